"""The Kinect v1 pinhole model and the camera's pose in the table frame.

Table frame (REP-103 style): origin at the centre of loc_0x0 on the table
surface, x along increasing row index (away from the robot), y along
increasing column index (to the left), z up, metres.  Camera frame: x right,
y down, z forward, as the pinhole intrinsics use.

Default pose: the camera sits on the robot at the front-right of the work
area, at (-0.30, -0.25, 0.65) m in the table frame, and looks at the grid's
centre, about 45° down.  Every cell is then in view and 0.7–1.1 m away.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from seeplan.world.grid import Grid

DEFAULT_EYE = (-0.30, -0.25, 0.65)


@dataclass(frozen=True)
class Intrinsics:
    width: int = 640
    height: int = 480
    fx: float = 525.0
    fy: float = 525.0
    cx: float = 319.5
    cy: float = 239.5

    def pixel_rays(self, du: np.ndarray | None = None, dv: np.ndarray | None = None) -> np.ndarray:
        """(H, W, 3) camera-frame ray directions with unit z (so t = depth),
        through pixel centres optionally shifted by (du, dv) pixels."""
        v, u = np.mgrid[0 : self.height, 0 : self.width].astype(np.float64)
        if du is not None:
            u = u + du
        if dv is not None:
            v = v + dv
        return np.stack([(u - self.cx) / self.fx, (v - self.cy) / self.fy, np.ones_like(u)], axis=-1)


def look_at(eye: np.ndarray, target: np.ndarray, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """table_from_camera (4×4) for a camera at ``eye`` looking at ``target``."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    f = target - eye
    f /= np.linalg.norm(f)
    right = np.cross(f, up)
    right /= np.linalg.norm(right)
    down = np.cross(f, right)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([right, down, f])
    T[:3, 3] = eye
    return T


def grid_centre(grid: Grid) -> np.ndarray:
    return np.array([(grid.rows - 1) * grid.pitch / 2, (grid.cols - 1) * grid.pitch / 2, 0.0])


@dataclass(frozen=True)
class Camera:
    """Intrinsics plus the pose ``table_from_camera``."""

    intrinsics: Intrinsics = field(default_factory=Intrinsics)
    table_from_camera: np.ndarray = field(default_factory=lambda: np.eye(4))

    @staticmethod
    def default(grid: Grid, eye=DEFAULT_EYE) -> Camera:
        """At ``eye``, looking at the grid's centre; a grid too large to be in view from there
        (8x6, say) is seen from further back along the same line, the least step that frames it."""
        cam = Camera(Intrinsics(), look_at(np.array(eye), grid_centre(grid)))
        centre = grid_centre(grid)
        for k in range(40):
            if cam.frames(grid):
                break
            back = centre + (np.array(eye) - centre) * (1.0 + 0.05 * (k + 1))
            cam = Camera(Intrinsics(), look_at(back, centre))
        return cam

    @staticmethod
    def opposite(grid: Grid, eye=DEFAULT_EYE) -> Camera:
        """:meth:`default` from the grid's other side: ``eye`` mirrored across the grid's middle
        column, so what a taller column hides from one side is seen from the other."""
        x, y, z = eye
        return Camera.default(grid, (x, (grid.cols - 1) * grid.pitch - y, z))

    def frames(self, grid: Grid, margin_m: float = 0.02, border_px: int = 16) -> bool:
        """Every cell, with ``margin_m`` around the grid and parts up to 0.12 m tall, is in view,
        ``border_px`` inside the image (the Kinect's dead band and a cut blob's edge)."""
        lo, hx, hy = -grid.pitch / 2 - margin_m, (grid.rows - 0.5) * grid.pitch + margin_m, \
            (grid.cols - 0.5) * grid.pitch + margin_m
        corners = np.array([[x, y, z] for x in (lo, hx) for y in (lo, hy) for z in (0.0, 0.12)])
        uv, depth = self.project(corners)
        k = self.intrinsics
        return bool((depth > 0).all() and (uv[:, 0] >= border_px).all() and (uv[:, 0] <= k.width - border_px).all()
                    and (uv[:, 1] >= border_px).all() and (uv[:, 1] <= k.height - border_px).all())

    @property
    def camera_from_table(self) -> np.ndarray:
        return np.linalg.inv(self.table_from_camera)

    @property
    def position(self) -> np.ndarray:
        return self.table_from_camera[:3, 3]

    def project(self, pts_table: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (N, 2) and depths (N,) of table-frame points."""
        T = self.camera_from_table
        pc = pts_table @ T[:3, :3].T + T[:3, 3]
        k = self.intrinsics
        uv = np.stack([k.fx * pc[:, 0] / pc[:, 2] + k.cx, k.fy * pc[:, 1] / pc[:, 2] + k.cy], axis=1)
        return uv, pc[:, 2]

    def to_json(self, grid: Grid, depth_scale: float) -> dict:
        k = self.intrinsics
        return {
            "width": k.width,
            "height": k.height,
            "fx": k.fx,
            "fy": k.fy,
            "cx": k.cx,
            "cy": k.cy,
            "depth_scale": depth_scale,
            "table_from_camera": [[round(float(x), 9) for x in row] for row in self.table_from_camera],
            "grid": {"rows": grid.rows, "cols": grid.cols, "pitch": grid.pitch},
        }

    @staticmethod
    def from_json(d: dict) -> Camera:
        k = Intrinsics(int(d["width"]), int(d["height"]), float(d["fx"]), float(d["fy"]),
                       float(d["cx"]), float(d["cy"]))
        T = np.array(d["table_from_camera"], dtype=float)
        if T.shape != (4, 4):
            raise ValueError("table_from_camera must be a 4x4 matrix")
        return Camera(k, T)
