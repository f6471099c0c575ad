"""What every strategy takes and returns.

A strategy is a function ``run(problem, oracle, options) -> StrategyResult``.
It sees shapes only through its oracle, and decides checks through a
:class:`~seeplan.feasibility.knowledge.Knowledge` of the oracle's answers
and the options' prior.  Whether its plans are truly feasible is judged
afterwards by a separate judge that holds the truth (:meth:`StrategyResult.judged_by`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from seeplan.feasibility.knowledge import Knowledge
from seeplan.feasibility.oracle import Oracle
from seeplan.feasibility.priors import CataloguePrior, Prior
from seeplan.planning.planner import Deadline, Status
from seeplan.world.task import Plan, Problem


@dataclass(frozen=True)
class Options:
    """The inputs every strategy shares."""

    n_plans: int = 1
    max_steps: int | None = None  # None: the problem's own bound
    timeout: float | None = None
    seed: int = 0
    restart: bool = False  # REPL only: a new clingo Control per replanning
    prior: Prior = field(default_factory=CataloguePrior)  # candidate shapes of unknown objects
    progress: Callable[[StrategyResult], None] | None = None  # called after each plan

    def steps(self, p: Problem) -> int:
        return p.max_steps if self.max_steps is None else self.max_steps


@dataclass(frozen=True)
class JudgedPlan:
    """A returned plan; ``feasible`` is None when nobody judged it (NONE
    without a truth judge)."""

    plan: Plan
    feasible: bool | None

    def to_dict(self) -> dict[str, Any]:
        return {**self.plan.to_dict(), "feasible": self.feasible}


@dataclass
class StrategyResult:
    """Status, plans and metrics of one run."""

    strategy: str
    prior: str = "catalogue"
    status: Status = Status.NO_PLAN
    plans: list[JudgedPlan] = field(default_factory=list)
    perception_queries: int = 0
    infeasible_plans: int = 0
    solver_calls: int = 0
    time_total: float = 0.0
    time_perception: float = 0.0
    timed_out: bool = False

    rejected_plans: int = 0  # plans the strategy produced and rejected itself

    @property
    def feasible_plans(self) -> int:
        return sum(p.feasible is True for p in self.plans)

    def judged_by(self, truth: Callable[[Plan], bool]) -> StrategyResult:
        """Judge every returned plan by the truth; ``infeasible_plans`` counts
        the plans rejected by the strategy and the returned ones the truth rejects."""
        self.plans = [JudgedPlan(jp.plan, truth(jp.plan)) for jp in self.plans]
        self.infeasible_plans = self.rejected_plans + sum(not jp.feasible for jp in self.plans)
        return self

    @property
    def time_planning(self) -> float:
        return max(0.0, self.time_total - self.time_perception)

    def stats_dict(self) -> dict[str, Any]:
        return {
            "prior": self.prior,
            "plans": len(self.plans),
            "perception_queries": self.perception_queries,
            "feasible_plans": self.feasible_plans,
            "infeasible_plans": self.infeasible_plans,
            "solver_calls": self.solver_calls,
            "time_s": {
                "total": round(self.time_total, 4),
                "planning": round(self.time_planning, 4),
                "perception": round(self.time_perception, 4),
            },
            "timed_out": self.timed_out,
        }


class Run:
    """Book-keeping shared by the strategies: the clock, the deadline, the
    result being filled in."""

    def __init__(self, name: str, problem: Problem, oracle: Oracle, options: Options) -> None:
        self.start = time.monotonic()
        self.deadline = Deadline(options.timeout)
        self.oracle = oracle
        self.options = options
        self.knowledge = Knowledge(oracle, problem.thresholds, options.prior)
        self.result = StrategyResult(name, prior=options.prior.name)

    def feasible(self, plan: Plan) -> None:
        """A plan the strategy found feasible and returns."""
        self.result.plans.append(JudgedPlan(plan, True))
        self._tick()

    def unjudged(self, plan: Plan) -> None:
        """A plan returned without a verdict (NONE)."""
        self.result.plans.append(JudgedPlan(plan, None))
        self._tick()

    def infeasible(self, plan: Plan) -> None:
        """A plan the strategy produced and rejected."""
        self.result.rejected_plans += 1
        self.result.infeasible_plans += 1
        self._tick()

    def _tick(self) -> None:
        if self.options.progress is not None:
            self.result.perception_queries = self.oracle.queries
            self.options.progress(self.result)

    def enough(self) -> bool:
        return self.result.feasible_plans >= self.options.n_plans

    def finish(self, solver_calls: int, interrupted: bool) -> StrategyResult:
        r = self.result
        r.solver_calls = solver_calls
        r.timed_out = interrupted or (self.deadline.expired and not self.enough())
        if r.timed_out:
            r.status = Status.TIMEOUT
        else:
            r.status = Status.SOLVED if r.plans else Status.NO_PLAN
        r.perception_queries = self.oracle.queries
        r.time_perception = self.oracle.perception_time
        r.time_total = time.monotonic() - self.start
        return r
