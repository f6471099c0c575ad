"""The feasibility checks: which checks a move needs, and how a check is
decided, fully or under partial knowledge.  This module is the only
definition; the ASP encoding's check atoms are tested equal to
:func:`move_checks`, and every strategy, the bound and the validator decide
through :func:`decide`.

A move ``move(o, l, r)`` in state s needs:

* a stack check ``unstackable(o, r, l, ori_is(l))`` when l is an object;
* a reach check for every other object b whose table cell is in front of o's
  table cell (reaching o), and for every object b ≠ o whose table cell is in
  front of the destination's table cell (placing at l); under a measured
  reach relation (:mod:`seeplan.world.reach`), on every side the relation
  keeps (the cell in front, and those beside it that matter), each with the
  part the hand holds there: o as it lies (reaching o), o as the move lays
  it (placing at l);
* under a relation that judges whole towers (``towers``: it measured what
  each stack carries, :mod:`seeplan.world.stability`), when l is an object, a
  carry check ``overloaded(x, r_x, y, r_y, k)`` for l and every object x
  below it: x, lying on y (or on the table), would bear k objects (those
  above it now, and o), k capped at ``MAX_LOAD``.

A check whose front cell holds no object is decided without shapes, so it is
never generated.

Every check rests on a *basis*, the proposition that decides it and that the
planner receives as an external atom: a stack check is its own basis; a reach
check rests on :class:`Blocks` (under the rule: is the blocker, lying as it
lies, taller than the reach clearance?, whatever is reached behind it; under a
measured relation: does the blocker, lying as it lies on that side, block the
hand holding the part, lying as it lies?); a carry check is its own basis.

Which checks a move needs depends on the relations only through a
:class:`~seeplan.world.geometry.CheckModel` (``Problem.check_model``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache
from itertools import product

from seeplan.world.geometry import CheckModel, Thresholds, blocks, blocks_part, unstackable
from seeplan.world.grid import Grid
from seeplan.world.reach import level_of, leveled, near_cell
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.stability import MAX_LOAD
from seeplan.world.state import State
from seeplan.world.task import Move

ShapeOf = Callable[[str], Shape]
# The shapes an object may have: one when known, several under a prior,
# None when nothing is known (a check that needs it stays open).
Candidates = Callable[[str], Sequence[Shape] | None]


@dataclass(frozen=True)
class StackCheck:
    """unstackable(upper, r_upper, lower, r_lower)."""

    upper: str
    r_upper: Orientation
    lower: str
    r_lower: Orientation

    kind = "unstackable"

    @property
    def needs(self) -> tuple[str, ...]:
        return (self.upper, self.lower)

    @property
    def basis(self) -> StackCheck:
        return self

    @property
    def pattern(self) -> tuple:
        return (self.r_upper, self.r_lower)

    def fails(self, shape: ShapeOf, th: Thresholds) -> bool:
        return unstackable(shape(self.upper), self.r_upper, shape(self.lower), self.r_lower, th)

    def __str__(self) -> str:
        return f"unstackable({self.upper},{self.r_upper},{self.lower},{self.r_lower})"


@dataclass(frozen=True)
class Blocks:
    """blocks(blocker, r_blocker): the basis of every reach check past this blocker (the rule);
    blocks(blocker, r_blocker, part, r_part, side): of every reach check past it, on that side,
    with that part in the hand (a measured reach relation)."""

    blocker: str
    r_blocker: Orientation
    part: str | None = None
    r_part: Orientation | None = None
    side: str = "front"

    @property
    def needs(self) -> tuple[str, ...]:
        return (self.blocker,) if self.part is None else (self.blocker, self.part)

    @property
    def basis(self) -> Blocks:
        return self

    @property
    def pattern(self) -> tuple:
        return (self.r_blocker,) if self.part is None else (self.r_blocker, self.r_part, self.side)

    def fails(self, shape: ShapeOf, th: Thresholds) -> bool:
        if self.part is None or self.r_part is None:
            return blocks(shape(self.blocker), self.r_blocker, th)
        return blocks_part(shape(self.blocker), self.r_blocker, shape(self.part), self.r_part, self.side, th)

    def __str__(self) -> str:
        if self.part is None:
            return f"blocks({self.blocker},{self.r_blocker})"
        return f"blocks({self.blocker},{self.r_blocker},{self.part},{self.r_part},{self.side})"


@dataclass(frozen=True)
class Raised:
    """blocks_raised(r_blocker, r_part, side): of every reach check past a raised neighbour lying
    ``r_blocker`` on ``side`` (a side with a level) with a part lying ``r_part`` in the hand:
    decided by the orientations alone (:attr:`seeplan.world.reach.ReachRelation.always`), so it
    needs no shape."""

    r_blocker: Orientation
    r_part: Orientation
    side: str

    @property
    def needs(self) -> tuple[str, ...]:
        return ()

    @property
    def basis(self) -> Raised:
        return self

    @property
    def pattern(self) -> tuple:
        return (self.r_blocker, self.r_part, self.side)

    def fails(self, shape: ShapeOf, th: Thresholds) -> bool:
        return (self.r_blocker.value, self.r_part.value, self.side) in th.reach.always

    def __str__(self) -> str:
        return f"blocks_raised({self.r_blocker},{self.r_part},{self.side})"


@dataclass(frozen=True)
class ReachCheck:
    """reach_blocked(blocker, c_blocker, r_blocker, target, c_target): does the
    blocker, standing in front of the reached cell, block the reach?  Under a
    measured reach relation it also names the part in the hand, lying ``r_part``,
    and the blocker's ``side`` of the reached cell."""

    blocker: str
    c_blocker: str
    r_blocker: Orientation
    target: str  # the object reached, or the destination location
    c_target: str
    part: str | None = None
    r_part: Orientation | None = None
    side: str = "front"

    kind = "reach_blocked"

    @property
    def needs(self) -> tuple[str, ...]:
        return self.basis.needs

    @property
    def basis(self) -> Blocks | Raised:
        if self.part is not None and self.r_part is not None and leveled(self.side)[1]:
            return Raised(self.r_blocker, self.r_part, self.side)
        return Blocks(self.blocker, self.r_blocker, self.part, self.r_part, self.side)

    def fails(self, shape: ShapeOf, th: Thresholds) -> bool:
        return self.basis.fails(shape, th)

    def __str__(self) -> str:
        held = "" if self.part is None else f",{self.part},{self.r_part},{self.side}"
        return (
            f"reach_blocked({self.blocker},{self.c_blocker},{self.r_blocker},"
            f"{self.target},{self.c_target}{held})"
        )


