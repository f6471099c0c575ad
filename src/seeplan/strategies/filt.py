"""FILT: plan blind, judge each plan step by step (stopping at its first
failing check), keep the feasible ones.  Nothing learnt goes back to the
planner."""

from __future__ import annotations

from contextlib import ExitStack

from seeplan.feasibility.oracle import Oracle
from seeplan.planning.peers import PeerPool, run_peer
from seeplan.planning.planner import Planner
from seeplan.planning.status import Status
from seeplan.strategies import peer
from seeplan.strategies.base import Options, Run, StrategyResult
from seeplan.world.task import Plan, Problem


def run(problem: Problem, oracle: Oracle, options: Options) -> StrategyResult:
    ctx = Run("filt", problem, oracle, options)
    if options.planner == "symk":
        return run_top_k(ctx, problem)
    planner = Planner(problem, seed=options.seed, levers=options.levers, settled=())  # blind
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
    k = max(o.n_plans, 1)
    with ExitStack() as stack:  # one warm child for every round (the options' pool, or this run's own)
        pool = o.peers if o.peers is not None else stack.enter_context(PeerPool())
        return _top_k_rounds(ctx, problem, bounded, k, pool)


def _top_k_rounds(ctx: Run, problem: Problem, bounded: Problem, k: int, pool: PeerPool) -> StrategyResult:
    judged: set[Plan] = set()
    calls = 0
    while True:
        r = run_peer(bounded, "symk", k, None, ctx.deadline.remaining(), pool)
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
