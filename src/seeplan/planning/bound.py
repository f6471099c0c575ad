"""The least possible perception queries, in hindsight.

``bound`` is the fewest objects whose true shapes, with the prior's
decisions for every other object, prove a shortest feasible plan feasible
(every check of it decided to pass) *and* refute every shorter plan (each
has a check decided to fail).  When no feasible plan exists within the step
bound, the fewest objects that refute every plan up to it.

It is a hindsight bound: it knows the answers before asking.  An online
strategy, which learns an answer only by asking, cannot always reach it.
Every run of INT ends holding such a certificate (it refuted each shorter
horizon and proved a plan from what it asked), so INT never asks fewer.

Exact: subsets of the objects by increasing size, each checked with clingo
(the planner holding the subset's decisions as externals, ``knowledge.lp``'s
``decided_only`` for the proof).  Knowledge only adds decisions, so the
first certificate found is a smallest one.  2^n subsets at worst: meant for
the small instances (up to about 6 objects and 4 steps).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import combinations

from clingo import Function

from seeplan.feasibility.priors import Prior
from seeplan.planning.facts import knowledge_assignment
from seeplan.planning.planner import Planner, plan_problem
from seeplan.world.checks import all_bases, decide
from seeplan.world.shapes import Shape
from seeplan.world.task import Instance

DECIDED_ONLY = Function("decided_only", [])


@dataclass
class Bound:
    instance: str
    prior: str
    bound: int
    certificate: tuple[str, ...]
    shortest: int | None  # None: no feasible plan within max_steps
    time_s: float = 0.0
    subsets_tried: int = field(default=0, repr=False)

    def to_json(self) -> dict:
        return {"instance": self.instance, "prior": self.prior, "bound": self.bound,
                "certificate": list(self.certificate), "shortest": self.shortest,
                "time_s": round(self.time_s, 4)}


def _exists(planner: Planner, h: int) -> bool:
    models = planner.solve(h)
    try:
        return next(models, None) is not None
    finally:
        models.close()


def _certifies(planner: Planner, shortest: int | None, max_steps: int) -> bool:
    """Whether the externals now assigned prove a plan of length ``shortest``
    and refute every shorter one."""
    if shortest is not None:
        planner.assign([DECIDED_ONLY], True)
        proved = _exists(planner, shortest)
        planner.assign([DECIDED_ONLY], False)
        if not proved:
            return False
    last = shortest - 1 if shortest is not None else max_steps
    return not any(_exists(planner, h) for h in range(last, -1, -1))


def least_queries(inst: Instance, prior: Prior) -> Bound:
    """The hindsight bound of ``inst`` under ``prior`` (see the module)."""
    start = time.perf_counter()
    p, truth = inst.problem, inst.shapes
    found = plan_problem(p, truth)
    shortest = len(found.plans[0]) if found.plans else None
    planner = Planner(p, extra=("knowledge.lp",))
    bases = list(all_bases(p.objects))
    pool = list(p.objects)
    tried = 0
    for k in range(len(pool) + 1):
        for subset in combinations(pool, k):
            tried += 1
            chosen = set(subset)

            def candidates(o: str, chosen: set[str] = chosen) -> Sequence[Shape] | None:
                return (truth[o],) if o in chosen else prior.candidates(o)

            decisions = {b: decide(b, candidates, p.thresholds) for b in bases}
            planner.assign_each(knowledge_assignment(decisions))
            if _certifies(planner, shortest, p.max_steps):
                return Bound(p.name, prior.name, k, tuple(subset), shortest,
                             time.perf_counter() - start, tried)
    raise AssertionError("the true shapes of every object always certify")  # pragma: no cover
