"""The model database: reference views of every catalogue shape as the sensor
sees them, with their descriptors, built deterministically and cached.

Each shape is rendered alone, with the scene camera and Kinect noise model,
in every orientation at four places on the grid (12 views), and segmented by
the bottom-up pipeline; the view's cluster is described (global extents and
colour, FPFH).  The cache lives in ``$SEEPLAN_CACHE_DIR`` or the user's cache
folder (``$XDG_CACHE_HOME/seeplan``, default ``~/.cache/seeplan``); its key
covers the catalogue's content hash, the parameters and the package
version.  A missing,
stale or corrupt cache file is rebuilt, never an error.
"""

from __future__ import annotations

import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from seeplan.cache import cached_path, content_key, fetch
from seeplan.files import write_atomic
from seeplan.perception import descriptors as D
from seeplan.perception.cloud import Cloud
from seeplan.perception.perceive import perceive
from seeplan.scenes.scene import render_state
from seeplan.version import __version__
from seeplan.world.catalogue import Catalogue
from seeplan.world.grid import Grid
from seeplan.world.shapes import Orientation
from seeplan.world.state import State
from seeplan.world.task import Goal, Instance, Problem

VIEW_CELLS = ("loc_0x2", "loc_1x0", "loc_3x1", "loc_4x2")
BUILD_SEED = 1_000_000  # noise seeds of reference views; scenes use other seeds


@dataclass
class View:
    shape: str
    orientation: Orientation
    axis: np.ndarray  # the object's long axis in the support frame
    described: D.Described


@dataclass
class ModelDatabase:
    views: list[View]
    key: str
    catalogue: Catalogue  # the one its views show: recognition answers with its shapes
    path: Path | None = None

    def shapes(self) -> list[str]:
        return self._shapes

    def global_matrix(self) -> np.ndarray:
        return self._global

    @cached_property
    def _shapes(self) -> list[str]:
        return sorted({v.shape for v in self.views})

    @cached_property
    def _global(self) -> np.ndarray:
        """Every view's global descriptor, stacked once (queried on every recognition)."""
        return np.stack([v.described.global_vector for v in self.views])


def params() -> dict:
    return {
        "voxel": D.VOXEL,
        "normal_radius": D.NORMAL_RADIUS,
        "fpfh_radius": D.FPFH_RADIUS,
        "v_bins": D.V_BINS,
        "cells": VIEW_CELLS,
        "seed": BUILD_SEED,
        "format": 2,
    }


def _content(catalogue: Catalogue) -> dict:
    return {"catalogue": catalogue.content_hash, "params": params(), "version": __version__}


def cache_key(catalogue: Catalogue) -> str:
    return content_key(**_content(catalogue))


def cache_path(catalogue: Catalogue) -> Path:
    return cached_path("models", ".npz", **_content(catalogue))


def _render_view(catalogue: Catalogue, shape_name: str, r: Orientation, cell: str, seed: int) -> View | None:
    grid = Grid()
    p = Problem("view", grid, State.of({"m": cell}, {"m": r}), Goal(), 0, catalogue=catalogue)
    frame, cam, placements = render_state(Instance(p, {"m": catalogue.shape(shape_name)}), seed=seed)
    k = cam.intrinsics
    rays = k.pixel_rays()
    z = frame.depth_mm / 1000.0
    xyz = (rays * np.where(z > 0, z, np.nan)[..., None]).reshape(-1, 3)
    cloud = Cloud(xyz, frame.color.reshape(-1, 3) / 255.0, (k.height, k.width), cam, grid, "view")
    result = perceive(cloud)
    if len(result.objects) != 1:
        return None
    blob = result.objects[0]
    pts = result.support.points[blob.indices]
    viewpoint = result.support.frame_from_camera[:3, 3]
    described = D.describe_points(pts, cloud.rgb[blob.indices], viewpoint)
    if described is None:
        return None
    axis = placements[0].pose[:3, 2].copy()
    return View(shape_name, r, axis, described)


def build(catalogue: Catalogue, progress: Callable[[int, int, str], None] | None = None) -> ModelDatabase:
    """Render and describe every reference view of the catalogue's shapes (deterministic)."""
    jobs = [(s, r, c) for s in catalogue.names for r in Orientation for c in VIEW_CELLS]
    views = []
    for i, (s, r, c) in enumerate(jobs):
        if progress:
            progress(i, len(jobs), f"{s} {r.value} {c}")
        v = _render_view(catalogue, s, r, c, BUILD_SEED + i)
        if v is not None:
            views.append(v)
    if progress:
        progress(len(jobs), len(jobs), "done")
    return ModelDatabase(views, cache_key(catalogue), catalogue)


def save(db: ModelDatabase, path: Path) -> None:
    arrays: dict[str, np.ndarray] = {
        "key": np.array(db.key),
        "shape": np.array([v.shape for v in db.views]),
        "orientation": np.array([v.orientation.value for v in db.views]),
        "axis": np.stack([v.axis for v in db.views]),
        "extents": np.stack([v.described.extents for v in db.views]),
        "color": np.stack([v.described.color for v in db.views]),
        "npoints": np.array([len(v.described.points) for v in db.views]),
        "points": np.concatenate([v.described.points for v in db.views]),
        "fpfh": np.concatenate([v.described.fpfh for v in db.views]),
    }
    write_atomic(path, lambda f: np.savez_compressed(f, **arrays))  # type: ignore[arg-type]


def _consistent(z: dict, n: int) -> bool:
    """Whether the cached arrays describe ``n`` views that fit together."""
    try:
        per_view = [z[k] for k in ("orientation", "axis", "extents", "color", "npoints")]
        if any(len(a) != n for a in per_view) or (z["npoints"] < 0).any():
            return False
        total = int(z["npoints"].sum())
        return (len(z["points"]) == total and len(z["fpfh"]) == total and z["points"].ndim == 2
                and z["points"].shape[1] == 3 and z["fpfh"].ndim == 2)
    except (KeyError, TypeError, ValueError, AttributeError):
        return False


def load(path: Path, catalogue: Catalogue) -> ModelDatabase | None:
    """The cached database of ``catalogue``, or None if missing, stale or corrupt."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            if str(npz["key"]) != cache_key(catalogue):
                return None
            z = {k: npz[k] for k in npz.files}  # decompress each array once
        n = len(z["shape"])
        if not _consistent(z, n):
            return None  # the right key, but arrays that do not fit together: rebuild
        offsets = np.concatenate([[0], np.cumsum(z["npoints"])])
        views = [
            View(
                str(z["shape"][i]),
                Orientation(str(z["orientation"][i])),
                z["axis"][i],
                D.Described(
                    z["points"][offsets[i] : offsets[i + 1]],
                    z["fpfh"][offsets[i] : offsets[i + 1]],
                    z["extents"][i],
                    z["color"][i],
                ),
            )
            for i in range(len(z["shape"]))
        ]
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None
    if not views:
        return None
    return ModelDatabase(views, cache_key(catalogue), catalogue, path)


def get(catalogue: Catalogue, progress: Callable[[int, int, str], None] | None = None,
        rebuild: bool = False) -> ModelDatabase:
    """The database of ``catalogue`` from the cache, building (and caching) it when needed
    (``db.path`` is None when the cache folder would not take it)."""
    path = cache_path(catalogue)
    db, _, stored = fetch(path, (lambda p: None) if rebuild else (lambda p: load(p, catalogue)),
                          lambda: build(catalogue, progress), save)
    db.path = path if stored else None
    return db
