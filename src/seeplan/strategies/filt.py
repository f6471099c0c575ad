"""FILT: plan blind, judge each plan step by step (stopping at its first
failing check), keep the feasible ones.  Nothing learnt goes back to the
planner."""

from __future__ import annotations

from seeplan.feasibility.oracle import Oracle
from seeplan.planning.peers import run_peer
from seeplan.planning.planner import Planner
from seeplan.planning.status import Status
from seeplan.strategies import peer
from seeplan.strategies.base import Options, Run, StrategyResult
from seeplan.world.task import Plan, Problem


def run(problem: Problem, oracle: Oracle, options: Options) -> StrategyResult:
    ctx = Run("filt", problem, oracle, options)
    if options.planner == "symk":
        return run_top_k(ctx, problem)
    planner = Planner(problem, seed=options.seed, levers=options.levers)
    for h in range(planner.first_horizon, options.steps(problem) + 1):
        for plan in planner.solve(h, ctx.deadline):
            if ctx.judge(problem, plan):
                break
        if ctx.enough() or planner.interrupted:
            break
    return ctx.finish(planner.solver_calls, planner.interrupted, planner)


def run_top_k(ctx: Run, problem: Problem) -> StrategyResult:
    """FILT over SymK's top-k plans: blind plans, cheapest first, judged in
    step order as clingo's are (k, then 4k, ... plans until enough are feasible)."""
    o = ctx.options
    bounded = peer.bounded(problem, o)
    k, calls = max(o.n_plans, 1), 0
    judged: set[Plan] = set()
    while True:
        r = run_peer(bounded, "symk", k, None, ctx.deadline.remaining())
        calls += 1
        for plan in r.plans:
            if plan in judged:
                continue
            judged.add(plan)
            if ctx.judge(problem, plan):
                break
        if ctx.enough() or r.status is not Status.SOLVED or len(r.plans) < k:
            break
        k *= 4
    return peer.finish(ctx, calls, r)
