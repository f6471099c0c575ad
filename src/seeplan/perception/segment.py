"""Find the supporting surface, remove it, and cluster what stands on it.

Calibrated input: points go to the table frame, are cropped to the grid plus
a margin and 0–0.6 m above the table, and the table plane is refined with
RANSAC near z = 0.  Uncalibrated input: several RANSAC planes are found in
the sensor's near range and the support is the upward-facing one with the
most points standing on it; the support frame has z along its normal and x
along the camera's view direction projected onto it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from seeplan.perception.cloud import Cloud, PerceptionError

MAX_HEIGHT = 0.60  # work volume above the support, metres: a tower of five of the catalogue's
# tallest standing parts (112.5 mm) is 0.56 m; at 0.40 a tower of five profiles lost its top
MIN_HEIGHT = 0.008  # points lower than this belong to the support
GRID_MARGIN = 0.10  # beyond the outer cell borders
NEAR_RANGE = (0.4, 1.2)  # uncalibrated: the sensor's near working range
PLANE_THRESHOLD = 0.005
MIN_SUPPORT_SIZE = 0.25  # an uncalibrated support is at least this wide both ways, metres
CLUSTER_EPS = 0.012
CLUSTER_MIN_POINTS = 12


@dataclass(frozen=True)
class Plane:
    """n·p + d = 0 in the input's reference frame, n toward the objects."""

    normal: np.ndarray
    d: float
    inliers: int

    def height(self, pts: np.ndarray) -> np.ndarray:
        return pts @ self.normal + self.d


@dataclass
class Support:
    """The support plane, the frame objects are reported in, and each valid
    point's coordinates in it (NaN elsewhere)."""

    plane: Plane  # in the table frame (calibrated) or camera frame
    frame_from_camera: np.ndarray  # 4×4
    points: np.ndarray  # (N, 3) in the support frame, heights corrected to the plane
    in_volume: np.ndarray  # (N,) inside the work volume


def _refit(pts: np.ndarray, n: np.ndarray, d: float, threshold: float) -> tuple[np.ndarray, float, np.ndarray]:
    """Least-squares refits on the inliers until the inlier set is stable: the
    fixed point does not depend on where it started, so the result is
    deterministic whatever RANSAC's thread scheduling did."""
    idx = np.flatnonzero(np.abs(pts @ n + d) < threshold)
    for _ in range(20):
        if len(idx) < 3:
            break
        centre = pts[idx].mean(axis=0)
        normal = np.linalg.svd(pts[idx] - centre, full_matrices=False)[2][2]
        n = normal if normal @ n > 0 else -normal
        d = -float(n @ centre)
        new = np.flatnonzero(np.abs(pts @ n + d) < threshold)
        if np.array_equal(new, idx):
            break
        idx = new
    return n, d, idx


def _ransac(pts: np.ndarray, threshold: float, iterations: int = 300) -> tuple[np.ndarray, float, np.ndarray]:
    """Open3D's RANSAC plane, then least-squares refits to a stable inlier set (whatever
    plane of the support RANSAC's draws found; Open3D's global generator is left alone)."""
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
    (a, b, c, d), _ = pcd.segment_plane(threshold, 3, iterations)
    n = np.array([a, b, c])
    s = np.linalg.norm(n)
    return _refit(pts, n / s, d / s, threshold)


def _transform(T: np.ndarray, pts: np.ndarray) -> np.ndarray:
    return pts @ T[:3, :3].T + T[:3, 3]


def calibrated_support(cloud: Cloud) -> Support:
    assert cloud.camera is not None and cloud.grid is not None
    g = cloud.grid
    T = cloud.camera.table_from_camera
    valid = cloud.valid()
    pts = np.full_like(cloud.xyz, np.nan)
    pts[valid] = _transform(T, cloud.xyz[valid])
    lo = -g.pitch / 2 - GRID_MARGIN
    in_xy = (
        (pts[:, 0] >= lo) & (pts[:, 0] <= (g.rows - 0.5) * g.pitch + GRID_MARGIN)
        & (pts[:, 1] >= lo) & (pts[:, 1] <= (g.cols - 0.5) * g.pitch + GRID_MARGIN)
    )
    near_table = valid & in_xy & (np.abs(pts[:, 2]) < 0.02)
    if near_table.sum() < 100:
        raise PerceptionError(f"{cloud.source}: no table plane found near the calibrated table frame")
    # the calibration says the table is z = 0: refit from there (deterministic)
    n, d, idx = _refit(pts[near_table], np.array([0.0, 0.0, 1.0]), 0.0, PLANE_THRESHOLD)
    if n[2] < 0.95 or len(idx) < 0.3 * near_table.sum():
        raise PerceptionError(f"{cloud.source}: no table plane found near the calibrated table frame")
    plane = Plane(n, float(d), int(len(idx)))
    h = plane.height(np.nan_to_num(pts))
    corrected = pts.copy()
    corrected[:, 2] = h
    in_volume = valid & in_xy & (h > -0.01) & (h < MAX_HEIGHT)
    return Support(plane, T, corrected, in_volume)


