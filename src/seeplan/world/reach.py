"""The reach relation: which neighbour, lying how and where, blocks the
hand's reach to a part lying how.  Either the paper's rule (a part standing
taller than ``reach_clearance_mm`` in the cell in front blocks any reach,
:func:`seeplan.world.geometry.blocks`), or a table measured in MuJoCo with
the hand (``reach.json``, written by :mod:`seeplan.physics.reach`, read
here: this module holds no MuJoCo).

``reach.json``::

    {"format": 3, "catalogue": {"name": ..., "content_hash": ...},
     "hand": {...the hand, seeplan.world.hand...},
     "parameters": {"trials": 10, "min_share": 0.95,
                    "levels_mm": [[0, 0], [20, 46], [18, 112.5], [40, 92], [36, 450]], ...},
     "reaches": [{"neighbour": ..., "neighbour_orientation": ..., "target": ...,
                  "target_orientation": ..., "side": "front", "level": 0, "trials": 10,
                  "touched": 0, "clear": true, "simulated": true, ...}, ...]}

A reach is clear when at least ``min_share`` of its trials touched nothing.
A reach with ``"simulated": false`` was recorded clear without a trial: its
neighbour lies beside all the hand sweeps (:mod:`seeplan.physics.sweep`).

**Raised neighbours** (format 3).  A part's *level* in a state is decided
from the orientations of the parts under it alone, never their shapes (which
a planner may not know yet), by :func:`next_level`: 0 on a cell
(``table``), 1 on a lying part at level 0 (``on_lying``), 2 on a standing
one (``on_standing``), 3 on a lying part at level 1 (``on_two_lying``), 4
anything higher (``higher``).  Each reach is measured at every level, the
neighbour raised on a pedestal, in each trial to a height drawn over the
level's range for the catalogue (``parameters.levels_mm``: from the lowest to
the highest that parts of the catalogue lying so raise it), as the placement
error is drawn.  A side that matters at level ``L`` ≥ 1 is named ``SIDE_lL``
(``front_l2``), and only a neighbour at that level is checked on it.  A
raised neighbour is judged by the orientations alone: it blocks when, at its
level and side, some part lying as it does blocks some part lying as the one
in the hand (:attr:`ReachRelation.always`), so no raised check waits on a
shape (in the packaged relation a raised neighbour in front blocks 412 to all
576 of the pairs, by level), and the planner grounds raised checks per side,
not per pair of objects.  A format 2 file measured the table only: its
relation judges every neighbour as if on the table.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cache, cached_property, lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from seeplan.files import load_json, read_text_file
from seeplan.world.catalogue import Catalogue
from seeplan.world.grid import Grid
from seeplan.world.shapes import Orientation
from seeplan.world.stability import Labelled
from seeplan.world.stability import needed as stands_needed

FORMAT = 3  # 1: before the diagonal approaches were measured; 2: before raised neighbours were
READS = (2, 3)
LEVELS = ("table", "on_lying", "on_standing", "on_two_lying", "higher")  # a format 3 file's levels
LEVEL_WORDS = ("on the table", "on a lying part", "on a standing part", "on two lying parts", "higher")


def next_level(level: int, r: Orientation) -> int:
    """The level of a part resting on a part at ``level`` lying ``r`` (:data:`LEVELS`)."""
    lying = r is not Orientation.VERT
    if level == 0:
        return 1 if lying else 2
    return 3 if level == 1 and lying else 4


def level_of(is_at: Mapping[str, str], ori_is: Mapping[str, Orientation], obj: str) -> int:
    """``obj``'s level in a state (``is_at``, ``ori_is``): 0 on a cell, else one up from the part it
    rests on, by that part's orientation (:func:`next_level`)."""
    under = is_at[obj]
    return 0 if under not in is_at else next_level(level_of(is_at, ori_is, under), ori_is[under])
