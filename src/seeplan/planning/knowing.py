"""A planner that holds a :class:`~seeplan.feasibility.knowledge.Knowledge`
as externals (``checks.lp``, ``knowledge.lp``): the one way knowledge
reaches clingo, for INT and for the hindsight bound.

Every check basis is one of three values: fails (``unstackable/4`` or
``blocks/2`` true), passes (``passes/4`` or ``passes_blocks/2`` true), open
(neither); ``known/1`` marks objects asked.  Every external is false by
default, the value of an open basis and of an object not asked yet, so a
sync assigns only what is decided.  Which unknown objects an open stack
check would ask when both are unknown is the prior's alone: facts over the
prior's classes of objects (``prior_class/2``, ``lower_only_class/4``,
``upper_only_class/4``), written once per planner.

A basis's value depends only on what :meth:`Knowledge.decide` reads: its
orientations and, for each object it needs, whether it is known and its
candidate shapes (``Knowledge.signature``).  A sync decides each such
pattern once and assigns the bases whose value changed.
"""

from __future__ import annotations

from functools import lru_cache

from clingo import Function, Symbol

from seeplan.feasibility.knowledge import Knowledge
from seeplan.feasibility.oracle import GroundTruth, Oracle
from seeplan.planning.facts import basis_args, basis_atom, const
from seeplan.planning.planner import Deadline, Planner
from seeplan.world.checks import Basis, Blocks, StackCheck, plan_checks
from seeplan.world.shapes import Orientation
from seeplan.world.task import Plan, Problem

DECIDED_ONLY: Symbol = Function("decided_only", [])
ORIENTS = tuple(Orientation)
OPEN = (False, False)  # fails, passes: both externals false


@lru_cache(maxsize=65536)
def passes_atom(b: Basis) -> Symbol:
    """The external that marks the basis decided to pass (knowledge.lp)."""
    return Function("passes" if isinstance(b, StackCheck) else "passes_blocks", basis_args(b))


def prior_facts(problem: Problem, knowledge: Knowledge) -> str:
    """The prior's facts of knowledge.lp: ``prior_class(O,K)``, objects of one
    class having the same candidate shapes, and ``lower_only_class/4``,
    ``upper_only_class/4``: for each pair of classes and orientations, whether
    the fewest queries that may prove an open stack check of two unknown
    objects are the lower alone or the upper alone
    (:meth:`Knowledge.proof_queries` of a knowledge that knows nothing)."""
    kn = knowledge
    blank = Knowledge(Oracle(GroundTruth({})), kn.thresholds, kn.prior, kn.catalogue)
    classes: dict[tuple, str] = {}
    member: dict[str, str] = {}
    for o in problem.objects:
        member[o] = classes.setdefault(blank.signature(o), o)  # a class is named by its first object
    lines = [f"prior_class({o},{k})." for o, k in member.items()]
    reps = sorted(set(member.values()))
    for u in reps:
        for lo in reps:
            for ru in ORIENTS:
                for rl in ORIENTS:
                    b = StackCheck(u, ru, lo, rl) if u != lo else None
                    if b is None:  # one class on both sides: two of its objects, if it has two
                        twin = next((o for o, k in member.items() if k == u and o != u), None)
                        if twin is None:
                            continue
                        b = StackCheck(u, ru, twin, rl)
                    if blank.decide(b) is not None:
                        continue
                    ask = blank.proof_queries(b)
                    if len(ask) == 1:
                        side = "lower" if ask[0] == b.lower else "upper"
                        lines.append(f"{side}_only_class({u},{ru.value},{lo},{rl.value}).")
    return "\n".join(lines) + "\n"


class KnowledgePlanner:
    """The planner of one problem, with a knowledge kept in its externals."""

    def __init__(self, problem: Problem, knowledge: Knowledge, seed: int = 0, levers: bool = True) -> None:
        self.problem, self.knowledge = problem, knowledge
        objs = problem.objects
        self._stacks = [StackCheck(u, ru, lo, rl) for u in objs for lo in objs if u != lo
                        for ru in ORIENTS for rl in ORIENTS]
        self.planner = Planner(problem, seed=seed, extra=("knowledge.lp",), levers=levers,
                               facts=prior_facts(problem, knowledge))
        self._blocks = [Blocks(b, r) for b in objs for r in ORIENTS]
        self._state: dict[Basis, tuple[bool, ...]] = {}  # absent: OPEN
        self._known: set[str] = set()
        self._synced: set[str] | None = None  # the objects known at the last sync
        self.sync()

    def sync(self, knowledge: Knowledge | None = None) -> None:
        """Assign the externals that changed since the last call.  Knowledge
        only grows, so only the bases that need a newly answered object can
        have changed; a new ``knowledge`` replaces the old and is synced in full."""
        if knowledge is not None:
            if knowledge.prior != self.knowledge.prior:
                raise ValueError("a knowledge planner keeps its prior: sync a knowledge of the same prior")
            self.knowledge, self._synced = knowledge, None
        kn = self.knowledge
        now = set(kn.oracle.known)
        new = now - self._synced if self._synced is not None else None
        self._synced = now
        sig = {o: kn.signature(o) for o in self.problem.objects}
        values: list[tuple[Symbol, bool]] = []
        patterns: dict[tuple, tuple[bool, ...]] = {}
        for b in self._stacks:
            if new is not None and b.upper not in new and b.lower not in new:
                continue
            key = (b.r_upper, b.r_lower, sig[b.upper], sig[b.lower])
            value = patterns.get(key)
            if value is None:
                d = kn.decide(b)
                value = patterns[key] = (d is True, d is False)
            self._set(b, value, values)
        for c in self._blocks:
            if new is None or c.blocker in new:
                d = kn.decide(c)
                self._set(c, (d is True, d is False), values)
        for o in self.problem.objects:
            if kn.oracle.knows(o) != (o in self._known):
                values.append((Function("known", [const(o)]), kn.oracle.knows(o)))
                (self._known.add if kn.oracle.knows(o) else self._known.discard)(o)
        self.planner.assign_each(values)

    def _set(self, b: Basis, value: tuple[bool, ...], out: list[tuple[Symbol, bool]]) -> None:
        old = self._state.get(b, OPEN)
        if value == old:
            return
        atoms = (basis_atom(b), passes_atom(b))
        out += [(a, v) for a, v, w in zip(atoms, value, old, strict=True) if v != w]
        if value == OPEN:
            self._state.pop(b, None)
        else:
            self._state[b] = value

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
