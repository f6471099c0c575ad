"""An admissible lower bound on the length of any plan: the moves that every
plan must make, read off the initial state and the goal (and, for rules 5 to 7
only, what is already known of the checks: no new perception query).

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
5. (given what is known of the reach checks: only for plans that
   respect them) an object ``B`` known to block a reach as it stands at the
   start, in the cell in front of a cell that some move must reach while
   ``B`` would still stand there unmoved: ``B`` moves.  Such cells are an
   object's table cell at the start, when the object moves (its first move
   picks it there), and the cell of a goal place that does not hold at the
   start on a cell (not on an object, which a plan may move elsewhere first):
   the object's last move reaches it.  Either move needs ``B`` gone or turned
   before it (``seeplan.world.checks``: every object of the front cell's
   column is a blocker of the move).

6. (given what is known of the checks: only for plans that respect them) a
   goal ``below(L,O)`` on a cell ``L`` whose column at the start is not empty,
   with top ``T``, when ``O`` is not in it yet, and the column as it stands is
   known not to bear ``O`` and the goal's objects above ``O`` (a carry check of
   one of its objects fails with that load or more; they all end above ``T``
   unless ``T`` moves): ``T`` moves.

7. (given what is known of the checks, under a relation that judges whole towers and a measured
   reach: only for plans that respect them) an object ``B`` standing at the start in a cell
   beside a goal cell ``C`` (on a side the reach relation keeps), and an object ``X`` that moves
   and whose goals put it on ``C`` (its goal cell, rule 5) under ``k >= 1`` goal objects: if
   ``B`` never moved, ``X``'s last move would reach ``C`` holding ``X`` in an orientation ``B``
   is not known to block, and ``X`` keeps it to the end; the last of the ``k`` to be placed
   then loads ``X`` with ``k`` parts or more, on its support for good (an object other than
   ``B``, or, unless its goals put it on an object, the table).  When every such carry check is
   known to fail, ``B`` moves.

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

from collections.abc import Callable

from seeplan.world.checks import Basis, Blocks, CarryCheck, Check, StackCheck, on_side
from seeplan.world.reach import near_cell
from seeplan.world.shapes import Orientation
from seeplan.world.stability import MAX_LOAD
from seeplan.world.task import Problem

Known = Callable[[Basis], bool]  # True: the check basis is known to fail (an object blocks a reach, a stack falls)


def least_moves(p: Problem, known: Known | None = None) -> dict[str, int]:
    """Each object that every plan moves, and how many times at least (``known``: rules 5 to 7 too)."""
    init, goal = p.init, p.goal
    must = {o for loc, o in goal.below if not init.is_below(loc, o)}
    must |= {o for o, loc in goal.at if init.is_at[o] != loc}
    must |= {o for o, r in goal.orientation if init.ori_is[o] != r}
    must |= {y for x, loc in goal.at if (y := init.on(loc)) is not None and y != x}
    changed = True
    # rule 3: the objects above a moving one; 5: the blockers of a reach that must be made; 6: weak goal columns' tops;
    # 7: the blockers that leave a goal tower's part no way to bear the parts above it
    while changed:
        more = {y for x in must if (y := init.on(x)) is not None}
        if known is not None:
            more |= _blockers_in_the_way(p, must, known) | _overloaded_tops(p, known)
            more |= _blockers_of_goal_loads(p, must, known)
        changed = not more <= must
        must |= more
    stays = {o for o, loc in goal.at if init.is_at[o] == loc}
    stays |= {o for loc, o in goal.below if init.is_below(loc, o)}
    return {o: 2 if o in stays else 1 for o in sorted(must)}


def _blockers_in_the_way(p: Problem, must: set[str], known: Known) -> set[str]:
    """Rule 5: the objects known to block, as they stand at the start, a reach that some move
    must make before they move (see the module).  Under a measured reach relation the part in
    the hand decides too: the mover as it lies at its first pick; at its last move, every
    orientation its goal allows."""
    init, grid, sides, levels = p.init, p.grid, p.check_model.reach, p.check_model.levels
    reached: set[tuple[str, str, tuple[Orientation, ...]]] = {(init.table_cell(o), o, (init.ori_is[o],))
                                                              for o in must}  # each moving object's first pick
    places = [(loc, o) for loc, o in p.goal.below if not init.is_below(loc, o)]
    places += [(loc, o) for o, loc in p.goal.at if init.is_at[o] != loc]
    reached |= {(loc, o, _laid(p, o)) for loc, o in places if grid.cell(loc) is not None}  # the last move of o
    out = set()
    for cell, mover, held in reached:
        for side in sides or (None,):
            near = near_cell(grid, cell, side)
            if near is None:
                continue
            for b in init.objects:
                if b == mover or init.table_cell(b) != near or (side and not on_side(init, b, side, levels)):
                    continue
                r_b = init.ori_is[b]
                if known(Blocks(b, r_b)) if side is None else all(known(Blocks(b, r_b, mover, r, side)) for r in held):
                    out.add(b)
    return out


def _laid(p: Problem, o: str) -> tuple[Orientation, ...]:
    """The orientations ``o`` may end in: its goal's, or any."""
    ends = dict(p.goal.orientation)
    return (ends[o],) if o in ends else tuple(Orientation)


