"""Invariants of the integration strategies, each run over every registered strategy."""


import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bfs import bfs_shortest_length
from conftest import toy_reach
from seeplan.feasibility import GroundTruth, Oracle, TruthJudge, simple_prior
from seeplan.planning.planner import Status, plan_problem
from seeplan.planning.validate import validate_plan
from seeplan.strategies import STRATEGIES, Options, run_strategy
from seeplan.world.loader import load_instance
from test_properties import instances

REACH = toy_reach()

VARIANTS = [(name, False) for name in STRATEGIES] + [("repl", True)]
IDS = [f"{n}{'-restart' if r else ''}" for n, r in VARIANTS]
CHECKED = [(n, r) for n, r in VARIANTS if n != "none"]
CHECKED_IDS = [f"{n}{'-restart' if r else ''}" for n, r in CHECKED]


def solve(inst, name, restart=False, prior="catalogue", **kw):
    oracle = Oracle(GroundTruth(inst.shapes))
    opts = Options(restart=restart, timeout=kw.pop("timeout", 300), prior=simple_prior(prior), **kw)
    return run_strategy(name, inst.problem, oracle, opts, TruthJudge(inst.problem, inst.shapes))


@pytest.fixture(params=VARIANTS, ids=IDS)
def variant(request):
    return request.param


@pytest.mark.parametrize("n_plans", [1, 20])
def test_feasible_plans_pass_the_validator(instance, variant, n_plans):
    r = solve(instance, *variant, n_plans=n_plans)
    for jp in r.plans:
        assert bool(validate_plan(instance.problem, jp.plan, instance.shapes)) is jp.feasible
        assert validate_plan(instance.problem, jp.plan)
    if variant[0] != "none":  # NONE returns plans unjudged by the strategy; the others only feasible ones
        assert all(jp.feasible for jp in r.plans) and r.feasible_plans == len(r.plans) >= 1


def test_no_plan_is_returned_twice(instance, variant):
    r = solve(instance, *variant, n_plans=60)
    plans = [jp.plan for jp in r.plans]
    assert len(set(plans)) == len(plans)
    assert [len(p) for p in plans] == sorted(len(p) for p in plans)


def test_same_seed_same_result(variant):
    p = load_instance("instance1")
    a = solve(p, *variant, n_plans=5, seed=7)
    b = solve(p, *variant, n_plans=5, seed=7)
    assert a.plans == b.plans
    assert (a.perception_queries, a.infeasible_plans, a.solver_calls) == (
        b.perception_queries,
        b.infeasible_plans,
        b.solver_calls,
    )


def test_seeds_change_the_solver_choices():
    p = load_instance("instance1")
    firsts = {solve(p, "pre", seed=s).plans[0].plan for s in range(6)}
    assert len(firsts) > 1


@pytest.mark.parametrize("name, restart", CHECKED, ids=CHECKED_IDS)
@pytest.mark.parametrize("instance_name, length", [("instance1", 2), ("instance2", 1), ("instance3", 4)])
def test_first_feasible_plan_length(name, restart, instance_name, length):
    r = solve(load_instance(instance_name), name, restart, n_plans=1)
    assert r.status is Status.SOLVED
    assert [len(jp.plan) for jp in r.plans] == [length]
    assert r.plans[0].feasible


def test_none_reports_the_blind_plan_judged_by_the_truth():
    r = solve(load_instance("instance1"), "none")
    assert r.perception_queries == 0
    assert len(r.plans) == 1 and len(r.plans[0].plan) == 1 and not r.plans[0].feasible
    assert r.infeasible_plans == 1 and r.feasible_plans == 0


@pytest.mark.parametrize("name", ["pre", "int"])
def test_pre_and_int_produce_no_infeasible_plan(instance, name):
    for n in (1, 100):
        assert solve(instance, name, n_plans=n).infeasible_plans == 0


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("prior, expected", [("catalogue", {"instance1": 1, "instance2": 0, "instance3": 3}),
                                             ("none", {"instance1": 1, "instance2": 0, "instance3": 4})])
def test_int_first_plan_asks_exactly_the_least_possible(instance, seed, prior, expected):
    r = solve(instance, "int", seed=seed, prior=prior)
    assert r.perception_queries == expected[instance.name]
    pre = solve(instance, "pre", seed=seed, prior=prior)
    assert pre.perception_queries == len(instance.problem.objects)


def test_the_prior_is_reported():
    r = solve(load_instance("instance1"), "int", prior="none")
    assert r.prior == "none" and r.stats_dict()["prior"] == "none"


@pytest.mark.parametrize("name, restart", [("filt", False), ("repl", False), ("repl", True), ("int", False)])
def test_instance2_first_plan_needs_no_query(name, restart):
    r = solve(load_instance("instance2"), name, restart)
    assert r.perception_queries == 0 and r.feasible_plans == 1


