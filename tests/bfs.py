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