@dataclass(frozen=True)
class CarryCheck:
    """overloaded(obj, r_obj, support, r_support, load): ``obj``, lying
    ``r_obj`` on ``support`` lying ``r_support`` (None, None: on the table),
    cannot bear ``load`` objects above it (the relation's measured capacity)."""

    obj: str
    r_obj: Orientation
    support: str | None
    r_support: Orientation | None
    load: int

    kind = "overloaded"

    @property
    def needs(self) -> tuple[str, ...]:
        return (self.obj,) if self.support is None else (self.obj, self.support)

    @property
    def basis(self) -> CarryCheck:
        return self

    @property
    def pattern(self) -> tuple:
        return (self.r_obj, self.r_support, self.load)

    def fails(self, shape: ShapeOf, th: Thresholds) -> bool:
        under = shape(self.support).name if self.support is not None else None
        return not th.stability.carries(shape(self.obj).name, self.r_obj, under, self.r_support, self.load)

    def __str__(self) -> str:
        under = f"{self.support},{self.r_support}" if self.support is not None else "table,-"
        return f"overloaded({self.obj},{self.r_obj},{under},{self.load})"


Check = StackCheck | ReachCheck | CarryCheck
Basis = StackCheck | Blocks | CarryCheck | Raised


def decide(check: Check | Basis, candidates: Candidates, th: Thresholds) -> bool | None:
    """Three-valued: True when the check fails for every combination of the
    candidate shapes of the objects it needs, False when it passes for every
    one, None (open) otherwise, or when an object it needs has no candidates."""
    names = check.needs
    found = [candidates(o) for o in names]
    sets = [s for s in found if s]
    if len(sets) < len(found):
        return None
    outcome: bool | None = None
    for combo in product(*sets):
        by_name = dict(zip(names, combo, strict=True))
        f = check.fails(by_name.__getitem__, th)
        if outcome is None:
            outcome = f
        elif f != outcome:
            return None
    return outcome


def known(shape: ShapeOf) -> Candidates:
    """Candidates when every shape is known."""
    return lambda o: (shape(o),)


def truth(shape: ShapeOf, th: Thresholds) -> Callable[[Check | Basis], bool]:
    """``check -> fails`` when every shape is known, decided once per pattern of
    what a basis reads (its kind, orientations and load, and its objects' shapes)."""
    memo: dict[tuple, bool] = {}

    def fails(check: Check | Basis) -> bool:
        b = check.basis
        key = (type(b), b.pattern, *(shape(o).name for o in b.needs))
        if key not in memo:
            memo[key] = b.fails(shape, th)
        return memo[key]

    return fails


