"""Tracking between looks: a new frame's blobs associated with the objects
the robot already knows, against the state its plan predicts.

A column at a cell the belief stacks on is explained first, and cut into one
blob per object (:mod:`seeplan.perception.column_fit`).  Every object not
explained so is matched to a blob left over by its *signature* (colour, and
its three measured extents sorted), fewest differences first (Hungarian
assignment).  An object no blob matches is reported, never guessed: the robot
cannot tell it apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from seeplan.perception.column_fit import (
    HEIGHT_TOL_M,
    MATCH_LIMIT,
    Height,
    Signature,
    best_fit,
    by_cells,
    cut,
    is_tilted,
    lone_resized,
)
from seeplan.perception.localize import FLOATING, Blob, describe
from seeplan.perception.perceive import Perception
from seeplan.world.shapes import Orientation
from seeplan.world.state import State, StateError


@dataclass
class Seen:
    """What one look makes of the scene, in the robot's names."""

    state: State | None  # None when some object cannot be told apart
    perception: Perception  # one blob per object (columns cut), named
    tilted: list[str] = field(default_factory=list)
    lost: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    extra: list[Blob] = field(default_factory=list)  # parts no object explains
    leaning: list[str] = field(default_factory=list)  # matched to a part whose height is none of its extents
    resized: dict[str, float] = field(default_factory=dict)  # a column's top or a lone part: its height (m), not its shape's


def columns_of(state: State) -> dict[str, list[str]]:
    """cell -> the objects stacked on it, bottom first."""
    out: dict[str, list[str]] = {}
    for o in state.objects:
        if state.is_at[o] not in state.is_at:
            col, x = [o], o
            while (x := state.on(x)) is not None:  # type: ignore[assignment]
                col.append(x)
            out[state.is_at[o]] = col
    return out


def _clamped_cell(p: Perception, b: Blob) -> str:
    assert p.cloud.grid is not None
    return p.cloud.grid.nearest(float(b.centroid[0]), float(b.centroid[1])).name


def _split(b: Blob, k: int, p: Perception) -> list[Blob] | None:
    """The blob cut into ``k`` parts by k-means over its points (seeded)."""
    from scipy.cluster.vq import kmeans2

    pts = p.support.points[b.indices]
    if len(pts) < 20 * k:
        return None
    _, label = kmeans2(pts, k, minit="++", seed=1234)
    parts = []
    for j in range(k):
        idx = b.indices[label == j]
        if len(idx) < 10:
            return None
        part = describe(idx, p.support, p.cloud.rgb)
        part.cell = _clamped_cell(p, part)
        parts.append(part)
    return parts


def _unmerged(left: list[Blob], missing: list[str], signatures: dict[str, Signature], p: Perception) -> list[Blob]:
    """Parts that touch are seen as one blob: a blob like none of the
    missing objects is cut in two or three when each piece is like one of them."""
    if len(missing) < 2:
        return left
    sigs = [signatures[o] for o in missing if o in signatures]
    out: list[Blob] = []
    for b in left:
        if not sigs or min(s.cost(b) for s in sigs) <= MATCH_LIMIT:
            out.append(b)
            continue
        for k in range(2, min(3, len(missing)) + 1):
            parts = _split(b, k, p)
            if parts and all(min(s.cost(x) for s in sigs) <= 2 * MATCH_LIMIT for x in parts):
                out += parts
                break
        else:
            out.append(b)
    return out


def _free_cell(p: Perception, taken: set[str], near: str) -> str | None:
    grid = p.cloud.grid
    assert grid is not None
    c0 = grid.cell(near)
    assert c0 is not None
    free = [c for c in grid.cells if c.name not in taken]
    return min(free, key=lambda c: (abs(c.x - c0.x) + abs(c.y - c0.y), c.name)).name if free else None


def _match_rest(missing: list[str], left: list[Blob], belief: State, signatures: dict[str, Signature],
                at: dict[str, str], ori: dict[str, Orientation], named: dict[str, Blob]) -> list[str]:
    """The objects no column explains, matched to the parts left at the least total cost (a
    part where the object was is cheaper); sets their cell, orientation and part.  The tilted ones."""
    tilted: list[str] = []
    if not (missing and left):
        return tilted
    costs = np.array([[(signatures[o].cost(b) if o in signatures else MATCH_LIMIT)
                       - (0.5 if b.cell == belief.table_cell(o) else 0.0) for b in left] for o in missing])
    rows, cols = linear_sum_assignment(costs)
    last = len(missing) == 1 and len(left) == 1  # everything else explained: the one part left is it
    for r, c in zip(rows, cols, strict=True):
        if costs[r, c] > (3 if last else 2) * MATCH_LIMIT:
            continue
        o, b = missing[r], left[c]
        at[o], ori[o], named[o] = str(b.cell), b.orientation, b
        if is_tilted(b, signatures.get(o)):
            tilted.append(o)
    return tilted


