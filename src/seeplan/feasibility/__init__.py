"""Feasibility from shapes: the oracle that counts and caches perception
queries, priors, the knowledge a strategy decides checks with, and judges."""

from seeplan.feasibility.judge import PlanJudgement, TruthJudge, judge_plan
from seeplan.feasibility.knowledge import Knowledge
from seeplan.feasibility.oracle import GroundTruth, Oracle, ShapeSource
from seeplan.feasibility.priors import PRIORS, CataloguePrior, NoPrior, Prior, simple_prior

__all__ = [
    "PRIORS",
    "CataloguePrior",
    "GroundTruth",
    "Knowledge",
    "NoPrior",
    "Oracle",
    "PlanJudgement",
    "Prior",
    "ShapeSource",
    "TruthJudge",
    "judge_plan",
    "simple_prior",
]
