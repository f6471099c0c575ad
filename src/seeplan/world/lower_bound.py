"""An admissible lower bound on the length of any plan: the moves that every
plan must make, read off the initial state and the goal alone (no shapes,
so it costs no perception query).

Each rule says an object moves at least once (or twice) in *every* plan:

1. a goal condition on ``O`` that does not hold at the start (``below(L,O)``,
   ``at(O,L)``, ``orientation(O,R)``): ``O`` moves.  (If ``O`` never moved,
   nothing under it could move either -- a move needs nothing on the moved
   object -- so its stack and orientation would stay as they are.)
2. an ``at(X,L)`` goal with another object ``Y`` directly at ``L`` at the
   start: ``Y`` moves (two objects are never directly at one location).
3. everything above an object that moves, moves (it must leave first).
4. an object that moves and must end where it started (an ``at`` goal that
   holds at the start): twice, since no move goes where the object stands.

The bound is the sum; every plan has at least as many moves.  The planner
starts its search at this horizon and requires these moves of every plan
(``levers.lp``, lever 4); the test suite checks the bound against
breadth-first search.
"""

from __future__ import annotations

from seeplan.world.task import Problem


def least_moves(p: Problem) -> dict[str, int]:
    """Each object that every plan moves, and how many times at least."""
    init, goal = p.init, p.goal
    must = {o for loc, o in goal.below if not init.is_below(loc, o)}
    must |= {o for o, loc in goal.at if init.is_at[o] != loc}
    must |= {o for o, r in goal.orientation if init.ori_is[o] != r}
    must |= {y for x, loc in goal.at if (y := init.on(loc)) is not None and y != x}
    changed = True
    while changed:  # rule 3: the objects above a moving one
        above = {y for x in must if (y := init.on(x)) is not None}
        changed = not above <= must
        must |= above
    stays = {o for o, loc in goal.at if init.is_at[o] == loc}
    return {o: 2 if o in stays else 1 for o in sorted(must)}


def lower_bound(p: Problem) -> int:
    """No plan of ``p`` is shorter than this (admissible: tested against breadth-first search)."""
    return sum(least_moves(p).values())
