"""clingo symbols to plans.  Nothing here parses solver text.

A model names step t's action ``move(O,L,R)`` by three atoms, ``moved(O,t)``,
``dest(L,t)`` and ``rot(R,t)`` (``actions.lp``: operator splitting)."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from typing import Any

from clingo import Symbol, SymbolType

from seeplan.world.checks import CarryCheck, Check, ReachCheck, StackCheck
from seeplan.world.shapes import Orientation
from seeplan.world.task import Move, Plan

PARTS = ("moved", "dest", "rot")  # the atoms of one action, in Move's argument order


def _name(s: Symbol) -> str:
    if s.type is not SymbolType.Function or s.arguments:
        raise ValueError(f"expected a constant, got {s}")
    return s.name


_UNSEEN: Any = object()  # no reading kept yet (None is the reading of an atom that is not a plan's)


def _atom(s: Symbol) -> tuple[str, int, str] | None:
    """(part, step, value) of one plan atom, or None for any other atom."""
    name = s.name
    if name in PARTS:
        args = s.arguments
        if len(args) == 2:
            return name, args[1].number, _name(args[0])
    return None


def decode_plan(symbols: Iterable[Symbol], seen: dict[Symbol, tuple[str, int, str] | None] | None = None) -> Plan:
    """The plan of a model's ``moved/2``, ``dest/2`` and ``rot/2`` atoms, ordered by step (1-based).
    Each accessor of a clingo symbol is a call into C, so ``seen`` (the caller's, one per
    planner) keeps each atom's reading: FILT decodes thousands of plans of the same atoms."""
    steps: dict[int, dict[str, str]] = defaultdict(dict)
    for s in symbols:
        if seen is None:
            atom = _atom(s)
        else:  # one lookup (a symbol's hash and equality are calls into C)
            atom = seen.get(s, _UNSEEN)
            if atom is _UNSEEN:
                atom = seen[s] = _atom(s)
        if atom is not None:
            part, t, value = atom
            steps[t][part] = value
    times = sorted(steps)
    if times != list(range(1, len(times) + 1)):
        raise ValueError(f"plan steps are not 1..n: {times}")
    if any(len(steps[t]) != len(PARTS) for t in times):
        raise ValueError(f"a step lacks one of {', '.join(PARTS)}: {dict(steps)}")
    return Plan(tuple(Move(steps[t]["moved"], steps[t]["dest"], Orientation(steps[t]["rot"])) for t in times))


def move_literals(m: Move, t: int) -> str:
    """ASP text of the action ``move(O,L,R)`` at step ``t`` (1-based), as a rule body."""
    return f"moved({m.obj},{t}), dest({m.to},{t}), rot({m.orientation.value},{t})"


def decode_checks(symbols: Iterable[Symbol]) -> list[tuple[int, Check]]:
    """The world check objects that a model's check atoms (``checks.lp``)
    make, as (0-based step, check), sorted: ``onto(L,Rp,t)`` with the step's
    move is a stack check; ``blocker(B,Cb,t)`` with ``ori_is(B,Rb,t-1)`` is a
    reach check for each ``front(K,Cb,C,t)`` (``pick``: of the moved object,
    ``dest``: of the destination); under a measured reach relation,
    ``near_blocker(K,S,B,Cb,t)`` with ``part(K,O,Ro,t)`` and the reached cell
    (``pick_cell``, ``dest_cell``) is one; ``rests(X,R,Y,Ry,t)`` with ``bears(X,K,t)``
    is a carry check.  Read the model with all its atoms."""
    symbols = list(symbols)
    moves = decode_plan(symbols).moves
    ori: dict[tuple[str, int], str] = {}
    fronts: dict[tuple[str, int], list[tuple[str, str]]] = defaultdict(list)
    blockers: list[tuple[str, str, int]] = []
    rests: list[tuple[str, str, Symbol, Symbol, int]] = []
    bears: dict[tuple[str, int], int] = {}
    near: list[tuple[str, str, str, str, int]] = []  # a measured reach's: kind, side, blocker, its cell, step
    reached: dict[tuple[str, int], str] = {}  # (kind, step) -> the cell reached
    parts: dict[tuple[str, int], str] = {}  # (kind, step) -> the orientation of the part in the hand
    out: list[tuple[int, Check]] = []
    for s in symbols:
        args = s.arguments
        if s.name == "near_blocker" and len(args) == 5:
            near.append((_name(args[0]), _name(args[1]), _name(args[2]), _name(args[3]), args[4].number))
        elif s.name in ("pick_cell", "dest_cell") and len(args) == 2:
            reached[(s.name[:-5], args[1].number)] = _name(args[0])
        elif s.name == "part" and len(args) == 4:
            parts[(_name(args[0]), args[3].number)] = _name(args[2])
        elif s.name == "ori_is" and len(args) == 3:
            ori[(_name(args[0]), args[2].number)] = _name(args[1])
        elif s.name == "front" and len(args) == 4:
            fronts[(_name(args[1]), args[3].number)].append((_name(args[0]), _name(args[2])))
        elif s.name == "blocker" and len(args) == 3:
            blockers.append((_name(args[0]), _name(args[1]), args[2].number))
        elif s.name == "rests" and len(args) == 5:
            rests.append((_name(args[0]), _name(args[1]), args[2], args[3], args[4].number))
        elif s.name == "bears" and len(args) == 3:
            bears[(_name(args[0]), args[2].number)] = args[1].number
        elif s.name == "onto" and len(args) == 3:
            t = args[2].number
            m = moves[t - 1]
            out.append((t - 1, StackCheck(m.obj, m.orientation, _name(args[0]), Orientation(_name(args[1])))))
    for b, cb, t in blockers:
        rb = Orientation(ori[(b, t - 1)])
        m = moves[t - 1]
        for role, c in fronts[(cb, t)]:
            out.append((t - 1, ReachCheck(b, cb, rb, m.obj if role == "pick" else m.to, c)))
    for kind, side, b, cb, t in near:
        m = moves[t - 1]
        out.append((t - 1, ReachCheck(b, cb, Orientation(ori[(b, t - 1)]), m.obj if kind == "pick" else m.to,
                                      reached[(kind, t)], m.obj, Orientation(parts[(kind, t)]), side)))
    for x, r, y, ry, t in rests:
        on_table = y.type is SymbolType.Number
        out.append((t - 1, CarryCheck(x, Orientation(r), None if on_table else _name(y),
                                      None if on_table else Orientation(_name(ry)), bears[(x, t)])))
    return sorted(out, key=lambda tc: (tc[0], str(tc[1])))
