"""Tracking between looks: a new frame's blobs associated with the objects
the robot already knows, against the state its plan predicts.

A column at a cell the belief stacks on is explained first, and cut into one
blob per object (:mod:`seeplan.perception.column_fit`).  Every object not
explained so is matched to a blob left over by its *signature* (colour, and
its three measured extents sorted), fewest differences first (Hungarian
assignment); a blob where an object was may be a piece of it, the rest hidden behind a
taller column.  Parts that touch are told apart by :mod:`seeplan.perception.touching`.  An
object no blob matches is reported, never guessed: the robot cannot tell it apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from seeplan.perception.column_fit import (
    MATCH_LIMIT,
    Height,
    Signature,
    best_fit,
    by_cells,
    cut,
    is_tilted,
    lone_resized,
    taller_than,
    top_measured,
)
from seeplan.perception.column_kept import keep_column
from seeplan.perception.crosswise import lower_ends
from seeplan.perception.localize import FLOATING, Blob
from seeplan.perception.occlusion import hidden_by
from seeplan.perception.perceive import Perception
from seeplan.perception.touching import clamped_cell, split_off, unmerged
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
    pieces: list[str] = field(default_factory=list)  # seen only in part where they were, the rest hidden
    measured: dict[str, float] = field(default_factory=dict)  # a column's top of no known height: its height (m)
    guessed: list[str] = field(default_factory=list)  # resized by a column kept as believed: guesses, not measures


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


def _match_rest(missing: list[str], left: list[Blob], belief: State, signatures: dict[str, Signature],
                p: Perception, at: dict[str, str], ori: dict[str, Orientation], named: dict[str, Blob]) -> tuple[list[str], list[str]]:
    """The objects no column explains, matched to the parts left at the least total cost (a
    part where the object was is cheaper, and may be a piece of it: the rest hidden behind a
    taller column); sets their cell, orientation and part.  (The tilted ones, the pieces.)"""
    tilted: list[str] = []
    pieces: list[str] = []
    if not (missing and left):
        return tilted, pieces

    def cost(o: str, b: Blob) -> tuple[float, bool]:  # (its cost, taken as a piece of o)
        if o not in signatures:
            return MATCH_LIMIT, False
        whole = signatures[o].cost(b)
        if b.cell != belief.table_cell(o):
            return whole, False
        piece = signatures[o].piece_cost(b)  # a piece: only of a part alone on the table
        if piece >= whole or belief.is_at[o] != b.cell or not _rest_hidden(p, b, signatures[o]):
            return whole - 0.5, False
        return piece - 0.5, True

    pairs = [[cost(o, b) for b in left] for o in missing]
    rows, cols = linear_sum_assignment(np.array([[c for c, _ in row] for row in pairs]))
    last = len(missing) == 1 and len(left) == 1  # everything else explained: the one part left is it
    for r, c in zip(rows, cols, strict=True):
        (cst, piece), o, b = pairs[r][c], missing[r], left[c]
        if cst > (3 if last else 2) * MATCH_LIMIT:
            continue
        at[o], ori[o], named[o] = str(b.cell), (belief.ori_is[o] if piece else b.orientation), b
        if piece:
            pieces.append(o)
        elif is_tilted(b, signatures.get(o)):
            tilted.append(o)
    return tilted, pieces


def _explain_columns(columns: dict[str, list[str]], left: list[Blob], floating: list[Blob], belief: State,
                     signatures: dict[str, Signature], height: Height, p: Perception, trusted: frozenset[str],
                     at: dict[str, str], ori: dict[str, Orientation], named: dict[str, Blob],
                     resized: dict[str, float], measured: dict[str, float],
                     notes: list[str]) -> tuple[list[Blob], list[Blob], list[tuple[list[str], int, Blob]]]:
    """Each believed column explained from its foot by a part at its cell (:func:`best_fit`), cut
    into one part per object; sets their places and parts, a top resized or measured.  (The parts
    and floating parts left, and the columns not explained whole though seen as one part.)"""
    short: list[tuple[list[str], int, Blob]] = []  # columns not explained whole, seen as one part
    for cell, column in sorted(columns.items()):
        here = [b for b in left if b.cell == cell]
        above = [b for b in floating if b.cell == cell]
        k, b, top = best_fit(here, above, column, cell, belief, signatures, height, p)
        if top is not None and column[-1] in trusted:  # its shape just asked again: the doubt is below
            k, b, top = 0, None, None
        if k < len(column) and top is None and len(here) == 1 and not above:
            short.append((column, k, here[0]))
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
        elif (h := top_measured(b, objs, belief, height)) is not None:
            measured[objs[-1]] = h  # its height here not known before: as measured, for the looks to come
    return left, floating, short


def _rest_hidden(p: Perception, b: Blob, whole: Signature) -> bool:
    """A taller part in another cell hides the middle of ``b``'s cell, as high as the whole part
    lies, from the camera."""
    grid = p.cloud.grid
    cell = grid.cell(str(b.cell)) if grid is not None else None
    if grid is None or cell is None:
        return False
    others = [x for x in p.objects if x.cell != b.cell]
    return hidden_by(p, np.array([*grid.centre(cell), max(whole.dims[2], b.height)]), others) is not None


def track(p: Perception, belief: State, signatures: dict[str, Signature], height: Height,
          strict: bool = False, trusted: frozenset[str] = frozenset()) -> Seen:
    """Associate ``p``'s blobs with the believed objects; the state seen.  ``strict`` (verifying a
    goal): an object no part shows is lost, never kept where it was believed, and kept under a part
    only when that part's column rises above the part alone.  ``trusted``: shapes just asked of
    this look (:mod:`seeplan.perception.column_kept`)."""
    at: dict[str, str] = {}
    ori: dict[str, Orientation] = {}
    named: dict[str, Blob] = {}
    notes: list[str] = []
    resized: dict[str, float] = {}
    measured: dict[str, float] = {}
    columns = columns_of(belief)
    left = by_cells(list(p.objects), sorted(columns), signatures, p)
    floating = [b for b, why in p.partial if why == FLOATING]
    for f in floating:
        f.cell = clamped_cell(p, f)
    guessed: list[str] = []
    left, floating, short = _explain_columns(columns, left, floating, belief, signatures, height, p, trusted,
                                             at, ori, named, resized, measured, notes)
    left = lower_ends(columns, left, belief, signatures, height, p, at, notes)
    floating = lower_ends(columns, floating, belief, signatures, height, p, at, notes)
    missing = [o for o in belief.objects if o not in at]
    left = unmerged(left, missing, signatures, p)
    for b in left:
        if b.cell == "off_grid":  # fallen beyond the grid's edge: the nearest cell, so it can be picked
            b.cell = clamped_cell(p, b)
            notes.append(f"a part off the grid, taken as at {b.cell}")
    tilted, pieces = _match_rest(missing, left, belief, signatures, p, at, ori, named)
    for column, k, b in short:
        kept = keep_column(column, k, b, belief, signatures, height, p, at, ori, named, strict, trusted)
        if kept is not None:
            tilted, pieces = [o for o in tilted if o not in column], [o for o in pieces if o not in column]
            h, doubted, replaced = kept
            left = [x for x in left if all(x is not r for r in replaced)]
            resized.update({o: h[o] for o in doubted})
            guessed += doubted
            measured.update({o: h[o] for o in column if o not in doubted and height(o, belief.ori_is[o]) is None})
            notes.append(f"{b.cell}: the column of {', '.join(column)} seen {b.height * 1000:.0f} mm high, as one part: "
                         + ("kept as believed, its shapes asked again" if doubted else "its top's height measured"))
    notes += [f"{o}: seen only in part at {at[o]}, the rest hidden" for o in pieces]
    leaning = list(tilted)  # its height is none of its extents (the last resort's are only guesses)
    lone = lone_resized([o for o in missing if o in at and o not in tilted + pieces], at, ori, named, height)
    notes += [f"{o}: {h * 1000:.0f} mm high alone, not as its shape says" for o, h in lone.items()]
    extra = [b for b in left if all(b is not named[o] for o in named)]
    extra = _last_resort(belief, signatures, at, ori, named, extra + floating, tilted, notes, height, p, strict)
    lost = [o for o in belief.objects if o not in at]
    notes += [f"{o}: not seen where it was, and no part seen matches it" for o in lost]
    notes += [f"an unexplained part at {b.cell} ({b.height * 1000:.0f} mm high)" for b in extra]
    _separate(at, p, notes, belief)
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
    return Seen(state, seen_p, sorted(tilted), lost, notes, extra, sorted(leaning), resized, sorted(pieces),
                dict(sorted(measured.items())), sorted(guessed))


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
        if o in signatures and split_off(o, belief, signatures, at, ori, named, p):
            notes.append(f"{o}: seen touching {at[o] if at[o] in at else 'another part'}; told apart by its points")
            missing.remove(o)
    for o in sorted(missing, key=lambda x: len(belief.supports(x))):  # bottom first: each goes under the one above
        loc = belief.is_at[o]
        above = _hidden_under(o, belief, at)
        if above and strict and not taller_than(named.get(above[0]), above[0], belief, signatures, height):
            continue  # verifying: the column is no taller than the part on top alone
        if above:  # seen standing where o was believed to carry it: o is under it, hidden in the column
            x = above[0]
            at[o], at[x], ori[o] = at[x], o, belief.ori_is[o]
            if x in named:  # cut by the heights from the cell up (o may lie in the column's middle)
                named[o], named[x] = cut(named[x], [*reversed(belief.supports(o)[:-1]), o, x], belief, height, p)[-2:]
            notes.append(f"{o}: not told apart under {x}; kept under it")
        elif not strict and (loc in at or loc not in belief.is_at) and loc not in at.values():
            at[o], ori[o] = loc, belief.ori_is[o]
            notes.append(f"{o}: not seen; kept where it was believed ({loc})")
    return extra


def _hidden_under(o: str, belief: State, at: dict[str, str]) -> list[str]:
    """The object seen where ``o`` was believed to carry it: an object believed above ``o``, seen on
    what was believed below ``o`` (the cell, or a part of the column), at ``o``'s cell; the
    nearest above first."""
    below = set(belief.supports(o))  # ends at the cell
    above = [x for x in at if at[x] in below and o in belief.supports(x) and _on_cell(at, x) == belief.table_cell(o)]
    return sorted(above, key=lambda x: belief.supports(x).index(o))


def _on_cell(at: dict[str, str], o: str) -> str:
    x = o
    while at.get(x) in at:
        x = at[x]
    return at.get(x, x)


def _separate(at: dict[str, str], p: Perception, notes: list[str], belief: State) -> None:
    """Two objects seen on one cell of the table (a fallen part beside
    another): the one not believed there (else the later) is given the nearest free cell, so the
    state stays one object per place (the robot can still pick it where it lies)."""
    taken: dict[str, str] = {}
    for o in sorted(at, key=lambda x: (at[x] != belief.is_at.get(x), x)):
        loc = at[o]
        if loc in at:  # on an object
            continue
        if loc in taken:
            assert p.cloud.grid is not None
            cell = p.cloud.grid.nearest_free(set(taken) | {v for v in at.values()}, loc)
            if cell is not None:
                notes.append(f"{o} lies beside {taken[loc]} at {loc}: taken as at {cell}")
                at[o] = cell
                loc = cell
        taken[loc] = o
