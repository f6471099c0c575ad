"""Top-down recognition of one object (one perception query).

1. Global matching: the nearest reference views by the global descriptor
   (sorted extents and colour) give a global score per shape.
2. Local matching for the best candidates: FPFH correspondences, RANSAC
   registration, ICP refinement, and a verification score, the mutual
   coverage between the object's points and the posed reference view (a
   partial view that merely fits inside a bigger model covers little of it).
3. Both combine into one score per shape; the best shape, its confidence,
   the runner-up, and the refined pose and orientation are returned.

Randomised steps are seeded from the query, so a query is reproducible.
"""

from __future__ import annotations

import time
import zlib
from dataclasses import dataclass, field

import numpy as np
import open3d as o3d
from scipy.spatial import cKDTree

from seeplan.perception import descriptors as D
from seeplan.perception.models import ModelDatabase, View
from seeplan.world.shapes import Orientation

SIGMA_EXTENT = 0.006  # metres
SIGMA_V = 0.08
SIGMA_S = 0.08
SIGMA_HIST = 0.35
CANDIDATE_SHAPES = 3
VIEWS_PER_SHAPE = 2
COVER_TOL = 0.004
GOOD_FIT = 0.6  # local score above which the registration's orientation is trusted
W_GLOBAL = 0.5
RANSAC_ITERATIONS = 400

QUIET = o3d.utility.VerbosityLevel.Error  # Open3D's warnings go to stdout, which holds results


@dataclass
class Recognition:
    shape: str
    confidence: float
    runner_up: tuple[str, float] | None
    orientation: Orientation | None  # refined by registration, when the fit is good
    pose: np.ndarray | None  # 4×4 support_from_reference-view, the refined pose
    scores: dict[str, dict[str, float]] = field(default_factory=dict)  # shape -> global/local/combined
    time_s: float = 0.0
    note: str = ""

    def to_json(self) -> dict:
        out = {
            "shape": self.shape,
            "confidence": round(self.confidence, 3),
            "orientation": self.orientation.value if self.orientation else None,
            "runner_up": (
                {"shape": self.runner_up[0], "confidence": round(self.runner_up[1], 3)}
                if self.runner_up else None
            ),
            "time_s": round(self.time_s, 4),
        }
        if self.note:
            out["note"] = self.note
        return out


def global_distances(db: ModelDatabase, q: np.ndarray) -> np.ndarray:
    """Squared normalised distance from a global vector to every view."""
    G = db.global_matrix()
    de = (G[:, :3] - q[:3]) / SIGMA_EXTENT
    ds = (G[:, 3] - q[3]) / SIGMA_S
    dv = (G[:, 4] - q[4]) / SIGMA_V
    dh = np.abs(G[:, 5:] - q[5:]).sum(axis=1) / SIGMA_HIST
    return (de**2).sum(axis=1) + ds**2 + dv**2 + dh**2


