"""Descriptors of one object's points (in the support frame, metres).

* global: the sensed principal extents, sorted, plus colour in HSV (whose
  value channel separates grey from black anodising): mean S and V and an
  8-bin histogram of V;
* local: FPFH (Fast Point Feature Histograms, Open3D) on a voxel-downsampled,
  centred cloud with estimated normals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d
from matplotlib.colors import rgb_to_hsv

VOXEL = 0.003
NORMAL_RADIUS = 2.5 * VOXEL
FPFH_RADIUS = 6 * VOXEL
V_BINS = 8
MIN_POINTS = 25  # fewer points: too small to describe


@dataclass
class Described:
    """A centred, downsampled cloud with its descriptors."""

    points: np.ndarray  # (M, 3), xy centred, z above the support
    fpfh: np.ndarray  # (M, 33)
    extents: np.ndarray  # (3,) sorted descending, metres
    color: np.ndarray  # (2 + V_BINS,) mean S, mean V, V histogram

    @property
    def global_vector(self) -> np.ndarray:
        return np.concatenate([self.extents, self.color])


def principal_extents(pts: np.ndarray) -> np.ndarray:
    """Height and the two in-plane principal extents (1–99 percentiles), sorted."""
    xy = pts[:, :2] - pts[:, :2].mean(axis=0)
    if len(pts) < 3:
        return np.zeros(3)
    _, vecs = np.linalg.eigh(np.cov(xy.T))
    proj = xy @ vecs
    inplane = np.ptp(np.percentile(proj, [1, 99], axis=0), axis=0)
    height = np.percentile(pts[:, 2], 99) - min(0.0, float(np.percentile(pts[:, 2], 1)))
    return np.sort(np.array([height, *inplane]))[::-1]


def color_descriptor(rgb: np.ndarray) -> np.ndarray:
    hsv = rgb_to_hsv(np.clip(rgb, 0, 1))
    hist, _ = np.histogram(hsv[:, 2], bins=V_BINS, range=(0, 1))
    hist = hist / max(1, hist.sum())
    return np.concatenate([[hsv[:, 1].mean(), hsv[:, 2].mean()], hist])


def to_cloud(pts: np.ndarray) -> o3d.geometry.PointCloud:
    return o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))


def describe_points(pts: np.ndarray, rgb: np.ndarray, viewpoint: np.ndarray) -> Described | None:
    """Descriptors of an object's points; None when too few to describe.
    ``viewpoint`` is the camera position in the same frame (normals face it)."""
    if len(pts) < MIN_POINTS:
        return None
    centred = pts.copy()
    offset = np.array([*centred[:, :2].mean(axis=0), 0.0])
    centred -= offset
    pcd = to_cloud(centred).voxel_down_sample(VOXEL)
    if len(pcd.points) < 10:
        return None
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=NORMAL_RADIUS, max_nn=30))
    pcd.orient_normals_towards_camera_location(np.asarray(viewpoint, float) - offset)
    fpfh = o3d.pipelines.registration.compute_fpfh_feature(  # type: ignore[call-arg]
        pcd, o3d.geometry.KDTreeSearchParamHybrid(radius=FPFH_RADIUS, max_nn=100)
    )
    return Described(
        np.asarray(pcd.points).copy(),
        np.asarray(fpfh.data).T.copy(),
        principal_extents(pts),
        color_descriptor(rgb),
    )
