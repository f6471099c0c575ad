"""A planner that holds a :class:`~seeplan.feasibility.knowledge.Knowledge`
as externals (``checks.lp``, ``knowledge.lp``): the one way knowledge
reaches clingo, for INT and for the hindsight bound.

Every check basis is one of three values: fails (``unstackable/4`` or
``blocks/2`` true), passes (``passes/4`` or ``passes_blocks/2`` true), open
(neither); ``known/1`` marks objects asked.  Every external is false by
default, the value of an open basis and of an object not asked yet, so a
sync assigns only what is decided.

The planner works on the problem's canonical renaming
(:mod:`seeplan.world.canonical`): two problems that differ only in their
objects' names give clingo the same program, and its seeded search is the
same for both: what it finds does not depend on the names.  (Its random signs
matter at depth: with none, the first plan of two towers of 4 among 20 objects
took 54 s; with them, a median 13 s over 12 seeds, one past 60 s.)  Plans go in and
come out in the problem's own names.

A basis's value depends only on what :meth:`Knowledge.decide` reads: its
orientations and, for each object it needs, whether it is known and its
candidate shapes (``Knowledge.signature``).  A sync decides each such
pattern once and assigns the bases whose value changed.
"""

from __future__ import annotations

from collections.abc import Generator, Mapping
from functools import lru_cache

from clingo import Function, Symbol

from seeplan.feasibility.knowledge import Knowledge
from seeplan.planning.facts import basis_args, basis_atom, const
from seeplan.planning.planner import Deadline, Planner
from seeplan.world.canonical import canonical
from seeplan.world.checks import Basis, Blocks, CarryCheck, Raised, StackCheck, all_bases, plan_checks
from seeplan.world.geometry import stable
from seeplan.world.shapes import Orientation
from seeplan.world.task import Plan, Problem

DECIDED_ONLY: Symbol = Function("decided_only", [])
PASSES = {StackCheck: "passes", Blocks: "passes_blocks", CarryCheck: "passes_carry",
          Raised: "passes_raised"}  # knowledge.lp (levels.lp)
ORIENTS = tuple(Orientation)
OPEN = (False, False)  # fails, passes: both externals false


def renamed(b: Basis, names: Mapping[str, str]) -> Basis:
    """A basis in other names (a canonical basis in the problem's own)."""
    if isinstance(b, Raised):
        return b
    if isinstance(b, Blocks):
        return Blocks(names[b.blocker], b.r_blocker, None if b.part is None else names[b.part], b.r_part, b.side)
    if isinstance(b, StackCheck):
        return StackCheck(names[b.upper], b.r_upper, names[b.lower], b.r_lower)
    return CarryCheck(names[b.obj], b.r_obj, None if b.support is None else names[b.support], b.r_support, b.load)


@lru_cache(maxsize=65536)
def passes_atom(b: Basis) -> Symbol:
    """The external that marks the basis decided to pass (knowledge.lp)."""
    return Function(PASSES[type(b)], basis_args(b))


def stack_odds(problem: Problem, knowledge: Knowledge) -> str:
    """``stack_odds(R,Rp,W)`` (knowledge.lp): for each pair of orientations, W
    is how much less likely than the likeliest pair a stack check of two
    objects unknown under the prior is to pass (tenths of the share of the
    candidate pairs that stand; a tie-break among equally cheap plans that
    the objects' names do not decide)."""
    cands = [c for o in problem.objects for c in (knowledge.prior.candidates(o, knowledge.catalogue) or ())]
    shapes = list({c.name: c for c in cands}.values())
    if not shapes:
        return ""
    th = knowledge.thresholds
    share = {(ru, rl): sum(stable(u, ru, lo, rl, th) for u in shapes for lo in shapes) / len(shapes) ** 2
             for ru in ORIENTS for rl in ORIENTS}
    top = max(share.values())
    return "".join(f"stack_odds({ru.value},{rl.value},{round(10 * (top - v))}). " for (ru, rl), v in share.items())


