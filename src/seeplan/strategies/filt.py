"""FILT: plan blind, judge each plan step by step (stopping at its first
failing check), keep the feasible ones.  Nothing learnt goes back to the
planner."""

from __future__ import annotations

from seeplan.feasibility.judge import judge_plan
from seeplan.feasibility.oracle import Oracle
from seeplan.planning.planner import Planner
from seeplan.strategies.base import Options, Run, StrategyResult
from seeplan.world.task import Problem


def judge(ctx: Run, problem: Problem, plan) -> bool:
    """Judge one blind plan in step order, record it; whether there are enough feasible plans now."""
    verdict = judge_plan(problem, plan, ctx.knowledge)
    if verdict.feasible:
        ctx.feasible(plan)
    else:
        ctx.infeasible(plan, verdict.failures)
    return ctx.enough()


def run(problem: Problem, oracle: Oracle, options: Options) -> StrategyResult:
    ctx = Run("filt", problem, oracle, options)
    if options.planner == "symk":
        from seeplan.strategies import peer

        return peer.run_filt(ctx, problem)
    planner = Planner(problem, seed=options.seed)
    for h in range(options.steps(problem) + 1):
        for plan in planner.solve(h, ctx.deadline):
            if judge(ctx, problem, plan):
                break
        if ctx.enough() or planner.interrupted:
            break
    return ctx.finish(planner.solver_calls, planner.interrupted)
