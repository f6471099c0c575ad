"""What tells a known part apart, and how a believed column is explained by one part of a look.

Bottom-up perception sees a stack as one column.  A column at a cell the belief stacks on is
explained by the longest bottom part of the predicted stack whose height it has (heights from
known shapes, else from the height last measured in the same orientation), or, when every
height below it is known and what rises above them is like the top object, by the whole stack
with its top at another height (its shape in doubt).  The column is then cut into one blob per
object by those heights, so recognition can be asked of a stacked object.

Input: a look's blobs, the believed state, the objects' signatures and heights.  Output: how
many of the column's objects a blob explains, and the cut blobs.  Used by
:mod:`seeplan.perception.track`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from seeplan.perception.localize import Blob, describe
from seeplan.perception.meeting import beyond_meeting
from seeplan.perception.perceive import Perception
from seeplan.world.shapes import Orientation
from seeplan.world.state import State

HEIGHT_TOL_M = 0.015  # a column this close to a predicted stack's height is that stack
MATCH_LIMIT = 1.0  # a signature cost above this: not the same part
SPAN_M = 0.04  # a blob longer than the longest believed part by this much is parts that touch
PIECE_POINTS = 40  # a believed column's cell with fewer of such a blob's points gets no piece of it
Height = Callable[[str, Orientation], float | None]  # metres, None when not known


@dataclass(frozen=True)
class Signature:
    """What tells a part apart without recognising it."""

    color: tuple[float, float, float]
    dims: tuple[float, float, float]  # metres, sorted, largest first

    @staticmethod
    def of(blob: Blob) -> Signature:
        d = sorted([blob.height, *blob.extents], reverse=True)
        return Signature(tuple(float(c) for c in blob.color), (d[0], d[1], d[2]))  # type: ignore[arg-type]

    def cost(self, blob: Blob) -> float:
        """0 for the same colour and extents; about 1 for a clearly different part."""
        other = Signature.of(blob)
        return self._colour(other) + float(np.max(np.abs(self._log_ratio(other)))) / 0.5

    def piece_cost(self, blob: Blob) -> float:
        """As :meth:`cost` for the part seen only in part (the rest hidden behind a nearer,
        taller column): its colour, and only its extents larger than the whole's count."""
        other = Signature.of(blob)
        return self._colour(other) + max(0.0, -float(np.min(self._log_ratio(other)))) / 0.5

    def _colour(self, other: Signature) -> float:
        a, b = np.maximum(self.color, 1e-3), np.maximum(other.color, 1e-3)
        chroma = float(np.abs(a / a.sum() - b / b.sum()).max()) / 0.03  # the hue, whatever the shading
        bright = abs(float(np.log(a.sum() / b.sum()))) / 0.9  # shading alone changes it by up to ~2x
        return chroma + bright

    def _log_ratio(self, other: Signature) -> np.ndarray:
        return np.log(np.maximum(self.dims, 1e-3)) - np.log(np.maximum(other.dims, 1e-3))


def _fit(blob: Blob, column: list[str], state: State, signatures: dict[str, Signature],
         height: Height) -> tuple[int, float]:
    """(how many of the column's objects, bottom first, the blob's height
    explains, how far off): 0 for none.  A lone object must also match its
    signature; its height in the predicted orientation is checked when known
    (a part the robot placed itself is trusted to lie as placed)."""
    if len(column) == 1:
        o = column[0]
        sig = signatures.get(o)
        cost = sig.cost(blob) if sig is not None else 0.0
        if cost > 2 * MATCH_LIMIT:  # where it was predicted: a looser match than anywhere else
            return 0, 0.0
        r = state.ori_is[o]
        h = height(o, r)
        if h is None:
            if _turned(blob, o, r, height):
                return 0, 0.0
            return 1, 0.01 * cost
        err = abs(blob.height - h)
        return (1, err + 0.01 * cost) if err < HEIGHT_TOL_M else (0, 0.0)
    total, best = 0.0, (0, 0.0)
    for k, o in enumerate(column, start=1):
        h = height(o, state.ori_is[o])
        if h is None:  # between its smallest and largest extent, then nothing more can be told
            sig = signatures.get(o)
            lo, hi = (min(sig.dims), max(sig.dims)) if sig else (0.0, np.inf)
            if k > 1 and total + lo - HEIGHT_TOL_M < blob.height < total + hi + HEIGHT_TOL_M:
                return k, HEIGHT_TOL_M
            return best
        total += h
        if -_shortfall(total) < blob.height - total < HEIGHT_TOL_M:
            best = (k, abs(blob.height - total))
    return best