# The neighbouring cells measured, in the approach frame: (diagonal, turn).  The hand travels along
# a grid axis (an "axial" approach, measured heading along the x axis) or a diagonal (measured
# heading 45 degrees); ``turn`` is the neighbour's direction from the cell in front, in eighths of
# a turn, positive to the right (front_left: between the front and the left).
SIDES: dict[str, tuple[bool, int]] = {
    "front": (False, 0), "front_left": (False, -1), "front_right": (False, 1), "left": (False, -2),
    "right": (False, 2), "diagonal_front": (True, 0), "diagonal_front_left": (True, -1),
    "diagonal_front_right": (True, 1), "diagonal_left": (True, -2), "diagonal_right": (True, 2)}
FRONTS = ("front", "diagonal_front")  # the sides the paper's rule means by "in front"
TURNED = "_turned"  # a side's name with this suffix: an approach a quarter turn from the one measured


LEVEL = "_l"  # a side's name with this suffix and a number: the neighbour raised to that level


@lru_cache(maxsize=4096)  # pure, and asked for every check of every move a search or a replay weighs
def leveled(side: str) -> tuple[str, int]:
    """(the side without its level, the level: 0 when it names none)."""
    head, _, k = side.rpartition(LEVEL)
    return (head, int(k)) if head and k.isdigit() else (side, 0)


@lru_cache(maxsize=4096)
def turned(side: str) -> tuple[str, bool]:
    """(the side measured, whether the approach is a quarter turn from the measured one: the
    parts' horizontal orientations swap, horiz_x for horiz_y); any level is dropped."""
    side = leveled(side)[0]
    return (side[:-len(TURNED)], True) if side.endswith(TURNED) else (side, False)


def side_name(side: str, level: int) -> str:
    return side if level == 0 else f"{side}{LEVEL}{level}"


def swap(r: Orientation) -> Orientation:
    """An orientation as a quarter turn about the vertical sees it."""
    return {Orientation.HORIZ_X: Orientation.HORIZ_Y, Orientation.HORIZ_Y: Orientation.HORIZ_X}.get(r, r)


