"""The first look's columns: a blob that no one part of the catalogue explains
is cut into parts that do, so each can be named and recognised.

* **Too long.**  Two parts lying end to end in neighbouring cells touch and
  are seen as one blob, longer than any part of the catalogue lies: it is cut
  where they meet, near the border of the two cells that hold most of its
  points (:mod:`seeplan.perception.meeting`).
* **A stack.**  Seen from above, a stack is one column.  It is explained by
  layers, bottom first, each a (shape, orientation) of the catalogue whose
  height and footprint fit the points between its foot and its top; the
  column's height is their sum.  How many layers: at least the task objects
  the task file names near that cell (``on:`` says their order); more when
  one part does not explain the column as well.  The column is cut into one
  blob per layer (``Blob.rests_on`` the one below), as tracking does from the
  second look on.  Two task objects near one cell with no ``on:`` between
  them, or two explanations that cut the column at different heights equally
  well, are reported by name (``Perception.ambiguous``), never guessed.

Input: the placed blobs of :func:`seeplan.perception.perceive.perceive` and the
task.  Output: the blobs, cut.  No shapes are decided here: a layer's
(shape, orientation) only says where to cut; recognition names the shape.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from seeplan.perception.localize import MIN_POINTS, Blob, describe, place_on_grid
from seeplan.perception.meeting import beyond_meeting
from seeplan.perception.segment import Support
from seeplan.world.catalogue import Catalogue
from seeplan.world.grid import Grid
from seeplan.world.shapes import Orientation

LENGTH_TOL_M = 0.02  # a blob this much longer than the longest part is two parts
HEIGHT_TOL_M = 0.012  # a column's height within this of a sum of part heights
CUT_TOL_M = 0.015  # cuts this close are the same cut (tracking's height tolerance)
MAX_LAYERS = 3  # unless the task names more near one cell
MARGIN_M = 0.004
TOP_BAND_M = 0.015  # the top layer's footprint: from its points this far below the column's top  # a layer's points: this far inside its foot and top
EXTRA_LAYER = 0.15  # a layer the task does not name must explain the column this much better
CLOSE = 0.05  # two explanations whose scores differ less than this, cutting differently: ambiguous


@dataclass(frozen=True)
class Part:
    """A (shape, orientation) of the catalogue as perception sees it: metres."""

    shape: str
    orientation: Orientation
    height: float
    footprint: tuple[float, float]  # sorted, largest first
    along_long: bool = True  # lying, its axis is along the footprint's longer side (a rod), not across (a disc)


def parts_of(catalogue: Catalogue) -> list[Part]:
    out = []
    for s in catalogue.shapes.values():
        for r in Orientation:
            f = sorted((x / 1000 for x in s.footprint(r)), reverse=True)
            out.append(Part(s.name, r, s.height(r) / 1000, (f[0], f[1]), s.length >= max(s.width, s.depth)))
    return out


def longest(catalogue: Catalogue) -> float:
    return max(max(s.length, s.width, s.depth) for s in catalogue.shapes.values()) / 1000


def split_long(blobs: list[Blob], support: Support, rgb: np.ndarray, grid: Grid, catalogue: Catalogue) -> list[Blob]:
    """Each blob longer than any part of ``catalogue`` lies, cut in two at a cell border."""
    out: list[Blob] = []
    limit = longest(catalogue) + LENGTH_TOL_M
    for b in blobs:
        parts = _cut_at_border(b, support, rgb, grid) if b.extents[0] > limit and b.cell != "off_grid" else None
        out += parts or [b]
    return out


def _cut_at_border(b: Blob, support: Support, rgb: np.ndarray, grid: Grid) -> list[Blob] | None:
    xy = support.points[b.indices][:, :2]
    cells = np.column_stack(grid.cell_index(xy[:, 0], xy[:, 1])).astype(int)
    vals, counts = np.unique(cells, axis=0, return_counts=True)
    if len(vals) < 2:
        return None
    two = vals[np.argsort(-counts, kind="stable")[:2]]
    centres = np.array([grid.centre(grid.nearest(*(c * grid.pitch))) for c in two])
    nearer = beyond_meeting(support.points[b.indices], centres[0], centres[1]).astype(int)
    out = []
    for k in range(2):
        idx = b.indices[nearer == k]
        if len(idx) < MIN_POINTS:
            return None
        part = describe(idx, support, rgb)
        place_on_grid(part, support, grid)
        part.notes = [n for n in part.notes if not n.startswith("spans")]
        out.append(part)
    return out if out[0].cell != out[1].cell else None


def layer_score(z: np.ndarray, xy: np.ndarray, axis: np.ndarray, base: float, part: Part, top: bool) -> float:
    """How badly ``part`` explains the points of the band [base, base + height): 0 is a perfect fit,
    about 1 a clearly wrong one (its footprint, relative; a band with no points explains nothing)."""
    if top:  # its upper face: the sides of a tall part carry the sensor's flying pixels
        band = z > max(base + MARGIN_M, float(np.percentile(z, 99)) - min(part.height / 2, TOP_BAND_M))
    else:
        band = (z > base + MARGIN_M) & (z < base + part.height - MARGIN_M)
    if band.sum() < 15:
        return 1.0
    pts = xy[band]
    c = np.median(pts, axis=0)
    across = np.array([-axis[1], axis[0]])
    along_t, across_t = (pts - c) @ axis, (pts - c) @ across
    spans = sorted((_span(along_t), _widest(along_t, across_t)), reverse=True)
    err = [abs(np.log(max(o, 5e-3) / p)) for o, p in zip(spans, part.footprint, strict=True)]
    return float(max(err)) if top else 0.5 * float(max(err))  # a lower layer is partly hidden


def _span(t: np.ndarray) -> float:
    return float(np.ptp(np.percentile(t, [2, 98])))


SLICE_M = 0.015  # the footprint is a bounding box: a part's width is that of its widest slice


def _widest(along: np.ndarray, across: np.ndarray) -> float:
    """The band's width across its axis: its widest slice's (a lying bolt is as wide as its head,
    not its shank), slices of fewer than 15 points aside."""
    slices = np.floor((along - along.min()) / SLICE_M).astype(int)
    widths = [_span(across[slices == k]) for k in np.unique(slices) if (slices == k).sum() >= 15]
    return max(widths) if widths else _span(across)


@dataclass(frozen=True)
class Explanation:
    layers: tuple[Part, ...]  # bottom first
    score: float

    def cuts(self) -> list[float]:
        return list(itertools.accumulate(p.height for p in self.layers[:-1]))


def explain(b: Blob, support: Support, parts: Sequence[Part], k: int) -> list[Explanation]:
    """The explanations of ``b`` by ``k`` layers whose heights sum to its height, best first."""
    pts = support.points[b.indices]
    z, xy = pts[:, 2], pts[:, :2]
    found: list[Explanation] = []
    memo: dict[tuple[float, int, bool], float] = {}

    def band(base: float, p: Part, top: bool) -> float:  # the band score, once per (foot, part)
        key = (round(base, 4), id(p), top)
        if key not in memo:
            memo[key] = layer_score(z, xy, b.axis, base, p, top)
        return memo[key]

    def grow(layers: list[Part], base: float, score: float) -> None:
        if len(layers) == k - 1:
            for p in parts:
                if abs(base + p.height - b.height) < HEIGHT_TOL_M * max(1, len(layers)):
                    s = score + band(base, p, True) + abs(base + p.height - b.height) / 0.05
                    found.append(Explanation((*layers, p), s / k))
            return
        for p in parts:
            if base + p.height < b.height - 0.01:
                grow([*layers, p], base + p.height, score + band(base, p, False))

    grow([], 0.0, 0.0)
    found.sort(key=lambda e: (e.score, [(p.shape, p.orientation.value) for p in e.layers]))
    return found


def best_explanation(b: Blob, support: Support, parts: Sequence[Part], named: int) -> tuple[Explanation | None, str | None]:
    """The layers of a column, at least ``named`` (and at least one) of them, and an ambiguity
    (one line) when another cut explains it about as well.  A layer beyond those the task names
    must pay for itself (``EXTRA_LAYER``)."""
    least = max(1, named)
    found = sorted((Explanation(e.layers, e.score + EXTRA_LAYER * (k - least))
                    for k in range(least, max(least, MAX_LAYERS) + 1) for e in explain(b, support, parts, k)),
                   key=lambda e: (e.score, len(e.layers), [(p.shape, p.orientation.value) for p in e.layers]))
    if not found:
        return None, None
    best = found[0]
    other = next((e for e in found[1:] if _cut_differently(e, best)), None)
    if other is not None and max(len(best.layers), len(other.layers)) > 1 and other.score - best.score < CLOSE:
        return best, (f"{b.cell}: a column of {b.height * 1000:.0f} mm: {_says(best)} or {_says(other)}; "
                      "name its objects in the task file (near, on)")
    return best, None


def _cut_differently(a: Explanation, b: Explanation) -> bool:
    ca, cb = a.cuts(), b.cuts()
    return len(ca) != len(cb) or any(abs(x - y) > CUT_TOL_M for x, y in zip(ca, cb, strict=True))


def _says(e: Explanation) -> str:
    return f"{len(e.layers)} parts cut at " + ", ".join(f"{c * 1000:.0f}" for c in e.cuts()) + " mm" \
        if len(e.layers) > 1 else "1 part"


LAYER_POINTS = 15  # a layer with fewer points cannot be described


def cut_column(b: Blob, e: Explanation, support: Support, rgb: np.ndarray,
               least: int = LAYER_POINTS) -> list[Blob] | None:
    """One blob per layer of ``e``, bottom first, each resting on the one before (None when a
    layer shows fewer than ``least`` points in its upper half: too few to describe, or, for layers
    the task does not name, fewer than a part alone must show; the lower half of a layer holds the
    top face of the one below)."""
    z = support.points[b.indices][:, 2]
    out: list[Blob] = []
    base = 0.0
    for k, p in enumerate(e.layers):
        top = np.inf if k == len(e.layers) - 1 else base + p.height
        inside = (z >= base) & (z < top)
        idx = b.indices[inside]
        if (inside & (z >= base + min(p.height / 2, CUT_TOL_M))).sum() < least:
            return None
        part = describe(idx, support, rgb)
        part.height = (b.height if k == len(e.layers) - 1 else base + p.height) - base
        part.centroid = np.array([*part.centroid[:2], base + part.height / 2])
        part.cell, part.orientation = b.cell, _orientation(p, part.axis)
        part.rests_on = out[-1] if out else None
        out.append(part)
        base += p.height
    return out


def _orientation(p: Part, axis: np.ndarray) -> Orientation:
    """The layer's orientation: ``p``'s, with lying along x or y told by the layer's own long side."""
    if p.orientation is Orientation.VERT:
        return p.orientation
    long_along_x = abs(float(axis[0])) >= abs(float(axis[1]))
    return Orientation.HORIZ_X if long_along_x == p.along_long else Orientation.HORIZ_Y