def all_bases(objects: Iterable[str], *, model: CheckModel) -> Iterator[Basis]:
    """Every basis over these objects: the domain of the check externals (with
    ``model.towers``, the carry checks' too; with a measured reach, a reach basis per
    blocker, part and side whose orientations can block there)."""
    objs = sorted(set(objects))
    if model.reach is None:
        for b in objs:
            for r in Orientation:
                yield Blocks(b, r)
    else:
        for b, part in product(objs, objs):
            if b != part:
                for r, r_p, side in product(Orientation, Orientation, model.reach):
                    if not leveled(side)[1] and model.may_block(r.value, r_p.value, side):  # no other can fail
                        yield Blocks(b, r, part, r_p, side)
        for r, r_p, side in product(Orientation, Orientation, model.reach):
            if (r.value, r_p.value, side) in model.always:  # raised: by the orientations alone
                yield Raised(r, r_p, side)
    for o in objs:
        for lower in objs:
            if o != lower:
                for r, r_l in product(Orientation, Orientation):
                    yield StackCheck(o, r, lower, r_l)
    if model.towers:
        yield from carry_bases(objs)


def carry_bases(objs: Sequence[str]) -> Iterator[CarryCheck]:
    loads = range(1, MAX_LOAD + 1)
    for x in objs:
        for r, k in product(Orientation, loads):
            yield CarryCheck(x, r, None, None, k)
        for y in objs:
            if x != y:
                for r, r_y, k in product(Orientation, Orientation, loads):
                    yield CarryCheck(x, r, y, r_y, k)


def _blockers(grid: Grid, s: State, cell: str, exclude: str) -> list[tuple[str, str]]:
    """(object, its table cell) for every object ≠ exclude on the cell in front of ``cell`` that
    can block a reach to it under the rule (:func:`seeplan.world.reach.near_cell`)."""
    name = near_cell(grid, cell, None)
    if name is None:
        return []
    return [(b, name) for b in s.in_cell(name) if b != exclude]


def on_side(s: State, b: str, side: str, levels: bool) -> bool:
    """Whether ``b`` is checked on ``side`` as far as its level goes: always, unless the relation
    measured levels, then when ``b`` is at the side's."""
    return not levels or level_of(s.is_at, s.ori_is, b) == leveled(side)[1]


def carry_checks(s: State, onto: str) -> list[CarryCheck]:
    """One more object on ``onto``: the load each object of its column would bear, top first."""
    out, x, load = [], onto, 1
    while x in s.is_at:
        y = s.is_at[x]
        support = y if y in s.is_at else None
        out.append(CarryCheck(x, s.ori_is[x], support, s.ori_is[y] if support else None, min(load, MAX_LOAD)))
        x, load = y, load + 1
    return out


def move_checks(grid: Grid, s: State, m: Move, *, model: CheckModel) -> list[Check]:
    """The checks that decide whether ``m`` is feasible in ``s``, stack check
    first (``model.towers``: the relation judges whole towers, so carry checks follow it);
    then the reach checks, reaching the object, then placing it, side by side."""
    checks: list[Check] = []
    if m.to in s.is_at:
        checks.append(StackCheck(m.obj, m.orientation, m.to, s.ori_is[m.to]))
        if model.towers:
            checks += carry_checks(s, m.to)
    c_o = s.table_cell(m.obj)
    c_d = s.table_cell(m.to) if m.to in s.is_at else m.to
    if model.reach is None:
        for b, c_b in _blockers(grid, s, c_o, m.obj):
            checks.append(ReachCheck(b, c_b, s.ori_is[b], m.obj, c_o))
        for b, c_b in _blockers(grid, s, c_d, m.obj):
            checks.append(ReachCheck(b, c_b, s.ori_is[b], m.to, c_d))
        return checks
    for target, cell, r_part in ((m.obj, c_o, s.ori_is[m.obj]), (m.to, c_d, m.orientation)):
        for side, c_b in near_cells(grid, cell, model.reach):
            for b in s.in_cell(c_b):
                if b != m.obj and on_side(s, b, side, model.levels):
                    checks.append(ReachCheck(b, c_b, s.ori_is[b], target, cell, m.obj, r_part, side))
    return checks


@lru_cache(maxsize=65536)
def near_cells(grid: Grid, cell: str, sides: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
    """(side, its cell) for each of ``sides``, in order, that has a cell near ``cell`` on the hand's
    approach (:func:`seeplan.world.reach.near_cell`; most sides of a relation have none there)."""
    return tuple((side, c) for side in sides if (c := near_cell(grid, cell, side)) is not None)


def plan_checks(grid: Grid, init: State, moves: Iterable[Move], *, model: CheckModel) -> Iterator[tuple[int, Check]]:
    """(step, check) for every check of every move of a plan, simulated from
    ``init`` (later moves are checked in the state the earlier ones leave), in step order and
    as asked: a judge that stops at a plan's first failing check simulates no further."""
    s = init
    for t, m in enumerate(moves):
        for c in move_checks(grid, s, m, model=model):
            yield t, c
        s = s.moved(m.obj, m.to, m.orientation)
