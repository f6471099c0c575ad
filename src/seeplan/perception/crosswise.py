"""A part lying across the one below it hides that part's middle from the
camera, and from an oblique view one of the lower part's ends may show as a
part of its own: low, small, beside the column.  The part on top overhangs
the one below, and its ends, with nothing seen under them, may show as
floating parts.  Tracking takes such a piece for what it is, an end of a
layer below the column's top, not an unexplained part (which the last resort
would give to some object it cannot see elsewhere).

Input: the believed columns explained whole (their objects placed and
named), the parts left.  Output: the parts left, without the pieces.
"""

from __future__ import annotations

import numpy as np

from seeplan.perception.column_fit import HEIGHT_TOL_M, MATCH_LIMIT, Height, Signature
from seeplan.perception.localize import Blob
from seeplan.perception.perceive import Perception
from seeplan.world.state import State

REACH_TOL_M = 0.015  # a piece's centre this far beyond half the lower part's length: not of it (placement errors)


def _layer_tops(column: list[str], belief: State, height: Height) -> list[float | None]:
    """The height of each layer's upper face above the table (None from an unknown height up)."""
    tops: list[float | None] = []
    total: float | None = 0.0
    for o in column:
        h = height(o, belief.ori_is[o])
        total = None if total is None or h is None else total + h
        tops.append(total)
    return tops


def _owner(b: Blob, column: list[str], tops: list[float | None], centre: np.ndarray,
           signatures: dict[str, Signature]) -> tuple[str, float] | None:
    """The layer below the top whose end ``b`` is (and the piece's cost), or None."""
    for o, top in zip(column[:-1], tops[:-1], strict=True):
        sig = signatures.get(o)
        if sig is None or top is None or abs(b.height - top) >= HEIGHT_TOL_M:
            continue
        far = float(np.linalg.norm(np.asarray(b.centroid[:2]) - centre))
        cost = sig.piece_cost(b)
        if far <= sig.dims[0] / 2 + REACH_TOL_M and cost <= MATCH_LIMIT:
            return o, cost
    return None


def lower_ends(columns: dict[str, list[str]], left: list[Blob], belief: State, signatures: dict[str, Signature],
               height: Height, p: Perception, at: dict[str, str], notes: list[str]) -> list[Blob]:
    """``left`` (the parts left, or the floating ones) without those that are a layer's end seen
    apart, a layer below the top of a column of two or more explained whole; each noted.  A part
    as like an object not yet placed stays.  (A floating part's height is its top's.)"""
    grid = p.cloud.grid
    if grid is None:
        return left
    missing = [o for o in belief.objects if o not in at]
    for cell, column in sorted(columns.items()):
        place = grid.cell(cell)
        if len(column) < 2 or place is None or any(o not in at for o in column) or at[column[0]] != cell:
            continue
        centre, tops = np.asarray(grid.centre(place)), _layer_tops(column, belief, height)
        for b in list(left):
            owner = _owner(b, column, tops, centre, signatures)
            if owner is None or any(m in signatures and signatures[m].cost(b) < owner[1] for m in missing):
                continue
            left = [x for x in left if x is not b]
            above = column[column.index(owner[0]) + 1]
            notes.append(f"{owner[0]}: an end seen apart at {b.cell}, under {above}")
    return left
