"""The levers (levers.lp) keep the plan set of the shortest horizon unchanged."""

from dataclasses import replace

import pytest

from seeplan.feasibility.judge import truth_decide
from seeplan.feasibility.oracle import GroundTruth, Oracle
from seeplan.planning.facts import failing_check_atoms
from seeplan.planning.planner import Deadline, Planner, enumerate_plans
from seeplan.strategies import Options, run_strategy
from seeplan.world.loader import load_instance
from seeplan.world.random_instances import random_task_instance
from seeplan.world.reach import RULE as RULE_REACH
from seeplan.world.shapes import Orientation
from seeplan.world.task import Goal, Instance


def _planner(inst, strategy, levers):
    """PRE's planner (the true checks, and the bound's rule 5 from them), or NONE's."""
    decide = truth_decide(inst)
    pre = strategy == "pre"
    planner = Planner(inst.problem, levers=levers, known=(lambda b: decide(b) is True) if pre else None)
    failing = []
    if pre:
        failing = failing_check_atoms(decide, inst.problem.objects, model=inst.problem.check_model)
        planner.assign(failing)
    return planner, (not failing and not inst.problem.goal.orientation, not failing)


def _plans(inst, strategy, levers):
    """The plans of the shortest horizon (as the planner with or without levers gives them)."""
    planner, (orient_free, cells_free) = _planner(inst, strategy, levers)
    plans, shortest = set(), None
    for plan in enumerate_plans(planner, 10**7, inst.problem.max_steps, Deadline(None), orient_free, cells_free):
        if shortest is not None and len(plan) > shortest:
            break
        shortest = len(plan)
        plans.add(plan)
    return plans, shortest


def _instances():
    out = [load_instance(n) for n in ("instance1", "instance2", "instance3")]
    out += [random_task_instance(s, max_steps=4) for s in range(25)]  # 30 instances in all
    # an orientation goal switches lever 2 off
    i1 = load_instance("instance1")
    out.append(Instance(replace(i1.problem, name="ori", goal=Goal(below=i1.problem.goal.below,
                                                                   orientation=(("obj1", Orientation.VERT),))), i1.shapes))
    # re-orient in place: away and back, the one double move a shortest plan may hold
    out.append(Instance(replace(i1.problem, name="turn", goal=Goal(at=(("obj1", "loc_0x1"),),
                                                                    orientation=(("obj1", Orientation.HORIZ_X),)),
                                max_steps=4), i1.shapes))
    return out


@pytest.mark.parametrize("strategy", ["none", "pre"])
def test_levers_keep_the_shortest_plan_set(strategy):
    compared = 0
    for inst in _instances():
        with_levers, h1 = _plans(inst, strategy, True)
        without, h0 = _plans(inst, strategy, False)
        assert h1 == h0 and with_levers == without, inst.problem.name
        compared += bool(without)
    assert compared >= 10


def test_the_first_plan_with_levers_is_a_shortest_plan():
    from seeplan.planning.validate import validate_plan

    for inst in _instances()[:8]:
        for strategy in ("none", "pre"):
            r = run_strategy(strategy, inst.problem, Oracle(GroundTruth(inst.shapes)), Options(levers=True))
            _, shortest = _plans(inst, strategy, False)
            if shortest is None:
                assert not r.plans
                continue
            plan = r.plans[0].plan
            assert len(plan) == shortest
            assert validate_plan(inst.problem, plan, inst.shapes if strategy == "pre" else None)


def _small_instances():
    """30 small random tasks (placements, stacks, two on one cell), plus an orientation
    and an at-goal that holds at the start but whose object must move (twice)."""
    out = [random_task_instance(s, max_steps=3) for s in range(100, 130)]
    i1 = load_instance("instance1")
    out.append(Instance(replace(i1.problem, name="turn", goal=Goal(at=(("obj1", "loc_0x1"),),
                                                                    orientation=(("obj1", Orientation.HORIZ_X),)),
                                max_steps=4), i1.shapes))
    return out


