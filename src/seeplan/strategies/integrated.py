"""INT (ours): the checks are evaluated lazily inside the solver's search.

A clingo propagator looks at every complete candidate plan (total
assignment).  For each check atom the candidate makes true
(``stack_check/5``, ``reach_check/3`` of ``checks.lp``) it decides the check:
from shapes already known if it can, otherwise by querying the oracle for
the shapes that check needs, one check at a time, stopping at the first
failure.  A failing check becomes a nogood for all time steps, so the
solver never outputs an infeasible plan and never asks about it again.
Checks that need no shapes (a reach check whose front cell is empty) have no
atom and never cause a query.  One solve call per horizon.
"""

from __future__ import annotations

from clingo import PropagateControl, PropagateInit, Symbol

from seeplan.feasibility.oracle import Oracle
from seeplan.planning.planner import Planner
from seeplan.strategies.base import Options, Run, StrategyResult
from seeplan.world.geometry import blocks, unstackable
from seeplan.world.shapes import Orientation
from seeplan.world.task import Problem

Key = tuple[str, ...]  # ("stack", O, R, L, Rp) or ("reach", B, Rb)


def _key(sym: Symbol) -> Key:
    kind = "stack" if sym.name == "stack_check" else "reach"
    return (kind, *(a.name for a in sym.arguments[:-1]))


class LazyChecks:
    """The propagator: decides check atoms on total assignments."""

    def __init__(self, problem: Problem, oracle: Oracle) -> None:
        self.problem, self.oracle = problem, oracle
        self.fails: dict[Key, bool] = {}
        self.lits_of: dict[Key, list[int]] = {}
        self.keys_of: dict[int, list[Key]] = {}

    def needs(self, key: Key) -> tuple[str, ...]:
        return (key[1], key[3]) if key[0] == "stack" else (key[1],)

    def evaluate(self, key: Key) -> bool:
        """Whether the check fails; queries the oracle for missing shapes."""
        if key not in self.fails:
            th, shape = self.problem.thresholds, self.oracle.shape
            if key[0] == "stack":
                _, o, r, lower, r_l = key
                f = unstackable(shape(o), Orientation(r), shape(lower), Orientation(r_l), th)
            else:
                f = blocks(shape(key[1]), Orientation(key[2]), th)
            self.fails[key] = f
        return self.fails[key]

    def init(self, init: PropagateInit) -> None:
        self.lits_of, self.keys_of = {}, {}
        for name, arity in (("stack_check", 5), ("reach_check", 3)):
            for atom in init.symbolic_atoms.by_signature(name, arity):
                lit = init.solver_literal(atom.literal)
                key = _key(atom.symbol)
                self.lits_of.setdefault(key, []).append(lit)
                self.keys_of.setdefault(lit, []).append(key)
        for lit in self.keys_of:
            init.add_watch(lit)
        for key in sorted(k for k, f in self.fails.items() if f):
            for lit in self.lits_of.get(key, ()):
                init.add_clause([-lit])

    def propagate(self, ctl: PropagateControl, changes: list[int]) -> None:
        """Reject at once a check literal already known to fail."""
        for lit in changes:
            if any(self.fails.get(k) for k in self.keys_of[lit]):
                if not ctl.add_clause([-lit], lock=True) or not ctl.propagate():
                    return

    def _candidate_failure(self, ctl: PropagateControl) -> Key | None:
        a = ctl.assignment
        true_keys = sorted({k for lit, ks in self.keys_of.items() if a.is_true(lit) for k in ks})
        # First what the known shapes decide, then query, one check at a time.
        known = [k for k in true_keys if all(map(self.oracle.knows, self.needs(k)))]
        unknown = [k for k in true_keys if k not in set(known)]
        for key in known + unknown:
            if self.evaluate(key):
                return key
        return None

    def check(self, ctl: PropagateControl) -> None:
        key = self._candidate_failure(ctl)
        if key is None:
            return
        a = ctl.assignment
        # Forbid the check at every time step; the violated literal goes last.
        for lit in sorted(self.lits_of[key], key=a.is_true):
            if not ctl.add_clause([-lit], lock=True):
                return


def run(problem: Problem, oracle: Oracle, options: Options) -> StrategyResult:
    ctx = Run("int", oracle, options)
    planner = Planner(problem, seed=options.seed, propagator=LazyChecks(problem, oracle))
    for h in range(options.steps(problem) + 1):
        models = planner.solve(h, ctx.deadline)
        for plan in models:
            ctx.feasible(plan)
            if ctx.enough():
                break
        models.close()
        if ctx.enough() or planner.interrupted:
            break
    return ctx.finish(planner.solver_calls, planner.interrupted)
