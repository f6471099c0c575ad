"""An independent simulator that checks a plan step by step.

It shares no code with the ASP encoding: preconditions and effects are
re-stated here in Python from the domain description, and the feasibility
checks are those of :mod:`seeplan.world.checks`, decided by given shapes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from seeplan.world.shapes import Shape
from seeplan.world.task import Plan, Problem
from seeplan.world.transitions import feasibility_failure, final_state, precondition_failure, successors

__all__ = ["Verdict", "feasibility_failure", "final_state", "precondition_failure", "successors", "validate_plan"]


@dataclass(frozen=True)
class Verdict:
    """The validator's answer: ``ok``, or the failing step and why."""

    ok: bool
    step: int | None = None
    reason: str = ""

    def __bool__(self) -> bool:
        return self.ok

    def __str__(self) -> str:
        return "valid" if self.ok else f"step {self.step}: {self.reason}"


def validate_plan(p: Problem, plan: Plan, shapes: Mapping[str, Shape] | None = None) -> Verdict:
    """Simulate ``plan`` from the initial state; the goal must hold after the
    last step and at no earlier time.  With ``shapes``, every check must pass
    under them; without, the checks are ignored."""
    s = p.init
    for t, m in enumerate(plan.moves):
        if p.goal.holds(s):
            return Verdict(False, t, "the goal already holds before this step")
        why = precondition_failure(p, s, m)
        if why is None and shapes is not None:
            why = feasibility_failure(p, s, m, shapes)
        if why is not None:
            return Verdict(False, t, f"{m}: {why}")
        s = s.moved(m.obj, m.to, m.orientation)
    if not p.goal.holds(s):
        return Verdict(False, len(plan), "the goal does not hold after the last step")
    return Verdict(True)