def _blockers_of_goal_loads(p: Problem, must: set[str], known: Known) -> set[str]:
    """Rule 7: the objects beside a goal cell that, unmoved, would leave a goal object of that
    cell's tower no orientation in which it can bear the goal's parts above it (see the module)."""
    if not p.stability.has_loads or p.check_model.reach is None:
        return set()  # the rule's reach blocks whatever the part: rule 5 counts such a blocker
    init, grid = p.init, p.grid
    cells, above = _goal_cells(p), _goal_above(p)
    on_object = {o for loc, o in p.goal.below if grid.cell(loc) is None} | {o for o, loc in p.goal.at
                                                                            if grid.cell(loc) is None}
    out: set[str] = set()
    for x in sorted(must):
        k = len(above.get(x, ()))
        if k == 0 or x not in cells:
            continue
        for b in init.objects:
            sides = [s for s in p.check_model.reach if near_cell(grid, cells[x], s) == init.table_cell(b)
                     and on_side(init, b, s, p.check_model.levels)]  # unmoved, b keeps its level
            if b == x or b in out or not sides:
                continue
            held = [r for r in _laid(p, x) if not any(known(Blocks(b, init.ori_is[b], x, r, s)) for s in sides)]
            supports: list[tuple[str | None, Orientation | None]] = [
                (y, r_y) for y in init.objects if y not in (x, b) for r_y in Orientation]
            supports += [] if x in on_object else [(None, None)]
            if all(known(CarryCheck(x, r, y, r_y, n)) for r in held for y, r_y in supports
                   for n in range(min(k, MAX_LOAD), MAX_LOAD + 1)):
                out.add(b)
    return out


def _goal_cells(p: Problem) -> dict[str, str]:
    """Each object whose goals put it on a cell, directly or through other objects (``below`` or
    ``at`` goals), with that cell: from its last move on, its column is that cell's (nothing
    under it moves while it lies there)."""
    parent = {o: loc for loc, o in p.goal.below} | {o: loc for o, loc in p.goal.at}
    out: dict[str, str] = {}
    for o in sorted(parent):
        chain, x = [], o
        while x in parent and x not in out and x not in chain:
            chain.append(x)
            x = parent[x]
        cell = out.get(x, x if p.grid.cell(x) is not None else None)
        if cell is not None:
            out.update(dict.fromkeys(chain, cell))
    return out


def in_the_way(p: Problem) -> frozenset[str]:
    """The objects that rule 5 counts if they block a reach as they stand: an answer on any of
    them may raise the bound."""
    return frozenset(_blockers_in_the_way(p, set(least_moves(p)), lambda b: True))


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


def _top(p: Problem, cell: str) -> str | None:
    """The clear top of ``cell``'s column at the start (None: the cell is empty)."""
    x = p.init.on(cell)
    while x is not None and (y := p.init.on(x)) is not None:
        x = y
    return x