class KnowledgePlanner:
    """The planner of one problem, with a knowledge kept in its externals."""

    def __init__(self, problem: Problem, knowledge: Knowledge, seed: int = 0, levers: bool = True,
                 settle: bool = False) -> None:
        """``settle``: when ``knowledge`` decides at least half the bases now (shapes known from
        an earlier look, a narrow prior), those become facts (failing) or nothing (passing) and only
        the open ones keep externals, so a check decided before the search grounds as PRE's do
        (``settled``).  Each open basis then costs a fact, so with less decided the externals stay
        for all.  Sound only while the knowledge grows (INT's): a :meth:`sync` with another
        knowledge then raises."""
        self.problem, self.knowledge = problem, knowledge
        self.names = canonical(problem)
        back = self.names.back
        # every basis the externals name (seeplan.world.checks.all_bases), in canonical names, paired with
        # itself in the problem's; those of two objects decided once per pattern of what they read, the
        # rule's reach bases (one object) on their own
        bases = [(b, renamed(b, back)) for b in all_bases(sorted(back), model=problem.check_model)]
        decided: list[bool | None] = [None] * len(bases)
        self._patterns: dict[tuple, bool | None] = {}  # decided per pattern, under the knowledge of the first sync
        if settle:
            sig = {o: knowledge.signature(o) for o in problem.objects}
            decided = [self._decided(orig, sig, self._patterns) for _, orig in bases]
        open_now = decided.count(None)
        self.settled = settle and 2 * open_now <= len(bases)
        kept = [bd for bd, d in zip(bases, decided, strict=True) if d is None or not self.settled]
        self._paired = [bd for bd in kept if not (isinstance(bd[0], Blocks) and bd[0].part is None)]
        self._blocks = [bd for bd in kept if isinstance(bd[0], Blocks) and bd[0].part is None]
        failing = [basis_atom(b) for (b, _), d in zip(bases, decided, strict=True) if d] if self.settled else None
        self.planner = Planner(self.names.problem(problem), seed=seed, extra=("knowledge.lp",), levers=levers,
                               facts=stack_odds(problem, knowledge),
                               known=lambda b: knowledge.fails(renamed(b, back)), settled=failing,
                               still_open=[basis_atom(b) for b, _ in kept] if self.settled else ())
        self._state: dict[Basis, tuple[bool, ...]] = {}  # absent: OPEN
        self._known: set[str] = set()
        self._synced: set[str] | None = None  # the objects known at the last sync
        self.sync()

    def rank(self, obj: str) -> str:
        """A tie-break among the problem's objects that their names do not decide."""
        return self.names.rank(obj)

    def sync(self, knowledge: Knowledge | None = None) -> None:
        """Assign the externals that changed since the last call.  Knowledge
        only grows, so only the bases that need a newly answered object can
        have changed; a new ``knowledge`` replaces the old and is synced in full."""
        if knowledge is not None:
            if self.settled:
                raise ValueError("a settled KnowledgePlanner holds only knowledge that grows from its own")
            self.knowledge, self._synced = knowledge, None
        kn = self.knowledge
        now = set(kn.oracle.known)
        new = now - self._synced if self._synced is not None else None
        self._synced = now
        sig = {o: kn.signature(o) for o in self.problem.objects}
        values: list[tuple[Symbol, bool]] = []
        patterns, self._patterns = (self._patterns if new is None else {}), {}
        for b, orig in self._paired:
            if new is not None and not new.intersection(orig.needs):
                continue
            d = self._decided(orig, sig, patterns)
            self._set(b, (d is True, d is False), values)
        for c, orig_c in self._blocks:
            if new is None or new.intersection(orig_c.needs):
                d = kn.decide(orig_c)
                self._set(c, (d is True, d is False), values)
        for o, k in self.names.forward.items():
            if kn.oracle.knows(o) != (k in self._known):
                values.append((Function("known", [const(k)]), kn.oracle.knows(o)))
                (self._known.add if kn.oracle.knows(o) else self._known.discard)(k)
        self.planner.assign_each(values)

    def _decided(self, orig: Basis, sig: Mapping[str, object], patterns: dict[tuple, bool | None]) -> bool | None:
        """:meth:`Knowledge.decide` of a basis, once per pattern of what it reads (a rule's reach
        basis, of one object, on its own)."""
        if isinstance(orig, Blocks) and orig.part is None:
            return self.knowledge.decide(orig)
        key = (type(orig), orig.pattern, *(sig[o] for o in orig.needs))
        if key not in patterns:
            patterns[key] = self.knowledge.decide(orig)
        return patterns[key]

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
        return [c for _, c in plan_checks(self.problem.grid, self.problem.init, plan.moves,
                                          model=self.problem.check_model)
                if self.knowledge.decide(c) is None]

    # --- the planner's answers, in the problem's own names ----------------------
    def best(self, h: int, deadline: Deadline | None = None, conflicts: int | None = None,
             give_up: int | None = None) -> tuple[Plan, int, bool] | None:
        """:meth:`Planner.best` (the candidate needing the fewest new queries)."""
        found = self.planner.best(h, deadline, conflicts, give_up)
        return None if found is None else (self.names.plan(found[0], back=True), found[1], found[2])

    def solve(self, h: int, deadline: Deadline | None = None, decided_only: bool = False) -> Generator[Plan, None, None]:
        """:meth:`Planner.solve`; ``decided_only``: only plans whose checks are all decided."""
        self.planner.assign([DECIDED_ONLY], decided_only)
        models = self.planner.solve(h, deadline)
        try:
            for plan in models:
                yield self.names.plan(plan, back=True)
        finally:
            models.close()  # the search ends before the external changes
            self.planner.assign([DECIDED_ONLY], False)

    def block(self, plan: Plan) -> None:
        self.planner.block(self.names.plan(plan))

    def exists(self, h: int, decided_only: bool, deadline: Deadline | None = None) -> bool:
        """Whether a plan of length ``h`` has no check known to fail (and,
        ``decided_only``, no open check either)."""
        return self.first(h, decided_only, deadline) is not None

    def first(self, h: int, decided_only: bool, deadline: Deadline | None = None) -> Plan | None:
        """A plan of length ``h`` as :meth:`exists` asks, or None."""
        models = self.solve(h, deadline, decided_only)
        try:
            return next(models, None)
        finally:
            models.close()
