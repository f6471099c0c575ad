"""Describe each cluster: centroid, height, in-plane axis and extents, cell,
orientation and colour (no shapes: that is top-down recognition's job)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from seeplan.perception.segment import Support
from seeplan.world.grid import Cell, Grid
from seeplan.world.shapes import Orientation

MIN_POINTS = 40  # smaller clusters are dropped
EDGE_PX = 3  # a cluster this close to the frame edge is cut by it
MAX_BAND_PX = 48  # an invalid run this short from the image border is the sensor's dead band
FOOT_POINTS = 10  # the lowest points but this many may be stray
FLOAT_GAP = 0.025  # lowest point higher than this above the support: not standing on it
VERT_RATIO = 1.2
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
    rests_on: Blob | None = field(default=None, repr=False)  # the part below it in a column cut by the first look

    @property
    def points(self) -> int:
        return len(self.indices)


def orientation_from_extents(height: float, extents: tuple[float, float], axis: np.ndarray) -> Orientation:
    """Where the object's own axis points, from its three extents.

    The orientation names follow the object's axis: the long axis of a rod
    (bolt, profile, tube), the short one of a disc (a nut, whose axis is its
    thickness).  So the axis is the extent *least like the other two* (the
    largest distance, in log scale, to the nearer of the others) among the
    height and the footprint's spans along the principal axis and across it:
    the height gives ``vert``, a footprint span lies along x or y.  A standing
    rod (height at least ``VERT_RATIO`` times the longer span) is ``vert``
    whatever its footprint, as before.  A lying disc's axis is then its short
    footprint direction, a standing disc is ``vert``.
    """
    long_, short = extents
    if height >= VERT_RATIO * long_:
        return Orientation.VERT
    logs = np.log(np.maximum([height, long_, short], 1e-6))
    unlike = [min(abs(logs[i] - logs[j]) for j in range(3) if j != i) for i in range(3)]
    k = int(np.argmax(unlike))
    if k == 0:
        return Orientation.VERT
    direction = axis if k == 1 else np.array([-axis[1], axis[0]])
    return Orientation.HORIZ_X if abs(direction[0]) >= abs(direction[1]) else Orientation.HORIZ_Y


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
    c = grid.cell_at(float(xy[0]), float(xy[1]))
    return c if grid.contains(c) else None


SPANS = "spans two cells"


def place_on_grid(blob: Blob, support: Support, grid: Grid) -> None:
    """Set the blob's cell; note when it spans two cells."""
    c = nearest_cell(grid, blob.centroid[:2])
    blob.cell = c.name if c else "off_grid"
    if c is None:
        return
    xy = support.points[blob.indices][:, :2]
    cells = np.column_stack(grid.cell_index(xy[:, 0], xy[:, 1])).astype(int)
    others = np.any(cells != [c.x, c.y], axis=1)
    if others.mean() > SPAN_FRACTION:
        vals, counts = np.unique(cells[others], axis=0, return_counts=True)
        o = vals[int(np.argmax(counts))]
        blob.notes.append(f"{SPANS}: {c.name} and loc_{o[0]}x{o[1]} ({others.mean():.0%} of its points)")


@dataclass(frozen=True)
class FrameEdges:
    """Where the valid depth of an organized frame ends along each image
    border: per row, the first and last valid column; per column, the first
    and last valid row; each with whether the invalid run from there to the
    border is short enough to be the sensor's dead band (a Kinect has no
    depth in a band of several pixels along its borders, wider on the right)
    rather than a region that sees nothing."""

    first_col: np.ndarray
    last_col: np.ndarray
    first_row: np.ndarray
    last_row: np.ndarray
    shape: tuple[int, int]

    @staticmethod
    def of(valid: np.ndarray) -> FrameEdges:
        """From the (h, w) mask of valid depth."""
        h, w = valid.shape
        any_r, any_c = valid.any(axis=1), valid.any(axis=0)
        first_col = np.where(any_r, valid.argmax(axis=1), w)
        last_col = np.where(any_r, w - 1 - valid[:, ::-1].argmax(axis=1), -1)
        first_row = np.where(any_c, valid.argmax(axis=0), h)
        last_row = np.where(any_c, h - 1 - valid[::-1, :].argmax(axis=0), -1)
        return FrameEdges(first_col, last_col, first_row, last_row, (h, w))

    def touches(self, indices: np.ndarray) -> bool:
        """Whether these pixels come within ``EDGE_PX`` of the frame edge: the
        image border, or the edge of the valid depth next to a border band."""
        h, w = self.shape
        v, u = np.divmod(indices, w)
        fc, lc, fr, lr = self.first_col[v], self.last_col[v], self.first_row[u], self.last_row[u]
        return bool(
            np.any((u <= fc + EDGE_PX) & (fc <= MAX_BAND_PX))
            or np.any((u >= lc - EDGE_PX) & (w - 1 - lc <= MAX_BAND_PX))
            or np.any((v <= fr + EDGE_PX) & (fr <= MAX_BAND_PX))
            or np.any((v >= lr - EDGE_PX) & (h - 1 - lr <= MAX_BAND_PX))
        )


FLOATING = "does not stand on the support"  # a cluster resting on another (a stack seen in pieces)


def partial_reason(blob: Blob, support: Support, edges: FrameEdges | None) -> str | None:
    """Why a cluster is not a whole object standing on the support, if it is
    not: cut by the frame edge (organized frames), or not standing on it."""
    if edges is not None and edges.touches(blob.indices):
        return "touches frame edge"
    z = np.sort(support.points[blob.indices][:, 2])
    lowest = float(z[min(len(z) - 1, FOOT_POINTS)])  # a count, not a share: a tall tower's foot is few points
    if lowest > FLOAT_GAP:
        return FLOATING
    return None