def _distinct(parts: Sequence[Part]) -> list[Part]:
    """One part per (height, footprint): shapes alike in size cut a column alike."""
    seen: dict[tuple, Part] = {}
    for p in parts:
        seen.setdefault((round(p.height, 3), round(p.footprint[0], 3), round(p.footprint[1], 3)), p)
    return list(seen.values())


CLEARLY = 0.3  # two parts must explain an unnamed blob this much better than one
SINGLE_OK = 0.35  # a blob one part explains this well is one part, unless the task names more


def cut_columns(blobs: list[Blob], support: Support, rgb: np.ndarray, grid: Grid, catalogue: Catalogue,
                named_at: dict[str, int]) -> tuple[list[Blob], list[str]]:
    """The first look's blobs with too-long ones split and columns cut into layers;
    ``named_at``: cell -> how many task objects the task file names near it.  Also the ambiguities."""
    parts = _distinct(parts_of(catalogue))
    out: list[Blob] = []
    ambiguous: list[str] = []
    for b in _merge_pieces(split_long(blobs, support, rgb, grid, catalogue), support, rgb, parts, named_at):
        named = named_at.get(str(b.cell), 0)
        if b.cell == "off_grid" or (named <= 1 and _one_part(b, support, parts)):
            out.append(b)
            continue
        e, why = best_explanation(b, support, parts, max(named, 2))
        if why:
            ambiguous.append(why)
        least = MIN_POINTS if e is not None and len(e.layers) > max(named, 1) else LAYER_POINTS  # unnamed layers
        cut = cut_column(b, e, support, rgb, least) if e is not None and len(e.layers) > 1 else None
        if e is None and named > 1:
            ambiguous.append(f"{b.cell}: the task names {named} objects near it, and no {named} parts of the "
                             f"catalogue make a column of {b.height * 1000:.0f} mm")
        out += cut or [b]
    return out, ambiguous


def _merge_pieces(blobs: list[Blob], support: Support, rgb: np.ndarray, parts: Sequence[Part],
                  named_at: dict[str, int]) -> list[Blob]:
    """Blobs in one cell that together are one part of the catalogue (a far part whose few points
    fall apart) are one blob, unless the task names more objects near that cell."""
    by_cell: dict[str, list[Blob]] = {}
    for b in blobs:
        by_cell.setdefault(str(b.cell), []).append(b)
    out: list[Blob] = []
    for cell, group in by_cell.items():
        if len(group) > 1 and cell != "off_grid" and named_at.get(cell, 0) <= 1:
            merged = describe(np.concatenate([b.indices for b in group]), support, rgb)
            merged.cell = cell
            if _one_part(merged, support, parts):
                out.append(merged)
                continue
        out += group
    return out


def _one_part(b: Blob, support: Support, parts: Sequence[Part]) -> bool:
    """One part: some part of the catalogue has the blob's height, and either fits its footprint
    fairly or no two parts explain it clearly better (the task named no stack here)."""
    one = explain(b, support, parts, 1)
    if not one:
        return False
    if one[0].score < SINGLE_OK:
        return True
    two = explain(b, support, parts, 2)
    return not two or two[0].score + CLEARLY > one[0].score