def track(p: Perception, belief: State, signatures: dict[str, Signature], height: Height,
          strict: bool = False) -> Seen:
    """Associate ``p``'s blobs with the believed objects; the state seen.  ``strict`` (verifying a
    goal): an object no part shows is lost, never kept where it was believed, and kept under a part
    only when that part's column rises above the part alone."""
    at: dict[str, str] = {}
    ori: dict[str, Orientation] = {}
    named: dict[str, Blob] = {}
    notes: list[str] = []
    resized: dict[str, float] = {}
    columns = columns_of(belief)
    left = by_cells(list(p.objects), sorted(columns), signatures, p)
    floating = [b for b, why in p.partial if why == FLOATING]
    for f in floating:
        f.cell = _clamped_cell(p, f)
    for cell, column in sorted(columns.items()):
        here = [b for b in left if b.cell == cell]
        above = [b for b in floating if b.cell == cell]
        k, b, top = best_fit(here, above, column, cell, belief, signatures, height, p)
        if k == 0 or b is None:
            continue
        used = [b] if any(b is h for h in here) else here + above
        left = [x for x in left if all(x is not u for u in used)]
        floating = [x for x in floating if all(x is not u for u in used)]
        objs = column[:k]
        for i, (o, part) in enumerate(zip(objs, cut(b, objs, belief, height, p), strict=True)):
            at[o] = cell if i == 0 else objs[i - 1]
            ori[o] = belief.ori_is[o]  # its height is the predicted one's: perceived orientations flicker
            named[o] = part
        if top is not None:  # its top at another height than its shape says: its shape in doubt (it lies as
            o = objs[-1]  # placed: a top's piece is too few points to tell its orientation)
            resized[o] = top
            notes.append(f"{o}: {top * 1000:.0f} mm high on {objs[-2]}, not as its shape says")
    missing = [o for o in belief.objects if o not in at]
    left = _unmerged(left, missing, signatures, p)
    for b in left:
        if b.cell == "off_grid":  # fallen beyond the grid's edge: the nearest cell, so it can be picked
            b.cell = _clamped_cell(p, b)
            notes.append(f"a part off the grid, taken as at {b.cell}")
    tilted = _match_rest(missing, left, belief, signatures, at, ori, named)
    leaning = list(tilted)  # its height is none of its extents (the last resort's are only guesses)
    lone = lone_resized([o for o in missing if o in at and o not in tilted], at, ori, named, height)
    notes += [f"{o}: {h * 1000:.0f} mm high alone, not as its shape says" for o, h in lone.items()]
    extra = [b for b in left if all(b is not named[o] for o in named)]
    extra = _last_resort(belief, signatures, at, ori, named, extra + floating, tilted, notes, height, p, strict)
    lost = [o for o in belief.objects if o not in at]
    notes += [f"{o}: not seen where it was, and no part seen matches it" for o in lost]
    notes += [f"an unexplained part at {b.cell} ({b.height * 1000:.0f} mm high)" for b in extra]
    _separate(at, p, notes)
    for o, b in named.items():
        b.name = o
    seen_p = Perception(p.cloud, p.support, [named[o] for o in sorted(named)], p.partial, [], p.time_s)
    state = State.of(at, ori) if not lost else None
    if state is not None:
        try:
            assert p.cloud.grid is not None
            state.validate(p.cloud.grid)
        except StateError as e:
            notes.append(f"what is seen is not a state: {e}")
            state, lost = None, sorted(at)
    resized = dict(sorted({**resized, **lone}.items()))
    return Seen(state, seen_p, sorted(tilted), lost, notes, extra, sorted(leaning), resized)


