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
(:class:`~seeplan.planning.knowing.KnowledgePlanner` holding the subset's
decisions as externals, ``knowledge.lp``'s ``decided_only`` for the proof).  Knowledge only adds decisions, so the
first certificate found is a smallest one.  2^n subsets at worst: meant for
the small instances (up to about 6 objects and 4 steps).
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from itertools import combinations

from seeplan.feasibility.knowledge import Knowledge
from seeplan.feasibility.oracle import GroundTruth, Oracle
from seeplan.feasibility.priors import Prior
from seeplan.planning.knowing import KnowledgePlanner
from seeplan.planning.planner import Deadline, plan_problem
from seeplan.planning.status import Status
from seeplan.world.task import Instance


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


def _certifies(kp: KnowledgePlanner, shortest: int | None, max_steps: int) -> bool:
    """Whether the knowledge now synced proves a plan of length ``shortest``
    and refutes every shorter one (those below the lower bound need no refuting)."""
    if shortest is not None and not kp.exists(shortest, decided_only=True):
        return False
    last = shortest - 1 if shortest is not None else max_steps
    return not any(kp.exists(h, decided_only=False) for h in range(last, kp.planner.first_horizon - 1, -1))


def knowledge_of(inst: Instance, prior: Prior, objects: Iterable[str]) -> Knowledge:
    """What is known with the true shapes of ``objects`` and the prior for the rest."""
    oracle = Oracle(GroundTruth(inst.shapes))
    for o in objects:
        oracle.shape(o)
    p = inst.problem
    return Knowledge(oracle, p.thresholds, prior, p.catalogue)


class BoundTimeout(TimeoutError):
    """The bound was not found within the time given (one line: how far it got)."""


def least_queries(inst: Instance, prior: Prior, timeout: float | None = None) -> Bound:
    """The hindsight bound of ``inst`` under ``prior`` (see the module);
    BoundTimeout past ``timeout`` seconds (checked between subsets)."""
    start = time.perf_counter()
    deadline = Deadline(timeout)
    p, truth = inst.problem, inst.shapes
    found = plan_problem(p, truth, timeout=timeout)
    if found.status is Status.TIMEOUT:
        raise BoundTimeout(f"{p.name}: no bound within {timeout:g} s (the shortest plan alone took longer)")
    shortest = len(found.plans[0]) if found.plans else None
    kp: KnowledgePlanner | None = None
    tried = 0
    for k in range(len(p.objects) + 1):
        for subset in combinations(p.objects, k):
            if deadline.expired:
                raise BoundTimeout(f"{p.name}: no bound within {timeout:g} s ({tried} subsets tried, "
                                   f"none of {k} objects certifies yet)")
            tried += 1
            knowledge = knowledge_of(inst, prior, subset)
            if kp is None:
                kp = KnowledgePlanner(p, knowledge)  # synced on construction
            else:
                kp.sync(knowledge)
            if _certifies(kp, shortest, p.max_steps):
                return Bound(p.name, prior.name, k, tuple(subset), shortest,
                             time.perf_counter() - start, tried)
    raise AssertionError("the true shapes of every object always certify")  # pragma: no cover
