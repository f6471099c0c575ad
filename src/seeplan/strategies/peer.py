"""NONE and PRE with a planning peer (Fast Downward, SymK) instead of clingo.

The peer gets the PDDL export (:mod:`seeplan.planning.pddl`): no checks for
NONE, every check decided from the recognised shapes for PRE.  FILT runs on
SymK's top-k: blind plans, cheapest first, judged in step order as FILT
judges clingo's (asking for k, then 4k, ... plans until enough are
feasible or there are no more).  REPL and INT need checks inside or
between solver calls, which a one-shot PDDL planner does not offer.
"""

from __future__ import annotations

from dataclasses import replace

from seeplan.planning.peers import PeerRun, run_peer
from seeplan.planning.status import Status
from seeplan.strategies.base import Run, StrategyResult
from seeplan.world.task import Problem

PEER_STRATEGIES = ("none", "pre")


class LazyWithPeer(ValueError):
    """A lazy strategy asked of a PDDL planner; ``str()`` is the one-line reason."""


def check_peer_strategy(strategy: str, planner: str, n_plans: int) -> None:
    """Raise LazyWithPeer unless ``strategy`` and ``n_plans`` can run on ``planner``."""
    if planner == "clingo":
        return
    if strategy == "filt" and planner == "symk":
        return
    if strategy not in PEER_STRATEGIES:
        raise LazyWithPeer(f"--strategy {strategy} needs checks inside or between solver calls, which a "
                           f"one-shot PDDL planner ({planner}) does not offer: use --strategy none or pre"
                           + (" (or filt with --planner symk)" if strategy == "filt" else ""))
    if planner == "fd" and n_plans > 1:
        raise LazyWithPeer("--planner fd finds one shortest plan: use --planner symk for --plans N")


def run(ctx: Run, problem: Problem, fails, judged: bool) -> StrategyResult:
    """Plans from the peer of ``ctx.options.planner``; ``judged``: they are
    feasible by construction (PRE), else returned unjudged (NONE)."""
    o = ctx.options
    r = run_peer(bounded(problem, o), o.planner, o.n_plans, fails, o.timeout, o.peers)
    for plan in r.plans[: o.n_plans]:
        ctx.feasible(plan) if judged else ctx.unjudged(plan)
    return finish(ctx, 1, r)


def bounded(problem: Problem, options) -> Problem:
    """The problem with the options' step bound (what the peer is given)."""
    steps = options.steps(problem)
    return problem if steps == problem.max_steps else replace(problem, max_steps=steps)


def finish(ctx: Run, calls: int, r: PeerRun) -> StrategyResult:
    """The run's result after the peer's last answer ``r``."""
    result = ctx.finish(calls, r.status is Status.TIMEOUT)
    if r.status is Status.ERROR:
        result.status, result.error = Status.ERROR, r.message or "the planner failed"
    return result
