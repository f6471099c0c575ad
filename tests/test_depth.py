"""Deep tasks: the families' generators, and the planner's shortest plans on
them equal to an exhaustive search over the world's own transitions."""

import pytest

from bfs import bfs_shortest_plans
from seeplan.feasibility.judge import truth_decide
from seeplan.physics.reach import physics_reach
from seeplan.planning.facts import failing_check_atoms
from seeplan.planning.planner import Deadline, Planner, enumerate_plans
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.families import DEEP, FamilyError, Variant, deep_instance, family_names
from seeplan.world.geometry import stable
from seeplan.world.goal_towers import goal_towers, unbuildable_towers
from seeplan.world.lower_bound import lower_bound
from seeplan.world.shapes import Orientation
from seeplan.world.stability import RULE, packaged_relation

PHYSICS = packaged_relation(packaged_catalogue())
REACH = physics_reach(packaged_catalogue())
SMALL = [Variant("towers", 2, 3, 4, (3,)), Variant("towers", 3, 3, 5, (3,)), Variant("two-towers", 2, 4, 5, (2, 2)),
         Variant("crowded", 2, 3, 5, (2,)), Variant("rearrange", 2, 3, 4, (2,)), Variant("rearrange", 2, 3, 5, (3,))]


def _small(n_seeds: int = 5):
    """Under the rule's stability and reach, the measured stability (odd seeds), and the measured
    reach too (seeds 3, 7, ...: the bound's rule 7 then applies)."""
    return [_small_instance(v, s) for v in SMALL for s in range(n_seeds)]


def _small_instance(v: Variant, s: int):
    inst = deep_instance(v, s, stability=PHYSICS if s % 2 else RULE)
    return inst.under(REACH) if s % 4 == 3 else inst


def _chains(goal):
    """The towers of a goal of below items, bottom first (a cell, then objects)."""
    up = {lower: upper for lower, upper in goal.below}
    return [[c, *_above(up, c)] for c in {lo for lo, _ in goal.below} - {u for _, u in goal.below}]


def _above(up, x):
    out = []
    while x in up:
        x = up[x]
        out.append(x)
    return out


def _part_on_part(chain, shapes, th) -> bool:
    """Some orientations stand every object of ``chain`` (bottom first) on the one below it."""
    ok = {r: True for r in Orientation}
    for lower, upper in zip(chain, chain[1:], strict=False):
        ok = {r: any(okl and stable(shapes[upper], r, shapes[lower], rl, th) for rl, okl in ok.items()) for r in ok}
    return any(ok.values())


@pytest.mark.parametrize("variant", [v for vs in DEEP.values() for v in vs], ids=lambda v: v.label)
def test_every_deep_variant_is_seeded_and_its_towers_can_stand(variant):
    a, b = deep_instance(variant, 3, stability=PHYSICS), deep_instance(variant, 3, stability=PHYSICS)
    assert a == b and a.name != deep_instance(variant, 4, stability=PHYSICS).name
    p = a.problem
    assert len(p.objects) == variant.objects and not p.goal.holds(p.init)
    assert p.max_steps >= lower_bound(p)
    if variant.family == "rearrange":
        held = {loc: o for o, loc in p.init.at}
        assert len(p.goal.at) == variant.param[0] == len({loc for _, loc in p.goal.at})
        assert all(loc in held and held[loc] != o for o, loc in p.goal.at)  # each to a cell another holds
        return
    towers = _chains(p.goal)
    assert sorted(len(t) - 1 for t in towers) == sorted(variant.param)
    for cell, *chain in towers:
        assert p.init.on(cell) is None  # a free cell
        assert _part_on_part(chain, a.shapes, p.thresholds), (a.name, chain)  # under the relation in use
    # the world's reading of the same towers (the loop's doubt): each stands part on part, loads and all;
    # a wrong answer for a part that leaves no orientations standing each on the one below brings it down
    assert sorted(goal_towers(p)) == sorted(tuple(chain) for _, *chain in towers)
    assert unbuildable_towers(p, a.shapes) == []
    for _, *chain in towers:
        for o, x in ((o, x) for o in chain for x in p.catalogue.shapes.values()):
            wrong = {**a.shapes, o: x}
            if not _part_on_part(chain, wrong, p.thresholds):
                assert tuple(chain) in unbuildable_towers(p, wrong), (chain, o, x.name)
                assert tuple(chain) not in unbuildable_towers(p, {u: y for u, y in wrong.items() if u != o})  # not all known


