"""The ground-truth run: an instance's true shapes answer the queries
(counted, optionally with a latency per query) and judge the plans.  The
API's ``plan``, the command line's ``plan``, the experiment runner and the
scale study all run a strategy on an instance through this function, and it
through :func:`seeplan.endtoend.compose.plan_with`."""

from __future__ import annotations

from seeplan.endtoend.compose import plan_with
from seeplan.feasibility.oracle import GroundTruth
from seeplan.strategies import Options, StrategyResult
from seeplan.world.task import Instance


class UnknownShapes(ValueError):
    """An instance that leaves shapes to perception cannot be planned from its truth (one line)."""


def plan_instance(inst: Instance, strategy: str, options: Options, query_latency: float = 0.0) -> StrategyResult:
    """Run ``strategy`` on ``inst``, its true shapes answering and judging."""
    if inst.unknown_shapes:
        raise UnknownShapes(f"{inst.name}: shapes unknown for {', '.join(inst.unknown_shapes)}: "
                            "plan from a scene folder to recognise them")
    return plan_with(strategy, inst.problem, GroundTruth(inst.shapes, latency=query_latency), options,
                     truth=inst.shapes).result
