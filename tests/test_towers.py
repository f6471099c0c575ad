"""Whole towers: what each stack carries (the load relation), decided in one
place (world.checks), and the same in the ASP, INT and the PDDL export."""

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

import seeplan
from conftest import needs
from seeplan.cli import app
from seeplan.experiments.physics_study import StudySettings, study_instances, tower_height
from seeplan.feasibility.judge import truth_decide, truth_failures
from seeplan.planning.planner import plan_problem
from seeplan.planning.validate import validate_plan
from seeplan.world import Goal, Grid, Problem
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.checks import CarryCheck, StackCheck, carry_checks, move_checks
from seeplan.world.geometry import CheckModel, Thresholds
from seeplan.world.loader import load_instance
from seeplan.world.lower_bound import unreachable_goals
from seeplan.world.shapes import Orientation
from seeplan.world.stability import MAX_LOAD, RelationError, packaged_relation, parse_relation
from seeplan.world.state import State
from seeplan.world.task import Instance, Move, Plan
from test_stability import LAB, _lab_relation

V, X, Y = Orientation.VERT, Orientation.HORIZ_X, Orientation.HORIZ_Y


def _loads(carries=lambda x, rx, y, ry: 1 if y is None else 0) -> dict:
    """A made-up load section for the lab relation: on the table one object carries one, on the box none."""
    rel = parse_relation(json.dumps(_lab_relation()), "lab.json", LAB)
    stacks = [(x, r.value, None, None) for x in LAB.names for r in Orientation]
    stacks += [k for k, (stood, n) in rel.table.items() if stood >= 19]
    rows = []
    for x, rx, y, ry in stacks:
        c = carries(x, rx, y, ry)
        stood = [10] * c + ([3] if c < MAX_LOAD else [])
        rows.append({"lower": x, "lower_orientation": rx, "support": y, "support_orientation": ry,
                     "trials": 10, "stood": stood, "carries": c})
    return {**_lab_relation(), "loads": {"parameters": {"trials": 10, "min_share": 0.95, "max_load": MAX_LOAD},
                                         "stacks": rows}}


def test_a_move_onto_a_tower_checks_the_load_of_every_object_under_it():
    s = State.of({"a": "loc_0x0", "b": "a", "c": "b", "d": "loc_1x0"}, {"a": V, "b": X, "c": Y, "d": V})
    assert carry_checks(s, "c") == [CarryCheck("c", Y, "b", X, 1), CarryCheck("b", X, "a", V, 2),
                                    CarryCheck("a", V, None, None, 3)]
    grid = load_instance("instance1").problem.grid
    checks = move_checks(grid, s, Move("d", "c", V), model=CheckModel(towers=True))
    assert checks[0] == StackCheck("d", V, "c", Y) and checks[1:4] == carry_checks(s, "c")
    assert not any(isinstance(c, CarryCheck) for c in move_checks(grid, s, Move("d", "c", V), model=CheckModel()))
    assert not any(isinstance(c, CarryCheck) for c in move_checks(grid, s, Move("c", "loc_2x0", V), model=CheckModel(towers=True)))


def test_a_relation_with_loads_decides_carry_checks():
    rel = parse_relation(json.dumps(_loads()), "lab.json", LAB)
    th = Thresholds(stability=rel)
    box = LAB.shapes["box_50"]
    assert rel.has_loads and not parse_relation(json.dumps(_lab_relation()), "lab.json", LAB).has_loads
    assert not CarryCheck("a", V, None, None, 1).fails(lambda o: box, th)
    assert CarryCheck("a", V, None, None, 2).fails(lambda o: box, th)
    assert CarryCheck("a", V, "b", V, 1).fails(lambda o: box, th)  # on the box, nothing more
    anything = parse_relation(json.dumps(_loads(lambda *k: MAX_LOAD)), "lab.json", LAB)
    assert not CarryCheck("a", V, "b", V, MAX_LOAD).fails(lambda o: box, Thresholds(stability=anything))


