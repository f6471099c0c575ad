"""Integration strategies, one module each, registered in one dict.

Every strategy is ``run(problem, oracle, options) -> StrategyResult``;
:func:`run_strategy` runs one and, given the truth, judges its plans.
"""

from collections.abc import Callable

from seeplan.feasibility.oracle import Oracle
from seeplan.strategies import filt, integrated, none, pre, repl
from seeplan.strategies.base import JudgedPlan, Options, StrategyResult
from seeplan.strategies.peer import check_peer_strategy
from seeplan.world.task import Plan, Problem

Strategy = Callable[[Problem, Oracle, Options], StrategyResult]

STRATEGIES: dict[str, Strategy] = {
    "none": none.run,
    "pre": pre.run,
    "filt": filt.run,
    "repl": repl.run,
    "int": integrated.run,
}


def run_strategy(
    name: str,
    problem: Problem,
    oracle: Oracle,
    options: Options,
    truth: Callable[[Plan], bool] | None = None,
) -> StrategyResult:
    """Run strategy ``name``; with ``truth`` (a truth judge), judge its plans.
    A lazy strategy with a PDDL planner (``options.planner``) raises
    :class:`seeplan.strategies.peer.LazyWithPeer`; an unknown ``name`` a ValueError."""
    if name not in STRATEGIES:
        raise ValueError(f"unknown strategy {name!r} (known: {', '.join(STRATEGIES)})")
    check_peer_strategy(name, options.planner, options.n_plans)
    result = STRATEGIES[name](problem, oracle, options)
    return result.judged_by(truth) if truth is not None else result


__all__ = ["STRATEGIES", "JudgedPlan", "Options", "Strategy", "StrategyResult", "run_strategy"]