def _overloaded_tops(p: Problem, known: Known) -> set[str]:
    """Rule 6: the tops of goal columns known not to bear the goal's objects to end above them."""
    above, out = _goal_above(p), set()
    for loc, o in p.goal.below:
        top = _top(p, loc)
        if (p.stability.has_loads and p.grid.cell(loc) is not None and top is not None
                and not p.init.is_below(loc, o) and _overloaded(p, loc, 1 + len(above.get(o, ())), known)):
            out.add(top)
    return out


def _overloaded(p: Problem, cell: str, more: int, known: Known) -> bool:
    """Some object of ``cell``'s column, as it stands, is known not to bear what is above it
    now and ``more`` objects on top (with any load from there up: the carry checks)."""
    init = p.init
    column = [o for o in init.objects if init.table_cell(o) == cell]
    for x in column:
        support = init.is_at[x] if init.is_at[x] in init.is_at else None
        r_support = init.ori_is[support] if support is not None else None
        load = sum(init.is_below(x, y) for y in column) + more
        if all(known(CarryCheck(x, init.ori_is[x], support, r_support, k))
               for k in range(min(load, MAX_LOAD), MAX_LOAD + 1)):
            return True
    return False


def _goal_above(p: Problem) -> dict[str, set[str]]:
    """Each object's objects that ``below`` goals put above it, directly or through one another."""
    over: dict[str, set[str]] = {}
    for loc, o in p.goal.below:
        over.setdefault(loc, set()).add(o)
    changed = True
    while changed:
        changed = False
        for x in list(over):
            more = set().union(*(over.get(y, set()) for y in over[x])) - over[x]
            if more:
                over[x] |= more
                changed = True
    return over


def lower_bound(p: Problem, known: Known | None = None) -> int:
    """No plan of ``p`` is shorter than this (admissible: tested against breadth-first search);
    ``known`` (what is known of the checks, rules 5 to 7): no plan that respects them."""
    return sum(least_moves(p, known).values()) + len(at_cycles(p))


def unreachable_goals(p: Problem, decide: Callable[[Check], bool | None]) -> list[Check]:
    """For each goal object that no plan can load as the goal needs under what is known
    (``decide``: True, the check is known to fail), one check that makes it so (its object's
    shape is the reason).  Any: the problem has no plan, however long.

    Goals ``below`` hold through stacks, so the goal's objects above ``X`` (those the ``below``
    goals put over it, directly or through one another) end in ``X``'s column.  When nothing is
    on ``X`` at the start, some move puts a part directly onto ``X``, in the orientation ``X``
    keeps from then on (nothing moves from under a part): ``X`` cannot take one when every stack
    check of every other object, in any orientation, onto ``X``, in every orientation the goal
    leaves it, is known to fail (a standing bolt offers no top; the check returned names the
    goal's part above and ``X``, whose shape is the reason).  When the relation judges whole
    towers, ``k`` such objects: the last of them to be placed, when its goal does not hold at
    the start, is placed onto that column, so ``X`` then bears ``k`` parts or more (nothing under
    it can change later).  ``X`` cannot, when every carry check of it is known to fail with any
    load from ``k`` up, in every orientation the goal leaves it, on the table or on any object in
    any orientation."""
    init, oris = p.init, dict(p.goal.orientation)
    over = _goal_above(p)  # each goal object's goal objects above it
    out: list[Check] = []
    for x, above in sorted(over.items()):
        if x not in init.is_at or all(init.is_below(x, o) for o in above):
            continue
        r_x = (oris[x],) if x in oris else tuple(Orientation)
        if p.stability.has_loads:
            loads = range(min(len(above), MAX_LOAD), MAX_LOAD + 1)
            supports = [(None, None)] + [(y, r) for y in p.objects if y != x for r in Orientation]
            if all(decide(CarryCheck(x, r, y, ry, k)) is True for r in r_x for k in loads for y, ry in supports):
                out.append(CarryCheck(x, r_x[0], None, None, loads[0]))
                continue
        if x not in init.is_at.values():  # nothing on it: a part is put directly onto it
            onto = [StackCheck(u, r_u, x, r) for u in sorted(p.objects) if u != x for r_u in Orientation for r in r_x]
            if onto and all(decide(c) is True for c in onto):
                out.append(next((c for c in onto if c.upper in above), onto[0]))
    return out
