"""Anytime planning: a feasible plan fast, then shorter ones, until the
shortest is proven or time runs out (Fast Downward's LAMA is the convention:
each plan found is reported as it is found, each shorter than the last).

A horizon is searched with idle steps allowed (``idle_ok`` in
``actions.lp``), so it holds every plan of that many steps *or fewer*, and
refuting it proves that no plan is that short: the question "a plan of at
most h steps?" is monotone in h.  The search asks it from below, and
from above whenever below runs out of its conflict budget; each side's
budget doubles when it runs out without an answer:

* from below, the lowest horizon not yet refuted (its plan would be a
  shortest; refuted, the proven lower bound rises by one);
* from above, while no plan is found, the horizon one above the bound, then
  two, four, ... above it each time its budget runs out (more steps hold
  more plans); once a plan is found, the middle between the bound and the
  best plan (bisection: a plan there halves the gap, and so does a
  refutation).

They meet when the best plan is proven shortest; the first answer from
above is a feasible plan however hard the proof from below is.

Every lever holds here (levers.lp): with idle steps, a horizon refuted with
lever 1 has no shortest plan, hence no plan at all.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from seeplan.world.task import Plan

START_CONFLICTS = 100  # the first budget of the lowest horizon not yet refuted
TOP_FACTOR = 4  # the first budget of the horizon above it, relative


class Outcome(Enum):
    REFUTED = "refuted"  # no plan of this length or shorter
    UNKNOWN = "unknown"  # the budget ran out first


# search(h, conflicts): a plan of at most h steps, or an outcome
HorizonSearch = Callable[[int, int], "Plan | Outcome"]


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
    """Plans of at most ``last`` steps, each shorter than the one before,
    recorded in ``trace``; ``first`` must be a proven lower bound (no plan is
    shorter).  Stops when the last plan is proven shortest, when no plan of
    ``last`` steps or fewer exists, or when ``expired()``."""
    start = time.monotonic() if start is None else start
    lower, upper = first, last + 1  # no plan has fewer than lower steps; the best has upper
    budget = {"bottom": START_CONFLICTS, "top": TOP_FACTOR * START_CONFLICTS}
    ahead = 1  # while no plan is found, the horizon asked from above is this far above the bound
    trace.lower_bound = lower
    while lower < upper and not expired():
        for side in ("bottom", "top"):
            h = lower if side == "bottom" else (min(lower + ahead, last) if upper > last else (lower + upper) // 2)
            if lower >= upper or (side == "top" and h <= lower):
                break
            found = search(h, budget[side])
            if expired():
                break
            if isinstance(found, Plan):
                upper = len(found)
                trace.found.append(Found(found, time.monotonic() - start, lower))
                yield found
            elif found is Outcome.REFUTED:
                lower = trace.lower_bound = h + 1
            else:
                budget[side] *= 2
                if side == "top" and upper > last:
                    ahead *= 2  # more steps hold more plans
            if side == "bottom" and found is not Outcome.UNKNOWN:
                break  # an answer from below: ask below again (from above only while below is stuck)
    trace.lower_bound = lower
    trace.optimal = bool(trace.found) and lower >= upper
