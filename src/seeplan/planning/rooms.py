"""Whole towers in the PDDL export: each column's *room*, with no quantifier.

The ASP judges a move onto a tower by the load each object under the
destination would bear (``checks.lp``).  STRIPS cannot count, so the export
keeps, for the top of every column, how many more objects the column takes:
``(room ?o ?h)`` with ``?h`` (type ``rlevel``) one of ``r0`` .. ``r3`` or ``rany`` (nothing in
the column has a measured limit).  ``place`` sets it: on a cell, the
object's capacity on the table; onto ``?to``, the least of ``?to``'s room
less one and the object's capacity on ``?to``.  A place onto ``?to`` needs
``?to``'s room at least one.  A column's room changes only when its top
does, so the rooms equal the per-object loads.

Static facts: ``(cap ?o ?r ?t ?rt ?c)`` (``?o`` lying ``?r`` on ``?t``
lying ``?rt`` bears ``?c`` more, for the pairs that stand), ``(cap-table ?o
?r ?c)``, ``(less ?h ?h1)`` (``?h1`` is ``?h`` less one) and ``(least ?a ?b
?c)``.  Capacities come from the carry checks decided by the true shapes
(:class:`seeplan.world.checks.CarryCheck`): the one definition.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from itertools import product

from seeplan.world.checks import CarryCheck, StackCheck
from seeplan.world.shapes import Orientation
from seeplan.world.stability import MAX_LOAD
from seeplan.world.state import State

ANY = "rany"  # the room of a column nothing in which has a measured limit
LEVELS = (*(f"r{k}" for k in range(MAX_LOAD)), ANY)
PREDICATES = ("(room ?o - obj ?h - rlevel)", "(less ?h - rlevel ?h1 - rlevel)",
              "(least ?a - rlevel ?b - rlevel ?c - rlevel)", "(cap ?o - obj ?r - orient ?t - obj ?rt - orient ?c - rlevel)",
              "(cap-table ?o - obj ?r - orient ?c - rlevel)")
Room = int | None  # objects more a column takes; None: any


def level(room: Room) -> str:
    return ANY if room is None else f"r{max(0, room)}"


def less_one(room: Room) -> Room:
    return None if room is None else room - 1


def least(a: Room, b: Room) -> Room:
    return b if a is None else a if b is None else min(a, b)


def place_part(to_cell: bool) -> tuple[list[str], list[str], list[str]]:
    """(parameters, preconditions, adds) of a place's room."""
    if to_cell:
        return ["?c - rlevel"], ["(cap-table ?o ?r ?c)"], ["(room ?o ?c)"]
    return (["?h - rlevel", "?h1 - rlevel", "?c - rlevel", "?m - rlevel"],
            ["(room ?to ?h)", "(less ?h ?h1)", "(cap ?o ?r ?to ?rt ?c)", "(least ?h1 ?c ?m)"], ["(room ?o ?m)"])


def _lit(*args: str) -> str:
    return f"({' '.join(args)})"


def capacity(fails: Callable, o: str, r: Orientation, t: str | None, rt: Orientation | None) -> Room:
    """How many objects ``o`` lying ``r`` on ``t`` (None: the table) bears, by ``fails``; None: any."""
    for k in range(1, MAX_LOAD + 1):
        if fails(CarryCheck(o, r, t, rt, k)):
            return k - 1
    return None


def _column(s: State, obj: str) -> Iterator[str]:
    """The objects under ``obj``, top down."""
    x = s.is_at[obj]
    while x in s.is_at:
        yield x
        x = s.is_at[x]


def init_facts(objects: Sequence[str], s: State, fails: Callable) -> list[str]:
    """The static capacity facts, and each object's room in ``s``."""
    rooms: list[Room] = [*range(MAX_LOAD), None]
    out = [_lit("less", level(h), level(less_one(h))) for h in rooms if h != 0]
    out += [_lit("least", level(a), level(b), level(least(a, b))) for a in rooms for b in rooms]
    for o, r in product(objects, Orientation):
        out.append(_lit("cap-table", o, r.value, level(capacity(fails, o, r, None, None))))
        for t, rt in product(objects, Orientation):
            if t != o and not fails(StackCheck(o, r, t, rt)):
                out.append(_lit("cap", o, r.value, t, rt.value, level(capacity(fails, o, r, t, rt))))
    room: dict[str, Room] = {}
    for o in sorted(objects, key=lambda o: len(list(_column(s, o)))):  # bottom up
        under = s.is_at[o]
        if under in s.is_at:
            room[o] = least(less_one(room[under]), capacity(fails, o, s.ori_is[o], under, s.ori_is[under]))
        else:
            room[o] = capacity(fails, o, s.ori_is[o], None, None)
    return out + [_lit("room", o, level(room[o])) for o in objects]
