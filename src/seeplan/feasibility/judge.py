"""Judging a whole plan with shapes from an oracle (FILT, REPL, statistics)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from seeplan.world.checks import Check, plan_checks
from seeplan.world.shapes import Shape
from seeplan.world.task import Plan, Problem


@dataclass(frozen=True)
class PlanJudgement:
    """Which checks of a plan fail."""

    failures: tuple[tuple[int, Check], ...]

    @property
    def feasible(self) -> bool:
        return not self.failures


def judge_plan(p: Problem, plan: Plan, shape_of: Callable[[str], Shape]) -> PlanJudgement:
    """Decide every check the plan's moves need, asking ``shape_of`` for the
    shapes those checks need (and no others)."""
    failures = tuple(
        (t, c) for t, c in plan_checks(p.grid, p.init, plan.moves) if c.fails(shape_of, p.thresholds)
    )
    return PlanJudgement(failures)