@lru_cache(maxsize=65536)  # a grid is a frozen value: the same cell and side name the same neighbour
def near_cell(grid: Grid, cell: str, side: str | None) -> str | None:
    """The cell whose objects can block a reach to ``cell``: under the rule (``side`` None) the
    cell in front, toward the shoulder (the paper's ``in_front``); under a measured relation the
    cell on ``side`` of the hand's approach to ``cell`` (:meth:`Grid.approach`), when that
    approach is the side's (axial or diagonal, turned or not)."""
    if side is None:
        return grid.front_name(cell)
    h = grid.approach(cell)
    base, quarter = turned(side)
    diagonal, turn = SIDES[base]
    if h is None or (h % 2 == 1) != diagonal or ((h // 2) % 2 == 1) != quarter:
        return None
    return grid.step(cell, h + 4 + turn)


def heading_deg(grid: Grid, cell: str) -> float:
    """The hand's heading as it reaches ``cell``, from the grid's x axis (:meth:`Grid.approach`)."""
    return 45.0 * (grid.approach(cell) or 0)


def needed(trials: int, min_share: float) -> int:
    """The trials that must touch nothing for a reach to be clear (as many as must stand for a stack)."""
    return stands_needed(trials, min_share)


Reach = tuple[str, str, str, str, str, int]  # neighbour, its orientation, target, its orientation, side, level
MAX_BYTES = 64 * 1024 * 1024


class ReachError(ValueError):
    """A reach file that cannot be used; ``str()`` is one line naming the file."""


@dataclass(frozen=True, eq=False)
class ReachRelation(Labelled):
    """``rule`` (the paper's 60 mm rule) or a table measured with the hand in MuJoCo."""

    name: str  # rule | physics | the file's name
    table: Mapping[Reach, tuple[int, int]] | None = field(default=None, repr=False)  # -> (touched, trials)
    min_share: float = 0.95
    catalogue_hash: str | None = None
    parameters: Mapping[str, Any] = field(default_factory=dict, repr=False)
    hand: Mapping[str, Any] = field(default_factory=dict, repr=False)
    content_hash: str = "rule"
    levels: int = 1  # the levels measured (LEVELS): 1, the table alone (format 2), or all of them

    def measured(self, neighbour: str, r_n: Orientation, target: str, r_t: Orientation,
                 side: str = "front") -> tuple[int, int]:
        """(touched, trials), for a turned side as measured with the orientations swapped, at the
        side's level; KeyError names a reach the table lacks."""
        assert self.table is not None, "the rule measures nothing"
        level = leveled(side)[1]
        base, quarter = turned(side)
        if quarter:
            r_n, r_t = swap(r_n), swap(r_t)
        key = (neighbour, r_n.value, target, r_t.value, base, level)
        if key not in self.table:
            raise KeyError(f"the reach relation {self.name} has no reach {key}")
        return self.table[key]

    def blocks(self, neighbour: str, r_n: Orientation, target: str, r_t: Orientation, side: str = "front") -> bool:
        """Whether ``neighbour`` lying ``r_n`` on the ``side`` cell blocks reaching ``target`` lying ``r_t``;
        raised (a side with a level), by the orientations alone (:attr:`always`)."""
        if leveled(side)[1]:
            return (r_n.value, r_t.value, side) in self.always
        return self.blocks_counts(*self.measured(neighbour, r_n, target, r_t, side))

    def blocks_counts(self, touched: int, trials: int) -> bool:
        """Whether a reach that touched in ``touched`` of ``trials`` is blocked."""
        return trials - touched < needed(trials, self.min_share)

    @cached_property
    def sides(self) -> tuple[str, ...]:
        """The sides where some neighbour blocks some reach, each also turned, by level: those that
        matter (the rule: the front)."""
        if self.table is None:
            return ("front",)
        hit = {(k[4], k[5]) for k, counts in self.table.items() if self.blocks_counts(*counts)}
        return tuple(side_name(s + t, k) for k in range(self.levels) for s in SIDES if (s, k) in hit
                     for t in ("", TURNED))

    @cached_property
    def patterns(self) -> frozenset[tuple[str, str, str]]:
        """(neighbour's orientation, part's orientation, side) for every side that matters on the
        table and every pair of orientations under which some neighbour blocks some part there:
        the shapes decide."""
        return self._blocking(lambda k: k == 0)

    @cached_property
    def always(self) -> frozenset[tuple[str, str, str]]:
        """The same for the sides with a level: a raised neighbour lying so blocks any part lying
        so there, whatever their shapes (a level is judged by the orientations alone: the parts
        under a neighbour, and so its height, are not known by shape; over the catalogue's pairs
        a raised neighbour in front blocks most: see docs/reach)."""
        return self._blocking(lambda k: k > 0)

    def _blocking(self, at: Callable[[int], bool]) -> frozenset[tuple[str, str, str]]:
        out = set()
        for (_, r_n, _, r_t, side, k), counts in (self.table or {}).items():
            if at(k) and self.blocks_counts(*counts):
                out.add((r_n, r_t, side_name(side, k)))
                out.add((swap(Orientation(r_n)).value, swap(Orientation(r_t)).value, side_name(side + TURNED, k)))
        return frozenset(out)



RULE = ReachRelation("rule")


def _fail(source: str, what: str) -> ReachError:
    return ReachError(f"{source}: {what}")


def parse_reach(text: str, source: str, catalogue: Catalogue, name: str | None = None) -> ReachRelation:
    """A reach file's text, checked against ``catalogue``: whole JSON, made for it, every reach of
    its (shape, orientation) pairs on every side, counts consistent with the parameters and verdicts."""
    try:
        data = load_json(text)
    except ValueError:
        raise _fail(source, "not a whole JSON reach file (truncated?)") from None
    if not isinstance(data, dict) or data.get("format") not in READS or "reaches" not in data:
        if isinstance(data, dict) and data.get("format") == 1:
            raise _fail(source, "format 1, measured before the diagonal approaches: measure it again "
                                "(seeplan physics reach)")
        raise _fail(source, f"not a seeplan reach file (format {FORMAT})")
    try:
        cat, params, rows, hand = data["catalogue"], data["parameters"], data["reaches"], data["hand"]
        trials, share = int(params["trials"]), float(params["min_share"])
        their_hash = str(cat["content_hash"])
    except (KeyError, TypeError, ValueError, AttributeError):
        raise _fail(source, "missing catalogue, hand, parameters.trials, parameters.min_share or reaches") from None
    if their_hash != catalogue.content_hash:
        raise _fail(source, f"made for catalogue {cat.get('name')!r} ({their_hash}), not {catalogue.name!r} "
                            f"({catalogue.content_hash})")
    if trials < 1 or not 0 < share <= 1 or not isinstance(hand, dict) or not isinstance(rows, list):
        raise _fail(source, "parameters: trials must be >= 1 and min_share in (0, 1]; hand an object, reaches a list")
    levels = 1 if data["format"] == 2 else len(LEVELS)
    table: dict[Reach, tuple[int, int]] = {}
    for i, row in enumerate(rows):
        key, counts = _row(i, row, source, trials, share, levels)
        if key in table:
            raise _fail(source, f"reaches.{i}: {' '.join(map(str, key))} twice")
        table[key] = counts
    wanted = {(a, ra.value, b, rb.value, s, k) for a in catalogue.names for ra in Orientation
              for b in catalogue.names for rb in Orientation for s in SIDES for k in range(levels)}
    missing = sorted(wanted - set(table))
    if missing:
        raise _fail(source, f"{len(missing)} reaches missing, the first {' '.join(map(str, missing[0]))}")
    keyed = sorted(table.items()) if levels > 1 else sorted((k[:5], v) for k, v in table.items())  # format 2's hash
    h = hashlib.sha256(json.dumps([keyed, trials, share], default=str).encode()).hexdigest()[:16]
    return ReachRelation(name or Path(source).name, table, share, their_hash, dict(params), dict(hand), h, levels)


def _row(i: int, row: Any, source: str, trials: int, share: float, levels: int) -> tuple[Reach, tuple[int, int]]:
    """One row of ``reaches``, checked: its key and (touched, trials)."""
    try:
        key = (str(row["neighbour"]), Orientation(row["neighbour_orientation"]).value, str(row["target"]),
               Orientation(row["target_orientation"]).value, str(row["side"]), int(row.get("level", 0)))
        n, touched, clear = int(row["trials"]), int(row["touched"]), row["clear"]
    except (KeyError, TypeError, ValueError, AttributeError):
        raise _fail(source, f"reaches.{i}: needs neighbour, target, their orientations, side, trials, touched, "
                            "clear") from None
    if key[4] not in SIDES:
        raise _fail(source, f"reaches.{i}: side {key[4]!r} is not one of {', '.join(SIDES)}")
    if not 0 <= key[5] < levels:
        raise _fail(source, f"reaches.{i}: level {key[5]} is not one of the {levels} measured")
    if n != trials or not 0 <= touched <= n:
        raise _fail(source, f"reaches.{i}: touched {touched} of {n} trials (the parameters say {trials})")
    if clear is not (n - touched >= needed(n, share)):
        raise _fail(source, f"reaches.{i}: clear is {clear}, but {touched} of {n} trials touched "
                            f"(min_share {share:g})")
    if row.get("simulated", True) is False and touched:
        raise _fail(source, f"reaches.{i}: touched {touched} of {n} trials, but not simulated")
    return key, (touched, n)


def load_reach(path: str | Path, catalogue: Catalogue) -> ReachRelation:
    """A ``reach.json`` for ``catalogue`` (ReachError, one line, when it cannot be used)."""
    p = Path(path)
    try:
        text = read_text_file(p, MAX_BYTES, "a reach file")
    except ValueError as e:
        raise _fail(str(p), str(e)) from None
    return parse_reach(text, str(p), catalogue)


PACKAGED = "robocup-reach.json"  # the packaged catalogue's reach relation, with the packaged hand


@cache
def packaged_reach(catalogue: Catalogue) -> ReachRelation | None:
    """The shipped ``physics`` reach relation, when ``catalogue`` is the one it was measured for."""
    try:
        text = resources.files("seeplan.world").joinpath("relations", PACKAGED).read_text(encoding="utf-8")
    except FileNotFoundError:  # a source tree before the relation was measured
        return None
    if load_json(text).get("catalogue", {}).get("content_hash") != catalogue.content_hash:
        return None
    return parse_reach(text, PACKAGED, catalogue, name="physics")
