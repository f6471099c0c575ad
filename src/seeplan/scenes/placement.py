"""Where each object of a world state stands: a seeded pose in the table frame.

Each object stands at its cell centre with a random offset (up to ±1.5 cm
per axis) and a yaw jitter (up to ±10°) about its orientation; a stacked
object rests on top of its support (offset up to ±0.5 cm from the support's
centre).  The same seed gives the same poses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from seeplan.world.grid import Grid
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.state import State

MAX_OFFSET = 0.015
MAX_STACK_OFFSET = 0.005
MAX_YAW_DEG = 10.0


@dataclass(frozen=True)
class Placement:
    obj: str
    shape: Shape
    cell: str
    orientation: Orientation
    pose: np.ndarray  # 4×4 table_from_object
    top_z: float  # height of its top above the table, metres

    def to_json(self) -> dict:
        return {
            "shape": self.shape.name,
            "cell": self.cell,
            "orientation": self.orientation.value,
            "table_from_object": [[round(float(x), 9) for x in row] for row in self.pose],
            "position": [round(float(x), 6) for x in self.pose[:3, 3]],
            "top_z": round(self.top_z, 6),
        }


def _lay(r: Orientation) -> Rotation:
    """Object frame (long axis +z, base at z=0) to its orientation about the origin."""
    if r is Orientation.VERT:
        return Rotation.identity()
    to_x = Rotation.from_euler("y", 90, degrees=True)  # object z -> table x; a flat faces down
    if r is Orientation.HORIZ_X:
        return to_x
    return Rotation.from_euler("z", 90, degrees=True) * to_x


def object_pose(shape: Shape, r: Orientation, xy: np.ndarray, base_z: float, yaw_deg: float) -> np.ndarray:
    """table_from_object of a shape lying ``r`` with its footprint centred at ``xy`` on a support at
    ``base_z`` (metres), turned by ``yaw_deg`` about the vertical."""
    L = shape.length / 1000
    lay = _lay(r)
    # centre the object on its footprint: vertical ones stand on their base,
    # lying ones are shifted back by half their length and lifted by half their depth
    centre_offset = np.array([0, 0, 0.0]) if r is Orientation.VERT else lay.apply([0, 0, -L / 2])
    lift = 0.0 if r is Orientation.VERT else shape.depth / 2000
    rot = Rotation.from_euler("z", yaw_deg, degrees=True) * lay
    T = np.eye(4)
    T[:3, :3] = rot.as_matrix()
    T[:3, 3] = np.array([xy[0], xy[1], base_z + lift]) + Rotation.from_euler(
        "z", yaw_deg, degrees=True
    ).apply(centre_offset)
    return T


def place(grid: Grid, shapes: dict[str, Shape], state: State, seed: int, jitter: bool = True) -> list[Placement]:
    """Poses for every object of ``state``, supports before what they carry
    (``jitter=False``: at the cell and support centres exactly, no yaw)."""
    rng = np.random.default_rng(seed)
    order = sorted(state.objects, key=lambda o: (len(state.supports(o)), o))
    draws = {o: (rng.uniform(-1, 1, 2), rng.uniform(-MAX_YAW_DEG, MAX_YAW_DEG)) for o in sorted(state.objects)}
    scale = 1.0 if jitter else 0.0
    placed: dict[str, Placement] = {}
    for o in order:
        loc, r, shape = state.is_at[o], state.ori_is[o], shapes[o]
        offset, yaw = draws[o][0] * scale, draws[o][1] * scale
        if loc in placed:
            below = placed[loc]
            xy = below.pose[:3, 3][:2].copy()
            if below.orientation is not Orientation.VERT:
                xy = footprint_centre(below.shape, below.pose)
            xy += offset * MAX_STACK_OFFSET
            base = below.top_z
        else:
            c = grid.cell(loc)
            assert c is not None
            xy = np.array(grid.centre(c)) + offset * MAX_OFFSET
            base = 0.0
        T = object_pose(shape, r, xy, base, yaw)
        placed[o] = Placement(o, shape, state.table_cell(o), r, T, base + shape.height(r) / 1000)
    return [placed[o] for o in sorted(placed)]


def footprint_centre(shape: Shape, pose: np.ndarray) -> np.ndarray:
    """The centre of a lying object's footprint (its mid-length point)."""
    mid = pose @ np.array([0, 0, shape.length / 2000, 1.0])
    return mid[:2].copy()


def placed_on(lower: Shape, r_l: Orientation, lower_pose: np.ndarray, upper: Shape, r_u: Orientation,
              offset: np.ndarray, yaw: float, gap: float) -> np.ndarray:
    """The upper's pose as the planner places it: centred on the lower's
    footprint, its contact face down on the lower's top."""
    centre = lower_pose[:2, 3] if r_l is Orientation.VERT else footprint_centre(lower, lower_pose)
    top = lower_pose[2, 3] + (lower.height(r_l) / 1000 if r_l is Orientation.VERT else lower.depth / 2000)
    return object_pose(upper, r_u, centre + offset, top + gap, yaw)


TILT_DEG = 20.0  # an axis farther than this from the nearest of x, y, z: not standing or lying cleanly


def orientation_of(pose: np.ndarray) -> Orientation:
    """Where the object's own axis (+z of its frame) points."""
    ax = pose[:3, 2]
    if abs(ax[2]) >= max(abs(ax[0]), abs(ax[1])):
        return Orientation.VERT
    return Orientation.HORIZ_X if abs(ax[0]) >= abs(ax[1]) else Orientation.HORIZ_Y


def tilt_deg(pose: np.ndarray) -> float:
    """The angle between the object's axis and the nearest of the table's axes."""
    ax = np.abs(pose[:3, 2]) / max(1e-12, float(np.linalg.norm(pose[:3, 2])))
    return float(np.degrees(np.arccos(np.clip(ax.max(), -1.0, 1.0))))


def vertical_span(shape: Shape, pose: np.ndarray) -> tuple[float, float]:
    """(lowest, highest) z of the shape's mesh at ``pose``, metres."""
    from seeplan.scenes.meshes import shape_vertices

    v = shape_vertices(shape) @ pose[:3, :3].T + pose[:3, 3]
    return float(v[:, 2].min()), float(v[:, 2].max())


def mid_point(shape: Shape, pose: np.ndarray) -> np.ndarray:
    """The object's mid-length point (x, y, z): its footprint centre however it lies."""
    return (pose @ np.array([0, 0, shape.length / 2000, 1.0]))[:3]


def placement_at(grid: Grid, obj: str, shape: Shape, pose: np.ndarray) -> Placement:
    """A placement of any pose (a fallen object lies where it fell): the
    nearest cell of its mid point, the orientation nearest its axis."""
    mid = mid_point(shape, pose)
    cell = grid.nearest(float(mid[0]), float(mid[1])).name
    return Placement(obj, shape, cell, orientation_of(pose), pose, vertical_span(shape, pose)[1])
