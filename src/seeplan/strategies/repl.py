"""REPL: judge each plan step by step (stopping at its first failing check);
after an infeasible one, hand every check that what is now known decides to
fail to the planner (lifted over all time steps) and solve again.

Multi-shot (default): one clingo Control; knowledge enters by assigning the
check externals, no regrounding.  ``restart``: a new Control for each
replanning, as the paper did.  Feasible plans already returned are blocked
before solving again, so no plan is returned twice.
"""

from __future__ import annotations

from clingo import Symbol

from seeplan.feasibility.judge import judge_plan
from seeplan.feasibility.knowledge import Knowledge
from seeplan.feasibility.oracle import Oracle
from seeplan.planning.facts import failing_check_atoms
from seeplan.planning.planner import Planner
from seeplan.strategies.base import Options, Run, StrategyResult
from seeplan.world.task import Plan, Problem


class _Replanner:
    """The current planner, the knowledge handed to it, and the plans to block."""

    def __init__(self, problem: Problem, knowledge: Knowledge, options: Options) -> None:
        self.problem, self.knowledge, self.options = problem, knowledge, options
        self.assigned: list[Symbol] = []
        self.returned: list[Plan] = []  # feasible plans of the current horizon
        self.unblocked: list[Plan] = []
        self.calls_before = 0
        self.planner = Planner(problem, seed=options.seed, levers=options.levers)

    @property
    def solver_calls(self) -> int:
        return self.calls_before + self.planner.solver_calls

    def next_horizon(self) -> None:
        self.returned, self.unblocked = [], []

    def returned_plan(self, plan: Plan) -> None:
        self.returned.append(plan)
        self.unblocked.append(plan)

    def learn(self) -> None:
        """Hand the planner every check that what is known decides to fail."""
        seen = set(self.assigned)
        atoms = failing_check_atoms(self.knowledge.decide, self.problem.objects,
                                    model=self.problem.check_model)
        new = [a for a in atoms if a not in seen]
        self.assigned += new
        if self.options.restart:
            self.calls_before += self.planner.solver_calls
            self.planner = Planner(self.problem, seed=self.options.seed, levers=self.options.levers)
            self.planner.assign(self.assigned)
            to_block = self.returned
        else:
            self.planner.assign(new)
            to_block = self.unblocked
        for plan in to_block:
            self.planner.block(plan)
        self.unblocked = []


def run(problem: Problem, oracle: Oracle, options: Options) -> StrategyResult:
    ctx = Run("repl", problem, oracle, options)
    rp = _Replanner(problem, ctx.knowledge, options)
    for h in range(rp.planner.first_horizon, options.steps(problem) + 1):
        rp.next_horizon()
        while True:
            replan = False
            models = rp.planner.solve(h, ctx.deadline)
            for plan in models:
                verdict = judge_plan(problem, plan, ctx.knowledge)
                if verdict.feasible:
                    ctx.feasible(plan)
                    rp.returned_plan(plan)
                    if ctx.enough():
                        break
                else:
                    ctx.infeasible(plan, verdict.failures)
                    replan = True
                    break
            models.close()
            if ctx.enough() or rp.planner.interrupted or not replan:
                break
            rp.learn()
        if ctx.enough() or rp.planner.interrupted:
            break
    return ctx.finish(rp.solver_calls, rp.planner.interrupted, rp.planner)