def _first_length(inst, strategy, levers):
    planner, (orient_free, cells_free) = _planner(inst, strategy, levers)
    first = next(enumerate_plans(planner, 1, inst.problem.max_steps, Deadline(None), orient_free, cells_free), None)
    return None if first is None else len(first)


def test_the_lower_bound_is_admissible_and_the_levers_keep_the_shortest_length():
    """The bound never exceeds breadth-first search's shortest length (ignoring the
    checks, which only lengthen plans), and the default planner (every lever on,
    starting at the bound) finds that length; with the true checks (and the bound's
    rule 5 from them, which raises it on some), the same length as the planner without levers."""
    from bfs import bfs_shortest_length
    from seeplan.world.lower_bound import lower_bound

    tight = solved = raised = 0
    for inst in _small_instances():
        shortest = bfs_shortest_length(inst.problem, None)
        lb = lower_bound(inst.problem)
        if shortest is not None:
            assert lb <= shortest, inst.problem.name
            tight += lb == shortest
            solved += 1
        assert _first_length(inst, "none", True) == shortest, inst.problem.name
        assert _first_length(inst, "pre", True) == _first_length(inst, "pre", False), inst.problem.name
        decide = truth_decide(inst)
        raised += lower_bound(inst.problem, lambda b, d=decide: d(b) is True) > lb  # rules 5, 6: PRE starts higher
    assert solved >= 25 and tight >= 10 and raised >= 3  # the bound is not trivially 0


def test_an_object_that_must_leave_and_come_back_counts_twice():
    from seeplan.world.lower_bound import least_moves

    turn = _small_instances()[-1].problem
    assert least_moves(turn) == {"obj1": 2}


TOWER_MOVED_WHOLE = """
name: tower_moved_whole
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: aluprofil_s40_100_gray, at: loc_1x1, orientation: horiz_x}
  obj2: {shape: nut_m30, at: obj1, orientation: vert}
goal:
  - below: [loc_3x1, obj1]
  - below: [obj1, obj2]
max_steps: 4
"""


def test_a_part_whose_goal_holds_but_whose_support_moves_counts_twice():
    """A nut on a profile, the profile to go to another cell with the nut still on it: the nut
    must leave and come back (when it first moves it is its column's clear top, so nothing above
    the profile is free for it).  The bound is 3, the shortest length without the levers."""
    from seeplan.world.loader import parse_instance
    from seeplan.world.lower_bound import least_moves, lower_bound

    inst = parse_instance(TOWER_MOVED_WHOLE)
    assert least_moves(inst.problem) == {"obj1": 1, "obj2": 2}
    assert lower_bound(inst.problem) == 3 == _first_length(inst, "none", False)


BLOCKED_BOTH_WAYS = """
name: blocked_both_ways
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: nut_m30, at: loc_2x2, orientation: vert}
  obj2: {shape: aluprofil_s40_100_gray, at: loc_1x1, orientation: vert}
  obj3: {shape: bolt_m20_100, at: loc_3x0, orientation: vert}
  obj4: {shape: aluprofil_s40_100_gray, at: loc_3x1, orientation: horiz_x}
goal:
  - below: [loc_4x0, obj1]
max_steps: 4
"""


def test_a_known_blocker_in_front_of_a_pick_or_a_goal_cell_moves():
    """Rule 5 of the bound: a nut to go to loc_4x0, a standing profile in front of it (loc_1x1)
    and a standing bolt in front of its goal cell (loc_3x0): both move, so 3 moves, the bare
    encoding's shortest length under the true checks (no bound, no levers) and PRE's first (the
    bound against breadth-first search: the small deep tasks' test); a lying profile in front of
    nothing that moves, and a bound that knows nothing of the checks, add none."""
    from seeplan.world.checks import truth
    from seeplan.world.loader import parse_instance
    from seeplan.world.lower_bound import least_moves, lower_bound

    inst = parse_instance(BLOCKED_BOTH_WAYS)
    p, th = inst.problem, inst.problem.thresholds
    decide = truth(inst.shapes.__getitem__, th)
    blocks = lambda b: decide(b) is True  # noqa: E731
    assert least_moves(p) == {"obj1": 1} and lower_bound(p) == 1
    assert least_moves(p, blocks) == {"obj1": 1, "obj2": 1, "obj3": 1}
    assert lower_bound(p, blocks) == 3 == _first_length(inst, "pre", False) == _first_length(inst, "pre", True)


