"""Ray-cast RGB-D frames of a world state with Open3D (Embree).

The scene: a table (a plain slab larger than the grid, its top at z = 0),
the objects at their seeded poses, a little clutter beyond the table edge
and a back wall.  Depth is the ray-cast distance along the optical axis,
then the Kinect model of :mod:`seeplan.scenes.sensor` is applied.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from seeplan.scenes.camera import Camera
from seeplan.scenes.meshes import material_of, shape_mesh
from seeplan.scenes.placement import Placement
from seeplan.scenes.sensor import (
    SensorModel,
    axial_sigma,
    lateral_sigma_px,
    quantise_disparity,
    to_millimetres,
)
from seeplan.world.grid import Grid

TABLE_RGB = (0.78, 0.70, 0.56)  # light beech
WALL_RGB = (0.85, 0.86, 0.88)
FLOOR_RGB = (0.42, 0.40, 0.38)
CLUTTER_RGB = ((0.55, 0.25, 0.20), (0.25, 0.35, 0.55))
LIGHT = np.array([-0.35, -0.25, 0.90]) / np.linalg.norm([-0.35, -0.25, 0.90])


@dataclass
class Frame:
    color: np.ndarray  # (H, W, 3) uint8
    depth_mm: np.ndarray  # (H, W) uint16
    object_ids: np.ndarray  # (H, W) int: index into placements, -1 for background


def _box(lo, hi) -> o3d.geometry.TriangleMesh:
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    m = o3d.geometry.TriangleMesh.create_box(*(hi - lo))
    m.translate(lo)
    return m


def _environment(grid: Grid) -> list[tuple[o3d.geometry.TriangleMesh, tuple, float]]:
    """(mesh, colour, dropout) of the table, floor, wall and clutter."""
    p = grid.pitch
    x0, x1 = -0.35, (grid.rows - 1) * p + 0.30
    y0, y1 = -0.40, (grid.cols - 1) * p + 0.35
    return [
        (_box([x0, y0, -0.04], [x1, y1, 0.0]), TABLE_RGB, 0.0),
        (_box([x0 - 1, y0 - 1.5, -0.80], [x1 + 1.5, y1 + 1.5, -0.78]), FLOOR_RGB, 0.0),
        (_box([x1 + 1.2, y0 - 1.5, -0.80], [x1 + 1.25, y1 + 1.5, 1.2]), WALL_RGB, 0.0),
        # clutter beyond the far table edge, on the floor
        (_box([x1 + 0.15, 0.00, -0.78], [x1 + 0.45, 0.25, -0.30]), CLUTTER_RGB[0], 0.0),
        (_box([x1 + 0.10, 0.35, -0.78], [x1 + 0.30, 0.55, -0.10]), CLUTTER_RGB[1], 0.0),
    ]


class SceneRaycaster:
    """The static scene of one world state, ready to cast rays at."""

    def __init__(self, grid: Grid, placements: list[Placement]) -> None:
        self.scene = o3d.t.geometry.RaycastingScene()
        self.colors: list[np.ndarray] = []
        self.dropout: list[float] = []
        self.object_of_geometry: list[int] = []
        for mesh, rgb, drop in _environment(grid):
            self._add(mesh, rgb, drop, -1)
        for i, pl in enumerate(placements):
            mesh = shape_mesh(pl.shape)
            mesh.transform(pl.pose)
            mat = material_of(pl.shape)
            self._add(mesh, mat.rgb, mat.dropout, i)

    def _add(self, mesh, rgb, dropout: float, obj_index: int) -> None:
        gid = self.scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(mesh))
        assert gid == len(self.colors)
        self.colors.append(np.array(rgb))
        self.dropout.append(dropout)
        self.object_of_geometry.append(obj_index)

    def cast(self, origins: np.ndarray, dirs: np.ndarray) -> dict[str, np.ndarray]:
        rays = np.concatenate([origins, dirs], axis=-1).reshape(-1, 6).astype(np.float32)
        ans = self.scene.cast_rays(o3d.core.Tensor(rays))  # type: ignore[call-overload]
        shape = origins.shape[:-1]
        return {
            "t": ans["t_hit"].numpy().reshape(shape).astype(np.float64),
            "gid": ans["geometry_ids"].numpy().reshape(shape).astype(np.int64),
            "normal": ans["primitive_normals"].numpy().reshape(*shape, 3).astype(np.float64),
        }

    def occluded(self, origins: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Whether the segment from each origin to its target is blocked."""
        d = targets - origins
        rays = np.concatenate([origins, d], axis=-1).reshape(-1, 6).astype(np.float32)
        hit = self.scene.test_occlusions(o3d.core.Tensor(rays), tnear=1e-3, tfar=0.995)  # type: ignore[call-overload]
        return hit.numpy().reshape(origins.shape[:-1]).astype(bool)


