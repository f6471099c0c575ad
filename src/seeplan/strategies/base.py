"""What every strategy takes and returns.

A strategy is a function ``run(problem, oracle, options) -> StrategyResult``.
The problem's shapes are the ground truth: strategies never read them, they
ask the oracle; only the statistics of NONE judge plans against them.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from seeplan.feasibility.oracle import Oracle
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
    progress: Callable[[StrategyResult], None] | None = None  # called after each plan

    def steps(self, p: Problem) -> int:
        return p.max_steps if self.max_steps is None else self.max_steps


@dataclass(frozen=True)
class JudgedPlan:
    plan: Plan
    feasible: bool

    def to_dict(self) -> dict[str, Any]:
        return {**self.plan.to_dict(), "feasible": self.feasible}


@dataclass
class StrategyResult:
    """Status, plans and metrics of one run."""

    strategy: str
    status: Status = Status.NO_PLAN
    plans: list[JudgedPlan] = field(default_factory=list)
    perception_queries: int = 0
    infeasible_plans: int = 0
    solver_calls: int = 0
    time_total: float = 0.0
    time_perception: float = 0.0
    timed_out: bool = False

    @property
    def feasible_plans(self) -> int:
        return sum(p.feasible for p in self.plans)

    @property
    def time_planning(self) -> float:
        return max(0.0, self.time_total - self.time_perception)

    def stats_dict(self) -> dict[str, Any]:
        return {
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

    def __init__(self, name: str, oracle: Oracle, options: Options) -> None:
        self.start = time.monotonic()
        self.deadline = Deadline(options.timeout)
        self.oracle = oracle
        self.options = options
        self.result = StrategyResult(name)

    def feasible(self, plan: Plan) -> None:
        self.result.plans.append(JudgedPlan(plan, True))
        self._tick()

    def infeasible(self, plan: Plan, report: bool = False) -> None:
        """Count an infeasible plan; ``report`` keeps it in the result (NONE)."""
        self.result.infeasible_plans += 1
        if report:
            self.result.plans.append(JudgedPlan(plan, False))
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
