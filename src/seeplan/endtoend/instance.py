"""The ground-truth run: an instance's true shapes answer the queries
(counted, optionally with a latency per query) and judge the plans.  The
API's ``plan``, the command line's ``plan``, the experiment runner and the
scale study all run a strategy on an instance through this one function."""

from __future__ import annotations

from seeplan.feasibility.judge import TruthJudge
from seeplan.feasibility.oracle import GroundTruth, Oracle
from seeplan.strategies import Options, StrategyResult, run_strategy
from seeplan.world.task import Instance


class UnknownShapes(ValueError):
    """An instance that leaves shapes to perception cannot be planned from its truth (one line)."""


def plan_instance(inst: Instance, strategy: str, options: Options, query_latency: float = 0.0) -> StrategyResult:
    """Run ``strategy`` on ``inst``, its true shapes answering and judging."""
    if inst.unknown_shapes:
        raise UnknownShapes(f"{inst.name}: shapes unknown for {', '.join(inst.unknown_shapes)}: "
                            "plan from a scene folder to recognise them")
    oracle = Oracle(GroundTruth(inst.shapes, latency=query_latency))
    return run_strategy(strategy, inst.problem, oracle, options, TruthJudge(inst.problem, inst.shapes))
