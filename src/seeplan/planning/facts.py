"""The world as ASP facts (program ``base``), and the check externals.
Shapes are never written: they reach the planner only through the
externals of the checks' bases (:mod:`seeplan.world.checks`)."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from functools import lru_cache

from clingo import Function, Number, Symbol

from seeplan.world.checks import Basis, Blocks, CarryCheck, Raised, StackCheck, all_bases
from seeplan.world.geometry import CheckModel
from seeplan.world.lower_bound import Known, least_moves
from seeplan.world.reach import LEVELS, leveled, near_cell, next_level
from seeplan.world.shapes import Orientation
from seeplan.world.stability import MAX_LOAD
from seeplan.world.task import Problem

ORIENTS = tuple(Orientation)


@lru_cache(maxsize=4096)
def const(name: str) -> Symbol:
    return Function(name, [])


def _fact(pred: str, *args: str) -> str:
    return f"{pred}({','.join(args)})." if args else f"{pred}."


def problem_facts(p: Problem, known: Known | None = None) -> str:
    """All facts of the problem as ASP text: sorts, geometry, state, goal; and the moves every
    plan makes (``known``: what is known of the checks, rules 5 to 7 of the lower bound)."""
    lines = [_fact("object", o) for o in p.objects]
    lines += [_fact("cell", c.name) for c in p.grid.cells]
    lines += [_fact("orient", r.value) for r in ORIENTS]
    lines += [_fact("in_front", c1.name, c2.name) for c1, c2 in p.grid.in_front_pairs]
    lines += [_fact("init_at", o, p.init.is_at[o]) for o in p.objects]
    lines += [_fact("init_ori", o, p.init.ori_is[o].value) for o in p.objects]
    lines += [_fact("goal_below", loc, o) for loc, o in p.goal.below]
    lines += [_fact("goal_at", o, loc) for o, loc in p.goal.at]
    lines += [_fact("goal_ori", o, r.value) for o, r in p.goal.orientation]
    least = least_moves(p, known)
    lines += [_fact("least_moves", o, str(k)) for o, k in least.items()]
    lines.append(_fact("lower_bound", str(sum(least.values()))))
    return "\n".join(lines) + "\n" + tower_facts(p)


TABLE = Number(0)  # a carry check's support and its orientation when the object stands on the table


def basis_args(b: Basis) -> list[Symbol]:
    if isinstance(b, StackCheck):
        return [const(b.upper), const(b.r_upper.value), const(b.lower), const(b.r_lower.value)]
    if isinstance(b, CarryCheck):
        under = [TABLE, TABLE] if b.support is None or b.r_support is None else [const(b.support),
                                                                                 const(b.r_support.value)]
        return [const(b.obj), const(b.r_obj.value), *under, Number(b.load)]
    if isinstance(b, Raised):
        return [const(b.r_blocker.value), const(b.r_part.value), const(b.side)]
    if b.part is None or b.r_part is None:
        return [const(b.blocker), const(b.r_blocker.value)]
    return [const(b.blocker), const(b.r_blocker.value), const(b.part), const(b.r_part.value), const(b.side)]


NAMES = {StackCheck: "unstackable", CarryCheck: "overload", Blocks: "blocks", Raised: "blocks_raised"}  # externals


@lru_cache(maxsize=65536)
def basis_atom(b: Basis) -> Symbol:
    """The external that, true, makes every check on this basis fail:
    ``unstackable(O,R,L,Rl)``, ``overload(X,R,Y,Ry,K)``, ``blocks(B,R)`` or, under a measured
    reach relation, ``blocks(B,R,O,Ro,S)`` (checks.lp), raised ``blocks_raised(Rb,Ro,S)`` (levels.lp)."""
    return Function(NAMES[type(b)], basis_args(b))


def failing_check_atoms(decide: Callable[[Basis], bool | None], objects: Iterable[str], *,
                        model: CheckModel) -> list[Symbol]:
    """The externals of every basis over ``objects`` decided to fail.
    Assigning them true hands the checks to the planner for all time steps."""
    return [basis_atom(b) for b in all_bases(objects, model=model) if decide(b) is True]


def tower_facts(p: Problem) -> str:
    """``towers.`` and ``max_load/1`` when the problem's relation judges whole towers; ``reach_parts.``,
    ``side/1`` and ``near/3`` when a measured reach relation decides its reach checks, and
    with ``near_at/3`` for ``near/3``, ``side_level/2``, ``next_level/3`` and ``always/3`` when it
    measured raised neighbours (checks.lp, levels.lp)."""
    out = f"towers. max_load({MAX_LOAD}).\n" if p.stability.has_loads else ""
    sides = p.check_model.reach
    if sides is None:
        return out
    near = [(side, b, c.name) for side in sides for c in p.grid.cells
            if (b := near_cell(p.grid, c.name, side))]
    may = sorted(m for m in p.reach.patterns if m[2] in sides)  # the externals of every basis all_bases names
    levels = p.check_model.levels  # levels.lp reads near_at/3 (once per side on the table) instead of near/3
    if levels:
        near = sorted({(leveled(s)[0], b, c) for s, b, c in near})
    out += ("reach_parts.\n" + "".join(_fact("side", s) for s in sides)
            + "".join(_fact("near_at" if levels else "near", *n) for n in near)
            + "".join(_fact("may_block", *m) for m in may) + "\n")
    if not levels:
        return out
    out += "".join(_fact("on_side", leveled(s)[0], str(leveled(s)[1]), s) for s in sides)
    steps = [(str(k), r.value, str(next_level(k, r))) for k in range(len(LEVELS)) for r in Orientation]
    always = sorted(m for m in p.check_model.always if m[2] in sides)  # the externals of the raised bases
    return (out + "".join(_fact("side_level", s, str(leveled(s)[1])) for s in sides)
            + "".join(_fact("next_level", *x) for x in steps) + "".join(_fact("always", *m) for m in always) + "\n")
