"""Brute-force breadth-first search over the validator's simulator: the
reference the planner's shortest lengths are compared with."""

from __future__ import annotations

from collections.abc import Mapping

from seeplan.planning.validate import successors
from seeplan.world.shapes import Shape
from seeplan.world.task import Problem


def bfs_shortest_length(p: Problem, shapes: Mapping[str, Shape] | None) -> int | None:
    """The length of a shortest plan within ``p.max_steps`` (feasible under
    ``shapes``; None: ignoring the checks), or None."""
    frontier = [p.init]
    seen = {p.init}
    for depth in range(p.max_steps + 1):
        if any(p.goal.holds(s) for s in frontier):
            return depth
        nxt = []
        for s in frontier:
            for _, s2 in successors(p, s, shapes):
                if s2 not in seen:
                    seen.add(s2)
                    nxt.append(s2)
        frontier = nxt
    return None



def bfs_shortest_plans(p: Problem, shapes: Mapping[str, Shape] | None, limit: int = 20_000) -> tuple[int | None, set]:
    """The length of a shortest plan within ``p.max_steps`` (feasible under
    ``shapes``; None: ignoring the checks) and every plan of that length (a
    set of move tuples; more than ``limit``: ValueError): iterative deepening
    over the validator's simulator, pruned by the admissible lower bound and
    by the states that reach no goal in the steps left."""
    from dataclasses import replace

    from seeplan.world.lower_bound import lower_bound

    def walk(s, moves: tuple, length: int, plans: set, dead: set) -> bool:
        left = length - len(moves)
        if left == 0:
            if not p.goal.holds(s):
                return False
            plans.add(moves)
            if len(plans) > limit:
                raise ValueError(f"{p.name}: more than {limit} shortest plans")
            return True
        if (s, left) in dead or lower_bound(replace(p, init=s)) > left:
            return False
        found = False
        for m, s2 in successors(p, s, shapes):
            found |= walk(s2, (*moves, m), length, plans, dead)
        if not found:
            dead.add((s, left))
        return found

    for length in range(p.max_steps + 1):
        plans: set = set()
        if walk(p.init, (), length, plans, set()):
            return length, plans
    return None, set()
