"""A believed column seen whole at its cell, at a height its objects' believed heights do not give.

Tracking (:mod:`seeplan.perception.track`) explains a believed column by the heights of its
objects (:mod:`seeplan.perception.column_fit`).  When one part stands at the column's cell, no
object of the column is seen anywhere else, and the part's height is one the column's objects
could make (between the sums of their smallest and largest extents), the column is still there:
what is wrong is a height, not the belief.

- The heights not known (a top never recognised, whose extents a first look may have seen
  short, part hidden) take what the known ones leave: measured, nothing in doubt.  When
  verifying a goal, only a top's height may be unknown.
- Otherwise a known height is wrong (a wrong recognition, or a part turned as it was placed).
  When one object's height alone can make the column (its extents allow what the others leave),
  the highest such object is in doubt, at that height: the parts below it were seen before it
  came.  Failing that, the column is cut in proportion to the heights believed, and every known
  one is in doubt.  Each in doubt has its shape asked again; its height is a guess, never kept as
  measured.  Never when verifying: a goal is never shown by heights guessed from the same look.

Input: the column's part, the column (bottom first), the belief, signatures and heights.
Output: a height per object (metres), and the objects whose shapes are in doubt; None when the
part is not that column.
"""

from __future__ import annotations

from seeplan.perception.column_fit import HEIGHT_TOL_M, Height, Signature, cut
from seeplan.perception.localize import Blob
from seeplan.perception.perceive import Perception
from seeplan.world.shapes import Orientation
from seeplan.world.state import State

HIDDEN_SHARE = 0.5  # a first look may see a part's extents this much short of its true ones


def _guess(sig: Signature, r: Orientation) -> float:
    """A part's height from its extents: standing, its longest; lying, its shortest."""
    return sig.dims[0] if r is Orientation.VERT else sig.dims[2]


def kept_heights(blob: Blob, column: list[str], belief: State, signatures: dict[str, Signature],
                 height: Height, strict: bool,
                 trusted: frozenset[str] = frozenset()) -> tuple[dict[str, float], list[str]] | None:
    """The heights that make ``blob`` the whole of ``column`` as believed, and the objects whose
    shapes that puts in doubt (see the module's doc; ``trusted``: shapes just asked of this look,
    not doubted alone); None when it cannot be that column."""
    if len(column) < 2 or any(o not in signatures for o in column):
        return None
    sigs = [signatures[o] for o in column]
    lo = sum(min(s.dims) for s in sigs) - HEIGHT_TOL_M
    hi = sum(max(s.dims) for s in sigs) * (1 + HIDDEN_SHARE) + HEIGHT_TOL_M
    if not lo < blob.height < hi:
        return None
    known = {o: h for o in column if (h := height(o, belief.ori_is[o])) is not None}
    unknown = [o for o in column if o not in known]
    guess = {o: _guess(signatures[o], belief.ori_is[o]) for o in unknown}
    rest = blob.height - sum(known.values())
    least = sum(min(signatures[o].dims) for o in unknown) - HEIGHT_TOL_M
    most = sum(max(signatures[o].dims) for o in unknown) * (1 + HIDDEN_SHARE) + HEIGHT_TOL_M
    if unknown and least < rest < most and (not strict or unknown == column[-1:]):
        share = rest / sum(guess.values())
        return {**known, **{o: g * share for o, g in guess.items()}}, []
    if strict:
        return None
    alone = [x for x in reversed(column) if x not in trusted] if not unknown else []
    for o in alone:  # one wrong height, the highest first: the parts below it were seen before it came
        rest = blob.height - sum(h for x, h in known.items() if x != o)
        if min(signatures[o].dims) - HEIGHT_TOL_M < rest < max(signatures[o].dims) * (1 + HIDDEN_SHARE) + HEIGHT_TOL_M:
            return {**known, o: rest}, [o]
    believed = {**known, **guess}
    share = blob.height / sum(believed.values())
    return {o: believed[o] * share for o in column}, sorted(known)


def keep_column(column: list[str], k: int, b: Blob, belief: State, signatures: dict[str, Signature],
                 height: Height, p: Perception, at: dict[str, str], ori: dict[str, Orientation],
                 named: dict[str, Blob], strict: bool,
                 trusted: frozenset[str]) -> tuple[dict[str, float], list[str], list[Blob]] | None:
    """A believed column whose cell shows one part, which none of the heights believed explains
    whole: when no object of it is seen at another cell and no other object is taken as a part at
    that cell, the column as believed (:func:`kept_heights`), cut
    by the heights that make it; sets its objects' places and parts.  (The heights, the objects in
    doubt, and the parts it replaces: the column's own, or pieces of it told apart as touching.)"""
    here = [o for o in named if named[o].cell == b.cell]
    if any(o in at and named[o].cell != b.cell for o in column[k:]) or any(x not in column for x in here):
        return None
    kept = kept_heights(b, column, belief, signatures, height, strict, trusted)
    if kept is None:
        return None
    h = kept[0]
    replaced = [b, *(named[o] for o in here)]
    for i, (o, part) in enumerate(zip(column, cut(b, column, belief, lambda o, r: h[o], p), strict=True)):
        at[o] = str(b.cell) if i == 0 else column[i - 1]
        ori[o], named[o] = belief.ori_is[o], part
    return h, kept[1], replaced
