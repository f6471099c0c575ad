"""A Rerun recording (``.rrd``) of one pass, for the Rerun viewer: the cloud,
the support plane and the grid, each cluster's points and box with its name,
cell and orientation, partial clusters greyed with their reason, each
perception query's answer, and the plan's moves on the ``step`` timeline.

Coordinates are those of perception: the table frame when the scene is
calibrated, else the support frame (z up from the support).  Needs the
``viewer`` extra (``rerun-sdk``).
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from seeplan.perception.localize import Blob
from seeplan.perception.perceive import Perception
from seeplan.world.task import Plan, Problem

MAX_POINTS = 150_000  # the cloud is thinned to this many points


@contextmanager
def open_recording(path: Path) -> Iterator[Any]:
    """A recording stream that writes to a temporary file beside ``path``, renamed to ``path``
    when the block ends; a block that fails or is interrupted leaves no partial recording."""
    try:
        import rerun as rr  # lazy: rerun-sdk is the optional viewer extra
    except ImportError:  # pragma: no cover
        raise RuntimeError("--rerun needs rerun-sdk: pip install 'seeplan[viewer]'") from None
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:12]}.tmp")
    rec = rr.RecordingStream("seeplan")
    rec.save(str(tmp))
    try:
        yield rec
        rec.flush()
        rec.disconnect()
        os.replace(tmp, path)
    except BaseException:
        try:
            rec.disconnect()
        finally:
            tmp.unlink(missing_ok=True)
        raise


def _box(rr, b: Blob, colour, label: str):
    angle = float(np.arctan2(b.axis[1], b.axis[0]))
    half = [b.extents[0] / 2, b.extents[1] / 2, b.height / 2]
    return rr.Boxes3D(centers=[[b.centroid[0], b.centroid[1], b.height / 2]], half_sizes=[half],
                      rotation_axis_angles=[rr.RotationAxisAngle(axis=[0, 0, 1], radians=angle)],
                      colors=[colour], labels=[label])


def _grid_lines(p: Perception) -> list[np.ndarray]:
    g = p.cloud.grid
    if g is None:
        return []
    lo, hi = -g.pitch / 2, (g.rows - 0.5) * g.pitch
    left = (g.cols - 0.5) * g.pitch
    lines = [np.array([[lo + i * g.pitch, -g.pitch / 2, 0], [lo + i * g.pitch, left, 0]]) for i in range(g.rows + 1)]
    lines += [np.array([[lo, -g.pitch / 2 + j * g.pitch, 0], [hi, -g.pitch / 2 + j * g.pitch, 0]])
              for j in range(g.cols + 1)]
    return lines


def log_perception(rec, p: Perception) -> None:
    import rerun as rr  # lazy: rerun-sdk is the optional viewer extra

    pts = p.support.points
    ok = np.all(np.isfinite(pts), axis=1)
    idx = np.flatnonzero(ok)
    if len(idx) > MAX_POINTS:
        idx = idx[:: int(np.ceil(len(idx) / MAX_POINTS))]
    rec.log("world/cloud", rr.Points3D(pts[idx], colors=np.nan_to_num(p.cloud.rgb[idx]), radii=0.0015),
            static=True)
    span = np.percentile(pts[ok][:, :2], [1, 99], axis=0) if ok.any() else np.zeros((2, 2))
    corners = [[span[0, 0], span[0, 1], 0], [span[1, 0], span[0, 1], 0], [span[1, 0], span[1, 1], 0],
               [span[0, 0], span[1, 1], 0], [span[0, 0], span[0, 1], 0]]
    rec.log("world/support", rr.LineStrips3D([corners], colors=[[120, 120, 255]], labels=["support plane"]),
            static=True)
    lines = _grid_lines(p)
    if lines:
        rec.log("world/grid", rr.LineStrips3D(lines, colors=[[200, 200, 200]]), static=True)
    for k, b in enumerate(p.objects):
        colour = [int(255 * c) for c in (0.9, 0.3 + 0.1 * (k % 5), 0.2 + 0.15 * (k % 4))]
        label = " ".join(s for s in (b.name, b.cell, b.orientation.value) if s)
        rec.log(f"world/objects/{b.name}", _box(rr, b, colour, label), static=True)
        rec.log(f"world/objects/{b.name}/points", rr.Points3D(pts[b.indices], colors=[colour], radii=0.002),
                static=True)
    for k, (b, why) in enumerate(p.partial):
        rec.log(f"world/partial/{k}", _box(rr, b, [128, 128, 128], f"partial: {why}"), static=True)


def log_query(rec, obj: str, shape: str, confidence: float, orientation: str | None) -> None:
    import rerun as rr  # lazy: rerun-sdk is the optional viewer extra

    text = f"query {obj}: {shape} ({confidence:.2f})" + (f", {orientation}" if orientation else "")
    rec.log("queries", rr.TextLog(text), static=False)
    rec.log(f"world/objects/{obj}/shape", rr.TextDocument(text), static=True)


def log_plan(rec, problem: Problem, plan: Plan, p: Perception) -> None:
    """The plan's moves on the ``step`` timeline, an arrow from each moved
    object to its destination cell."""
    import rerun as rr  # lazy: rerun-sdk is the optional viewer extra

    pitch = problem.grid.pitch
    where = {b.name: b.centroid[:2] for b in p.objects}
    state = problem.init
    for t, m in enumerate(plan.moves):
        rec.set_time("step", sequence=t + 1)
        start = where.get(m.obj, np.zeros(2))
        cell = problem.grid.cell(state.table_cell(m.to) if m.to in state.is_at else m.to)
        end = np.array([cell.x * pitch, cell.y * pitch]) if cell is not None else start
        rec.log("plan/move", rr.Arrows3D(origins=[[*start, 0.15]], vectors=[[*(end - start), 0]],
                                        labels=[str(m)], colors=[[230, 25, 75]]))
        rec.log("plan/log", rr.TextLog(f"{t}: {m}"))
        where[m.obj] = end
        state = state.moved(m.obj, m.to, m.orientation)