COLUMN_TOO_WEAK = """
name: column_too_weak
grid: {rows: 5, cols: 3}
objects:
  nut: {shape: nut_m20, at: loc_2x1, orientation: horiz_x}
  a: {shape: bolt_m20_100, at: loc_0x0, orientation: horiz_x}
  b: {shape: aluprofil_s40_100_black, at: loc_0x2, orientation: horiz_x}
  c: {shape: aluprofil_f20_100_black, at: loc_4x0, orientation: horiz_x}
  d: {shape: aluprofil_s40_100_gray, at: loc_4x2, orientation: horiz_y}
goal:
  - below: [loc_2x1, a]
  - below: [a, b]
  - below: [b, c]
  - below: [c, d]
max_steps: 6
"""


def test_a_goal_column_too_weak_for_the_tower_has_its_top_moved():
    """Rule 6 of the bound: a tower of 4 to stand at loc_2x1, where a lying nut is known (under
    the measured relation) not to bear 4 parts: the nut moves, so 5 moves, the length of PRE
    without the bound or levers; the relation of pairs (no loads) and a bound that knows nothing
    of the checks add none.  (A replan of two towers among 20 objects refuted the horizon below
    its shortest in 2 s with this rule, 21 s without.)"""
    from seeplan.world.checks import truth
    from seeplan.world.loader import parse_instance
    from seeplan.world.lower_bound import least_moves, lower_bound
    from seeplan.world.stability import packaged_relation

    pairs = parse_instance(COLUMN_TOO_WEAK)
    inst = pairs.under(packaged_relation(pairs.catalogue))
    p = inst.problem
    decide = truth(inst.shapes.__getitem__, p.thresholds)
    known = lambda b: decide(b) is True  # noqa: E731
    assert set(least_moves(p)) == {"a", "b", "c", "d"}
    assert set(least_moves(p, known)) == {"nut", "a", "b", "c", "d"}
    assert lower_bound(p, known) == 5 == _first_length(inst, "pre", False) == _first_length(inst, "pre", True)
    decide_pairs = truth(pairs.shapes.__getitem__, pairs.problem.thresholds)
    assert set(least_moves(pairs.problem, lambda b: decide_pairs(b) is True)) == {"a", "b", "c", "d"}


BESIDE_THE_TOWER = """
name: beside_the_tower
grid: {rows: 5, cols: 3}
objects:
  bolt: {shape: bolt_m20_100, at: loc_0x0, orientation: vert}
  a: {shape: aluprofil_f20_100_gray, at: loc_0x2, orientation: horiz_x}
  b: {shape: aluprofil_f20_100_black, at: loc_2x0, orientation: horiz_x}
  c: {shape: aluprofil_f20_100_gray, at: loc_2x2, orientation: horiz_y}
  wall: {shape: aluprofil_s40_100_black, at: loc_3x1, orientation: WALL}
goal:
  - below: [loc_4x2, bolt]
  - below: [bolt, a]
  - below: [a, b]
  - below: [b, c]
max_steps: 6
"""