def _kabsch(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rigid transforms (…×4×4) taking point sets a onto b (…×k×3), least squares."""
    ca, cb = a.mean(axis=-2, keepdims=True), b.mean(axis=-2, keepdims=True)
    u, _, vt = np.linalg.svd(np.swapaxes(a - ca, -1, -2) @ (b - cb))
    d = np.sign(np.linalg.det(np.swapaxes(vt, -1, -2) @ np.swapaxes(u, -1, -2)))
    fix = np.broadcast_to(np.eye(3), d.shape + (3, 3)).copy()
    fix[..., 2, 2] = d
    R = np.swapaxes(vt, -1, -2) @ fix @ np.swapaxes(u, -1, -2)
    T = np.broadcast_to(np.eye(4), d.shape + (4, 4)).copy()
    T[..., :3, :3] = R
    T[..., :3, 3] = cb[..., 0, :] - (R @ ca[..., 0, :, None])[..., 0]
    return T


def _ransac(view: D.Described, query: D.Described, rng: np.random.Generator) -> np.ndarray:
    """RANSAC over mutual-nearest FPFH correspondences, seeded and vectorised.
    (Open3D's feature RANSAC is multi-threaded and not reproducible, so the
    hypotheses are drawn here with NumPy; Open3D computes the FPFH features
    and refines with ICP.)"""
    _, fwd = cKDTree(query.fpfh).query(view.fpfh)
    _, back = cKDTree(view.fpfh).query(query.fpfh)
    src = np.flatnonzero(back[fwd] == np.arange(len(fwd)))
    if len(src) < 3:
        src = np.arange(len(fwd))
    a, b = view.points[src], query.points[fwd[src]]
    picks = np.stack([rng.choice(len(src), 3, replace=False) for _ in range(RANSAC_ITERATIONS)])
    pa, pb = a[picks], b[picks]  # (K, 3, 3)
    da = np.linalg.norm(pa - np.roll(pa, 1, axis=1), axis=2)
    db = np.linalg.norm(pb - np.roll(pb, 1, axis=1), axis=2)
    # edge lengths must agree (as Open3D's edge-length checker) and not be degenerate
    ok = np.all(np.minimum(da, db) >= 0.9 * np.maximum(da, db), axis=1) & (da.min(axis=1) >= 2 * D.VOXEL)
    if not ok.any():
        return np.eye(4)
    T = _kabsch(pa[ok], pb[ok])  # (K', 4, 4)
    moved = np.einsum("kij,mj->kmi", T[:, :3, :3], a) + T[:, None, :3, 3]
    counts = (np.linalg.norm(moved - b[None], axis=2) < 1.5 * D.VOXEL).sum(axis=1)
    return T[int(np.argmax(counts))]


def _register(view: D.Described, query: D.Described, seed: int) -> tuple[np.ndarray, float]:
    """Pose the reference view onto the query; (transform, mutual coverage)."""
    reg = o3d.pipelines.registration
    initial = _ransac(view, query, np.random.default_rng(seed))
    src, tgt = D.to_cloud(view.points), D.to_cloud(query.points)
    with o3d.utility.VerbosityContextManager(QUIET):  # this call's warnings only, not the process's
        icp = reg.registration_icp(src, tgt, COVER_TOL, initial, reg.TransformationEstimationPointToPoint())
    T = icp.transformation
    posed = view.points @ T[:3, :3].T + T[:3, 3]
    d_q, _ = cKDTree(posed).query(query.points)
    d_m, _ = cKDTree(query.points).query(posed)
    c_q, c_m = float(np.mean(d_q < COVER_TOL)), float(np.mean(d_m < COVER_TOL))
    cover = 2 * c_q * c_m / (c_q + c_m) if c_q + c_m > 0 else 0.0
    return T, cover


def orientation_of_axis(axis: np.ndarray) -> Orientation:
    a = np.abs(axis)
    if a[2] >= max(a[0], a[1]):
        return Orientation.VERT
    return Orientation.HORIZ_X if a[0] >= a[1] else Orientation.HORIZ_Y


def query_seed(name: str, n_points: int) -> int:
    return zlib.crc32(f"{name}:{n_points}".encode()) & 0x7FFFFFFF


def recognise(
    db: ModelDatabase,
    pts: np.ndarray,
    rgb: np.ndarray,
    viewpoint: np.ndarray,
    name: str = "object",
) -> Recognition:
    """Recognise one object from its points (support frame) and colours."""
    start = time.perf_counter()
    q = D.describe_points(pts, rgb, viewpoint)
    if q is None:
        return _too_small(db, pts, rgb, start)
    d2 = global_distances(db, q.global_vector)
    shapes = db.shapes()
    best_view: dict[str, list[int]] = {}
    for i in np.argsort(d2, kind="stable"):
        best_view.setdefault(db.views[i].shape, []).append(int(i))
    g = {s: float(np.exp(-0.5 * d2[best_view[s][0]] / 4.0)) for s in shapes}
    candidates = sorted(shapes, key=lambda s: -g[s])[:CANDIDATE_SHAPES]
    seed = query_seed(name, len(pts))
    local = {s: 0.0 for s in shapes}
    fits: dict[str, tuple[np.ndarray, View]] = {}
    for s in candidates:
        for i in best_view[s][:VIEWS_PER_SHAPE]:
            T, cover = _register(db.views[i].described, q, seed)
            if cover > local[s]:
                local[s], fits[s] = cover, (T, db.views[i])
    combined = {s: W_GLOBAL * g[s] + (1 - W_GLOBAL) * local[s] for s in shapes}
    ranked = sorted(shapes, key=lambda s: (-combined[s], s))
    best = ranked[0]
    orientation, pose = None, None
    if best in fits:
        T, view = fits[best]
        pose = T
        if local[best] >= GOOD_FIT:
            orientation = orientation_of_axis(T[:3, :3] @ view.axis)
    return Recognition(
        best,
        combined[best],
        (ranked[1], combined[ranked[1]]) if len(ranked) > 1 else None,
        orientation,
        pose,
        {s: {"global": g[s], "local": local[s], "combined": combined[s]} for s in shapes},
        time.perf_counter() - start,
    )


def _too_small(db: ModelDatabase, pts: np.ndarray, rgb: np.ndarray, start: float) -> Recognition:
    """A clear low-confidence answer for an object too small to describe."""
    shapes = db.shapes()
    if len(pts) >= 3:
        qv = np.concatenate([D.principal_extents(pts), D.color_descriptor(rgb)])
        d2 = global_distances(db, qv)
        order = [db.views[i].shape for i in np.argsort(d2, kind="stable")]
        ranked = list(dict.fromkeys(order))
    else:
        ranked = shapes
    return Recognition(
        ranked[0], 0.05, (ranked[1], 0.02) if len(ranked) > 1 else None, None, None, {},
        time.perf_counter() - start, note=f"too few points ({len(pts)}) to describe",
    )
