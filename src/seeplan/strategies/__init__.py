"""Integration strategies, one module each, registered in one dict.

Every strategy is ``run(problem, oracle, options) -> StrategyResult``.
"""

from collections.abc import Callable

from seeplan.feasibility.oracle import Oracle
from seeplan.strategies import filt, integrated, none, pre, repl
from seeplan.strategies.base import JudgedPlan, Options, StrategyResult
from seeplan.world.task import Problem

Strategy = Callable[[Problem, Oracle, Options], StrategyResult]

STRATEGIES: dict[str, Strategy] = {
    "none": none.run,
    "pre": pre.run,
    "filt": filt.run,
    "repl": repl.run,
    "int": integrated.run,
}

__all__ = ["STRATEGIES", "JudgedPlan", "Options", "Strategy", "StrategyResult"]
