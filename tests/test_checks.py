"""The one check model: three-valued decisions, the encoding's check atoms
against world.checks, fail-first, and INT against the hindsight bound."""

from itertools import product

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import toy_reach
from seeplan.feasibility import CataloguePrior, GroundTruth, Knowledge, NoPrior, Oracle, simple_prior
from seeplan.planning.bound import least_queries
from seeplan.planning.hitting import least_queries_hitting
from seeplan.planning.planner import Planner
from seeplan.strategies import STRATEGIES, Options
from seeplan.world import Orientation, Thresholds
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.checks import Blocks, StackCheck, decide, known, plan_checks
from seeplan.world.stability import packaged_relation
from test_properties import instances

REACH = toy_reach(levels=True)  # format 3: raised neighbours checked at their levels

CATALOGUE = packaged_catalogue().shapes  # the packaged shapes, by name

V, X, Y = Orientation.VERT, Orientation.HORIZ_X, Orientation.HORIZ_Y
TH = Thresholds()
ALL = tuple(CATALOGUE.values())


def cands(**fixed):
    """Candidates: the named objects fixed to one shape, the rest any catalogue shape."""
    return lambda o: (CATALOGUE[fixed[o]],) if o in fixed else ALL


# (upper, r_u, lower, r_l, known shapes, expected: True fails, False passes, None open)
DECISIONS = [
    # nothing known: exactly the four orientation pairs no catalogue pair can stack
    *[("a", ru, "b", rl, {}, True) for ru, rl in ((X, V), (Y, V), (X, Y), (Y, X))],
    *[("a", ru, "b", rl, {}, None) for ru, rl in ((V, V), (V, X), (V, Y), (X, X), (Y, Y))],
    # a lower that offers no top decides the check alone, whatever lies on it
    *[("a", ru, "b", rl, {"b": "bolt_m20_100"}, True) for ru in Orientation for rl in Orientation],
    *[("a", ru, "b", rl, {"b": "nut_m20"}, True) for ru in Orientation for rl in (X, Y)],
    *[("a", ru, "b", rl, {"b": "tube_r20"}, True) for ru in Orientation for rl in (X, Y)],
    # a round upper lying has no contact face
    *[("a", ru, "b", rl, {"a": "bolt_m20_100"}, True) for ru in (X, Y) for rl in Orientation],
    # one shape known, the other still open
    ("a", V, "b", V, {"a": "bolt_m20_100"}, None),  # stable on an S40, not on a bolt
    ("a", V, "b", V, {"b": "nut_m30"}, False),  # anything standing rests on a standing M30 nut
    ("a", V, "b", V, {"b": "nut_m20"}, None),  # an M30 nut overhangs an M20 nut too far, a bolt does not
    ("a", X, "b", X, {"b": "aluprofil_s40_100_gray"}, None),  # a profile yes, a bolt no
    # both known: the rule itself
    ("a", V, "b", V, {"a": "bolt_m20_100", "b": "nut_m30"}, False),
    ("a", X, "b", X, {"a": "aluprofil_f20_100_gray", "b": "aluprofil_f20_100_black"}, False),
    ("a", X, "b", Y, {"a": "aluprofil_f20_100_gray", "b": "aluprofil_f20_100_black"}, True),
]


@pytest.mark.parametrize("upper, r_u, lower, r_l, fixed, expected", DECISIONS)
def test_stack_decisions_under_the_catalogue(upper, r_u, lower, r_l, fixed, expected):
    assert decide(StackCheck(upper, r_u, lower, r_l), cands(**fixed), TH) is expected


@pytest.mark.parametrize("r, fixed, expected", [
    (X, {}, False), (Y, {}, False),  # no catalogue object blocks a reach when lying
    (V, {}, None),  # a standing nut does not, a standing bolt does
    (V, {"b": "bolt_m20_100"}, True), (V, {"b": "aluprofil_f20_100_gray"}, True),
    (V, {"b": "nut_m30"}, False), (V, {"b": "tube_r20"}, False),
])
def test_blocks_decisions_under_the_catalogue(r, fixed, expected):
    assert decide(Blocks("b", r), cands(**fixed), TH) is expected


def test_no_prior_decides_nothing_without_every_shape():
    none = lambda o: None  # noqa: E731
    for ru, rl in product(Orientation, Orientation):
        assert decide(StackCheck("a", ru, "b", rl), none, TH) is None
    one = lambda o: (CATALOGUE["bolt_m20_100"],) if o == "b" else None  # noqa: E731
    assert decide(StackCheck("a", V, "b", V), one, TH) is None  # the paper: a check needs both shapes


@pytest.mark.parametrize("upper, lower", list(product(sorted(CATALOGUE), repeat=2)))
def test_decisions_with_every_shape_known_are_the_rule(upper, lower):
    shapes = {"a": CATALOGUE[upper], "b": CATALOGUE[lower]}
    for ru, rl in product(Orientation, Orientation):
        c = StackCheck("a", ru, "b", rl)
        assert decide(c, known(shapes.__getitem__), TH) is c.fails(shapes.__getitem__, TH)


def test_fail_first_asks_the_lower_object_of_a_stack():
    oracle = Oracle(GroundTruth({"a": CATALOGUE["nut_m20"], "b": CATALOGUE["bolt_m20_100"]}))
    kn = Knowledge(oracle, TH, CataloguePrior())
    check = StackCheck("a", V, "b", V)
    assert kn.fail_first([check]) == "b"
    assert kn.resolve(check) is True and oracle.known == ("b",)  # the bolt alone refutes it


