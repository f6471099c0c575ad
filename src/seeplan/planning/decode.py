"""clingo symbols to plans.  Nothing here parses solver text.

A model names step t's action ``move(O,L,R)`` by three atoms, ``moved(O,t)``,
``dest(L,t)`` and ``rot(R,t)`` (``actions.lp``: operator splitting)."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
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
    ``reach_blocker(K,S,B,t)`` with ``part(K,O,Ro,t)``, the blocker's table cell
    (``tcell(B,Cb,t-1)``) and the reached cell (``pick_cell``, ``dest_cell``) is
    one; ``rests(X,R,Y,Ry,t)`` with ``bears(X,K,t)`` is a carry check.  Read the
    model with all its atoms."""
    symbols = list(symbols)
    moves = decode_plan(symbols).moves
    atoms: dict[tuple[str, int], list[Sequence[Symbol]]] = defaultdict(list)
    for s in symbols:
        atoms[(s.name, len(s.arguments))].append(s.arguments)
    ori = {(_name(o), t.number): _name(r) for o, r, t in atoms[("ori_is", 3)]}
    cells = {(_name(o), t.number): _name(c) for o, c, t in atoms[("tcell", 3)]}
    reached = {(kind, t.number): _name(c) for kind in ("pick", "dest") for c, t in atoms[(f"{kind}_cell", 2)]}
    parts = {(_name(k), t.number): _name(r) for k, _, r, t in atoms[("part", 4)]}  # the part in the hand
    bears = {(_name(x), t.number): k.number for x, k, t in atoms[("bears", 3)]}
    fronts: dict[tuple[str, int], list[tuple[str, str]]] = defaultdict(list)
    for k, cb, c, t in atoms[("front", 4)]:
        fronts[(_name(cb), t.number)].append((_name(k), _name(c)))
    out: list[tuple[int, Check]] = []
    for lower, r_l, t in atoms[("onto", 3)]:
        m = moves[t.number - 1]
        out.append((t.number - 1, StackCheck(m.obj, m.orientation, _name(lower), Orientation(_name(r_l)))))
    for b, cb, t in atoms[("blocker", 3)]:
        m, rb = moves[t.number - 1], Orientation(ori[(_name(b), t.number - 1)])
        for role, reached_cell in fronts[(_name(cb), t.number)]:
            out.append((t.number - 1, ReachCheck(_name(b), _name(cb), rb, m.obj if role == "pick" else m.to,
                                                 reached_cell)))
    for k, side, b, t in atoms[("reach_blocker", 4)]:
        kind, blocker, n = _name(k), _name(b), t.number
        m = moves[n - 1]
        out.append((n - 1, ReachCheck(blocker, cells[(blocker, n - 1)], Orientation(ori[(blocker, n - 1)]),
                                      m.obj if kind == "pick" else m.to, reached[(kind, n)], m.obj,
                                      Orientation(parts[(kind, n)]), _name(side))))
    for x, r, y, ry, t in atoms[("rests", 5)]:
        on_table = y.type is SymbolType.Number
        out.append((t.number - 1, CarryCheck(_name(x), Orientation(_name(r)), None if on_table else _name(y),
                                             None if on_table else Orientation(_name(ry)),
                                             bears[(_name(x), t.number)])))
    return sorted(out, key=lambda tc: (tc[0], str(tc[1])))
