"""NONE: plan blind and report every plan the planner produced.

The plans are judged against the ground truth for the statistics only; that
evaluation is not perception (the oracle is never asked), as in the paper's
NONE column."""

from __future__ import annotations

from seeplan.feasibility.judge import judge_plan
from seeplan.feasibility.oracle import Oracle
from seeplan.planning.planner import Planner, enumerate_plans
from seeplan.strategies.base import Options, Run, StrategyResult
from seeplan.world.task import Problem


def run(problem: Problem, oracle: Oracle, options: Options) -> StrategyResult:
    ctx = Run("none", oracle, options)
    planner = Planner(problem, seed=options.seed)
    truth = problem.shapes.__getitem__
    for plan in enumerate_plans(planner, options.n_plans, options.steps(problem), ctx.deadline):
        if judge_plan(problem, plan, truth).feasible:
            ctx.feasible(plan)
        else:
            ctx.infeasible(plan, report=True)
    # NONE never asks for more than it was told: "solved" means the planner
    # produced a plan, feasible or not.
    return ctx.finish(planner.solver_calls, planner.interrupted)
