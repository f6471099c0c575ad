"""Task families for the studies and benchmarks: the shallow tasks of
:func:`seeplan.world.random_instances.scale_instance` (one to four objects
moved), and deep ones a lab gives a robot:

* ``towers``: a tower of 3-6 objects at one free cell (16 objects, 8x6);
* ``two-towers``: two towers, 3+3 and 4+4 (20 objects, 8x6);
* ``crowded``: a tower of 3 on a crowded grid (12 objects on 5x3, 3 free cells);
* ``rearrange``: k objects, each to the cell another object holds now
  (``at`` goals; k = 4 among 12 on 6x4, 6 among 16 and 8 among 20 on 8x6).
  Some of those others are movers themselves: a cycle of them needs one
  more move than its objects.

Objects start on distinct random cells (no stacks), of random shapes and
orientations.  A tower goal is ``below: [cell, a], [a, b], [b, c], ...``,
bottom first, and its order always has orientations under which every
object stands on the one below it *under the relation in use*, so a
``no_plan`` is the planner's finding, not the generator's.  Every instance
is a pure function of its family, variant and seed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from seeplan.world.catalogue import Catalogue, packaged_catalogue
from seeplan.world.checks import carry_checks
from seeplan.world.geometry import Thresholds, stable
from seeplan.world.grid import Grid
from seeplan.world.lower_bound import lower_bound
from seeplan.world.random_instances import scale_instance, scatter
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.stability import RULE, StabilityRelation
from seeplan.world.state import State
from seeplan.world.task import Goal, Instance, Problem

SLACK = 4  # max_steps of a deep task: its lower bound plus this


@dataclass(frozen=True)
class Variant:
    """One size of one family: ``param`` is the towers' heights (towers) or k (rearrange)."""

    family: str
    rows: int
    cols: int
    objects: int
    param: tuple[int, ...] = ()

    @property
    def label(self) -> str:
        what = {"rearrange": f"k{self.param[0]}" if self.param else "",
                "shallow": ""}.get(self.family, "h" + "+".join(map(str, self.param)))
        return "-".join(x for x in (self.family, what, f"{self.rows}x{self.cols}", f"n{self.objects}") if x)

    @property
    def grid(self) -> Grid:
        return Grid(self.rows, self.cols)

    @property
    def deep(self) -> bool:
        return self.family != "shallow"


DEEP: dict[str, tuple[Variant, ...]] = {
    "towers": tuple(Variant("towers", 8, 6, 16, (h,)) for h in (3, 4, 5, 6)),
    "two-towers": (Variant("two-towers", 8, 6, 20, (3, 3)), Variant("two-towers", 8, 6, 20, (4, 4))),
    "crowded": (Variant("crowded", 5, 3, 12, (3,)),),
    "rearrange": (Variant("rearrange", 6, 4, 12, (4,)), Variant("rearrange", 8, 6, 16, (6,)),
                  Variant("rearrange", 8, 6, 20, (8,))),
}
FAMILIES = ("shallow", *DEEP)


class FamilyError(ValueError):
    """An unknown family, or a variant the generator cannot fill; ``str()`` is one line."""


def family_names(text: str) -> tuple[str, ...]:
    """``shallow,towers`` -> its families, each once, in :data:`FAMILIES` order; ``all`` or
    ``deep`` name several.  FamilyError names an unknown one."""
    asked = [t.strip() for t in text.split(",")]
    if not text.strip() or any(not t for t in asked):
        raise FamilyError(f"--tasks: {text!r}: name families of {', '.join(FAMILIES)} (or all, deep)")
    chosen: set[str] = set()
    for t in asked:
        if t == "all":
            chosen |= set(FAMILIES)
        elif t == "deep":
            chosen |= set(DEEP)
        elif t in FAMILIES:
            chosen.add(t)
        else:
            raise FamilyError(f"--tasks: unknown family {t!r}: choose of {', '.join(FAMILIES)} (or all, deep)")
    return tuple(f for f in FAMILIES if f in chosen)


def carries_one_more(chain: Sequence[tuple[str, Orientation]], shapes: dict[str, Shape], th: Thresholds) -> bool:
    """Whether the tower ``chain`` (bottom first) takes one more object on top (its carry checks pass)."""
    if not th.stability.has_loads:
        return True
    names = [o for o, _ in chain]
    s = State.of({o: names[i - 1] if i else "base" for i, o in enumerate(names)}, dict(chain))
    return not any(c.fails(shapes.__getitem__, th) for c in carry_checks(s, names[-1]))


