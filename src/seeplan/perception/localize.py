"""Describe each cluster: centroid, height, in-plane axis and extents, cell,
orientation and colour (no shapes: that is top-down recognition's job)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from seeplan.perception.segment import Support
from seeplan.world.grid import Cell, Grid
from seeplan.world.shapes import Orientation

MIN_POINTS = 40  # smaller clusters are dropped
BORDER_PX = 2  # a cluster this close to the image border is cut by it
FLOAT_GAP = 0.025  # lowest point higher than this above the support: not standing on it
VERT_RATIO = 1.2
ASPECT = 1.5
SPAN_FRACTION = 0.25  # this much of a cluster in another cell: it spans two cells


@dataclass
class Blob:
    """One object candidate."""

    indices: np.ndarray  # into the frame
    centroid: np.ndarray  # support frame
    height: float
    axis: np.ndarray  # unit in-plane principal axis
    extents: tuple[float, float]  # along the principal axis, across it
    color: np.ndarray
    cell: str | None = None  # None when uncalibrated; "off_grid" when off the grid
    orientation: Orientation = Orientation.VERT
    name: str = ""
    notes: list[str] = field(default_factory=list)

    @property
    def points(self) -> int:
        return len(self.indices)


def orientation_from_extents(height: float, extents: tuple[float, float], axis: np.ndarray) -> Orientation:
    """vert if tall; else lying along x or y if elongated; else vert (flat and compact)."""
    long_, short = extents
    if height >= VERT_RATIO * long_:
        return Orientation.VERT
    if long_ >= ASPECT * max(short, 1e-6):
        return Orientation.HORIZ_X if abs(axis[0]) >= abs(axis[1]) else Orientation.HORIZ_Y
    return Orientation.VERT


def describe(indices: np.ndarray, support: Support, rgb: np.ndarray) -> Blob:
    pts = support.points[indices]
    xy = pts[:, :2]
    centre = np.median(xy, axis=0)
    cov = np.cov((xy - centre).T) if len(xy) > 2 else np.eye(2)
    w, v = np.linalg.eigh(cov)
    axis = v[:, int(np.argmax(w))]
    across = np.array([-axis[1], axis[0]])
    a = (xy - centre) @ axis
    b = (xy - centre) @ across
    ext = (float(np.ptp(np.percentile(a, [1, 99]))), float(np.ptp(np.percentile(b, [1, 99]))))
    height = float(np.percentile(pts[:, 2], 99))
    centroid = np.array([*np.mean(xy, axis=0), height / 2])
    blob = Blob(indices, centroid, height, axis, ext, rgb[indices].mean(axis=0))
    blob.orientation = orientation_from_extents(height, ext, axis)
    return blob


def nearest_cell(grid: Grid, xy: np.ndarray) -> Cell | None:
    """The cell whose centre is nearest, if within half a pitch (per axis)."""
    c = Cell(int(np.floor(xy[0] / grid.pitch + 0.5)), int(np.floor(xy[1] / grid.pitch + 0.5)))
    return c if grid.contains(c) else None


def place_on_grid(blob: Blob, support: Support, grid: Grid) -> None:
    """Set the blob's cell; note when it spans two cells."""
    c = nearest_cell(grid, blob.centroid[:2])
    blob.cell = c.name if c else "off_grid"
    if c is None:
        return
    xy = support.points[blob.indices][:, :2]
    cells = np.floor(xy / grid.pitch + 0.5).astype(int)
    others = np.any(cells != [c.x, c.y], axis=1)
    if others.mean() > SPAN_FRACTION:
        vals, counts = np.unique(cells[others], axis=0, return_counts=True)
        o = vals[int(np.argmax(counts))]
        blob.notes.append(
            f"spans two cells: {c.name} and loc_{o[0]}x{o[1]} ({others.mean():.0%} of its points)"
        )


def partial_reason(blob: Blob, support: Support, image_shape: tuple[int, int] | None) -> str | None:
    """Why a cluster is not a whole object standing on the support, if it is not."""
    if image_shape is not None:
        h, w = image_shape
        v, u = np.divmod(blob.indices, w)
        if (u.min() < BORDER_PX or v.min() < BORDER_PX or u.max() >= w - BORDER_PX
                or v.max() >= h - BORDER_PX):
            return "touches image border"
    lowest = float(np.percentile(support.points[blob.indices][:, 2], 2))
    if lowest > FLOAT_GAP:
        return "does not stand on the support"
    return None
