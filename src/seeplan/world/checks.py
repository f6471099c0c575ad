"""Which feasibility checks a move needs, and what they need to be decided.

A move ``move(o, l, r)`` in state s needs:

* a stack check ``unstackable(o, r, l, ori_is(l))`` when l is an object;
* a reach check for every other object b whose table cell is in front of o's
  table cell (reaching o), and for every object b ≠ o whose table cell is in
  front of the destination's table cell (placing at l).

A check whose front cell holds no object is decided without shapes, so it is
never generated.  Stack checks need both shapes; reach checks need the
blocker's shape only.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

from seeplan.world.geometry import Thresholds, blocks, unstackable
from seeplan.world.grid import Grid
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.state import State
from seeplan.world.task import Move


@dataclass(frozen=True)
class StackCheck:
    """unstackable(upper, r_upper, lower, r_lower)."""

    upper: str
    r_upper: Orientation
    lower: str
    r_lower: Orientation

    @property
    def needs(self) -> tuple[str, ...]:
        return (self.upper, self.lower)

    def fails(self, shape: Callable[[str], Shape], th: Thresholds) -> bool:
        return unstackable(shape(self.upper), self.r_upper, shape(self.lower), self.r_lower, th)

    def __str__(self) -> str:
        return f"unstackable({self.upper},{self.r_upper},{self.lower},{self.r_lower})"


@dataclass(frozen=True)
class ReachCheck:
    """reach_blocked(blocker, c_blocker, r_blocker, target, c_target): does the
    blocker, standing in front of the reached cell, block the reach?"""

    blocker: str
    c_blocker: str
    r_blocker: Orientation
    target: str  # the object reached, or the destination location
    c_target: str

    @property
    def needs(self) -> tuple[str, ...]:
        return (self.blocker,)

    def fails(self, shape: Callable[[str], Shape], th: Thresholds) -> bool:
        return blocks(shape(self.blocker), self.r_blocker, th)

    def __str__(self) -> str:
        return (
            f"reach_blocked({self.blocker},{self.c_blocker},{self.r_blocker},"
            f"{self.target},{self.c_target})"
        )


Check = StackCheck | ReachCheck


def _blockers(grid: Grid, s: State, cell: str, exclude: str) -> list[tuple[str, str]]:
    """(object, its table cell) for every object ≠ exclude standing in front of ``cell``."""
    c = grid.cell(cell)
    front = grid.front_of(c) if c is not None else None
    if front is None:
        return []
    return [
        (b, front.name)
        for b in s.objects
        if b != exclude and s.table_cell(b) == front.name
    ]


def move_checks(grid: Grid, s: State, m: Move) -> list[Check]:
    """The checks that decide whether ``m`` is feasible in ``s``."""
    checks: list[Check] = []
    if m.to in s.is_at:
        checks.append(StackCheck(m.obj, m.orientation, m.to, s.ori_is[m.to]))
    c_o = s.table_cell(m.obj)
    for b, c_b in _blockers(grid, s, c_o, m.obj):
        checks.append(ReachCheck(b, c_b, s.ori_is[b], m.obj, c_o))
    c_d = s.table_cell(m.to) if m.to in s.is_at else m.to
    for b, c_b in _blockers(grid, s, c_d, m.obj):
        checks.append(ReachCheck(b, c_b, s.ori_is[b], m.to, c_d))
    return checks


def plan_checks(grid: Grid, init: State, moves: Iterable[Move]) -> list[tuple[int, Check]]:
    """(step, check) for every check of every move of a plan, simulated from
    ``init`` (later moves are checked in the state the earlier ones leave)."""
    out: list[tuple[int, Check]] = []
    s = init
    for t, m in enumerate(moves):
        out += [(t, c) for c in move_checks(grid, s, m)]
        s = s.moved(m.obj, m.to, m.orientation)
    return out
