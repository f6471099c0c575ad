"""NONE: plan blind and return every plan the planner produced, unjudged.

The oracle is never asked.  Whether the plans are feasible is for the truth
judge to say (:meth:`StrategyResult.judged_by`), as in the paper's NONE
column; that judgement is not perception."""

from __future__ import annotations

from seeplan.feasibility.oracle import Oracle
from seeplan.planning.planner import Planner, decided_plans
from seeplan.strategies import peer
from seeplan.strategies.base import Options, Run, StrategyResult
from seeplan.world.task import Problem


def run(problem: Problem, oracle: Oracle, options: Options) -> StrategyResult:
    ctx = Run("none", problem, oracle, options)
    if options.planner != "clingo":
        return peer.run(ctx, problem, None, judged=False)
    planner = Planner(problem, seed=options.seed, levers=options.levers, settled=())
    for plan in decided_plans(planner, options.n_plans, options.steps(problem), ctx.deadline, ctx.result.anytime):
        ctx.unjudged(plan)
    # NONE never asks for more than it was told: "solved" means the planner
    # produced a plan, feasible or not.
    return ctx.finish(planner.solver_calls, planner.interrupted, planner)
