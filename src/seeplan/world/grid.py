"""The work area: a rows × cols grid of cells and the in-front relation.

Cells are named ``loc_<x>x<y>``: x is the row (0 = front, nearest the robot),
y the column (0 = right).  The robot's shoulder stands at cell coordinates
``shoulder`` (default (−1, −1), beyond the front-right corner).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any

_CELL_RE = re.compile(r"^loc_(\d+)x(\d+)$")
# the eight directions to a neighbouring cell, counter-clockwise from the x axis (toward the back row)
COMPASS = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))


@dataclass(frozen=True, order=True)
class Cell:
    """A grid cell by its integer coordinates."""

    x: int
    y: int

    @property
    def name(self) -> str:
        return f"loc_{self.x}x{self.y}"

    def __str__(self) -> str:
        return self.name

    @staticmethod
    def parse(name: str) -> Cell | None:
        """The cell a name denotes, or None when the name is not a cell name."""
        return _parse(name)


@lru_cache(maxsize=4096)
def _parse(name: str) -> Cell | None:
    """Cell.parse, once per name (the checks and the simulator ask it millions of times)."""
    m = _CELL_RE.match(name)
    return Cell(int(m.group(1)), int(m.group(2))) if m else None


@dataclass(frozen=True)
class Grid:
    """The work area's geometry."""

    rows: int = 5
    cols: int = 3
    pitch: float = 0.12
    shoulder: tuple[float, float] = (-1.0, -1.0)

    def __post_init__(self) -> None:
        if self.rows < 1 or self.cols < 1:
            raise ValueError("a grid needs at least one row and one column")
        if self.pitch <= 0:
            raise ValueError("the cell pitch must be positive")

    @cached_property
    def cells(self) -> tuple[Cell, ...]:
        return tuple(Cell(x, y) for x in range(self.rows) for y in range(self.cols))

    def contains(self, cell: Cell) -> bool:
        return 0 <= cell.x < self.rows and 0 <= cell.y < self.cols

    def cell_index(self, x: Any, y: Any) -> tuple[Any, Any]:
        """The point-to-cell rule every reader shares: the (row, column) whose square holds the
        table point (x, y), metres, as floats; elementwise for arrays of points."""
        return (x / self.pitch + 0.5) // 1, (y / self.pitch + 0.5) // 1

    def cell_at(self, x: float, y: float) -> Cell:
        """The cell whose square holds the table point (x, y), metres.  It may lie off the grid
        (``contains`` says); ``nearest`` clamps."""
        i, j = self.cell_index(x, y)
        return Cell(int(i), int(j))

    def centre(self, cell: Cell) -> tuple[float, float]:
        """The table point (x, y), metres, at the centre of ``cell``."""
        return cell.x * self.pitch, cell.y * self.pitch

    def nearest(self, x: float, y: float) -> Cell:
        """The cell whose centre is nearest to the table point (x, y), metres; beyond the
        grid's edge, the nearest edge cell (a part fallen off can still be picked)."""
        c = self.cell_at(x, y)
        return Cell(min(max(c.x, 0), self.rows - 1), min(max(c.y, 0), self.cols - 1))

    def nearest_free(self, taken: set[str], near: str) -> str | None:
        """The cell nearest ``near`` (city-block; ties by name) not in ``taken``; None when none is free."""
        c0 = self.cell(near)
        assert c0 is not None
        free = [c for c in self.cells if c.name not in taken]
        return min(free, key=lambda c: (abs(c.x - c0.x) + abs(c.y - c0.y), c.name)).name if free else None

    def cell(self, name: str) -> Cell | None:
        """The grid cell with this name, or None if it is not on this grid."""
        named = self._named
        if name in named:
            return named[name]
        c = Cell.parse(name)  # a name spelt otherwise (loc_01x2) still denotes its cell
        return c if c is not None and self.contains(c) else None

    @cached_property
    def _named(self) -> dict[str, Cell]:
        return {c.name: c for c in self.cells}

    def front_name(self, name: str) -> str | None:
        """The name of the cell in front of the cell named ``name`` (None: none, or not a cell
        of this grid); looked up once per cell name (the checks ask it millions of times)."""
        fronts = self._front_names
        if name in fronts:
            return fronts[name]
        c = self.cell(name)
        front = self.front_of(c) if c is not None else None
        return front.name if front is not None else None

    @cached_property
    def _front_names(self) -> dict[str, str | None]:
        return {c.name: (f.name if (f := self._fronts[c]) is not None else None) for c in self.cells}

    @cached_property
    def _fronts(self) -> dict[Cell, Cell | None]:
        return {c: self._front_of(c) for c in self.cells}

    def front_of(self, cell: Cell) -> Cell | None:
        """The cell in front of ``cell`` (toward the shoulder), if any (see
        :meth:`_front_of`; worked out once per cell of the grid)."""
        fronts = self._fronts
        return fronts[cell] if cell in fronts else self._front_of(cell)

    def _front_of(self, cell: Cell) -> Cell | None:
        """The cell in front of ``cell`` (toward the shoulder), if any.

        It is the cell containing the point one pitch from the cell's centre
        along the straight line toward the shoulder, when that point is on
        the grid and is not the cell itself.
        """
        dx = self.shoulder[0] - cell.x
        dy = self.shoulder[1] - cell.y
        norm = math.hypot(dx, dy)
        if norm == 0:
            return None
        px, py = cell.x + dx / norm, cell.y + dy / norm
        front = Cell(math.floor(px + 0.5), math.floor(py + 0.5))
        if front == cell or not self.contains(front):
            return None
        return front

    def approach(self, name: str) -> int | None:
        """The direction the hand travels over the last pitch to the cell named ``name``, in
        eighths of a turn from the x axis (:data:`COMPASS`): from the cell in front toward it
        (the reach rule's in front, toward the shoulder), or, for a cell with none in front,
        the shoulder's direction to the nearest eighth; None: not a cell of this grid."""
        return self._approach(name)

    @lru_cache(maxsize=1024)  # noqa: B019  (a grid is a frozen value: the cache keeps a few alive)
    def _approach(self, name: str) -> int | None:
        c = self.cell(name)
        if c is None:
            return None
        f = self.front_of(c)
        if f is not None:
            return COMPASS.index((c.x - f.x, c.y - f.y))
        turn = math.atan2(c.y - self.shoulder[1], c.x - self.shoulder[0]) / (math.pi / 4)
        return round(turn) % 8

    def step(self, name: str, direction: int) -> str | None:
        """The neighbour of the cell named ``name`` one step toward ``direction`` (:data:`COMPASS`),
        when it is a cell of the grid."""
        c = self.cell(name)
        if c is None:
            return None
        dx, dy = COMPASS[direction % 8]
        near = Cell(c.x + dx, c.y + dy)
        return near.name if self.contains(near) else None

    def in_front(self, c1: Cell, c2: Cell) -> bool:
        """in_front(c1, c2): c1 is the cell in front of c2."""
        return self.front_of(c2) == c1

    @cached_property
    def in_front_pairs(self) -> tuple[tuple[Cell, Cell], ...]:
        """All pairs (c1, c2) with in_front(c1, c2)."""
        pairs = []
        for c2 in self.cells:
            c1 = self._fronts[c2]
            if c1 is not None:
                pairs.append((c1, c2))
        return tuple(pairs)
