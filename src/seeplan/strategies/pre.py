"""PRE: recognise every object first, hand all checks to the planner, then plan."""

from __future__ import annotations

from seeplan.feasibility.oracle import Oracle
from seeplan.planning.facts import failing_check_atoms
from seeplan.planning.planner import Planner, decided_plans
from seeplan.strategies import peer
from seeplan.strategies.base import Options, Run, StrategyResult
from seeplan.world.lower_bound import unreachable_goals
from seeplan.world.task import Problem


def run(problem: Problem, oracle: Oracle, options: Options) -> StrategyResult:
    ctx = Run("pre", problem, oracle, options)
    for obj in problem.objects:
        oracle.shape(obj)
    if options.planner != "clingo":
        return peer.run(ctx, problem, lambda b: bool(ctx.knowledge.decide(b)), judged=True)
    if unreachable_goals(problem, ctx.knowledge.decide):  # a goal part cannot bear the goal above it: no plan, however long
        return ctx.finish(0, False)
    failing = failing_check_atoms(ctx.knowledge.decide, problem.objects, model=problem.check_model)
    planner = Planner(problem, seed=options.seed, levers=options.levers, known=ctx.knowledge.fails,
                      settled=failing)
    for plan in decided_plans(planner, options.n_plans, options.steps(problem), ctx.deadline,
                              ctx.result.anytime):
        ctx.feasible(plan)
    return ctx.finish(planner.solver_calls, planner.interrupted, planner)
