"""Goal verification: when a look shows the goal, is it shown?  The look is tracked again
strictly (:func:`seeplan.perception.track.track`, ``strict``); what that shows decides whether
the goal holds as seen, the belief must change (replan), or a goal object must be placed again.

Input: the look (``Seen``), a ``recheck`` that tracks the same look strictly from a belief, the
parts' signatures.  Output: None (verified), a ``Seen`` (what is really seen), or ``"obj: why"``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from seeplan.perception.column_fit import MATCH_LIMIT, Signature
from seeplan.perception.track import Seen, columns_of
from seeplan.world.grid import Grid
from seeplan.world.state import State, StateError
from seeplan.world.task import Problem

Recheck = Callable[[State], Seen]


MAX_REPAIRS = 2  # goal objects placed again before an unverified goal is a failure


def verify(recheck: Recheck, signatures: dict[str, Signature], problem: Problem, seen: Seen) -> Seen | str | None:
    """The goal holds as seen: is it shown?  The look is tracked again strictly (no object kept where
    it was believed).  None: verified.  A
    Seen: the strict look sees another state (replan from it).  A string ``"obj: why"``: an object
    the goal names is not shown where believed, or leans (place it again)."""
    assert seen.state is not None
    strict = recheck(seen.state)
    if strict.state is not None and strict.state != seen.state:
        strict.notes.append("the goal looked reached, but a strict look sees otherwise")
        return strict
    named = problem.goal.names() & set(seen.state.objects)
    moved = _unexplained_goal_part(recheck, signatures, seen.state, strict, named, problem.grid)
    if moved is not None:
        return moved
    column = {o: k for col in columns_of(seen.state).values() for k, o in enumerate(col)}
    askew = _askew(seen, named)
    unsure = sorted({o for o in strict.lost if o in named} | {o for o in strict.leaning if o in named} | set(askew),
                    key=lambda o: (-column.get(o, 0), o))
    if not unsure:
        return None
    o = unsure[0]
    where = seen.state.is_at[o]
    if o in askew:
        return f"{o}: the column under it leans ({askew[o] * 1000:.0f} mm off its foot)"
    return f"{o}: " + (f"leans on {where}" if o not in strict.lost else f"not shown on {where}" if where in
                       seen.state.is_at else f"not shown at {where}")


ASKEW_M = 0.045  # a column's top this far (in plan) from its foot: it leans (upright towers: under 30 mm)


def _askew(seen: Seen, named: frozenset[str]) -> dict[str, float]:
    """The tops of the goal's columns seen leaning: the top's part centred this far from the foot's."""
    assert seen.state is not None
    part = {b.name: b for b in seen.perception.objects}
    out = {}
    for col in columns_of(seen.state).values():
        if len(col) < 2 or not named & set(col) or col[0] not in part or col[-1] not in part:
            continue
        off = float(np.linalg.norm(part[col[-1]].centroid[:2] - part[col[0]].centroid[:2]))
        if off > ASKEW_M:
            out[col[-1]] = off
    return out


def _unexplained_goal_part(recheck: Recheck, signatures: dict[str, Signature], state: State, strict: Seen,
                           named: frozenset[str], grid: Grid) -> Seen | None:
    """A part no object explains that is like an object the goal names: that object is there (it
    fell, and a column's height alone cannot tell it is gone); the look tracked with it there (in
    a cell another part holds, beside it: tracking gives it the nearest free cell)."""
    taken = {state.table_cell(o) for o in state.objects}
    bare = [o for o in named if o in signatures and not any(state.is_at[x] == o for x in state.objects)]
    for b in strict.extra:
        likest = sorted((signatures[o].cost(b), o) for o in bare)  # (one that bears a part is where believed)
        to = None if b.cell is None else b.cell if b.cell not in taken else grid.nearest_free(taken, b.cell)
        if not likest or likest[0][0] > 2 * MATCH_LIMIT or to is None:
            continue
        o = likest[0][1]
        try:
            moved = recheck(state.moved(o, to, b.orientation))
        except StateError:
            continue
        if moved.state is not None:
            moved.notes.append(f"{o}: not where it was believed; the part at {b.cell} is like it")
            return moved
    return None