def standing_order(objects: Sequence[str], shapes: dict[str, Shape], th: Thresholds,
                   rng: np.random.Generator) -> list[tuple[str, Orientation]] | None:
    """A random order of ``objects``, bottom first, with orientations under which each
    stands on the one below it (by :func:`seeplan.world.geometry.stable`) and, under a
    relation that judges whole towers, every object bears the ones above it; or None."""

    def extend(chain: list[tuple[str, Orientation]], rest: list[str]) -> list[tuple[str, Orientation]] | None:
        if not rest:
            return chain
        for i in rng.permutation(len(rest)):
            o = rest[int(i)]
            for j in rng.permutation(3):
                r = list(Orientation)[int(j)]
                if chain and not (stable(shapes[o], r, shapes[chain[-1][0]], chain[-1][1], th)
                                  and carries_one_more(chain, shapes, th)):
                    continue
                found = extend([*chain, (o, r)], [x for x in rest if x != o])
                if found:
                    return found
        return None

    return extend([], list(objects))


def _towers(rng: np.random.Generator, p: Problem, shapes: dict[str, Shape],
            heights: tuple[int, ...]) -> Goal | None:
    """Towers of ``heights`` on distinct free cells, of distinct objects, each in a standing order."""
    free = [c.name for c in p.grid.cells if p.init.on(c.name) is None]
    if len(free) < len(heights) or sum(heights) > len(p.objects):
        return None
    cells = [free[int(i)] for i in rng.permutation(len(free))[: len(heights)]]
    pool = [str(o) for o in rng.permutation(list(p.objects))]
    below: list[tuple[str, str]] = []
    for cell, h in zip(cells, heights, strict=True):
        for _ in range(50):  # a set of h objects with a standing order (most sets have one)
            pick = [pool[int(i)] for i in rng.permutation(len(pool))[:h]]
            order = standing_order(pick, shapes, p.thresholds, rng)
            if order:
                break
        else:
            return None
        chain = [o for o, _ in order]
        pool = [o for o in pool if o not in chain]
        below += [(cell, chain[0]), *zip(chain, chain[1:], strict=False)]
    return Goal(below=tuple(below))


def _rearrange(rng: np.random.Generator, p: Problem, k: int) -> Goal | None:
    """``k`` objects, each to the cell another object holds now (each cell once)."""
    objs = list(p.objects)
    if k >= len(objs):
        return None
    movers = [objs[int(i)] for i in rng.permutation(len(objs))[:k]]
    for _ in range(100):
        holders = [objs[int(i)] for i in rng.permutation(len(objs))[:k]]
        if all(m != h for m, h in zip(movers, holders, strict=True)):
            return Goal(at=tuple(sorted((m, p.init.is_at[h]) for m, h in zip(movers, holders, strict=True))))
    return None


def deep_instance(variant: Variant, seed: int, catalogue: Catalogue | None = None,
                  stability: StabilityRelation = RULE) -> Instance:
    """One seeded instance of a deep ``variant`` (FamilyError when 100 draws fill none)."""
    cat = catalogue or packaged_catalogue()
    for attempt in range(100):
        rng = np.random.default_rng([seed, attempt])
        at, ori, shapes = scatter(rng, variant.grid, variant.objects, cat)
        p = Problem(f"{variant.label}-s{seed}", variant.grid, State.of(at, ori), Goal(), 0,
                    Thresholds(stability=stability), cat)
        goal = _rearrange(rng, p, variant.param[0]) if variant.family == "rearrange" else \
            _towers(rng, p, shapes, variant.param)
        if goal is None or goal.holds(p.init):
            continue
        p = Problem(p.name, p.grid, p.init, goal, 0, p.thresholds, cat)
        return Instance(Problem(p.name, p.grid, p.init, goal, lower_bound(p) + SLACK, p.thresholds, cat), shapes)
    raise FamilyError(f"{variant.label}: no instance in 100 draws (seed {seed}); too few objects or cells?")


def family_instance(variant: Variant, seed: int, catalogue: Catalogue | None = None,
                    stability: StabilityRelation = RULE, max_steps: int = 10) -> Instance:
    """An instance of any variant: a shallow one is :func:`scale_instance`."""
    if variant.deep:
        return deep_instance(variant, seed, catalogue, stability)
    return scale_instance(seed, variant.objects, variant.grid, max_steps=max_steps, catalogue=catalogue,
                          stability=stability)
