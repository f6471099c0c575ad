"""World states: where every object is (``is_at``) and how it lies (``ori_is``)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

from seeplan.world.grid import Grid
from seeplan.world.shapes import Orientation


class StateError(ValueError):
    """A state that violates the domain's state constraints."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


@dataclass(frozen=True)
class State:
    """An assignment of a location (a cell name or an object) and an orientation
    to every object.  Both maps are stored as sorted tuples so states hash."""

    at: tuple[tuple[str, str], ...]
    ori: tuple[tuple[str, Orientation], ...]

    @staticmethod
    def of(at: Mapping[str, str], ori: Mapping[str, Orientation]) -> State:
        return State(tuple(sorted(at.items())), tuple(sorted(ori.items())))

    @cached_property
    def is_at(self) -> dict[str, str]:
        return dict(self.at)

    @cached_property
    def ori_is(self) -> dict[str, Orientation]:
        return dict(self.ori)

    @cached_property
    def objects(self) -> tuple[str, ...]:
        return tuple(o for o, _ in self.at)

    @cached_property
    def _on(self) -> dict[str, str]:
        """location -> the object directly on it."""
        return {loc: o for o, loc in self.at}

    def on(self, loc: str) -> str | None:
        """The object directly at cell / on object ``loc``, if any."""
        return self._on.get(loc)

    def supports(self, obj: str) -> list[str]:
        """The chain of locations under ``obj``, nearest first (ends at a cell)."""
        chain, seen = [], {obj}
        loc = self.is_at[obj]
        while True:
            chain.append(loc)
            if loc not in self.is_at:
                return chain
            if loc in seen:
                raise StateError(f"objects.{obj}.at", f"the stack under {obj} loops")
            seen.add(loc)
            loc = self.is_at[loc]

    def is_below(self, loc: str, obj: str) -> bool:
        """is_below(loc, obj): ``loc`` is under ``obj``, directly or through a stack."""
        return loc in self.supports(obj)

    def table_cell(self, obj: str) -> str:
        """The cell under ``obj``'s stack."""
        cells = self._table_cells
        if obj not in cells:
            cells[obj] = self.supports(obj)[-1]
        return cells[obj]

    def in_cell(self, cell: str) -> tuple[str, ...]:
        """The objects whose stack stands on table cell ``cell``, by name."""
        return self._by_cell.get(cell, ())

    @cached_property
    def _by_cell(self) -> dict[str, tuple[str, ...]]:
        """table cell -> the objects of its stack, by name (each stack walked once, from its bottom)."""
        out: dict[str, tuple[str, ...]] = {}
        for o, loc in self.at:
            if loc not in self.is_at:  # a stack's bottom: walk up it
                col, x = [o], self._on.get(o)
                while x is not None and x not in col:
                    col.append(x)
                    x = self._on.get(x)
                out[loc] = tuple(sorted((*out.get(loc, ()), *col)))  # (a state not validated may hold two)
        return out

    @cached_property
    def _table_cells(self) -> dict[str, str]:
        """object -> the cell under its stack, filled as asked (once per object and state)."""
        return {}

    def moved(self, obj: str, to: str, r: Orientation) -> State:
        if obj not in self.is_at:
            return State.of({**self.is_at, obj: to}, {**self.ori_is, obj: r})
        # the same objects in the same (sorted) order: only obj's entries change
        return State(tuple((o, to if o == obj else loc) for o, loc in self.at),
                     tuple((o, r if o == obj else x) for o, x in self.ori))

    def validate(self, grid: Grid) -> None:
        """Raise StateError unless every object stands on a grid cell or an
        object, alone, and no stack loops."""
        objects = set(self.is_at)
        holder: dict[str, str] = {}
        for o, loc in self.at:
            if loc == o:
                raise StateError(f"objects.{o}.at", f"{o} cannot stand on itself")
            if loc not in objects and grid.cell(loc) is None:
                raise StateError(
                    f"objects.{o}.at",
                    f"{loc!r} is neither a cell of the {grid.rows}x{grid.cols} grid nor an object",
                )
            if loc in holder:
                raise StateError(
                    f"objects.{o}.at", f"{holder[loc]} and {o} are both directly at {loc}"
                )
            holder[loc] = o
        for o in objects:
            self.supports(o)
