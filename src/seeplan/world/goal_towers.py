"""The goal's towers, part on part, and whether the shapes recognised let one be built so.

A tower of the goal is a chain of ``below`` goals from a cell: ``below(cell, x1)``,
``below(x1, x2)``, ..., each object named under exactly one other and over at most one.
Goals ``below`` hold through stacks, so a plan may put other parts in between, and a tower that
cannot stand part on part is no proof that the task has no plan
(:func:`seeplan.world.lower_bound.unreachable_goals` gives the proofs).  But the tasks people set
and the study's families build their towers part on part, so such a tower is the sign of a
wrong recognition among its parts: the loop confirms them (asks them again of new looks until
two answers agree) before it searches (:mod:`seeplan.endtoend.robot_planning`).

Input: a problem and the shapes known.  Output: the towers that no orientations of their
parts let stand part on part (every stack and, under a relation that judges towers, every
load checked by :func:`seeplan.world.checks.decide`).
"""

from __future__ import annotations

from collections.abc import Mapping

from seeplan.world.checks import CarryCheck, Check, StackCheck, decide, known
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.task import Problem


def goal_towers(p: Problem) -> list[tuple[str, ...]]:
    """Each chain of ``below`` goals from a cell, bottom first (its objects; the cell left out),
    when every object in it is named under exactly one other and over at most one; sorted."""
    under: dict[str, list[str]] = {}
    over: dict[str, list[str]] = {}
    for loc, o in p.goal.below:
        over.setdefault(loc, []).append(o)
        under.setdefault(o, []).append(loc)
    towers = []
    for loc, tops in sorted(over.items()):
        if p.grid.cell(loc) is None or len(tops) != 1:
            continue
        chain: list[str] = []
        x: str | None = tops[0]
        while x is not None and len(under.get(x, ())) == 1 and x not in chain:
            chain.append(x)
            nxt = over.get(x, [])
            x = nxt[0] if len(nxt) == 1 else None
        if len(chain) >= 2:
            towers.append(tuple(chain))
    return towers


def stands_part_on_part(p: Problem, tower: tuple[str, ...], shapes: Mapping[str, Shape]) -> bool:
    """Whether some orientations of ``tower``'s objects (the goal's, where it names one) pass every
    check of the tower built part on part, by ``shapes``: none is known to fail."""
    th, ends = p.thresholds, dict(p.goal.orientation)
    cands = known(shapes.__getitem__)
    fails = lambda c: decide(c, cands, th) is True  # noqa: E731
    n = len(tower)

    def checks(i: int, r: Orientation, below: Orientation | None) -> list[Check]:
        x, y = tower[i], tower[i - 1] if i else None
        out: list[Check] = [] if y is None or below is None else [StackCheck(x, r, y, below)]
        if p.stability.has_loads and i < n - 1:
            out.append(CarryCheck(x, r, y, below, n - 1 - i))
        return out

    def search(i: int, below: Orientation | None) -> bool:
        if i == n:
            return True
        oris = (ends[tower[i]],) if tower[i] in ends else tuple(Orientation)
        return any(not any(fails(c) for c in checks(i, r, below)) and search(i + 1, r) for r in oris)

    return search(0, None)


def unbuildable_towers(p: Problem, shapes: Mapping[str, Shape]) -> list[tuple[str, ...]]:
    """The goal towers whose objects are all in ``shapes`` and that cannot stand part on part."""
    return [t for t in goal_towers(p) if all(o in shapes for o in t) and not stands_part_on_part(p, t, shapes)]
