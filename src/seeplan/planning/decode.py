"""clingo symbols to plans.  Nothing here parses solver text."""

from __future__ import annotations

from collections.abc import Iterable

from clingo import Symbol, SymbolType

from seeplan.world.checks import Check, ReachCheck, StackCheck
from seeplan.world.shapes import Orientation
from seeplan.world.task import Move, Plan


def _name(s: Symbol) -> str:
    if s.type is not SymbolType.Function or s.arguments:
        raise ValueError(f"expected a constant, got {s}")
    return s.name


def decode_plan(symbols: Iterable[Symbol]) -> Plan:
    """The plan of a model's ``move(O,L,R,T)`` atoms, ordered by T (1-based)."""
    steps: dict[int, Move] = {}
    for s in symbols:
        if s.name != "move" or len(s.arguments) != 4:
            continue
        o, loc, r, t = s.arguments
        steps[t.number] = Move(_name(o), _name(loc), Orientation(_name(r)))
    times = sorted(steps)
    if times != list(range(1, len(times) + 1)):
        raise ValueError(f"plan steps are not 1..n: {times}")
    return Plan(tuple(steps[t] for t in times))


def move_symbol_args(m: Move, t: int) -> str:
    """ASP text of ``move(O,L,R,t)`` for constraints (1-based t)."""
    return f"move({m.obj},{m.to},{m.orientation.value},{t})"


def decode_checks(symbols: Iterable[Symbol]) -> list[tuple[int, Check]]:
    """The world check objects of a model's ``stack_check/5`` and
    ``reach_check/6`` atoms, as (0-based step, check), sorted.  A reach
    check names its role (``pick``: the moved object, ``dest``: the
    destination); the object is read off the model's move of that step."""
    symbols = list(symbols)
    moves = decode_plan(symbols).moves
    out: list[tuple[int, Check]] = []
    for s in symbols:
        args = s.arguments
        if s.name == "stack_check" and len(args) == 5:
            o, r, lower, r_l = (_name(a) for a in args[:4])
            out.append((args[4].number - 1, StackCheck(o, Orientation(r), lower, Orientation(r_l))))
        elif s.name == "reach_check" and len(args) == 6:
            b, cb, rb, role, cx = (_name(a) for a in args[:5])
            t = args[5].number - 1
            x = moves[t].obj if role == "pick" else moves[t].to
            out.append((t, ReachCheck(b, cb, Orientation(rb), x, cx)))
    return sorted(out, key=lambda tc: (tc[0], str(tc[1])))
