"""Judging plans: a strategy's judge asks only what it must; the truth judge
holds the true shapes and gives the statistics."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from seeplan.feasibility.knowledge import Knowledge
from seeplan.world.checks import Check, known, plan_checks, truth
from seeplan.world.reasons import why_entry
from seeplan.world.shapes import Shape
from seeplan.world.task import Plan, Problem


@dataclass(frozen=True)
class PlanJudgement:
    """The failing checks of a plan, as (step, check), in step order."""

    failures: tuple[tuple[int, Check], ...]

    @property
    def feasible(self) -> bool:
        return not self.failures


def judge_plan(p: Problem, plan: Plan, knowledge: Knowledge) -> PlanJudgement:
    """The first failing check of ``plan`` in step order: each check decided
    from what is known, else by asking fail-first for the shapes it still
    needs; stops at the first failure (so it is the validator's)."""
    for t, c in plan_checks(p.grid, p.init, plan.moves, model=p.check_model):
        if knowledge.resolve(c):
            return PlanJudgement(((t, c),))
    return PlanJudgement(())


def truth_failures(p: Problem, plan: Plan, shapes: Mapping[str, Shape]) -> PlanJudgement:
    """Every check of ``plan`` that fails under the true shapes."""
    return PlanJudgement(
        tuple((t, c) for t, c in plan_checks(p.grid, p.init, plan.moves, model=p.check_model)
              if c.fails(shapes.__getitem__, p.thresholds))
    )


class TruthJudge:
    """Judges plans by the true shapes, for the statistics only: it is never
    handed to a strategy, and asking it is not perception."""

    def __init__(self, problem: Problem, shapes: Mapping[str, Shape]) -> None:
        missing = [o for o in problem.objects if o not in shapes]
        if missing:
            raise ValueError(f"true shapes unknown for {', '.join(missing)}")
        self.problem, self.shapes = problem, dict(shapes)

    def __call__(self, plan: Plan) -> bool:
        return truth_failures(self.problem, plan, self.shapes).feasible

    def why(self, plan: Plan) -> list[dict]:
        """Every failing check of ``plan`` under the true shapes, in step order, with its reason."""
        shapes = known(self.shapes.__getitem__)
        return [why_entry(t, c, shapes, self.problem.thresholds)
                for t, c in truth_failures(self.problem, plan, self.shapes).failures]


def truth_decide(inst):
    """``basis -> fails`` from an instance's true shapes (PRE's view of every check)."""
    return truth(inst.shapes.__getitem__, inst.problem.thresholds)