TALL_M, TALL_SHARE = 0.2, 0.2  # a column taller than this is seen up to this share of the excess short


def _shortfall(total: float) -> float:
    """How much shorter than ``total`` a column may be seen: the top of a tall thin tower shows few
    points (a standing bolt's end is 20 mm across), so its measured top falls short."""
    return HEIGHT_TOL_M + TALL_SHARE * max(0.0, total - TALL_M)


def _turned(blob: Blob, o: str, predicted: Orientation, height: Height) -> bool:
    """The blob is ``o`` standing where it was predicted lying, or lying where predicted standing:
    it is seen in that other orientation, at the height measured for it there (its height in the
    predicted one is not known, so only the other can be told)."""
    r = blob.orientation
    if (r is Orientation.VERT) == (predicted is Orientation.VERT):
        return False  # between horiz_x and horiz_y the height tells nothing
    h = height(o, r)
    return h is not None and abs(blob.height - h) < HEIGHT_TOL_M


def _merged(blobs: list[Blob], cell: str, p: Perception) -> Blob:
    out = describe(np.concatenate([b.indices for b in blobs]), p.support, p.cloud.rgb)
    out.cell = cell
    return out


def cut(blob: Blob, objs: list[str], state: State, height: Height, p: Perception) -> list[Blob]:
    """One blob per stacked object, by the heights of those below."""
    if len(objs) == 1:
        return [blob]
    z = p.support.points[blob.indices][:, 2]
    out, base = [], 0.0
    for k, o in enumerate(objs):
        h = height(o, state.ori_is[o]) or 0.0
        top = np.inf if k == len(objs) - 1 else base + h
        idx = blob.indices[(z >= base) & (z < top)]
        part = describe(idx, p.support, p.cloud.rgb) if len(idx) > 10 else blob
        part.cell = blob.cell
        part.orientation = state.ori_is[o]
        out.append(part)
        base += h
    return out


def best_fit(here: list[Blob], above: list[Blob], column: list[str], cell: str, belief: State,
              signatures: dict[str, Signature], height: Height,
              p: Perception) -> tuple[int, Blob | None, float | None]:
    """The part of a believed column's cell that explains most of the column from its foot
    (ties: the smaller height error), or the column's pieces merged when that explains more;
    and, when the whole column is explained only with its top at another height
    (:func:`_top_height`), that height."""
    k, err = 0, 0.0
    b: Blob | None = None
    for cand in here:
        kc, ec = _fit(cand, column, belief, signatures, height)
        if kc > k or (kc == k and kc and ec < err):
            k, b, err = kc, cand, ec
    if len(column) > k and len(here) + len(above) > 1:  # a column seen in pieces explains more?
        merged = _merged(here + above, cell, p)
        kc, _ = _fit(merged, column, belief, signatures, height)
        if kc > k:
            k, b = kc, merged
    if len(column) > max(k, 1):
        for cand in [b] if b is not None else here:
            top = _top_height(cand, column, belief, signatures, height, p)
            if top is not None:
                return len(column), cand, top
    return k, b, None


def _top_height(blob: Blob, column: list[str], state: State, signatures: dict[str, Signature],
                height: Height, p: Perception) -> float | None:
    """The height of the column's top object when the blob is the whole column with that top
    at a height its shape does not give (a wrong recognition, or a part that turned as it was
    placed): every object below it has a known height, and what rises above them is like the
    top object (colour and extents, by its signature).  None otherwise."""
    sig = signatures.get(column[-1])
    below = [height(o, state.ori_is[o]) for o in column[:-1]]
    if sig is None or any(h is None for h in below):
        return None
    base = float(sum(below))  # type: ignore[arg-type]
    rest = blob.height - base
    if not max(HEIGHT_TOL_M, min(sig.dims) - HEIGHT_TOL_M) < rest < max(sig.dims) + HEIGHT_TOL_M:
        return None  # (not the column without its top)
    idx = blob.indices[p.support.points[blob.indices][:, 2] >= base + 0.005]
    if len(idx) < 20:
        return None
    piece = describe(idx, p.support, p.cloud.rgb)
    piece.height = rest
    return rest if sig.cost(piece) <= 2 * MATCH_LIMIT else None


