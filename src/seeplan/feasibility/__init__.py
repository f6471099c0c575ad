"""Feasibility from shapes, and the oracle that counts and caches perception queries."""

from seeplan.feasibility.oracle import GroundTruth, Oracle, ShapeSource
from seeplan.feasibility.judge import PlanJudgement, judge_plan

__all__ = ["GroundTruth", "Oracle", "PlanJudgement", "ShapeSource", "judge_plan"]