def test_int_asks_only_the_standing_bolt_in_front_of_the_goal_object_whatever_the_names():
    from seeplan.world.canonical import canonical
    from seeplan.world.task import Instance

    inst = load_instance("instance1")
    ren = canonical(inst.problem)
    renamed = Instance(ren.problem(inst.problem), {ren.forward[o]: s for o, s in inst.shapes.items()})
    for named in (inst, renamed):
        oracle = Oracle(GroundTruth(named.shapes))
        STRATEGIES["int"](named.problem, oracle, Options())
        assert len(oracle.known) == 1  # no query refutes the empty plan; one decides the reach check
        asked = oracle.known[0]
        assert named.problem.init.is_at[asked] == "loc_0x0" and named.shapes[asked].name == inst.shapes["sco1"].name


def test_filt_finishes_instance3():
    inst = load_instance("instance3")
    r = solve(inst, "filt", timeout=600)
    assert r.status is Status.SOLVED and len(r.plans[0].plan) == 4
    blind3 = plan_problem(inst.problem, n_plans=10**6, max_steps=3).plans
    assert len(blind3) > 100
    assert r.infeasible_plans >= len(blind3)  # every blind 3-step plan is checked and dropped
    assert not r.timed_out and validate_plan(inst.problem, r.plans[0].plan, inst.shapes)
    assert r.rejected and all(jp.why and not validate_plan(inst.problem, jp.plan, inst.shapes) for jp in r.rejected)


def test_timeout_is_reported_with_what_was_found():
    r = solve(load_instance("instance3"), "filt", timeout=0.3, n_plans=10**6)
    assert r.status is Status.TIMEOUT and r.timed_out
    assert r.time_total < 5


def test_no_plan_within_max_steps(variant):
    r = solve(load_instance("instance3"), *variant, max_steps=2)
    assert r.status is Status.NO_PLAN and r.plans == []


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances(), st.booleans())
def test_strategies_agree_with_bfs(inst, reach):
    """(reach: under a measured reach relation, whose checks read the part in the hand, on three sides)"""
    inst = inst.under(REACH) if reach else inst
    p = inst.problem
    expected = bfs_shortest_length(p, inst.shapes)
    for name, restart in CHECKED:
        r = solve(inst, name, restart, n_plans=3)
        if expected is None:
            assert r.status is Status.NO_PLAN, name
            continue
        assert r.status is Status.SOLVED, name
        assert len(r.plans[0].plan) == expected, name
        assert all(validate_plan(p, jp.plan, inst.shapes) for jp in r.plans), name
        if name in ("pre", "int"):
            assert r.infeasible_plans == 0


def test_oracle_counts_caches_and_times():
    p = load_instance("instance1")
    asked: list[str] = []

    class Counting(GroundTruth):
        def recognise(self, obj):
            asked.append(obj)
            return super().recognise(obj)

    o = Oracle(Counting(p.shapes, latency=0.01))
    assert o.shape("obj1") == o.shape("obj1") == p.shapes["obj1"]
    o.shape("sco1")
    assert asked == ["obj1", "sco1"]  # the second ask of obj1 is answered from the cache
    assert o.queries == 2 and o.known == ("obj1", "sco1")
    assert o.perception_time >= 0.02


def test_query_latency_counts_as_perception_time():
    p = load_instance("instance3")
    o = Oracle(GroundTruth(p.shapes, latency=0.05))
    r = STRATEGIES["pre"](p.problem, o, Options())
    assert r.time_perception >= 4 * 0.05
    assert r.time_total >= r.time_perception


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances(), st.booleans(), st.integers(0, 3))
def test_int_with_shapes_known_before_settles_them_and_finds_pres_plans(inst, reach, unknown):
    """Shapes given from an earlier look: INT's planner settles what they decide into facts (as
    PRE's are) and keeps externals for the rest; its plans of the shortest length are PRE's, all."""
    from seeplan.planning import knowing

    inst = inst.under(REACH) if reach else inst
    p = inst.problem
    expected = bfs_shortest_length(p, inst.shapes)
    settled = []
    built = knowing.KnowledgePlanner.__init__

    def spy(self, *a, **kw):
        built(self, *a, **kw)
        settled.append(self.settled)

    given = {o: inst.shapes[o] for o in sorted(p.objects)[unknown:]}
    runs = {}
    for name in ("pre", "int"):
        oracle = Oracle(GroundTruth(inst.shapes), given if name == "int" else None)
        opts = Options(n_plans=10**4, max_steps=expected or 0, prior=simple_prior("catalogue"))
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(knowing.KnowledgePlanner, "__init__", spy)
            runs[name] = run_strategy(name, p, oracle, opts, TruthJudge(p, inst.shapes))
    assert settled and (settled[0] or unknown > 0)  # every shape given: every basis is decided
    assert {jp.plan for jp in runs["int"].plans} == {jp.plan for jp in runs["pre"].plans}
    assert runs["int"].infeasible_plans == 0
