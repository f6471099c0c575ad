"""Reading RGB-D input: a calibrated scene folder or a bare point cloud file.

Errors are :class:`PerceptionError`, whose message is one line naming the
file and what is wrong with it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from seeplan.perception.cloud import Cloud, PerceptionError
from seeplan.perception.rosbag import is_bag, read_bag
from seeplan.scenes.camera import Camera
from seeplan.world.errors import first_error
from seeplan.world.grid import Grid

__all__ = ["Cloud", "PerceptionError", "calibrated", "read_camera", "read_cloud_file", "read_input",
           "read_scene_folder"]


def _read_png(path: Path) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    if not path.is_file():
        raise PerceptionError(f"{path}: missing")
    try:
        with Image.open(path) as im:
            return np.asarray(im)
    except (UnidentifiedImageError, OSError, SyntaxError) as e:
        raise PerceptionError(f"{path}: not a readable PNG ({e})") from None


class _GridSpec(BaseModel):
    model_config = ConfigDict(extra="ignore")
    rows: Annotated[int, Field(ge=1, le=50)]
    cols: Annotated[int, Field(ge=1, le=50)]
    pitch: Annotated[float, Field(gt=0, le=10, allow_inf_nan=False)]


class CameraSpec(BaseModel):
    """``camera.json``: positive focal lengths and depth scale, a principal
    point inside the image, ``table_from_camera`` a rigid transform."""

    model_config = ConfigDict(extra="ignore")
    width: Annotated[int, Field(ge=1, le=10_000)]
    height: Annotated[int, Field(ge=1, le=10_000)]
    fx: Annotated[float, Field(gt=0, allow_inf_nan=False)]
    fy: Annotated[float, Field(gt=0, allow_inf_nan=False)]
    cx: Annotated[float, Field(allow_inf_nan=False)]
    cy: Annotated[float, Field(allow_inf_nan=False)]
    depth_scale: Annotated[float, Field(gt=0, allow_inf_nan=False)]
    table_from_camera: list[list[Annotated[float, Field(allow_inf_nan=False)]]]
    grid: _GridSpec

    @model_validator(mode="after")
    def _geometry(self) -> CameraSpec:
        if not (0 <= self.cx < self.width and 0 <= self.cy < self.height):
            raise ValueError("the principal point (cx, cy) must lie inside the image")
        T = np.array(self.table_from_camera, dtype=float)
        if T.shape != (4, 4):
            raise ValueError("table_from_camera: must be a 4x4 matrix")
        if not np.allclose(T[3], [0, 0, 0, 1]):
            raise ValueError("table_from_camera: the last row must be 0 0 0 1")
        R = T[:3, :3]
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-4) or np.linalg.det(R) < 0:
            raise ValueError("table_from_camera: the rotation must be orthonormal (a rigid transform)")
        return self


def read_camera(cam_path: Path) -> tuple[Camera, Grid, float]:
    """A ``camera.json``: the camera, the grid and the depth scale."""
    if not cam_path.is_file():
        raise PerceptionError(f"{cam_path}: missing")
    try:
        meta = json.loads(cam_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise PerceptionError(f"{cam_path}: not a JSON camera file ({type(e).__name__})") from None
    try:
        spec = CameraSpec.model_validate(meta)
    except ValidationError as e:
        raise PerceptionError("{}: {}: {}".format(cam_path, *first_error(e))) from None
    camera = Camera.from_json(spec.model_dump())
    g = spec.grid
    return camera, Grid(g.rows, g.cols, g.pitch), spec.depth_scale


def calibrated(cloud: Cloud, cam_path: Path) -> Cloud:
    """An uncalibrated frame (a bag's, a PCD's) with the camera and grid of a
    ``camera.json`` (the points stay in the camera frame)."""
    camera, grid, _ = read_camera(cam_path)
    return Cloud(cloud.xyz, cloud.rgb, cloud.image_shape, camera, grid, cloud.source)


def cloud_of_frame(color: np.ndarray, depth_mm: np.ndarray, camera: Camera, grid: Grid, source: str) -> Cloud:
    """An in-memory frame (8-bit colour, depth in mm, 0 = none) as a calibrated cloud."""
    k = camera.intrinsics
    z = depth_mm.astype(np.float64) / 1000.0
    xyz = k.pixel_rays() * np.where(z > 0, z, np.nan)[..., None]
    return Cloud(xyz.reshape(-1, 3), color[..., :3].reshape(-1, 3) / 255.0, (k.height, k.width), camera, grid,
                 source)


def read_scene_folder(folder: Path) -> Cloud:
    """A scene folder: color.png, depth.png and camera.json (nothing else is read)."""
    camera, grid, scale = read_camera(folder / "camera.json")
    k = camera.intrinsics
    color = _read_png(folder / "color.png")
    depth = _read_png(folder / "depth.png")
    if color.ndim != 3 or color.shape[:2] != (k.height, k.width) or color.shape[2] < 3:
        raise PerceptionError(
            f"{folder / 'color.png'}: expected {k.width}x{k.height} RGB, got shape {color.shape}"
        )
    if depth.shape != (k.height, k.width) or depth.dtype.kind not in "ui":
        raise PerceptionError(
            f"{folder / 'depth.png'}: expected {k.width}x{k.height} 16-bit depth, got {depth.shape} {depth.dtype}"
        )
    z = depth.astype(np.float64) / scale
    rays = k.pixel_rays()
    xyz = rays * np.where(z > 0, z, np.nan)[..., None]
    cloud = Cloud(
        xyz.reshape(-1, 3),
        color[..., :3].reshape(-1, 3) / 255.0,
        (k.height, k.width),
        camera,
        grid,
        str(folder),
    )
    if not cloud.valid().any():
        raise PerceptionError(f"{folder / 'depth.png'}: no valid depth")
    return cloud


def read_cloud_file(path: Path) -> Cloud:
    """A PCD or PLY point cloud, organized or not; uncalibrated."""
    import open3d as o3d  # heavy: only for cloud files

    if not path.exists():
        raise PerceptionError(f"{path}: missing")
    if not path.is_file():
        raise PerceptionError(f"{path}: not a regular file (expected a scene folder, a .pcd or .ply point cloud, "
                              "or a ROS bag)")
    if path.suffix.lower() not in (".pcd", ".ply"):
        raise PerceptionError(f"{path}: expected a scene folder, a .pcd or .ply point cloud, or a ROS bag")
    _check_pcd_size(path)
    try:
        with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):  # stdout holds results
            pcd = o3d.io.read_point_cloud(str(path), remove_nan_points=False,  # type: ignore[arg-type]
                                          remove_infinite_points=False)
    except MemoryError:
        raise PerceptionError(f"{path}: too large to read into memory") from None
    xyz = np.asarray(pcd.points, dtype=np.float64)
    if len(xyz) == 0:
        raise PerceptionError(f"{path}: empty or unreadable point cloud")
    rgb = np.asarray(pcd.colors) if pcd.has_colors() else np.full_like(xyz, 0.5)
    shape = _pcd_organized_shape(path, len(xyz))
    cloud = Cloud(xyz, rgb, shape, None, None, str(path))
    if not cloud.valid().any():
        raise PerceptionError(f"{path}: every point is NaN or invalid")
    return cloud


def _pcd_header(path: Path) -> dict[str, str]:
    header: dict[str, str] = {}
    with path.open("rb") as f:
        for _ in range(20):
            line = f.readline(4096).decode("ascii", "replace").strip()
            if not line or line.startswith("#"):
                continue
            key, _, value = line.partition(" ")
            header[key.upper()] = value
            if key.upper() == "DATA":
                break
    return header


def _check_pcd_size(path: Path) -> None:
    """Refuse a PCD whose header claims more points than the file can hold
    (Open3D would allocate them all before finding out)."""
    if path.suffix.lower() != ".pcd":
        return
    h = _pcd_header(path)
    try:
        points = int(h["POINTS"]) if "POINTS" in h else int(h["WIDTH"]) * int(h["HEIGHT"])
        sizes = [int(x) for x in h["SIZE"].split()]
        counts = [int(x) for x in h.get("COUNT", "").split()] or [1] * len(sizes)
    except (KeyError, ValueError):
        return  # a header Open3D judges itself
    data = h.get("DATA", "ascii").strip().lower()
    if data == "binary":
        per_point = sum(s * c for s, c in zip(sizes, counts, strict=False))
    elif data == "ascii":
        per_point = 2  # at least a digit and a separator
    else:  # binary_compressed: no bound from the size, but no frame has 10^8 points
        per_point = 0
    if points < 0 or points * per_point > path.stat().st_size or points > 10**8:
        raise PerceptionError(f"{path}: the header claims {points} points, more than the file holds")


def _pcd_organized_shape(path: Path, n: int) -> tuple[int, int] | None:
    """(height, width) from a PCD header when it is organized."""
    if path.suffix.lower() != ".pcd":
        return None
    header = _pcd_header(path)
    try:
        w, h = int(header["WIDTH"]), int(header["HEIGHT"])
    except (KeyError, ValueError):
        return None
    return (h, w) if h > 1 and w * h == n else None


def read_input(path: Path, topic: str | None = None, index: int | None = None) -> Cloud:
    """A scene folder, a point cloud file, or a frame of a ROS bag (message
    ``index`` of ``topic``: see :mod:`seeplan.perception.rosbag`)."""
    if is_bag(path):
        return read_bag(path, topic, index or 0)
    if topic is not None or index is not None:
        raise PerceptionError(f"{path}: --topic and --index apply to ROS bags (.bag, or a folder with metadata.yaml)")
    if path.is_dir():
        return read_scene_folder(path)
    return read_cloud_file(path)