def _frame_on_plane(n: np.ndarray, d: float, origin_hint: np.ndarray) -> np.ndarray:
    """support_from_camera with z = n and x = the camera's view direction on the plane."""
    o = origin_hint - (origin_hint @ n + d) * n
    x = np.array([0.0, 0.0, 1.0]) - n[2] * n
    if np.linalg.norm(x) < 1e-6:
        x = np.array([1.0, 0.0, 0.0]) - n[0] * n
    x /= np.linalg.norm(x)
    y = np.cross(n, x)
    R = np.column_stack([x, y, n])  # camera_from_support rotation
    T = np.eye(4)
    T[:3, :3] = R.T
    T[:3, 3] = -R.T @ o
    return T


def uncalibrated_support(cloud: Cloud, max_planes: int = 4) -> Support:
    valid = cloud.valid()
    z = cloud.xyz[:, 2]
    near = valid & (z >= NEAR_RANGE[0]) & (z <= NEAR_RANGE[1])
    if near.sum() < 500:
        raise PerceptionError(f"{cloud.source}: too few points in the near range to find a surface")
    pts = cloud.xyz[near]
    sample = pts[:: max(1, len(pts) // 40000)]
    candidates = []
    remaining = sample
    for _ in range(max_planes):
        if len(remaining) < 500:
            break
        n, d, idx = _ransac(remaining, 0.01, 400)
        if len(idx) < 0.05 * len(sample):
            break
        inl = remaining[idx]
        if d < 0:  # orient the normal toward the camera (at the origin)
            n, d = -n, -d
        candidates.append((n, d, inl))
        remaining = np.delete(remaining, idx, axis=0)
    best, best_score = None, -1.0
    for n, d, inl in candidates:
        T = _frame_on_plane(n, d, inl.mean(axis=0))
        s_in = _transform(T, inl)
        s_all = _transform(T, sample)
        lo, hi = np.percentile(s_in[:, :2], [2, 98], axis=0)
        above = (s_all[:, 2] > 0.02) & (s_all[:, 2] < MAX_HEIGHT)
        inside = np.all((s_all[:, :2] >= lo) & (s_all[:, :2] <= hi), axis=1)
        upward = -n[1]  # camera y points down: an upward surface has n_y < 0
        score = float((above & inside).sum())
        big = bool(np.all(hi - lo >= MIN_SUPPORT_SIZE))
        if upward > 0.3 and big and score > best_score:
            best, best_score = (n, d, inl), score
    if best is None:
        raise PerceptionError(f"{cloud.source}: no plane found: no upward-facing surface in the near range")
    n, d, inl = best
    # refine on all near points close to the chosen plane
    close = near & (np.abs(np.nan_to_num(cloud.xyz) @ n + d) < 0.02)
    n, d, idx = _refit(cloud.xyz[close], n, d, PLANE_THRESHOLD)
    plane = Plane(n, float(d), int(len(idx)))
    T = _frame_on_plane(n, d, cloud.xyz[close][idx].mean(axis=0))
    pts_s = np.full_like(cloud.xyz, np.nan)
    pts_s[valid] = _transform(T, cloud.xyz[valid])
    lo, hi = np.percentile(pts_s[close][:, :2], [1, 99], axis=0)
    inside = np.all((np.nan_to_num(pts_s[:, :2]) >= lo - 0.05) & (np.nan_to_num(pts_s[:, :2]) <= hi + 0.05), axis=1)
    in_volume = near & inside & (pts_s[:, 2] > -0.01) & (pts_s[:, 2] < MAX_HEIGHT)
    return Support(plane, T, pts_s, in_volume)


def find_support(cloud: Cloud) -> Support:
    return calibrated_support(cloud) if cloud.calibrated else uncalibrated_support(cloud)


def cluster(support: Support, max_points: int = 15000) -> list[np.ndarray]:
    """Euclidean clusters (DBSCAN) of the points above the support: index
    arrays into the frame, largest first.  Large sets are clustered on a
    voxel grid (a third of the cluster distance) and mapped back."""
    above = support.in_volume & (support.points[:, 2] > MIN_HEIGHT)
    idx = np.flatnonzero(above)
    if len(idx) == 0:
        return []
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(support.points[idx]))
    if len(idx) > max_points:
        voxel = CLUSTER_EPS / 3
        down, _, traces = pcd.voxel_down_sample_and_trace(
            voxel, pcd.get_min_bound() - voxel, pcd.get_max_bound() + voxel
        )
        vlabels = np.asarray(down.cluster_dbscan(CLUSTER_EPS, max(3, CLUSTER_MIN_POINTS // 4)))
        labels = np.empty(len(idx), dtype=np.int64)
        for v, members in enumerate(traces):
            labels[np.asarray(members)] = vlabels[v]
    else:
        labels = np.asarray(pcd.cluster_dbscan(CLUSTER_EPS, CLUSTER_MIN_POINTS, print_progress=False))
    clusters = [idx[labels == k] for k in range(labels.max() + 1)]
    return sorted(clusters, key=lambda c: (-len(c), int(c[0])))
