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
4. an object that moves and whose goal place holds at the start (an ``at``
   goal, or a ``below(L,O)`` goal with ``L`` under ``O`` already): twice.  No
   move goes where the object stands; and when ``O`` first moves it is the
   clear top of its column, so nothing above ``L`` is clear for it: it must
   leave ``L``'s column and come back.

And one move more for each cycle of ``at`` goals (:func:`at_cycles`):
objects x1, ..., xk, each to go directly where the next one stands now (xk
where x1 stands).  Take the one whose last move comes first, xi: the place
it goes to must be free then, so x(i+1) has left it before; but x(i+1)'s
own last move comes later.  So x(i+1) moves twice, one move more than rule 1
counts for it; the cycles share no object, so their extra moves add up.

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
    stays |= {o for loc, o in goal.below if init.is_below(loc, o)}
    return {o: 2 if o in stays else 1 for o in sorted(must)}


def at_cycles(p: Problem) -> list[tuple[str, ...]]:
    """The cycles of ``at`` goals (see the module), each from its smallest object: x goes directly
    where the next one stands at the start, none of them already where its goal wants it."""
    init = p.init
    nxt = {x: y for x, loc in p.goal.at if init.is_at[x] != loc and (y := init.on(loc)) is not None and y != x}
    cycles, seen = [], set()
    for start in sorted(nxt):
        path, x = [], start
        while x in nxt and x not in seen and x not in path:
            path.append(x)
            x = nxt[x]
        seen |= set(path)
        if x in path:  # closed a cycle: from x back to x
            cyc = path[path.index(x):]
            k = cyc.index(min(cyc))
            cycles.append(tuple(cyc[k:] + cyc[:k]))
    return cycles


def lower_bound(p: Problem) -> int:
    """No plan of ``p`` is shorter than this (admissible: tested against breadth-first search)."""
    return sum(least_moves(p).values()) + len(at_cycles(p))