def is_tilted(blob: Blob, sig: Signature | None) -> bool:
    """Its height is none of its three extents: not standing or lying cleanly."""
    if sig is None:
        return False
    return min(abs(blob.height - d) for d in sig.dims) > max(0.012, 0.25 * min(sig.dims))


def lone_resized(objs: list[str], at: dict[str, str], ori: dict[str, Orientation], named: dict[str, Blob],
                 height: Height) -> dict[str, float]:
    """The parts matched alone on the table, nothing on them, at a height their believed shape does
    not give in the orientation seen (a wrong recognition): their heights as seen."""
    bearing = set(at.values())
    out = {}
    for o in objs:
        h = height(o, ori[o])
        b = named[o]
        if o not in bearing and at[o] == b.cell and h is not None and not -_shortfall(h) < b.height - h < HEIGHT_TOL_M:
            out[o] = float(b.height)
    return out


def by_cells(blobs: list[Blob], cells: list[str], signatures: dict[str, Signature], p: Perception) -> list[Blob]:
    """Each blob longer than any believed part (parts that touch across cells: a part fallen
    against a tower) cut at the borders of the believed columns' ``cells`` it covers (two: where
    the parts meet), one piece per cell with enough of its points; every other blob as it is."""
    grid = p.cloud.grid
    found = [grid.cell(n) for n in cells] if grid is not None else []
    if grid is None or len(cells) < 2 or None in found:
        return blobs
    centres = np.array([grid.centre(c) for c in found if c is not None])
    longest = max((max(s.dims) for s in signatures.values()), default=np.inf)
    out: list[Blob] = []
    for b in blobs:
        if max(b.extents) <= longest + SPAN_M:
            out.append(b)
            continue
        xy = p.support.points[b.indices][:, :2]
        nearest = np.argmin(((xy[:, None, :] - centres[None, :, :]) ** 2).sum(axis=2), axis=1)
        counts = np.bincount(nearest, minlength=len(centres))
        kept = np.flatnonzero(counts >= PIECE_POINTS)
        if len(kept) < 2:
            out.append(b)
            continue
        nearest = kept[np.argmin(((xy[:, None, :] - centres[None, kept, :]) ** 2).sum(axis=2), axis=1)]
        if len(kept) == 2:  # two parts end to end: cut where they meet
            far = beyond_meeting(p.support.points[b.indices], centres[kept[0]], centres[kept[1]])
            nearest = np.where(far, kept[1], kept[0])
        for i in kept:  # (a few points nearer another cell go to the nearest kept one)
            part = describe(b.indices[nearest == i], p.support, p.cloud.rgb)
            part.cell = cells[i]
            out.append(part)
    return out


def top_measured(b: Blob, objs: list[str], belief: State, height: Height) -> float | None:
    """The height of a column's top whose height in its orientation is not known, when those of
    every part below it are: the column's height less theirs."""
    if len(objs) < 2 or height(objs[-1], belief.ori_is[objs[-1]]) is not None:
        return None
    below = [height(o, belief.ori_is[o]) for o in objs[:-1]]
    return None if any(h is None for h in below) else b.height - float(sum(below))  # type: ignore[arg-type]


def taller_than(b: Blob | None, x: str, belief: State, signatures: dict[str, Signature], height: Height) -> bool:
    """The part taken as ``x`` rises clearly above what ``x`` alone would: something is under it."""
    if b is None:
        return False
    h = height(x, belief.ori_is[x])
    if h is None:
        sig = signatures.get(x)
        h = min(sig.dims) if sig is not None else 0.0
    return b.height > h + HEIGHT_TOL_M
