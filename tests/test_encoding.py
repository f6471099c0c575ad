"""Table-driven encoding tests: instance → expected shortest length / plans."""

import pytest

from conftest import toy_reach
from seeplan.planning.facts import failing_check_atoms
from seeplan.planning.planner import Deadline, Planner, Status, plan_problem
from seeplan.planning.validate import validate_plan
from seeplan.world import Orientation
from seeplan.world.checks import truth
from seeplan.world.loader import load_instance, parse_instance
from seeplan.world.random_instances import random_task_instance
from seeplan.world.stability import packaged_relation
from seeplan.world.task import Move, Plan

V, X, Y = Orientation.VERT, Orientation.HORIZ_X, Orientation.HORIZ_Y

SHORTEST = [
    # name, checks, expected shortest length
    ("instance1", False, 1),
    ("instance1", True, 2),
    ("instance2", False, 1),
    ("instance2", True, 1),
    ("instance3", False, 3),
    ("instance3", True, 4),
]


@pytest.mark.parametrize("name, checks, length", SHORTEST)
def test_shortest_lengths(name, checks, length):
    inst = load_instance(name)
    r = plan_problem(inst.problem, inst.shapes if checks else None)
    assert r.status is Status.SOLVED
    assert [len(p) for p in r.plans] == [length]


def test_instance1_blind_plans_are_all_infeasible():
    inst = load_instance("instance1")
    p = inst.problem
    r = plan_problem(p, n_plans=100, max_steps=1)
    assert len(r.plans) == 3  # the three orientations of move(obj1, loc_2x1, _)
    assert all(not validate_plan(p, plan, inst.shapes) for plan in r.plans)
    assert all(validate_plan(p, plan) for plan in r.plans)


def test_instance2_one_step_plans_are_exactly_the_three_orientations():
    inst = load_instance("instance2")
    r = plan_problem(inst.problem, inst.shapes, n_plans=100, max_steps=1)
    assert {plan for plan in r.plans} == {Plan((Move("obj1", "loc_2x1", r_),)) for r_ in (V, X, Y)}


def test_instance3_blind_shortest_plans_all_infeasible():
    inst = load_instance("instance3")
    r = plan_problem(inst.problem, n_plans=10_000, max_steps=3)
    assert r.plans and all(len(plan) == 3 for plan in r.plans)
    assert not any(validate_plan(inst.problem, plan, inst.shapes) for plan in r.plans)


def test_instance3_feasible_plans_end_with_a_standing_bolt():
    inst = load_instance("instance3")
    r = plan_problem(inst.problem, inst.shapes, n_plans=50)
    assert len(r.plans) == 50
    for plan in r.plans:
        assert validate_plan(inst.problem, plan, inst.shapes)
        assert plan.moves[-1] == Move("obj3", plan.moves[-1].to, V)


@pytest.mark.parametrize("checks", [False, True])
def test_enumeration_continues_to_longer_horizons_without_repeats(instance, checks):
    shapes = instance.shapes if checks else None
    r = plan_problem(instance.problem, shapes, n_plans=100)
    lengths = [len(p) for p in r.plans]
    assert lengths == sorted(lengths)
    assert len(set(r.plans)) == len(r.plans)
    assert all(validate_plan(instance.problem, plan, shapes) for plan in r.plans)


def test_no_plan_within_max_steps():
    inst = load_instance("instance3")
    r = plan_problem(inst.problem, inst.shapes, max_steps=3)
    assert r.status is Status.NO_PLAN and r.plans == []


def test_goal_already_true_gives_the_empty_plan():
    inst = parse_instance(
        "name: t\nobjects: {a: {shape: nut_m20, at: loc_1x1, orientation: vert}}\n"
        "goal: [{at: [a, loc_1x1]}]\nmax_steps: 2\n"
    )
    r = plan_problem(inst.problem, inst.shapes, n_plans=5)
    assert r.status is Status.SOLVED and r.plans == [Plan(())]


@pytest.mark.parametrize(
    "goal, length",
    [
        ("[{orientation: [a, horiz_x]}]", 1),
        ("[{at: [b, a]}]", 1),
        ("[{below: [b, a]}]", 1),
        ("[{below: [loc_0x2, a]}, {orientation: [a, vert]}]", 1),
        ("[{at: [a, b]}, {orientation: [b, horiz_y]}]", 2),
    ],
)
def test_goal_kinds(goal, length):
    inst = parse_instance(
        "name: t\nobjects:\n"
        "  a: {shape: nut_m30, at: loc_1x1, orientation: vert}\n"
        "  b: {shape: aluprofil_s40_100_gray, at: loc_2x2, orientation: horiz_x}\n"
        f"goal: {goal}\nmax_steps: 3\n"
    )
    r = plan_problem(inst.problem, inst.shapes)
    assert [len(x) for x in r.plans] == [length]
    assert validate_plan(inst.problem, r.plans[0], inst.shapes)


def test_timeout_reports_timeout():
    r = plan_problem(load_instance("instance3").problem, n_plans=10**9, timeout=0.3)
    assert r.status is Status.TIMEOUT
    assert r.time_s < 3.0


def test_seed_gives_reproducible_plans():
    inst = load_instance("instance1")
    a = plan_problem(inst.problem, inst.shapes, n_plans=5, seed=3).plans
    b = plan_problem(inst.problem, inst.shapes, n_plans=5, seed=3).plans
    assert a == b


@pytest.mark.parametrize("name", ["instance1", "instance3", "random2", "random5"])
def test_a_settled_planner_finds_the_plans_of_assigned_externals_and_declares_none(name):
    """Checks decided before grounding as facts (NONE, PRE, FILT) plan exactly as the same
    verdicts assigned to externals: every plan of every horizon up to the shortest, under the
    physics stability relation and a measured reach; and no check external is declared."""
    base = load_instance(name) if name.startswith("instance") else random_task_instance(int(name[-1]))
    inst = base.under(packaged_relation(base.catalogue)).under(toy_reach())
    p = inst.problem
    failing = failing_check_atoms(truth(inst.shapes.__getitem__, p.thresholds), p.objects, model=p.check_model)
    assert failing  # something fails, so the facts matter
    assigned, settled = Planner(p, levers=False), Planner(p, levers=False, settled=failing)
    assigned.assign(failing)
    plans: set = set()
    for h in range(p.max_steps + 1):
        plans = set(assigned.solve(h, Deadline(60)))
        assert set(settled.solve(h, Deadline(60))) == plans, h
        assert not assigned.interrupted and not settled.interrupted
        if plans:
            break
    assert plans  # the shortest horizon was reached
    checks = {"unstackable", "blocks", "overload"}
    assert not [s for s in settled.ctl.symbolic_atoms if s.is_external and s.symbol.name in checks]
    assert [s for s in assigned.ctl.symbolic_atoms if s.is_external and s.symbol.name in checks]