@pytest.mark.parametrize("damage, words", [
    (lambda d: d["loads"].pop("stacks"), "loads: needs"),
    (lambda d: d["loads"]["stacks"].pop(), "stacks missing"),
    (lambda d: d["loads"]["stacks"][0].update(carries=2), "carries 2, but its trials stood"),
    (lambda d: d["loads"]["stacks"][0].update(trials=5), "the parameters say 10"),
    (lambda d: d["loads"]["stacks"][0].update(support="nowhere", support_orientation="vert"), "not a stack"),
    (lambda d: d["loads"]["parameters"].update(max_load=9), "max_load must be"),
])
def test_a_bad_load_section_is_one_line(damage, words):
    data = _loads()
    damage(data)
    with pytest.raises(RelationError) as e:
        parse_relation(json.dumps(data), "lab.json", LAB)
    assert words in str(e.value) and "\n" not in str(e.value), str(e.value)


PHYSICS = packaged_relation(packaged_catalogue())
GOLDEN = Path(__file__).resolve().parent / "golden" / "study_towers.json"  # benchmarks/bench_towers.py --golden


def _study_towers() -> dict:
    return {i.name: i for i in study_instances(StudySettings()) if tower_height(i) >= 3}


def test_the_tower_check_refuses_the_study_towers_that_topple():
    """The pair relation's shortest plans of the physics study's towers, replayed in MuJoCo
    (tests/golden/study_towers.json): under the relation with its loads, every plan whose tower
    fell is refused, by a carry check only (its pairs stand).  (The issue's second target, that
    95 % of those that stood are allowed, is not met: 92 of 115; bench_towers.py measures it.)"""
    assert PHYSICS.has_loads
    insts, rows = _study_towers(), json.loads(GOLDEN.read_text())
    fell = [r for r in rows if not r["replayed"]]
    assert fell
    for row in fell:
        inst = insts[row["instance"]].under(PHYSICS)
        plan = Plan(tuple(Move(o, t, Orientation(r)) for o, t, r in row["plan"]))
        fails = truth_failures(inst.problem, plan, inst.shapes).failures
        assert fails and all(isinstance(c, CarryCheck) for _, c in fails), row


def _tiny_tower() -> Instance:
    """The study's toppling tower3-102 in small: a standing profile, a standing bolt on it, a
    40 mm profile on the bolt.  The pairs stand; the bolt on the standing profile bears nothing."""
    init = State.of({"a": "loc_0x0", "b": "loc_1x0", "c": "loc_0x1"}, {"a": V, "b": V, "c": X})
    goal = Goal(below=(("loc_1x1", "a"), ("a", "b"), ("b", "c")))
    shapes = {"a": "aluprofil_f20_100_black", "b": "bolt_m20_100", "c": "aluprofil_s40_100_black"}
    cat = packaged_catalogue()
    return Instance(Problem("tiny-tower", Grid(rows=2, cols=2), init, goal, 5),
                    {o: cat.shape(s) for o, s in shapes.items()}).under(PHYSICS)


def test_fd_and_int_plan_a_tower_the_loads_allow_as_clingo_does():
    """A tower whose pair-relation plan the loads refuse: Fast Downward over the PDDL export (its
    rooms) finds clingo's shortest length, INT its plans, none infeasible, all valid under the loads."""
    needs("up_fast_downward")
    from seeplan.planning.peers import PeerPool, run_peer

    inst = _tiny_tower()
    want = plan_problem(inst.problem, inst.shapes, n_plans=1).plans[0]
    assert not truth_failures(inst.problem, want, inst.shapes).failures
    standing = Plan((Move("a", "loc_1x1", V), Move("b", "a", V), Move("c", "b", Y)))
    refused = truth_failures(inst.problem, standing, inst.shapes).failures
    assert [c for _, c in refused] == [CarryCheck("b", V, "a", V, 1)]  # the pairs' plan
    with PeerPool() as pool:
        r = run_peer(inst.problem, "fd", 1, truth_decide(inst), 120, pool)
    assert r.status == "solved" and len(r.plans[0]) == len(want), r
    assert validate_plan(inst.problem, r.plans[0], inst.shapes)
    run = seeplan.plan(inst, strategy="int", plans=3, stability=PHYSICS)
    assert run.plans and {len(p) for p in run.plans} == {len(want)} and all(jp.feasible for jp in run.result.plans)