def test_families_are_named_once_and_bad_names_get_one_line():
    assert family_names("rearrange,shallow,rearrange") == ("shallow", "rearrange")
    assert family_names("all")[0] == "shallow" and set(family_names("deep")) == set(DEEP)
    for bad in ("", "towers,", "tower"):
        with pytest.raises(FamilyError) as e:
            family_names(bad)
        assert "\n" not in str(e.value)


def _shortest_plans(inst, checks: bool, levers: bool = True):
    p = inst.problem
    decide = truth_decide(inst)
    planner = Planner(p, levers=levers, known=(lambda b: decide(b) is True) if checks else None)
    failing = failing_check_atoms(decide, p.objects, model=p.check_model) if checks else []
    planner.assign(failing)
    plans, shortest = set(), None
    for plan in enumerate_plans(planner, 10**6, p.max_steps, Deadline(None), not failing and not p.goal.orientation,
                                not failing):
        if shortest is not None and len(plan) > shortest:
            break
        shortest = len(plan)
        plans.add(plan.moves)
    return shortest, plans


@pytest.mark.parametrize("checks", [False, True], ids=["none", "pre"])
def test_the_planner_finds_every_shortest_plan_of_small_deep_tasks(checks):
    """On at least 30 small deep tasks (those with at most 600 shortest plans), with the true
    checks and without: the planner's first length and its set of shortest plans, every lever on
    and the bare encoding alike, are those of an exhaustive search over the world's transitions
    (seeplan.world.transitions), not the encoding's."""
    compared = deep = 0
    for inst in _small(6):
        try:
            length, reference = bfs_shortest_plans(inst.problem, inst.shapes if checks else None, limit=600)
        except ValueError:  # too many to enumerate here
            continue
        assert _shortest_plans(inst, checks) == (length, reference), inst.name
        assert _shortest_plans(inst, checks, levers=False) == (length, reference), inst.name
        compared += 1
        deep += length is not None and length >= 3
    assert compared >= 30 and deep >= 20, (compared, deep)


def test_a_cycle_of_at_goals_costs_one_move_more_and_the_bound_stays_admissible():
    """Two objects that swap cells need three moves, not two; on 30 small rearrangements (cycles
    among them) the bound never exceeds the exhaustive shortest length, and is often exact."""
    from seeplan.world.loader import parse_instance
    from seeplan.world.lower_bound import at_cycles

    swap = parse_instance("name: swap\nobjects:\n  a: {shape: nut_m20, at: loc_0x0, orientation: vert}\n"
                          "  b: {shape: nut_m20, at: loc_0x1, orientation: vert}\n"
                          "goal: [{at: [a, loc_0x1]}, {at: [b, loc_0x0]}]\nmax_steps: 4\n")
    assert at_cycles(swap.problem) == [("a", "b")] and lower_bound(swap.problem) == 3
    assert bfs_shortest_plans(swap.problem, None)[0] == 3
    cycles = tight = 0
    for v in (Variant("rearrange", 2, 3, 4, (2,)), Variant("rearrange", 2, 2, 4, (3,))):
        for s in range(15):
            p = deep_instance(v, s).problem
            shortest = bfs_shortest_plans(p, None, limit=10**6)[0]
            assert shortest is not None and lower_bound(p) <= shortest, p.name
            cycles += bool(at_cycles(p))
            tight += lower_bound(p) == shortest
    assert cycles >= 5 and tight >= 20


def test_a_cheapest_plan_search_that_finds_none_within_its_limit_still_finds_one(monkeypatch):
    """INT's candidate search (:meth:`Planner.best`) with a conflict limit too small to find any
    plan: the first plan at any cost, then bettered within the limit; never a cost below the
    proven optimum's, and the optimum's own cost when it says proven."""
    from seeplan.feasibility import simple_prior
    from seeplan.planning.bound import knowledge_of
    from seeplan.planning.knowing import KnowledgePlanner

    taken = []
    first = Planner._first_then_improved
    monkeypatch.setattr(Planner, "_first_then_improved", lambda self, *a: taken.append(1) or first(self, *a))
    prior = simple_prior("catalogue")
    for inst in [deep_instance(v, s, stability=PHYSICS) for v in SMALL for s in range(2)]:
        def fresh(inst=inst):
            return KnowledgePlanner(inst.problem, knowledge_of(inst, prior, ()))
        exact = fresh()
        h = next(h for h in range(exact.planner.first_horizon, inst.problem.max_steps + 1)
                 if exact.best(h) is not None)
        _, least, proven = exact.best(h)
        assert proven
        found = fresh().best(h, conflicts=1)
        assert found is not None, inst.name
        plan, cost, says_proven = found
        assert 0 < len(plan.moves) <= h and cost >= least and (cost == least or not says_proven), inst.name
    assert len(taken) >= len(SMALL), taken  # the limit found no plan on most: the path was taken
