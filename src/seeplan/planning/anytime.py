"""Anytime planning: a feasible plan fast, then shorter ones, until the
shortest is proven or time runs out (Fast Downward's LAMA is the convention:
each plan found is reported as it is found, each shorter than the last).

The horizons are searched interleaved, as Rintanen's Madagascar does
(algorithm B, with a geometric budget): every horizon from the lowest not yet
refuted to one below the best plan gets a conflict budget, which doubles
each time that horizon is tried and neither solved nor refuted.  A plan found
at horizon h makes h the new upper end; a horizon refuted (every plan of
that length ruled out) whose lower horizons are all refuted raises the proven
lower bound.  The search ends when the two meet: the best plan is a shortest
one.

Lever 1 (no object moves twice in a row, ``levers.lp``) holds for shortest
plans only, so it is on only at the lowest horizon not yet refuted: a plan
of that length would be a shortest one.  Every other lever holds for any
plan of any length.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from seeplan.world.task import Plan

START_CONFLICTS = 100  # the first budget of every horizon


class Outcome(Enum):
    REFUTED = "refuted"  # no plan of this length
    UNKNOWN = "unknown"  # the budget ran out first


# search(h, conflicts, shortest_so_far): a plan of length h, or an outcome;
# ``shortest_so_far`` is True when every horizon below h is refuted.
HorizonSearch = Callable[[int, int, bool], "Plan | Outcome"]


@dataclass
class Found:
    """One plan of an anytime run: its length, when it was found (seconds from
    the start) and the proven lower bound at that time."""

    plan: Plan
    time_s: float
    lower_bound: int

    def to_json(self) -> dict[str, Any]:
        return {"length": len(self.plan), "time_s": round(self.time_s, 4), "lower_bound": self.lower_bound}


@dataclass
class Trace:
    """What an anytime run found: every plan in order (each shorter than the
    last), the proven lower bound at the end, and whether the last plan is
    proven shortest (``optimal``)."""

    found: list[Found] = field(default_factory=list)
    lower_bound: int = 0
    optimal: bool = False

    @property
    def gap(self) -> int | None:
        """The last plan's length above the proven lower bound (None: no plan)."""
        return len(self.found[-1].plan) - self.lower_bound if self.found else None

    def to_json(self) -> dict[str, Any]:
        return {"plans": [f.to_json() for f in self.found], "lower_bound": self.lower_bound,
                "optimal": self.optimal, "gap": self.gap}


def anytime(search: HorizonSearch, first: int, last: int, expired: Callable[[], bool], trace: Trace,
            start: float | None = None) -> Iterator[Plan]:
    """Plans of ``first``..``last`` steps, each shorter than the one before,
    recorded in ``trace``; ``first`` must be a proven lower bound (no plan is
    shorter).  Stops when the last plan is proven shortest, when every horizon
    is refuted (no plan), or when ``expired()``."""
    start = time.monotonic() if start is None else start
    lower, upper = first, last + 1  # horizons below lower are refuted; the best plan has upper steps
    budget: dict[int, int] = {}
    refuted: set[int] = set()
    trace.lower_bound = lower
    while lower < upper and not expired():
        for h in range(lower, upper):
            if h in refuted:
                continue
            conflicts = budget.get(h, START_CONFLICTS)
            found = search(h, conflicts, h == lower)
            if expired():
                return
            if isinstance(found, Plan):
                upper = h
                trace.found.append(Found(found, time.monotonic() - start, lower))
                yield found
                break
            if found is Outcome.REFUTED:
                refuted.add(h)
                while lower in refuted:
                    lower += 1
                trace.lower_bound = lower
            else:
                budget[h] = 2 * conflicts
    trace.lower_bound = lower
    trace.optimal = bool(trace.found) and lower == upper