def test_physics_towers_quick_measures_the_stacks_on_the_table(tmp_path):
    pytest.importorskip("mujoco")
    r = CliRunner().invoke(app, ["physics", "towers", "--quick", "--workers", "1", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    text = (tmp_path / "towers.txt").read_text()
    assert "24 stacks" in text and "bolt_m20_100" in text
    assert not (tmp_path / "relation.json").exists()  # a smoke test is not a relation
    bolt_lying = next(line for line in text.splitlines() if "bolt_m20_100" in line and "horiz_x" in line)
    assert bolt_lying.split()[2] == "0"  # a round part lying offers no top: it carries nothing


def _tower_on(bottom: str) -> Instance:
    """Three parts to stand on ``bottom``, which is to lie along x."""
    names = {"a": bottom, "b": "aluprofil_f20_100_black", "c": "nut_m20", "d": "aluprofil_f20_100_gray"}
    init = State.of({"a": "loc_0x0", "b": "loc_0x1", "c": "loc_0x2", "d": "loc_1x0"}, {"a": X, "b": Y, "c": V, "d": Y})
    goal = Goal(below=(("a", "b"), ("b", "c"), ("c", "d")), orientation=(("a", X),))
    cat = packaged_catalogue()
    return Instance(Problem("tower-on-lying", Grid(rows=2, cols=3), init, goal, 9),
                    {o: cat.shape(s) for o, s in names.items()}).under(PHYSICS)


def test_a_goal_part_that_offers_no_top_has_no_plan_at_the_first_horizon_and_is_named():
    """Nothing is on the standing bolt at the start and a goal puts a part above it: some move puts
    a part directly onto it, and no part can stand on a standing bolt.  INT and PRE end at their
    first horizon; the loop asks the bolt again, not the part that was to go on it."""
    from seeplan.endtoend.asking import doubted_shapes

    cat = packaged_catalogue()
    init = State.of({"a": "loc_0x0", "b": "loc_0x1", "c": "loc_1x0"}, {"a": V, "b": Y, "c": V})
    goal = Goal(below=(("a", "b"),), orientation=(("a", V),))
    for bottom, nothing in (("bolt_m20_100", False), ("aluprofil_s40_100_black", True)):
        inst = Instance(Problem("on-a-bolt", Grid(rows=2, cols=3), init, goal, 6),
                        {"a": cat.shape(bottom), "b": cat.shape("nut_m20"), "c": cat.shape("nut_m30")})
        assert (unreachable_goals(inst.problem, truth_decide(inst)) == []) is nothing
        assert doubted_shapes(inst.problem, inst.shapes) == ([] if nothing else ["a"])
        for strategy in ("int", "pre"):
            r = seeplan.plan(inst, strategy=strategy, stability="rule", reach="rule").result
            assert (r.status.value == "solved") is nothing, (bottom, strategy)
            assert nothing or r.horizon == r.from_horizon


def test_a_goal_part_that_cannot_bear_the_goal_above_it_has_no_plan_and_is_named():
    """Goals below hold through stacks, so three goal parts above a lying bolt end in its
    column: at the last one's placement the bolt bears three parts or more, which it cannot, on
    any support.  INT ends with no plan at its first horizon (it searched to horizon 9 before),
    and the loop names the bolt's shape as the one to ask again.  On a lying 40 mm profile,
    the tower is built.  (Under the rule's reach: under the measured one, raised neighbours refute
    the first horizon before any answer, so INT learns the bolt's shape one horizon later.)"""
    from seeplan.endtoend.asking import doubted_shapes

    wrong, right = _tower_on("bolt_m20_100"), _tower_on("aluprofil_s40_100_black")
    unreachable = unreachable_goals(wrong.problem, truth_decide(wrong))
    assert unreachable == [CarryCheck("a", X, None, None, 3)]
    assert unreachable_goals(right.problem, truth_decide(right)) == []
    assert doubted_shapes(wrong.problem, wrong.shapes) == ["a"] and doubted_shapes(right.problem, right.shapes) == []
    r = seeplan.plan(wrong, strategy="int", stability=PHYSICS, reach="rule").result
    assert r.status.value == "no_plan" and r.horizon == r.from_horizon
    assert seeplan.plan(right, strategy="int", stability=PHYSICS, reach="rule").plans
    assert seeplan.plan(wrong, strategy="int", stability=PHYSICS).result.status.value == "no_plan"
