"""Levers against the wall: search control that leaves the plan set of the
shortest horizon unchanged (``levers.lp``; tested on random instances).

* Lever 1, redundant constraint: no object moves twice in a row except
  back to where it stood.  A shortest plan never does (the single move
  from the start is a shorter plan with the same checks), so the constraint
  is on up to and at the first horizon with plans, and off beyond it, where
  longer plans may well contain such pairs.
* Lever 2, orientation symmetry (only when no check fails and no goal
  names an orientation): every horizon below the shortest is refuted with
  ``vert`` moves only; at the first horizon where a ``vert`` plan exists,
  the lever is switched off and the horizon enumerated in full.  (A plan
  with other orientations has a ``vert`` twin with the same states' cells,
  so both switch on at the same horizon.)
* Lever 3, cell symmetry (only when no check fails): the spare cells
  (empty at the start, named by no goal) are interchangeable, so shorter
  horizons are refuted with the spare cells taken in order (a move to one
  needs every smaller one used before); switched off with lever 2.  (Any
  plan becomes such a plan by renaming spare cells in the order of first
  use: same length, same goal.)
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from clingo import Function

from seeplan.planning.anytime import Outcome, Trace, anytime
from seeplan.world.task import Plan, Problem


def spare_facts(p: Problem) -> str:
    """Lever 3's spare cells (empty at the start, named by no goal) sorted
    by name (any fixed order serves), as ``spare_first/1`` and ``spare_after/2``."""
    named = {loc for loc, _ in p.goal.below} | {loc for _, loc in p.goal.at}
    taken = set(p.init.is_at.values())
    spare = sorted(c.name for c in p.grid.cells if c.name not in taken and c.name not in named)
    facts = [f"spare_first({spare[0]})."] if spare else []
    facts += [f"spare_after({a},{b})." for a, b in zip(spare, spare[1:], strict=False)]
    return "\n".join(facts) + "\n"


def _switch(planner: Any, name: str, value: bool) -> None:
    if planner.levers:  # a planner without levers.lp has no switches: nothing to do
        planner.ctl.assign_external(Function(name, []), value)


def lever_plans(planner: Any, n_plans: int, max_steps: int, deadline: Any, orient_free: bool,
                cells_free: bool = False) -> Iterator[Plan]:
    """Up to ``n_plans`` plans, shortest first (the one loop of
    :func:`seeplan.planning.planner.enumerate_plans`); with levers,
    ``orient_free``: lever 2 applies; ``cells_free`` (no check fails): lever 3 applies."""
    _switch(planner, "prune", True)
    _switch(planner, "prune_orient", orient_free)
    _switch(planner, "prune_cells", cells_free)
    found, seen = 0, set()
    symmetric, prune_on = planner.levers and (orient_free or cells_free), True
    for h in range(planner.first_horizon, max_steps + 1):
        if symmetric:
            first = next(iter(planner.solve(h, deadline)), None)
            if planner.interrupted:
                return
            if first is None:
                continue
            symmetric = False
            _switch(planner, "prune_orient", False)
            _switch(planner, "prune_cells", False)
            if n_plans == 1:  # a plan of the shortest horizon: done
                yield first
                return
        for plan in planner.solve(h, deadline):
            if plan in seen:
                continue
            seen.add(plan)
            yield plan
            found += 1
            if found >= n_plans:
                return
        if planner.interrupted:
            return
        if found and prune_on:  # past the shortest horizon: longer plans may move an object twice
            prune_on = False
            _switch(planner, "prune", False)


def anytime_lever_plans(planner: Any, max_steps: int, deadline: Any, orient_free: bool, cells_free: bool,
                        trace: Trace) -> Iterator[Plan]:
    """Plans of :func:`seeplan.planning.anytime.anytime`, each shorter than the
    last: idle steps allowed, every lever on where it applies (with idle steps
    each holds for any horizon: lever 1 because a horizon with a plan has a
    shortest one among its plans)."""
    allow_idle(planner, True)
    _switch(planner, "prune", True)
    _switch(planner, "prune_orient", orient_free)
    _switch(planner, "prune_cells", cells_free)

    def search(h: int, conflicts: int) -> Plan | Outcome:
        found: Plan | Outcome = planner.attempt(h, conflicts, deadline)
        return found

    yield from anytime(search, planner.first_horizon, max_steps, lambda: deadline.expired, trace)


def allow_idle(planner: Any, value: bool) -> None:
    """Let a step hold no action (``idle_ok``, actions.lp): a horizon then holds every shorter plan too."""
    planner.ctl.assign_external(Function("idle_ok", []), value)
