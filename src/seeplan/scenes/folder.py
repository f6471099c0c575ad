"""The scene folder: colour, depth, camera, organized cloud, truth, preview.

```
color.png     640×480 RGB, 8-bit
depth.png     640×480 uint16, depth in units of 1/depth_scale metres, 0 = no measurement
camera.json   intrinsics, depth_scale, table_from_camera (4×4), grid
cloud.pcd     organized 640×480 x y z rgb, metres, camera frame, NaN where depth is 0
truth.json    the instance, plus each object's exact pose in the table frame and its cell
preview.png   colour and depth side by side, the grid drawn on the colour
```
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from PIL import Image, ImageDraw, ImageFont

from seeplan.scenes.camera import Camera
from seeplan.scenes.placement import Placement
from seeplan.scenes.render import Frame
from seeplan.world.grid import Grid

DEPTH_SCALE = 1000.0


def backproject(depth_m: np.ndarray, camera: Camera) -> np.ndarray:
    """(H, W, 3) camera-frame points; NaN where depth is 0."""
    k = camera.intrinsics
    rays = k.pixel_rays()
    z = np.where(depth_m > 0, depth_m, np.nan)
    return rays * z[..., None]


def write_pcd(path: Path, xyz: np.ndarray, rgb: np.ndarray) -> None:
    """An organized binary PCD (x y z rgb) of an (H, W, 3) cloud."""
    h, w = xyz.shape[:2]
    c = rgb.reshape(-1, 3).astype(np.uint32)
    packed = ((c[:, 0] << 16) | (c[:, 1] << 8) | c[:, 2]).view(np.float32)
    data = np.empty(h * w, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<f4")])
    flat = xyz.reshape(-1, 3).astype(np.float32)
    data["x"], data["y"], data["z"], data["rgb"] = flat[:, 0], flat[:, 1], flat[:, 2], packed
    header = (
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb\n"
        "SIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
        f"WIDTH {w}\nHEIGHT {h}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {h * w}\nDATA binary\n"
    )
    path.write_bytes(header.encode("ascii") + data.tobytes())


def depth_colormap(depth_mm: np.ndarray) -> np.ndarray:
    """Depth as a turbo-coloured RGB image with hill-shading so that object
    relief shows; black where there is no depth."""
    valid = depth_mm > 0
    if not valid.any():
        return np.zeros((*depth_mm.shape, 3), np.uint8)
    z = depth_mm.astype(float)
    lo, hi = np.percentile(z[valid], [1, 80])
    norm = np.clip((z - lo) / max(hi - lo, 1.0), 0, 1)
    filled = np.where(valid, z, hi)
    gy, gx = np.gradient(filled)
    relief = np.clip(0.75 - 0.08 * (gx + gy), 0.35, 1.0)
    rgb = colormaps["turbo"](norm)[..., :3] * relief[..., None]
    out = (rgb * 255).astype(np.uint8)
    out[~valid] = 0
    return out


def grid_overlay(color: np.ndarray, camera: Camera, grid: Grid) -> Image.Image:
    """The colour image with the grid's cell borders drawn on the table."""
    img = Image.fromarray(color)
    draw = ImageDraw.Draw(img)
    p = grid.pitch
    xs = (np.arange(grid.rows + 1) - 0.5) * p
    ys = (np.arange(grid.cols + 1) - 0.5) * p
    for x in xs:
        uv, _ = camera.project(np.array([[x, ys[0], 0], [x, ys[-1], 0]]))
        draw.line([tuple(uv[0]), tuple(uv[1])], fill=(255, 255, 255), width=1)
    for y in ys:
        uv, _ = camera.project(np.array([[xs[0], y, 0], [xs[-1], y, 0]]))
        draw.line([tuple(uv[0]), tuple(uv[1])], fill=(255, 255, 255), width=1)
    font = ImageFont.load_default(size=11)
    for c in grid.cells:  # label each cell near its front-right corner
        uv, _ = camera.project(np.array([[(c.x - 0.32) * p, (c.y - 0.3) * p, 0]]))
        draw.text(tuple(uv[0]), f"{c.x}x{c.y}", fill=(255, 255, 255), font=font, anchor="mm",
                  stroke_width=1, stroke_fill=(60, 60, 60))
    return img


def preview(frame: Frame, camera: Camera, grid: Grid) -> Image.Image:
    left = grid_overlay(frame.color, camera, grid)
    right = Image.fromarray(depth_colormap(frame.depth_mm))
    out = Image.new("RGB", (left.width + right.width, left.height))
    out.paste(left, (0, 0))
    out.paste(right, (left.width, 0))
    return out


PNG_LEVEL = 1  # lossless either way; zlib's fastest level writes a frame in a fifth of the default's time


def write_scene(
    out: Path,
    frame: Frame,
    camera: Camera,
    grid: Grid,
    instance: dict,
    placements: list[Placement],
    meta: dict,
) -> None:
    """Write every file of the scene folder ``out`` (created if needed)."""
    out.mkdir(parents=True, exist_ok=True)
    Image.fromarray(frame.color).save(out / "color.png", compress_level=PNG_LEVEL)
    Image.fromarray(frame.depth_mm).save(out / "depth.png", compress_level=PNG_LEVEL)
    (out / "camera.json").write_text(json.dumps(camera.to_json(grid, DEPTH_SCALE), indent=2))
    xyz = backproject(frame.depth_mm / DEPTH_SCALE, camera)
    write_pcd(out / "cloud.pcd", xyz, frame.color)
    truth = {
        "instance": instance,
        **meta,
        "objects": {pl.obj: pl.to_json() for pl in placements},
    }
    (out / "truth.json").write_text(json.dumps(truth, indent=2))
    preview(frame, camera, grid).save(out / "preview.png", compress_level=PNG_LEVEL)
