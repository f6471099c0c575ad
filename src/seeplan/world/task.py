"""Planning problems, goals, moves and plans."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from seeplan.world.catalogue import Catalogue, packaged_catalogue
from seeplan.world.geometry import DEFAULT_THRESHOLDS, CheckModel, Thresholds
from seeplan.world.grid import Grid
from seeplan.world.reach import ReachRelation
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.stability import StabilityRelation
from seeplan.world.state import State


@dataclass(frozen=True)
class Goal:
    """A conjunction of is_below, is_at and ori_is conditions."""

    below: tuple[tuple[str, str], ...] = ()  # (loc_or_obj, obj): loc under obj
    at: tuple[tuple[str, str], ...] = ()  # (obj, loc_or_obj)
    orientation: tuple[tuple[str, Orientation], ...] = ()  # (obj, r)

    def holds(self, s: State) -> bool:
        return (
            all(s.is_below(loc, o) for loc, o in self.below)
            and all(s.is_at[o] == loc for o, loc in self.at)
            and all(s.ori_is[o] == r for o, r in self.orientation)
        )

    def names(self) -> frozenset[str]:
        """Every object or location the goal names."""
        return frozenset({x for pair in (*self.below, *self.at) for x in pair} | {o for o, _ in self.orientation})

    def to_list(self) -> list[dict[str, list[str]]]:
        """The goal items in the file format."""
        items: list[dict[str, list[str]]] = [{"below": list(b)} for b in self.below]
        items += [{"at": list(a)} for a in self.at]
        items += [{"orientation": [o, r.value]} for o, r in self.orientation]
        return items


@dataclass(frozen=True)
class Move:
    """move(obj, to, orientation)."""

    obj: str
    to: str
    orientation: Orientation

    def __str__(self) -> str:
        return f"move({self.obj},{self.to},{self.orientation})"


@dataclass(frozen=True)
class Plan:
    """A sequence of moves; step t is ``moves[t]``."""

    moves: tuple[Move, ...]

    def __len__(self) -> int:
        return len(self.moves)

    def __str__(self) -> str:
        return "\n".join(f"{t}: {m}." for t, m in enumerate(self.moves))

    def to_dict(self) -> dict[str, object]:
        """The plan in the JSON format of ``seeplan plan --json``."""
        return {
            "length": len(self.moves),
            "steps": [
                {"t": t, "object": m.obj, "to": m.to, "orientation": m.orientation.value}
                for t, m in enumerate(self.moves)
            ],
        }


@dataclass(frozen=True)
class Problem:
    """A planning problem: an initial state, a goal and a bound on the plan
    length.  It holds no object's shape (a strategy learns them from its
    oracle), only the catalogue they come from: the candidates of an object
    not yet looked at."""

    name: str
    grid: Grid
    init: State
    goal: Goal
    max_steps: int
    thresholds: Thresholds = field(default=DEFAULT_THRESHOLDS)
    catalogue: Catalogue = field(default_factory=packaged_catalogue, compare=False, repr=False)

    @property
    def objects(self) -> tuple[str, ...]:
        return tuple(sorted(self.init.is_at))

    @property
    def stability(self) -> StabilityRelation:
        """The relation its stack checks are decided by."""
        return self.thresholds.stability

    @property
    def reach(self) -> ReachRelation:
        """The relation its reach checks are decided by."""
        return self.thresholds.reach

    @property
    def check_model(self) -> CheckModel:
        """Which checks its moves need (:mod:`seeplan.world.checks`)."""
        return self.thresholds.model

    def under(self, relation: StabilityRelation | ReachRelation) -> Problem:
        """The same problem, its stack checks (a stability relation) or its reach checks (a reach
        relation) decided by ``relation``."""
        if isinstance(relation, ReachRelation):
            return replace(self, thresholds=replace(self.thresholds, reach=relation))
        return replace(self, thresholds=replace(self.thresholds, stability=relation))

    def locations(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.grid.cells) + self.objects


@dataclass(frozen=True)
class Instance:
    """A problem and the true shapes of its objects, as an instance file or a
    rendered scene states them.  The truth is for rendering and for judging
    results; strategies never see it.  ``shapes`` may leave objects out
    (shape unknown, e.g. a perceived initial state)."""

    problem: Problem
    shapes: Mapping[str, Shape]
    task: frozenset[str] = frozenset()  # objects declared task objects (the task file names them)

    @property
    def name(self) -> str:
        return self.problem.name

    @property
    def catalogue(self) -> Catalogue:
        return self.problem.catalogue

    def under(self, relation: StabilityRelation | ReachRelation) -> Instance:
        """The same instance, its stack checks decided by ``relation``."""
        return Instance(self.problem.under(relation), self.shapes, self.task)

    @property
    def unknown_shapes(self) -> tuple[str, ...]:
        """Objects whose shape the instance leaves to perception."""
        return tuple(o for o in self.problem.objects if o not in self.shapes)
