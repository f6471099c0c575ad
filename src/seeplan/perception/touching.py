"""Parts that touch, seen as one blob, told apart by their points (for tracking,
:mod:`seeplan.perception.track`): a blob like none of the objects missing cut in two or three
by k-means; a lone part's blob that also holds a missing object's, cut in two.

Input: a look (``Perception``), the objects' signatures.  Output: the blobs cut.
"""

from __future__ import annotations

from seeplan.perception.column_fit import MATCH_LIMIT, Signature
from seeplan.perception.localize import Blob, describe
from seeplan.perception.perceive import Perception
from seeplan.world.shapes import Orientation
from seeplan.world.state import State


def clamped_cell(p: Perception, b: Blob) -> str:
    """The grid's cell nearest the blob's centre, on the grid or off it."""
    assert p.cloud.grid is not None
    return p.cloud.grid.nearest(float(b.centroid[0]), float(b.centroid[1])).name


def split(b: Blob, k: int, p: Perception) -> list[Blob] | None:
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
        part.cell = clamped_cell(p, part)
        parts.append(part)
    return parts


CELLS = 6  # the k-means cells a blob's points are grouped by, when a cut in two fails


def regrouped(b: Blob, p: Perception) -> list[list[Blob]]:
    """Every grouping in two of the ``CELLS`` k-means cells of ``b``'s points on the table's
    plane: the cuts of two parts touching end to side (an L, a T), which k-means in two cuts across
    both parts."""
    from scipy.cluster.vq import kmeans2

    xy = p.support.points[b.indices][:, :2]
    if len(xy) < 20 * CELLS:
        return []
    _, label = kmeans2(xy, CELLS, minit="++", seed=1234)
    out = []
    for mask in range(1, 2 ** (CELLS - 1)):  # the last cell always in the second piece: each cut once
        first = ((mask >> label) & 1).astype(bool) & (label < CELLS - 1)
        if first.sum() < 10 or (~first).sum() < 10:
            continue
        pieces = [describe(b.indices[sel], p.support, p.cloud.rgb) for sel in (first, ~first)]
        for x in pieces:
            x.cell = clamped_cell(p, x)
        out.append(pieces)
    return out


def unmerged(left: list[Blob], missing: list[str], signatures: dict[str, Signature], p: Perception) -> list[Blob]:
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
            parts = split(b, k, p)
            if parts and all(min(s.cost(x) for s in sigs) <= 2 * MATCH_LIMIT for x in parts):
                out += parts
                break
        else:
            out.append(b)
    return out


def split_off(o: str, belief: State, signatures: dict[str, Signature], at: dict[str, str],
               ori: dict[str, Orientation], named: dict[str, Blob], p: Perception) -> bool:
    """``o`` touches a part taken as another object ``x`` on the table: cut
    x's blob in two (by k-means; when no such cut fits, by its points' cells regrouped), and keep
    the cut when one piece is like x and the other like o.
    Which piece is which: the likelier, a piece at the cell where its object was counting as
    likelier (two parts alike, end to end, keep their cells)."""
    def cost(y: str, b: Blob) -> float:
        return signatures[y].cost(b) - (0.5 if b.cell == belief.table_cell(y) else 0.0)

    lone = [(x, b) for x, b in named.items()
            if x in signatures and at.get(x) not in at and not any(at[y] == x for y in at)]  # alone on the table
    best = None
    def by_kmeans(b: Blob) -> list[list[Blob]]:
        parts = split(b, 2, p)
        return [parts] if parts else []

    for cuts in (by_kmeans, lambda b: regrouped(b, p)):  # k-means first
        for x, b in lone:
            for parts in cuts(b):
                a, c = min((parts, parts[::-1]), key=lambda ac: cost(x, ac[0]) + cost(o, ac[1]))
                if signatures[x].cost(a) <= 2 * MATCH_LIMIT and signatures[o].cost(c) <= 2 * MATCH_LIMIT and (
                        best is None or cost(x, a) + cost(o, c) < best[0]) and \
                        signatures[x].cost(a) + signatures[o].cost(c) < signatures[x].cost(b):
                    best = (cost(x, a) + cost(o, c), x, a, c)
        if best is not None:
            break
    if best is None:
        return False
    _, x, a, c = best
    named[x], named[o] = a, c
    at[x] = str(a.cell)  # the piece's own cell, no longer the pair's
    at[o], ori[o] = str(c.cell), c.orientation
    return True
