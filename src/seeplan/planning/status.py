"""How a planning run ended: one enum for clingo, the peers, every strategy
and the studies (its ``value`` is what JSON and CSV carry)."""

from __future__ import annotations

from enum import Enum


class Status(str, Enum):
    SOLVED = "solved"
    NO_PLAN = "no_plan"
    TIMEOUT = "timeout"
    ERROR = "error"  # the planner failed (its message says why)


def status_of(found: bool, timed_out: bool) -> Status:
    """The one rule: a run that ran out of time timed out (whatever it found);
    else it solved when it found what it was asked for, else there is no plan."""
    if timed_out:
        return Status.TIMEOUT
    return Status.SOLVED if found else Status.NO_PLAN
