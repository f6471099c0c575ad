"""Seeded random instances for scene tests, benchmarks and experiments.

Objects stand on distinct cells (no stacks).  An object lying along x keeps
the cells in front of and behind it free, one lying along y the cells beside
it, so that neighbours never touch.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from seeplan.world.catalogue import Catalogue, packaged_catalogue
from seeplan.world.geometry import Thresholds
from seeplan.world.grid import Cell, Grid
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.stability import RULE, StabilityRelation
from seeplan.world.state import State
from seeplan.world.task import Goal, Instance, Problem
from seeplan.world.transitions import successors

Allowed = Callable[[Shape, Orientation], bool]


def everything(shape: Shape, r: Orientation) -> bool:
    return True


def _blocked_by(c: Cell, r: Orientation) -> list[Cell]:
    if r is Orientation.HORIZ_X:
        return [Cell(c.x - 1, c.y), Cell(c.x + 1, c.y)]
    if r is Orientation.HORIZ_Y:
        return [Cell(c.x, c.y - 1), Cell(c.x, c.y + 1)]
    return []


def random_instance(
    seed: int,
    *,
    grid: Grid | None = None,
    n_objects: tuple[int, int] = (2, 5),
    allowed: Allowed = everything,
    objects: list[tuple[str, Orientation]] | None = None,
    catalogue: Catalogue | None = None,
) -> Instance:
    """A random initial state (goal: the first object at the grid's centre)
    of ``catalogue``'s shapes (default: the packaged ones).  ``objects``
    fixes the shapes and orientations, else they are drawn."""
    rng = np.random.default_rng(seed)
    grid = grid or Grid()
    cat = catalogue or packaged_catalogue()
    n = len(objects) if objects else int(rng.integers(n_objects[0], n_objects[1] + 1))
    pairs = [(s, r) for s in cat.names for r in Orientation if allowed(cat.shape(s), r)]
    at: dict[str, str] = {}
    ori: dict[str, Orientation] = {}
    shapes: dict[str, Shape] = {}
    used: dict[Cell, Orientation] = {}
    for i in range(n):
        for _ in range(100):
            c = grid.cells[int(rng.integers(len(grid.cells)))]
            s, r = objects[i] if objects else pairs[int(rng.integers(len(pairs)))]
            if c in used or any(b in used for b in _blocked_by(c, r)):
                continue
            if any(c in _blocked_by(u, ru) for u, ru in used.items()):
                continue
            used[c] = r
            o = f"o{i + 1}"
            at[o], ori[o], shapes[o] = c.name, r, cat.shape(s)
            break
    first = sorted(at)[0]  # (an object that found no free cell in 100 draws is left out)
    centre = Cell(grid.rows // 2, grid.cols // 2).name
    problem = Problem(
        name=f"random{seed}",
        grid=grid,
        init=State.of(at, ori),
        goal=Goal(below=((centre, first),)),
        max_steps=3,
        thresholds=Thresholds(),
        catalogue=cat,
    )
    return Instance(problem, shapes)


def covering_instances(n_scenes: int, per_scene: int = 4, seed: int = 0,
                       catalogue: Catalogue | None = None) -> list[Instance]:
    """Random scenes that together show every shape in every orientation
    (round-robin over the pairs, each scene's objects on free cells)."""
    cat = catalogue or packaged_catalogue()
    pairs = [(s, r) for s in cat.names for r in Orientation]
    out = []
    for k in range(n_scenes):
        objs = [pairs[(k * per_scene + j) % len(pairs)] for j in range(per_scene)]
        out.append(random_instance(seed + k, objects=objs, catalogue=cat))
    return out


def random_task_instance(seed: int, n_objects: tuple[int, int] = (3, 5), max_steps: int = 4,
                         catalogue: Catalogue | None = None) -> Instance:
    """A random layout (as :func:`random_instance`) with a random goal: one
    object placed at a random cell, or stacked on another, or two objects
    stacked on one cell.  For the strategy and bound benchmarks."""
    inst = random_instance(seed, n_objects=n_objects, catalogue=catalogue)
    p = inst.problem
    rng = np.random.default_rng(10_000 + seed)
    objs = list(p.objects)
    a, b = (str(x) for x in rng.choice(objs, size=2, replace=False))
    cell = p.grid.cells[int(rng.integers(len(p.grid.cells)))].name
    kind = int(rng.integers(3))
    if kind == 0:
        goal = Goal(below=((cell, a),))
    elif kind == 1:
        goal = Goal(below=((b, a),))
    else:
        goal = Goal(below=((cell, a), (cell, b)))
    return Instance(replace(p, name=f"task{seed}", goal=goal, max_steps=max_steps), inst.shapes)


def scatter(rng: np.random.Generator, grid: Grid, n_objects: int, cat: Catalogue
            ) -> tuple[dict[str, str], dict[str, Orientation], dict[str, Shape]]:
    """``n_objects`` objects ``o01``, ``o02``, ... on distinct random cells of
    ``grid`` (no stacks), each of a random shape and orientation."""
    if n_objects > len(grid.cells):
        raise ValueError(f"{n_objects} objects do not fit on {len(grid.cells)} cells")
    names = cat.names
    cells = [grid.cells[i] for i in rng.permutation(len(grid.cells))[:n_objects]]
    at, ori, shapes = {}, {}, {}
    for i, c in enumerate(cells):
        o = f"o{i + 1:02d}"
        at[o], ori[o] = c.name, list(Orientation)[int(rng.integers(3))]
        shapes[o] = cat.shape(names[int(rng.integers(len(names)))])
    return at, ori, shapes


def scale_instance(seed: int, n_objects: int, grid: Grid, *, walk: tuple[int, int] = (3, 8),
                   goals: tuple[int, int] = (1, 4), max_steps: int = 10,
                   catalogue: Catalogue | None = None, stability: StabilityRelation = RULE) -> Instance:
    """A scale-study instance: ``n_objects`` random shapes and orientations on
    distinct cells of ``grid``; a seeded random walk of feasible moves (under
    the true shapes) of ``walk`` steps; a goal of one to four of the moved
    objects as the walk left them, placed (``below: [cell, o]``) or stacked
    (``below: [p, o]``).  The walk is a feasible plan, so the shortest
    feasible length is at most its length."""
    if n_objects > len(grid.cells):
        raise ValueError(f"{n_objects} objects do not fit on {len(grid.cells)} cells")
    for attempt in range(TRIES):  # a layout whose walk reaches no goal that differs from the start: the next seed
        found = _scale_attempt(seed + 7919 * attempt, n_objects, grid, walk, goals, max_steps,
                               catalogue or packaged_catalogue(), stability)
        if found is not None:
            return found
    raise ValueError(f"no task of {n_objects} objects on a {grid.rows}x{grid.cols} grid in {TRIES} seeded layouts "
                     "(no move leads anywhere)")


TRIES = 50  # seeded layouts tried for a scale instance before giving up


def _scale_attempt(seed: int, n_objects: int, grid: Grid, walk: tuple[int, int], goals: tuple[int, int],
                   max_steps: int, cat: Catalogue, stability: StabilityRelation) -> Instance | None:
    rng = np.random.default_rng(seed)
    at, ori, shapes = scatter(rng, grid, n_objects, cat)
    name = f"scale-{grid.rows}x{grid.cols}-n{n_objects}-s{seed}"
    base = Problem(name, grid, State.of(at, ori), Goal(), max_steps, Thresholds(stability=stability), cat)
    s, moved = base.init, []
    for _ in range(int(rng.integers(walk[0], walk[1] + 1))):
        options = list(successors(base, s, shapes))
        if not options:
            break
        onto = [m for m in options if m[0].to in s.is_at] if rng.random() < 0.4 else []
        m, s = (onto or options)[int(rng.integers(len(onto or options)))]
        moved.append(m.obj)
    chosen = list(dict.fromkeys(reversed(moved)))[: int(rng.integers(goals[0], goals[1] + 1))]
    below = []
    for o in sorted(chosen):
        support = s.is_at[o]
        below.append((support, o) if support in s.is_at and rng.random() < 0.7 else (s.table_cell(o), o))
    goal = Goal(below=tuple(below))
    if not below or goal.holds(base.init):
        return None
    return Instance(replace(base, goal=goal), shapes)


def tower_instance(seed: int, height: int = 3, n_objects: tuple[int, int] = (3, 5), max_steps: int = 6,
                   catalogue: Catalogue | None = None, stability: StabilityRelation = RULE) -> Instance:
    """A random layout (as :func:`random_instance`) whose goal is a tower of
    ``height`` of its objects on one cell, bottom first: ``below: [cell, a]``,
    ``[a, b]``, ``[b, c]``, ... (for the physics study: stacks of three or more)."""
    inst = random_instance(seed, n_objects=(max(height, n_objects[0]), max(height, n_objects[1])),
                           catalogue=catalogue)
    p = inst.problem
    rng = np.random.default_rng(20_000 + seed)
    chain = [str(o) for o in rng.choice(list(p.objects), size=height, replace=False)]
    cell = p.grid.cells[int(rng.integers(len(p.grid.cells)))].name
    below = ((cell, chain[0]), *zip(chain, chain[1:], strict=False))
    problem = replace(p, name=f"tower{height}-{seed}", goal=Goal(below=below), max_steps=max_steps,
                      thresholds=Thresholds(stability=stability))
    return Instance(problem, inst.shapes)
