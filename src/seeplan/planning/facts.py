"""The world as ASP facts (program ``base``).  Shapes are never written: they
reach the planner only through the check externals."""

from __future__ import annotations

from collections.abc import Callable, Iterable

from clingo import Function, Symbol

from seeplan.world.geometry import blocks, unstackable
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.task import Problem

ORIENTS = tuple(Orientation)


def const(name: str) -> Symbol:
    return Function(name, [])


def _fact(pred: str, *args: str) -> str:
    return f"{pred}({','.join(args)})." if args else f"{pred}."


def problem_facts(p: Problem) -> str:
    """All facts of the problem as ASP text: sorts, geometry, state, goal."""
    lines = [_fact("object", o) for o in p.objects]
    lines += [_fact("cell", c.name) for c in p.grid.cells]
    lines += [_fact("orient", r.value) for r in ORIENTS]
    lines += [_fact("in_front", c1.name, c2.name) for c1, c2 in p.grid.in_front_pairs]
    lines += [_fact("init_at", o, p.init.is_at[o]) for o in p.objects]
    lines += [_fact("init_ori", o, p.init.ori_is[o].value) for o in p.objects]
    lines += [_fact("goal_below", loc, o) for loc, o in p.goal.below]
    lines += [_fact("goal_at", o, loc) for o, loc in p.goal.at]
    lines += [_fact("goal_ori", o, r.value) for o, r in p.goal.orientation]
    return "\n".join(lines) + "\n"


def unstackable_atom(o: str, r: Orientation, lower: str, r_l: Orientation) -> Symbol:
    return Function("unstackable", [const(o), const(r.value), const(lower), const(r_l.value)])


def blocks_atom(b: str, r: Orientation) -> Symbol:
    return Function("blocks", [const(b), const(r.value)])


def failing_check_atoms(
    p: Problem, shape_of: Callable[[str], Shape], known: Iterable[str]
) -> list[Symbol]:
    """The check externals that fail given the shapes of the ``known`` objects:
    every ``unstackable`` over two known objects and every ``blocks`` of a
    known object.  Assigning them true hands the checks to the planner for
    all time steps."""
    known = sorted(set(known))
    th = p.thresholds
    atoms = [
        blocks_atom(b, r) for b in known for r in ORIENTS if blocks(shape_of(b), r, th)
    ]
    for o in known:
        for lower in known:
            if o == lower:
                continue
            for r in ORIENTS:
                for r_l in ORIENTS:
                    if unstackable(shape_of(o), r, shape_of(lower), r_l, th):
                        atoms.append(unstackable_atom(o, r, lower, r_l))
    return atoms
