"""The domain's transitions in Python, restated from the domain description
(not from the ASP encoding): a move's preconditions, its feasibility under
given shapes, the moves executable in a state and where a plan leads.
The validator (:mod:`seeplan.planning.validate`) and the random instances
build on them."""

from __future__ import annotations

from collections.abc import Iterator, Mapping

from seeplan.world.checks import move_checks
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.state import State
from seeplan.world.task import Move, Plan, Problem


def precondition_failure(p: Problem, s: State, m: Move) -> str | None:
    """Why ``m`` is not executable in ``s`` (ignoring feasibility), or None."""
    objects = s.is_at
    if m.obj not in objects:
        return f"{m.obj} is not an object"
    if m.to not in objects and p.grid.cell(m.to) is None:
        return f"{m.to} is not a location"
    if m.to == m.obj:
        return f"{m.obj} cannot be moved onto itself"
    if objects[m.obj] == m.to:
        return f"{m.obj} is already at {m.to}"
    if s.on(m.obj) is not None:
        return f"{s.on(m.obj)} is on {m.obj}"
    if s.on(m.to) is not None:
        return f"{s.on(m.to)} is already at {m.to}"
    if m.to in objects and s.is_below(m.obj, m.to):
        return f"{m.to} is above {m.obj}"
    return None


def feasibility_failure(p: Problem, s: State, m: Move, shapes: Mapping[str, Shape]) -> str | None:
    """The first failing check of ``m`` in ``s`` under these shapes, or None."""
    for check in move_checks(p.grid, s, m, model=p.check_model):
        if check.fails(shapes.__getitem__, p.thresholds):
            return f"infeasible: {check}"
    return None


def successors(
    p: Problem, s: State, shapes: Mapping[str, Shape] | None
) -> Iterator[tuple[Move, State]]:
    """Every executable move in ``s`` (feasible under ``shapes``; None: ignore
    the checks) and the state it leads to."""
    for o in p.objects:
        for to in p.locations():
            if precondition_failure(p, s, Move(o, to, Orientation.VERT)):  # (no precondition reads the orientation)
                continue
            for r in Orientation:
                m = Move(o, to, r)
                if shapes is not None and feasibility_failure(p, s, m, shapes):
                    continue
                yield m, s.moved(o, to, r)


def final_state(p: Problem, plan: Plan) -> State:
    """The state after executing ``plan`` (preconditions are not checked)."""
    s = p.init
    for m in plan.moves:
        s = s.moved(m.obj, m.to, m.orientation)
    return s