def _last_resort(belief: State, signatures: dict[str, Signature], at: dict[str, str],
                 ori: dict[str, Orientation], named: dict[str, Blob], extra: list[Blob], tilted: list[str],
                 notes: list[str], height: Height, p: Perception, strict: bool = False) -> list[Blob]:
    """Objects still unplaced take the parts still unexplained, likest
    first, whatever the likeness (a part leaning on another rests on what
    is seen at its cell); an object with no part left stays where it was
    believed, if that place is free, noted as unseen."""
    missing = [o for o in belief.objects if o not in at]
    while missing and extra:
        o, b = min(((o, b) for o in missing for b in extra),
                   key=lambda ob: signatures[ob[0]].cost(ob[1]) if ob[0] in signatures else MATCH_LIMIT)
        top = next((x for x in sorted(at) if _on_cell(at, x) == b.cell and x not in at.values()), None)
        at[o], ori[o], named[o] = (top if top is not None else str(b.cell)), b.orientation, b
        tilted.append(o)
        notes.append(f"{o}: taken as the part at {b.cell} ({b.height * 1000:.0f} mm high), tilted")
        missing.remove(o)
        extra = [x for x in extra if x is not b]
    for o in list(missing):
        if o in signatures and _split_off(o, belief, signatures, at, ori, named, p):
            notes.append(f"{o}: seen touching {at[o] if at[o] in at else 'another part'}; told apart by its points")
            missing.remove(o)
    for o in missing:
        loc = belief.is_at[o]
        above = [x for x in at if at[x] == belief.table_cell(o) and o in belief.supports(x)]
        if above and strict and not _taller_than(named.get(above[0]), above[0], belief, signatures, height):
            continue  # verifying: the column is no taller than the part on top alone
        if above:  # seen standing where o was believed to carry it: o is under it, hidden in the column
            x = above[0]
            at[o], at[x], ori[o] = at[x], o, belief.ori_is[o]
            if x in named:
                named[o], named[x] = cut(named[x], [o, x], belief, height, p)
            notes.append(f"{o}: not told apart under {x}; kept under it")
        elif not strict and (loc in at or loc not in belief.is_at) and loc not in at.values():
            at[o], ori[o] = loc, belief.ori_is[o]
            notes.append(f"{o}: not seen; kept where it was believed ({loc})")
    return extra


def _taller_than(b: Blob | None, x: str, belief: State, signatures: dict[str, Signature], height: Height) -> bool:
    """The part taken as ``x`` rises clearly above what ``x`` alone would: something is under it."""
    if b is None:
        return False
    h = height(x, belief.ori_is[x])
    if h is None:
        sig = signatures.get(x)
        h = min(sig.dims) if sig is not None else 0.0
    return b.height > h + HEIGHT_TOL_M


def _split_off(o: str, belief: State, signatures: dict[str, Signature], at: dict[str, str],
               ori: dict[str, Orientation], named: dict[str, Blob], p: Perception) -> bool:
    """``o`` touches a part taken as another object ``x`` on the table: cut
    x's blob in two, and keep the cut when one piece is like x and the other like o.
    Which piece is which: the likelier, a piece at the cell where its object was counting as
    likelier (two parts alike, end to end, keep their cells)."""
    def cost(y: str, b: Blob) -> float:
        return signatures[y].cost(b) - (0.5 if b.cell == belief.table_cell(y) else 0.0)

    best = None
    for x, b in named.items():
        if x not in signatures or at.get(x) in at or any(at[y] == x for y in at):
            continue  # only a lone part on the table
        parts = _split(b, 2, p)
        if not parts:
            continue
        a, c = min((parts, parts[::-1]), key=lambda ac: cost(x, ac[0]) + cost(o, ac[1]))
        if signatures[x].cost(a) <= 2 * MATCH_LIMIT and signatures[o].cost(c) <= 2 * MATCH_LIMIT and (
                best is None or cost(x, a) + cost(o, c) < best[0]) and \
                signatures[x].cost(a) + signatures[o].cost(c) < signatures[x].cost(b):
            best = (cost(x, a) + cost(o, c), x, a, c)
    if best is None:
        return False
    _, x, a, c = best
    named[x], named[o] = a, c
    at[x] = str(a.cell)  # the piece's own cell, no longer the pair's
    at[o], ori[o] = str(c.cell), c.orientation
    return True


def _on_cell(at: dict[str, str], o: str) -> str:
    x = o
    while at.get(x) in at:
        x = at[x]
    return at.get(x, x)


def _separate(at: dict[str, str], p: Perception, notes: list[str]) -> None:
    """Two objects seen on one cell of the table (a fallen part beside
    another): the later one is given the nearest free cell, so the state
    stays one object per place (the robot can still pick it where it lies)."""
    taken: dict[str, str] = {}
    for o in sorted(at):
        loc = at[o]
        if loc in at:  # on an object
            continue
        if loc in taken:
            cell = _free_cell(p, set(taken) | {v for v in at.values()}, loc)
            if cell is not None:
                notes.append(f"{o} lies beside {taken[loc]} at {loc}: taken as at {cell}")
                at[o] = cell
                loc = cell
        taken[loc] = o
