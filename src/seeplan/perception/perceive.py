"""The bottom-up pipeline: one frame to named objects with cells and orientations."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from seeplan.perception.associate import TaskSpec, name_objects, named_near, stack_questions
from seeplan.perception.cloud import Cloud, PerceptionError
from seeplan.perception.columns import HEIGHT_TOL_M, cut_columns
from seeplan.perception.localize import (
    FLOATING,
    MIN_POINTS,
    Blob,
    FrameEdges,
    describe,
    partial_reason,
    place_on_grid,
)
from seeplan.perception.segment import Support, cluster, find_support
from seeplan.world.catalogue import Catalogue
from seeplan.world.grid import Grid
from seeplan.world.loader import UNKNOWN_SHAPE, InstanceSpec, instance_from_spec
from seeplan.world.shapes import Orientation
from seeplan.world.task import Problem


@dataclass
class Perception:
    cloud: Cloud
    support: Support
    objects: list[Blob]
    partial: list[tuple[Blob, str]]
    ambiguous: list[str] = field(default_factory=list)
    time_s: float = 0.0

    def object(self, name: str) -> Blob:
        for b in self.objects:
            if b.name == name:
                return b
        raise KeyError(name)

    def to_json(self) -> dict:
        pl = self.support.plane
        r = lambda v, n=4: [round(float(x), n) for x in v]  # noqa: E731
        return {
            "calibrated": self.cloud.calibrated,
            "frame": "table" if self.cloud.calibrated else "support",
            "plane": {"normal": r(pl.normal, 5), "d": round(pl.d, 5), "inliers": pl.inliers},
            "objects": [
                {
                    "name": b.name,
                    **({"cell": b.cell} if b.cell is not None else {}),
                    "orientation": b.orientation.value,
                    "centroid": r(b.centroid),
                    "height": round(b.height, 4),
                    "extents": r(b.extents),
                    "axis": r(b.axis, 3),
                    "color": r(b.color, 3),
                    "points": b.points,
                    **({"notes": b.notes} if b.notes else {}),
                }
                for b in self.objects
            ],
            "partial": [
                {"centroid": r(b.centroid), "points": b.points, "reason": why} for b, why in self.partial
            ],
            "ambiguous": self.ambiguous,
            "time_s": round(self.time_s, 4),
        }


def _ambiguities(objects: list[Blob]) -> list[str]:
    msgs = []
    by_cell: dict[str, list[Blob]] = {}
    for b in objects:
        if b.cell and b.cell != "off_grid" and b.rests_on is None:
            by_cell.setdefault(b.cell, []).append(b)
        msgs += [f"{b.name}: {n}" for n in b.notes]
    for cell, bs in sorted(by_cell.items()):
        if len(bs) > 1:
            names = ", ".join(b.name for b in bs)
            msgs.append(f"{cell}: {len(bs)} objects in one cell ({names}); stacks are not supported yet")
    return msgs


def perceive(cloud: Cloud, task: TaskSpec | None = None, catalogue: Catalogue | None = None) -> Perception:
    """Segment, localize and name the objects of one frame.  With ``catalogue`` (the first look of
    a scene on a grid): blobs no one part explains are cut (:mod:`seeplan.perception.columns`)."""
    start = time.perf_counter()
    support = find_support(cloud)
    edges = FrameEdges.of(cloud.valid().reshape(cloud.image_shape)) if cloud.organized else None
    objects, partial, faint = [], [], []
    for idx in cluster(support):
        if len(idx) < MIN_POINTS:
            faint.append(idx)
            continue
        blob = describe(idx, support, cloud.rgb)
        why = partial_reason(blob, support, edges)
        if why:
            partial.append((blob, why))
            continue
        if cloud.grid is not None:
            place_on_grid(blob, support, cloud.grid)
        objects.append(blob)
    if cloud.grid is not None:
        faint_parts, faint_tops = _faint_parts(faint, objects + [b for b, _ in partial], support, cloud, edges)
        objects += faint_parts
        partial += [(b, FLOATING) for b in faint_tops]
    if task is not None and task.objects and cloud.grid is None:
        raise PerceptionError(f"{cloud.source}: task objects need a calibrated scene with a grid")
    cut: list[str] = []
    if catalogue is not None and cloud.grid is not None:  # the first look: columns and parts end to end
        feet = _hidden_feet(partial, objects, support, cloud.grid, catalogue)
        objects += feet
        partial = [(b, why) for b, why in partial if all(b is not f for f in feet)]
        objects, cut = cut_columns(objects, support, cloud.rgb, cloud.grid, catalogue, named_near(task))
    name_objects(objects, task, cloud.grid)
    named = set(task.objects) if task is not None else set()
    objects.sort(key=lambda b: (b.name not in named, len(b.name), b.name))  # the task's objects first
    result = Perception(cloud, support, objects, partial)
    result.ambiguous = cut + stack_questions(task) + _ambiguities(objects)
    result.time_s = time.perf_counter() - start
    return result


FAINT_POINTS = 20  # a cell's small clusters together: a part seen by few points (a far, flat nut)


def _faint_parts(faint: list, seen: list[Blob], support: Support, cloud: Cloud,
                 edges) -> tuple[list[Blob], list[Blob]]:
    """Parts seen by few points: the clusters too small to be a part alone, taken together per
    cell of the grid that no part occupies, when they add up to ``FAINT_POINTS`` (a flat nut at
    the far edge of an 8x6 grid shows 20-50 points, sometimes in two clusters).  Also those that
    seem to float (a lying tube there may show only its top)."""
    assert cloud.grid is not None
    by_cell: dict[str, list] = {}
    for idx in faint:
        b = describe(idx, support, cloud.rgb)
        place_on_grid(b, support, cloud.grid)
        if b.cell != "off_grid":
            by_cell.setdefault(str(b.cell), []).append(idx)
    taken = {b.cell for b in seen}
    parts: list[Blob] = []
    tops: list[Blob] = []
    for cell, pieces in sorted(by_cell.items()):
        idx = np.concatenate(pieces)
        if cell in taken or len(idx) < FAINT_POINTS:
            continue
        blob = describe(idx, support, cloud.rgb)
        why = partial_reason(blob, support, edges)
        if why in (None, FLOATING):
            place_on_grid(blob, support, cloud.grid)
            (tops if why else parts).append(blob)
    return parts, tops


def _hidden_feet(partial: list[tuple[Blob, str]], seen: list[Blob], support: Support, grid: Grid,
                 catalogue: Catalogue) -> list[Blob]:
    """Clusters that seem to float but are a part on the table with its foot hidden (behind a part
    in front, from the camera; or far off, only its top seen): the only such cluster in a cell no
    part occupies, its top as high as a part of the catalogue stands or lies on the table."""
    heights = [s.height(r) / 1000 for s in catalogue.shapes.values() for r in Orientation]
    by_cell: dict[str, list[Blob]] = {}
    for b, why in partial:
        if why == FLOATING:
            place_on_grid(b, support, grid)
            by_cell.setdefault(str(b.cell), []).append(b)
    taken = {b.cell for b in seen}
    return [bs[0] for cell, bs in sorted(by_cell.items()) if cell not in taken and cell != "off_grid"
            and len(bs) == 1 and min(abs(bs[0].height - h) for h in heights) < HEIGHT_TOL_M]


def to_problem(p: Perception, task: TaskSpec, source: str = "<perceived>",
               catalogue: Catalogue | None = None) -> Problem:
    """The perceived initial state as a planning problem of ``catalogue``'s
    shapes (default: the packaged ones), shapes unknown."""
    if p.cloud.grid is None:
        raise PerceptionError(f"{p.cloud.source}: an instance needs a calibrated scene with a grid")
    if p.ambiguous:
        raise PerceptionError(f"{p.cloud.source}: ambiguous scene: {p.ambiguous[0]}")
    off = [b.name for b in p.objects if b.cell == "off_grid"]
    if off:
        raise PerceptionError(f"{p.cloud.source}: off the grid: {', '.join(off)}")
    spec = InstanceSpec(
        name=task.name,
        grid={"rows": p.cloud.grid.rows, "cols": p.cloud.grid.cols, "pitch": p.cloud.grid.pitch},  # type: ignore[arg-type]
        objects={
            b.name: {"shape": UNKNOWN_SHAPE, "at": b.rests_on.name if b.rests_on is not None else b.cell,  # type: ignore[misc]
                     "orientation": b.orientation}
            for b in p.objects
        },
        goal=task.goal,
        max_steps=task.max_steps,
    )
    return instance_from_spec(spec, source, catalogue).problem
