"""What a strategy knows of the shapes: the oracle's answers, and its prior
for every object not asked yet.  Every check is decided here, through the
one three-valued :func:`seeplan.world.checks.decide`, and queries are asked
fail-first."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from seeplan.feasibility.oracle import Oracle
from seeplan.feasibility.priors import CataloguePrior, Prior
from seeplan.world.catalogue import Catalogue, packaged_catalogue
from seeplan.world.checks import Basis, Check, decide
from seeplan.world.geometry import Thresholds
from seeplan.world.shapes import Shape


class Knowledge:
    """Decides checks from the shapes known so far and the prior's candidates."""

    def __init__(self, oracle: Oracle, thresholds: Thresholds, prior: Prior | None = None,
                 catalogue: Catalogue | None = None) -> None:
        self.oracle = oracle
        self.prior = prior or CataloguePrior()
        self.catalogue = catalogue or packaged_catalogue()  # the problem's: the prior's candidates
        self.thresholds = thresholds
        self._cache: dict[tuple, bool | None] = {}
        self._names: dict[tuple[str, bool], tuple[str, ...] | None] = {}

    def candidates(self, obj: str) -> Sequence[Shape] | None:
        if self.oracle.knows(obj):
            return (self.oracle.shape(obj),)
        return self.prior.candidates(obj, self.catalogue)

    def _key(self, b: Basis) -> tuple:
        """What a decision depends on: the kind of basis, its orientations and
        the candidate shapes of the objects it needs (not their names)."""
        return (type(b), b.pattern, tuple(self._candidate_names(o) for o in b.needs))

    def signature(self, obj: str) -> tuple[bool, tuple[str, ...] | None]:
        """What a decision reads of ``obj``: whether it is known, and its candidate shapes' names."""
        return (self.oracle.knows(obj), self._candidate_names(obj))

    def _candidate_names(self, obj: str) -> tuple[str, ...] | None:
        key = (obj, self.oracle.knows(obj))
        if key not in self._names:
            c = self.candidates(obj)
            self._names[key] = None if c is None else tuple(s.name for s in c)
        return self._names[key]

    def fails(self, check: Check | Basis) -> bool:
        """``check`` is known to fail (the lower bound's rules 5 to 7)."""
        return self.decide(check) is True

    def decide(self, check: Check | Basis) -> bool | None:
        """True: fails; False: passes; None: open under what is known."""
        b = check.basis
        key = self._key(b)
        if key not in self._cache:
            self._cache[key] = decide(b, self.candidates, self.thresholds)
        return self._cache[key]

    def unknown(self, check: Check | Basis) -> list[str]:
        return [o for o in check.needs if not self.oracle.knows(o)]

    def if_answer(self, check: Check | Basis, obj: str, shape: Shape) -> bool | None:
        """The decision of ``check`` were ``shape`` the answer for ``obj``."""
        return decide(check.basis, lambda o: (shape,) if o == obj else self.candidates(o), self.thresholds)

    def may_prove(self, check: Check | Basis, obj: str) -> bool:
        """Whether some candidate answer for ``obj`` alone would decide the
        check to pass."""
        b = check.basis
        key = ("may_prove", self._key(b), b.needs.index(obj))
        if key not in self._cache:
            self._cache[key] = any(self.if_answer(b, obj, s) is False for s in self.prior.candidates(obj, self.catalogue) or ())
        return bool(self._cache[key])

    def proof_queries(self, check: Check | Basis) -> tuple[str, ...]:
        """The fewest unknown objects whose answers may prove an open check:
        one that alone may (the lower of a stack first), else all it needs."""
        unknown = self.unknown(check)
        if self.decide(check) is not None or len(unknown) < 2:
            return tuple(unknown)
        for o in sorted(unknown, key=lambda o: getattr(check.basis, "lower", None) != o):
            if self.may_prove(check, o):
                return (o,)
        return tuple(unknown)

    def refutation_odds(self, obj: str, open_checks: Sequence[Check]) -> float:
        """The fraction of ``obj``'s candidate shapes under which one of the
        open checks would be decided to fail (0 without a prior to weigh)."""
        cands = self.prior.candidates(obj, self.catalogue)
        if not cands:
            return 0.0
        mine = [c for c in open_checks if obj in c.basis.needs]
        hits = sum(any(self.if_answer(c, obj, s) is True for c in mine) for s in cands)
        return hits / len(cands)

    def fail_first(self, open_checks: Sequence[Check], rank: Callable[[str], Any] | None = None,
                   prefer: frozenset[str] = frozenset()) -> str:
        """The unknown object whose answer is most likely to refute one of
        these open checks; ties go to an object of ``prefer`` (one whose answer
        may raise the lower bound), then to the object in the most open checks,
        then to the lower object of a stack, then by ``rank`` (one that the
        objects' names do not decide, such as where they stand), else by name."""
        objs = sorted({o for c in open_checks for o in self.unknown(c)})
        if not objs:
            raise ValueError("no open check needs an unknown object")
        last = rank or (lambda o: o)

        def score(o: str) -> tuple:
            n = sum(o in c.basis.needs for c in open_checks)
            lower = sum(getattr(c, "lower", None) == o for c in open_checks)
            return (-self.refutation_odds(o, open_checks), o not in prefer, -n, -lower, last(o))

        return min(objs, key=score)

    def resolve(self, check: Check) -> bool:
        """Decide ``check``, asking fail-first for the shapes it still needs."""
        d = self.decide(check)
        while d is None:
            self.oracle.shape(self.fail_first([check]))
            d = self.decide(check)
        return d
