"""The ``extents`` prior: the catalogue shapes that fit an object's
bottom-up size, before any recognition.

A shape fits a blob when, in some orientation, its nominal height and
footprint match the measured ones within the sensor's error at the blob's
distance z from the camera, taken from the Kinect model
(:mod:`seeplan.scenes.sensor`):

* σz(z) axial noise (Nguyen et al.) and ΔZ(z) = k z² one disparity step;
  σL(z) = lateral noise in pixels × z / f and one pixel p(z) = z / f.
* Height is measured as the 99th percentile of the point heights, so it
  reads high by about 2.33 σz: it must lie in
  [h − 3σz − ΔZ, h + 2.33σz + 3σz + ΔZ].
* Footprint extents are the 1st–99th percentile spans along and across the
  principal axis: each of the two edges spreads by 2.33 σL plus a mixed
  pixel, and thin parts (a bolt's shank behind its head) can lose 3σL + 2p;
  a span must lie in [a − 3σL − 2p, a·κ + 2(2.33σL + p) + 3σL], where κ = √2
  for a square footprint (its principal axis is arbitrary, up to the
  diagonal) and 1 otherwise.

Matching any orientation, not only the perceived one, keeps the true shape
a candidate when bottom-up perception gets the orientation wrong; the
checks are still decided in the perceived orientation, as the plan is.
"""

from __future__ import annotations

import math

import numpy as np

from seeplan.feasibility.priors import CandidatePrior
from seeplan.perception.localize import Blob
from seeplan.perception.perceive import Perception
from seeplan.scenes.sensor import SensorModel, axial_sigma, lateral_sigma_px
from seeplan.world.shapes import CATALOGUE, Orientation, Shape

HEIGHT_BIAS_SIGMAS = 2.33  # the 99th percentile of a normal error
SIGMAS = 3.0


def tolerances(z: float, fx: float) -> dict[str, float]:
    """The error terms in millimetres at distance ``z`` metres."""
    sz = float(axial_sigma(np.array(z), np.array(0.0))) * 1000
    dz = SensorModel().disparity_k * z * z * 1000
    px = z / fx * 1000
    sl = float(lateral_sigma_px(np.array(0.0))) * px
    return {"sigma_z": sz, "step_z": dz, "sigma_l": sl, "pixel": px}


def fits(shape: Shape, height_mm: float, extents_mm: tuple[float, float], tol: dict[str, float]) -> bool:
    """Whether ``shape`` in some orientation matches the measured size."""
    sz, dz, sl, px = tol["sigma_z"], tol["step_z"], tol["sigma_l"], tol["pixel"]
    long_, short = max(extents_mm), min(extents_mm)
    for r in Orientation:
        h = shape.height(r)
        if not (h - SIGMAS * sz - dz <= height_mm <= h + (HEIGHT_BIAS_SIGMAS + SIGMAS) * sz + dz):
            continue
        a, b = sorted(shape.footprint(r), reverse=True)
        kappa = math.sqrt(2) if a == b else 1.0
        lo = SIGMAS * sl + 2 * px
        hi = 2 * (HEIGHT_BIAS_SIGMAS * sl + px) + SIGMAS * sl
        if a - lo <= long_ <= a * kappa + hi and b - lo <= short <= b * kappa + hi:
            return True
    return False


def blob_candidates(blob: Blob, camera_xyz: np.ndarray, fx: float) -> tuple[Shape, ...]:
    z = float(np.linalg.norm(blob.centroid - camera_xyz))
    tol = tolerances(z, fx)
    ext = (blob.extents[0] * 1000, blob.extents[1] * 1000)
    return tuple(s for s in CATALOGUE.values() if fits(s, blob.height * 1000, ext, tol))


def extents_prior(p: Perception) -> CandidatePrior:
    """Candidate shapes of every perceived object (an object nothing fits
    may be any catalogue shape)."""
    camera = p.support.frame_from_camera[:3, 3]
    fx = p.cloud.camera.intrinsics.fx if p.cloud.camera is not None else 525.0
    return CandidatePrior({b.name: blob_candidates(b, camera, fx) for b in p.objects})
