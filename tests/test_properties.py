"""Property tests: the planner against a brute-force BFS on random small instances."""

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bfs import bfs_shortest_length
from seeplan.planning.planner import Status, plan_problem
from seeplan.planning.validate import validate_plan
from seeplan.world import Goal, Grid, Orientation, Problem, State
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.stability import packaged_relation
from seeplan.world.task import Instance

CATALOGUE = packaged_catalogue().shapes  # the packaged shapes, by name
PHYSICS = packaged_relation(packaged_catalogue())

SHAPES = sorted(CATALOGUE)


@st.composite
def instances(draw):
    grid = Grid(rows=draw(st.integers(2, 3)), cols=draw(st.integers(1, 3)))
    n = draw(st.integers(1, 3))
    names = [f"o{i}" for i in range(n)]
    cells = [c.name for c in grid.cells]
    at, ori = {}, {}
    for i, o in enumerate(names):
        free = [c for c in cells if c not in at.values()]
        tops = [b for b in names[:i] if b not in at.values()]
        at[o] = draw(st.sampled_from(free + tops))
        ori[o] = draw(st.sampled_from(list(Orientation)))
    locs = cells + names
    kinds = draw(st.lists(st.sampled_from(["below", "at", "orientation"]), min_size=1, max_size=2))
    below, at_goal, ori_goal = [], [], []
    for k in kinds:
        o = draw(st.sampled_from(names))
        if k == "below":
            below.append((draw(st.sampled_from(locs)), o))
        elif k == "at":
            at_goal.append((o, draw(st.sampled_from(locs))))
        else:
            ori_goal.append((o, draw(st.sampled_from(list(Orientation)))))
    problem = Problem(
        name="random",
        grid=grid,
        init=State.of(at, ori),
        goal=Goal(tuple(below), tuple(at_goal), tuple(ori_goal)),
        max_steps=draw(st.integers(0, 3)),
    )
    return Instance(problem, {o: CATALOGUE[draw(st.sampled_from(SHAPES))] for o in names})


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances(), st.booleans(), st.booleans())
def test_planner_matches_bfs_and_validator(inst, checks, towers):
    """(towers: under the packaged physics relation, which judges whole towers; the BFS decides every
    check in world.checks, the planner in checks.lp)"""
    if towers:
        inst = inst.under(PHYSICS)
    p, shapes = inst.problem, (inst.shapes if checks else None)
    expected = bfs_shortest_length(p, shapes)
    r = plan_problem(p, shapes, n_plans=5)
    if expected is None:
        assert r.status is Status.NO_PLAN
        return
    assert r.status is Status.SOLVED
    assert len(r.plans[0]) == expected
    assert len(set(r.plans)) == len(r.plans)
    for plan in r.plans:
        assert validate_plan(p, plan, shapes), (plan, validate_plan(p, plan, shapes))
