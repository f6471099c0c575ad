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

from seeplan.feasibility.judge import judge_plan
from seeplan.feasibility.knowledge import Knowledge
from seeplan.feasibility.oracle import Oracle
from seeplan.feasibility.priors import CataloguePrior, Prior
from seeplan.planning.anytime import Trace
from seeplan.planning.peers import PeerPool
from seeplan.planning.planner import Deadline
from seeplan.planning.status import Status, status_of
from seeplan.world.reasons import why_entry
from seeplan.world.shapes import Shape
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
    rejected: int = 20  # how many rejected plans to keep, with why they fail
    progress: Callable[[StrategyResult], None] | None = None  # called after each plan
    planner: str = "clingo"  # or a peer: fd, symk (none and pre only)
    levers: bool = True  # clingo: seeplan.planning.levers
    anytime: bool = False  # a feasible plan fast, then shorter ones (seeplan.planning.anytime; n_plans 1)
    peers: PeerPool | None = None  # warm peer children for planner fd/symk (None: a cold one per call)

    def steps(self, p: Problem) -> int:
        return p.max_steps if self.max_steps is None else self.max_steps


@dataclass(frozen=True)
class JudgedPlan:
    """A returned or rejected plan; ``feasible`` is None when nobody judged
    it (NONE without a truth judge); ``why`` lists its failing checks found,
    in step order, as ``{step, check, objects, reason}``."""

    plan: Plan
    feasible: bool | None
    why: tuple[dict, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        out = {**self.plan.to_dict(), "feasible": self.feasible}
        return {**out, "why": list(self.why)} if self.feasible is False else out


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
    time_ground: float = 0.0  # clingo's grounding and search, of the last planner (what dominates)
    time_search: float = 0.0
    atoms: int = 0  # the last planner's ground program (clingo's symbolic atoms)
    horizon: int = 0  # the last planner's horizon grounded, and the one its search started at
    from_horizon: int = 0

    rejected_plans: int = 0  # plans the strategy produced and rejected itself
    rejected: list[JudgedPlan] = field(default_factory=list)  # the first of them, with why
    known: dict[str, Shape] = field(default_factory=dict, repr=False)  # the shapes known at the end, asked or given
    candidate_prior: Prior | None = field(default=None, repr=False)  # what it assumed of the others
    planner: str = "clingo"
    error: str = ""  # why, when status is error
    stability: dict = field(default_factory=lambda: {"name": "rule"})  # the relation its stack checks were decided by
    reach: dict = field(default_factory=lambda: {"name": "rule"})  # ... and its reach checks
    anytime: Trace | None = None  # an anytime run: each plan's length and time, the proven lower bound

    @property
    def best(self) -> JudgedPlan | None:
        """The plan to carry out: the shortest returned, among those judged feasible when there
        are such (the first plan of a run, the last of an anytime run)."""
        pool = [jp for jp in self.plans if jp.feasible] or self.plans
        return min(pool, key=lambda jp: len(jp.plan)) if pool else None

    @property
    def feasible_plans(self) -> int:
        return sum(p.feasible is True for p in self.plans)

    def judged_by(self, truth: Callable[[Plan], bool]) -> StrategyResult:
        """Judge every returned plan by the truth (a judge whose ``why(plan)``,
        if it has one, explains the infeasible ones); ``infeasible_plans``
        counts the plans rejected by the strategy and the returned ones the
        truth rejects."""
        why = getattr(truth, "why", lambda plan: ())
        self.plans = [JudgedPlan(jp.plan, ok, () if ok else tuple(why(jp.plan)))
                      for jp in self.plans for ok in (truth(jp.plan),)]
        self.infeasible_plans = self.rejected_plans + sum(not jp.feasible for jp in self.plans)
        return self

    @property
    def time_planning(self) -> float:
        return max(0.0, self.time_total - self.time_perception)

    def to_json(self) -> dict[str, Any]:
        """The result's part of ``plan --json`` and ``solve --json`` (one definition for both)."""
        out = {"strategy": self.strategy, "prior": self.prior, "stability": self.stability, "reach": self.reach,
               "status": self.status.value,
               "plans": [p.to_dict() for p in self.plans], "rejected": [p.to_dict() for p in self.rejected],
               "stats": self.stats_dict()}
        return {**out, "anytime": self.anytime.to_json()} if self.anytime is not None else out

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
            "planner": self.planner,
            "stability": self.stability,
            "reach": self.reach,
            **({"error": self.error} if self.error else {}),
        }


class Run:
    """Book-keeping shared by the strategies: the clock, the deadline, the
    result being filled in."""

    def __init__(self, name: str, problem: Problem, oracle: Oracle, options: Options) -> None:
        self.start = time.monotonic()
        self.deadline = Deadline(options.timeout)
        self.oracle = oracle
        self.options = options
        self.knowledge = Knowledge(oracle, problem.thresholds, options.prior, problem.catalogue)
        self.result = StrategyResult(name, prior=options.prior.name, planner=options.planner,
                                     stability=problem.stability.to_json(), reach=problem.reach.to_json(),
                                     anytime=Trace() if options.anytime else None)

    def feasible(self, plan: Plan) -> None:
        """A plan the strategy found feasible and returns."""
        self.result.plans.append(JudgedPlan(plan, True))
        self._tick()

    def unjudged(self, plan: Plan) -> None:
        """A plan returned without a verdict (NONE)."""
        self.result.plans.append(JudgedPlan(plan, None))
        self._tick()

    def infeasible(self, plan: Plan, failures: tuple = ()) -> None:
        """A plan the strategy produced and rejected, for these (step, check) failures."""
        r = self.result
        r.rejected_plans += 1
        r.infeasible_plans += 1
        if len(r.rejected) < self.options.rejected:
            kn = self.knowledge
            r.rejected.append(JudgedPlan(plan, False, tuple(
                why_entry(t, c, kn.candidates, kn.thresholds) for t, c in failures)))
        self._tick()

    def _tick(self) -> None:
        if self.options.progress is not None:
            self.result.perception_queries = self.oracle.queries
            self.options.progress(self.result)

    def judge(self, problem: Problem, plan: Plan) -> bool:
        """Judge one blind plan in step order (stopping at its first failing
        check) and record it; whether there are enough feasible plans now."""
        verdict = judge_plan(problem, plan, self.knowledge)
        if verdict.feasible:
            self.feasible(plan)
        else:
            self.infeasible(plan, verdict.failures)
        return self.enough()

    def enough(self) -> bool:
        return self.result.feasible_plans >= self.options.n_plans

    def finish(self, solver_calls: int, interrupted: bool, planner: Any = None) -> StrategyResult:
        r = self.result
        if planner is not None:
            r.time_ground, r.time_search = planner.ground_time, planner.solve_time
            r.atoms, r.horizon, r.from_horizon = planner.ground_size(), planner.horizon, planner.first_horizon
        r.solver_calls = solver_calls
        r.timed_out = interrupted or (self.deadline.expired and not self.enough())
        r.status = status_of(bool(r.plans), r.timed_out)
        if r.anytime is not None:  # anytime: solved by any feasible plan; timed_out: the shortest is not proven
            r.timed_out = not r.anytime.optimal and self.deadline.expired
            r.status = Status.SOLVED if r.plans else status_of(False, r.timed_out)
        r.perception_queries = self.oracle.queries
        r.time_perception = self.oracle.perception_time
        r.known, r.candidate_prior = self.oracle.shapes, self.options.prior
        r.time_total = time.monotonic() - self.start
        return r


ANYTIME = ("none", "pre", "int")  # the strategies with an anytime mode

