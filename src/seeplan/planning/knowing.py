"""A planner that holds a :class:`~seeplan.feasibility.knowledge.Knowledge`
as externals (``checks.lp``, ``knowledge.lp``): the one way knowledge
reaches clingo, for INT and for the hindsight bound.

Every check basis is assigned one of three values: fails (``unstackable/4``
or ``blocks/2`` true), open (``open_unstackable/4`` or ``open_blocks/2``
true), passes (both false); ``unknown/1`` marks objects not asked yet, and
``asks/5`` the objects an open stack check would still need.
"""

from __future__ import annotations

from clingo import Function, Symbol

from seeplan.feasibility.knowledge import Knowledge
from seeplan.planning.facts import basis_args, basis_atom, const, open_atom
from seeplan.planning.planner import Deadline, Planner
from seeplan.world.checks import StackCheck, all_bases, plan_checks
from seeplan.world.task import Plan, Problem

DECIDED_ONLY: Symbol = Function("decided_only", [])


class KnowledgePlanner:
    """The planner of one problem, with a knowledge kept in its externals."""

    def __init__(self, problem: Problem, knowledge: Knowledge, seed: int = 0, levers: bool = True) -> None:
        self.problem, self.knowledge = problem, knowledge
        self.planner = Planner(problem, seed=seed, extra=("knowledge.lp",), levers=levers)
        self.bases = [(b, basis_atom(b), open_atom(b)) for b in all_bases(problem.objects)]
        self.asks = {b: [(o, Function("asks", [*basis_args(b), const(o)])) for o in b.needs]
                     for b, _, _ in self.bases if isinstance(b, StackCheck)}
        self.unknown = [(o, Function("unknown", [const(o)])) for o in problem.objects]
        self._assigned: dict[Symbol, bool] = {}
        self._synced: set[str] | None = None  # the objects known at the last sync
        self.sync()

    def sync(self, knowledge: Knowledge | None = None) -> None:
        """Assign the externals that changed since the last call.  Knowledge
        only grows, so only the bases that need a newly answered object can
        have changed; a new ``knowledge`` replaces the old and is synced in full."""
        if knowledge is not None:
            self.knowledge, self._synced = knowledge, None
        kn = self.knowledge
        now = set(kn.oracle.known)
        new = now - self._synced if self._synced is not None else None
        self._synced = now
        values = []
        for b, fails, undecided in self.bases:
            if new is not None and new.isdisjoint(b.needs):
                continue
            d = kn.decide(b)
            values += [(fails, d is True), (undecided, d is None)]
            if b in self.asks:
                ask = kn.proof_queries(b) if d is None else ()
                values += [(atom, o in ask) for o, atom in self.asks[b]]
        values += [(atom, not kn.oracle.knows(o)) for o, atom in self.unknown]
        changed = [(a, v) for a, v in values if self._assigned.get(a, False) != v]
        self.planner.assign_each(changed)
        self._assigned.update(changed)

    def open_checks(self, plan: Plan) -> list:
        return [c for _, c in plan_checks(self.problem.grid, self.problem.init, plan.moves)
                if self.knowledge.decide(c) is None]

    def exists(self, h: int, decided_only: bool, deadline: Deadline | None = None) -> bool:
        """Whether a plan of length ``h`` has no check known to fail (and,
        ``decided_only``, no open check either)."""
        return self.first(h, decided_only, deadline) is not None

    def first(self, h: int, decided_only: bool, deadline: Deadline | None = None) -> Plan | None:
        """A plan of length ``h`` as :meth:`exists` asks, or None."""
        self.planner.assign([DECIDED_ONLY], decided_only)
        models = self.planner.solve(h, deadline)
        try:
            return next(models, None)
        finally:
            models.close()
            self.planner.assign([DECIDED_ONLY], False)