def test_knowledge_refreshes_after_an_answer():
    oracle = Oracle(GroundTruth({"a": CATALOGUE["nut_m20"], "b": CATALOGUE["bolt_m20_100"]}))
    kn = Knowledge(oracle, TH, CataloguePrior())
    check = StackCheck("a", V, "b", V)
    assert kn.decide(check) is None
    oracle.shape("b")
    assert kn.decide(check) is True


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances(), st.integers(0, 3), st.booleans(), st.booleans())
def test_encoding_check_atoms_equal_the_world_checks(inst, seed, towers, reach):
    """(towers: under the packaged physics relation, whose carry checks follow every move onto an
    object; reach: under a measured reach relation, whose checks read the part in the hand on three sides, and
    a raised neighbour's level)"""
    inst = inst.under(packaged_relation(packaged_catalogue())) if towers else inst
    p = inst.under(REACH).problem if reach else inst.problem
    planner = Planner(p, seed=seed)
    for h in range(1, 4):
        models = planner.solve_checked(h)
        for k, (plan, atoms) in enumerate(models):
            expected = sorted(plan_checks(p.grid, p.init, plan.moves, model=p.check_model), key=lambda tc: (tc[0], str(tc[1])))
            assert atoms == expected, plan
            if k >= 30:
                break
        models.close()


PLAN_CAP = 2000  # plans enumerated per strategy: a 3-step, 3-object instance can have 10^5 of them


def _plan_set(inst, name, prior):
    r = STRATEGIES[name](inst.problem, Oracle(GroundTruth(inst.shapes)),
                         Options(n_plans=PLAN_CAP, prior=prior, timeout=120))
    return r, {jp.plan for jp in r.plans}


def _complete(a: set, b: set) -> tuple[set, set]:
    """Both sets whole when neither reached the cap; else the lengths both enumerated in full
    (plans come shortest first, so every length below the last one reached is complete)."""
    if len(a) < PLAN_CAP and len(b) < PLAN_CAP:
        return a, b
    top = min(max(map(len, a)), max(map(len, b)))
    return {p for p in a if len(p) < top}, {p for p in b if len(p) < top}


@settings(max_examples=30, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])  # the same examples every run: a suite time that does not swing
@given(instances(), st.sampled_from(["none", "catalogue"]), st.integers(0, 2))
def test_int_asks_at_least_the_bound_and_finds_the_plans_of_pre(inst, prior_name, seed):
    prior = simple_prior(prior_name)
    b = least_queries(inst, prior)
    assert least_queries_hitting(inst, prior).bound == b.bound  # the hitting-set form is the same bound
    first = STRATEGIES["int"](inst.problem, Oracle(GroundTruth(inst.shapes)), Options(seed=seed, prior=prior))
    assert first.perception_queries >= b.bound
    assert (len(first.plans[0].plan) if first.plans else None) == b.shortest
    pre, pre_plans = _plan_set(inst, "pre", prior)
    lazy, int_plans = _plan_set(inst, "int", prior)
    theirs, ours = _complete(pre_plans, int_plans)
    assert ours == theirs
    assert lazy.infeasible_plans == 0


def test_bound_reference_values():
    from seeplan.world.loader import load_instance

    expected = {("instance1", "none"): (1, ("sco1",)), ("instance1", "catalogue"): (1, ("sco1",)),
                ("instance2", "none"): (0, ()), ("instance2", "catalogue"): (0, ()),
                ("instance3", "none"): (4, None), ("instance3", "catalogue"): (3, None)}
    for (name, prior), (bound, cert) in expected.items():
        for form in (least_queries, least_queries_hitting):
            b = form(load_instance(name), simple_prior(prior))
            assert b.bound == bound, (name, prior, form)
            assert cert is None or b.certificate == cert
            assert len(b.certificate) == b.bound


def test_no_prior_is_the_papers_semantics():
    assert NoPrior().candidates("x", packaged_catalogue()) is None and len(CataloguePrior().candidates("x", packaged_catalogue())) == len(CATALOGUE)


def _scale_instance(grid, n, seed):
    from seeplan.experiments.scale import make_instance
    from seeplan.world.families import Variant
    rows, cols = (int(x) for x in grid.split("x"))
    return make_instance(Variant("shallow", rows, cols, n), seed, 10, packaged_catalogue())


@pytest.mark.parametrize("grid,n,seed", [("8x6", 6, 6000), ("5x3", 12, 12012)])
def test_the_hitting_set_bound_certifies_and_is_least(grid, n, seed):
    """Its certificate certifies (the subset form's own test) and no set of
    one object fewer does, so none smaller does (knowledge only adds
    decisions): exact on 12 objects, where the subset form is not run and
    shorter plans must be cut (3 rounds)."""
    from itertools import combinations

    from seeplan.planning.bound import _certifies, knowledge_of
    from seeplan.planning.knowing import KnowledgePlanner

    inst = _scale_instance(grid, n, seed)
    prior = simple_prior("catalogue")
    b = least_queries_hitting(inst, prior)
    assert n <= 8 or b.subsets_tried > 2  # rounds: the cuts were exercised
    if n <= 8:
        assert least_queries(inst, prior).bound == b.bound
    kp = KnowledgePlanner(inst.problem, knowledge_of(inst, prior, ()))
    kp.sync(knowledge_of(inst, prior, b.certificate))
    assert _certifies(kp, b.shortest, inst.problem.max_steps)
    for fewer in combinations(inst.problem.objects, b.bound - 1):
        kp.sync(knowledge_of(inst, prior, fewer))
        assert not _certifies(kp, b.shortest, inst.problem.max_steps)