def render(
    grid: Grid,
    placements: list[Placement],
    camera: Camera,
    sensor: SensorModel,
    seed: int,
) -> Frame:
    """One colour + depth frame of the placed objects."""
    rng = np.random.default_rng(seed + 7919)
    k = camera.intrinsics
    R, eye = camera.table_from_camera[:3, :3], camera.table_from_camera[:3, 3]
    rc = SceneRaycaster(grid, placements)
    H, W = k.height, k.width
    origins = np.broadcast_to(eye, (H, W, 3))

    # Pass 1 at pixel centres: incidence angles for the lateral noise.
    first = rc.cast(origins, k.pixel_rays() @ R.T)
    du = dv = None
    if sensor.lateral_noise:
        theta0 = _incidence(first, k.pixel_rays() @ R.T)
        sl = lateral_sigma_px(np.nan_to_num(theta0, nan=0.0))
        du, dv = rng.normal(0, 1, (H, W)) * sl, rng.normal(0, 1, (H, W)) * sl
    dirs = k.pixel_rays(du, dv) @ R.T
    hit = first if du is None else rc.cast(origins, dirs)

    z = hit["t"].copy()  # unit-z camera rays: t is the depth
    valid = np.isfinite(z)
    theta = _incidence(hit, dirs)
    gid = np.where(valid, hit["gid"], 0)
    color = _shade(rc, hit, valid, gid)

    if sensor.grazing_cutoff_deg is not None:
        valid &= ~(theta > np.radians(sensor.grazing_cutoff_deg))
    if sensor.shadows:
        points = origins + dirs * np.where(valid, z, 0)[..., None]
        projector = eye + R[:, 0] * sensor.baseline
        shadow = rc.occluded(np.broadcast_to(projector, (H, W, 3)), points)
        valid &= ~shadow
    if sensor.material_dropout:
        drop = np.array(rc.dropout)[gid]
        valid &= rng.random((H, W)) >= drop
    if sensor.axial_noise:
        z = z + rng.normal(0, 1, (H, W)) * axial_sigma(np.where(valid, z, 1.0), np.nan_to_num(theta))
    if sensor.min_range is not None:
        valid &= z >= sensor.min_range
    z = np.where(valid, z, 0.0)
    if sensor.quantise:
        z = quantise_disparity(z, sensor.disparity_k)
    if sensor.color_noise:
        color = color + rng.normal(0, sensor.color_noise / 255, color.shape)
    obj = np.where(np.isfinite(hit["t"]), np.array(rc.object_of_geometry)[gid], -1)
    rgb8 = np.clip(np.round(color * 255), 0, 255).astype(np.uint8)
    return Frame(rgb8, to_millimetres(z), obj)


def _incidence(hit: dict[str, np.ndarray], dirs: np.ndarray) -> np.ndarray:
    """Angle between the viewing ray and the surface normal (NaN on no hit)."""
    d = dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)
    cos = np.abs(np.sum(d * hit["normal"], axis=-1))
    theta = np.arccos(np.clip(cos, 0.0, 1.0))
    return np.where(np.isfinite(hit["t"]), theta, np.nan)


def _shade(rc: SceneRaycaster, hit, valid: np.ndarray, gid: np.ndarray) -> np.ndarray:
    """Lambertian shading under one light plus ambient; black where nothing is hit."""
    albedo = np.array(rc.colors)[gid]
    n = hit["normal"]
    lambert = np.clip(np.abs(np.sum(n * LIGHT, axis=-1)), 0, 1)
    shade = 0.45 + 0.55 * lambert
    return np.where(np.isfinite(hit["t"])[..., None], albedo * shade[..., None], 0.0)
