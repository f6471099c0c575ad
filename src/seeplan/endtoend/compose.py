"""Running a strategy: the one composition every caller goes through (``plan``
and the ground-truth runs, ``solve``, the robot's loop, the experiment, the
scale study).

:func:`plan_with` runs a strategy on a problem (which carries its stability
relation) with its options and a source of answers: it counts the answers in
an oracle, judges the plans by the truth when there is one, and, when the
source refines orientations (recognition does), re-plans from the corrected
state until recognition corrects nothing more.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from seeplan.feasibility.judge import TruthJudge
from seeplan.feasibility.oracle import Oracle, ShapeSource
from seeplan.planning.planner import Deadline
from seeplan.strategies import Options, StrategyResult, run_strategy
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.state import State
from seeplan.world.task import Problem


@dataclass(frozen=True)
class Correction:
    """Recognition refined an object's orientation: the plan starts from the corrected state."""

    object: str
    before: Orientation
    after: Orientation

    def to_json(self) -> dict:
        return {"object": self.object, "from": self.before.value, "to": self.after.value}

    def __str__(self) -> str:
        return f"{self.object}: {self.before} -> {self.after}"


def corrections_of(problem: Problem, results: Mapping) -> list[Correction]:
    """The objects whose refined orientation (a recognition's) differs from the state's."""
    return [Correction(o, problem.init.ori_is[o], rec.orientation) for o, rec in sorted(results.items())
            if getattr(rec, "orientation", None) is not None and rec.orientation != problem.init.ori_is[o]]


def corrected(problem: Problem, fixes: list[Correction]) -> Problem:
    ori = dict(problem.init.ori_is)
    ori.update({c.object: c.after for c in fixes})
    return replace(problem, init=State.of(problem.init.is_at, ori))


@dataclass
class Planned:
    """A strategy's result, the oracle that counted its answers, and the problem it planned
    from (the one given, corrected by recognition)."""

    result: StrategyResult
    oracle: Oracle
    problem: Problem
    corrections: list[Correction] = field(default_factory=list)


def plan_with(strategy: str, problem: Problem, source: ShapeSource, options: Options, *,
              given: Mapping[str, Shape] | None = None, truth: Mapping[str, Shape] | None = None,
              correct: bool = False) -> Planned:
    """Run ``strategy`` on ``problem``, its queries answered by ``source``
    (``given``: shapes known before, not counted), its plans judged by
    ``truth`` when given; ``correct``: re-plan while the source's answers
    (its ``results``) refine an object's orientation."""
    oracle = Oracle(source, given)
    fixes: list[Correction] = []
    calls, elapsed = 0, 0.0
    deadline = Deadline(options.timeout)  # one limit for every re-plan
    while True:
        judge = TruthJudge(problem, truth) if truth is not None else None
        step = options if not fixes else replace(options, timeout=deadline.remaining())
        result = run_strategy(strategy, problem, oracle, step, judge)
        calls, elapsed = calls + result.solver_calls, elapsed + result.time_total
        new = corrections_of(problem, getattr(source, "results", {})) if correct else []
        if not new:
            break
        fixes += new
        problem = corrected(problem, new)
    result.solver_calls, result.time_total = calls, elapsed
    return Planned(result, oracle, problem, fixes)