@pytest.mark.parametrize(("wall", "moves"), [("vert", 5), ("horiz_x", 4)])
def test_a_part_beside_a_goal_tower_that_leaves_a_tower_part_no_way_to_bear_it_moves(wall, moves):
    """Rule 7 of the bound, under the measured relations: a tower of a bolt and three profiles
    to stand at loc_4x2, with a profile on loc_3x1, diagonally in front of it.  Standing, it
    blocks the hand placing a lying profile there, and the first profile, standing, cannot bear
    the two above it on any support but the table and that wall: so the wall moves, 5 moves.
    Lying, it blocks nothing: 4.  Rule 5 alone counts neither, and the bound equals the length of
    PRE without the bound or levers."""
    from seeplan.physics.reach import physics_reach
    from seeplan.world.checks import truth
    from seeplan.world.loader import parse_instance
    from seeplan.world.lower_bound import least_moves, lower_bound
    from seeplan.world.stability import packaged_relation

    pairs = parse_instance(BESIDE_THE_TOWER.replace("WALL", wall))
    inst = pairs.under(packaged_relation(pairs.catalogue)).under(physics_reach(pairs.catalogue))
    p = inst.problem
    decide = truth(inst.shapes.__getitem__, p.thresholds)
    known = lambda b: decide(b) is True  # noqa: E731
    assert ("wall" in least_moves(p, known)) is (moves == 5)
    assert lower_bound(p, known) == moves == _first_length(inst, "pre", False) == _first_length(inst, "pre", True)
    rule = inst.under(RULE_REACH)  # the rule's reach blocks whatever the part: rule 5 decides, rule 7 adds nothing
    decide_rule = truth(rule.shapes.__getitem__, rule.problem.thresholds)
    assert lower_bound(rule.problem, lambda b: decide_rule(b) is True) <= _first_length(rule, "pre", False)


def test_int_raises_its_bound_when_an_answer_shows_a_blocker():
    """INT knows no shape at the start (bound 1); once its answers show the two blockers, its
    search starts again from the bound they give (3), PRE's length, and asks only those two."""
    from seeplan.endtoend.instance import plan_instance
    from seeplan.world.loader import parse_instance

    r = plan_instance(parse_instance(BLOCKED_BOTH_WAYS), "int", Options())
    assert (r.status.value, len(r.plans[0].plan), r.from_horizon, r.perception_queries) == ("solved", 3, 3, 2)


def test_int_asks_first_among_equally_likely_the_answer_that_may_raise_its_bound():
    """Loop study episode 47 (two towers of four among 20): two objects as likely to refute INT's
    first candidate, one of them standing in front of a part that must move.  Asking that one
    first raises the bound (rule 5) and skips a horizon's search (INT: 160 s to 53 s, the same
    9 queries).  ``in_the_way`` names the objects whose answers may raise the bound."""
    from seeplan.feasibility.knowledge import Knowledge
    from seeplan.feasibility.priors import CataloguePrior
    from seeplan.world.checks import ReachCheck
    from seeplan.world.loader import parse_instance
    from seeplan.world.lower_bound import in_the_way

    inst = parse_instance(BLOCKED_BOTH_WAYS)
    assert in_the_way(inst.problem) == {"obj2", "obj3"}
    kn = Knowledge(Oracle(GroundTruth(inst.shapes)), inst.problem.thresholds, CataloguePrior())
    V = Orientation.VERT
    checks = [ReachCheck("obj2", "loc_1x1", V, "obj1", "loc_2x2"), ReachCheck("obj4", "loc_1x1", V, "obj1", "loc_2x2")]
    assert kn.fail_first(checks) == "obj2" and kn.fail_first(checks, prefer=frozenset({"obj4"})) == "obj4"


def test_a_horizon_below_the_first_is_tested_when_solved():
    """The goal test of a horizon below the lower bound is grounded only when that horizon is
    solved; solved, it finds what the planner without levers finds there: nothing."""
    checked = 0
    for inst in _small_instances():
        planner = Planner(inst.problem)
        for h in range(planner.first_horizon):
            assert next(iter(planner.solve(h)), None) is None, inst.problem.name
            assert next(iter(Planner(inst.problem, levers=False).solve(h)), None) is None
            checked += 1
        if planner.first_horizon:  # and the horizons above still find their plans
            assert _first_length(inst, "none", True) == _first_length(inst, "none", False)
    assert checked >= 10
