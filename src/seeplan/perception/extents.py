"""The ``extents`` prior: the catalogue shapes that fit an object's
bottom-up size, before any recognition.

Occlusion, the projector's shadow and dark-surface dropout only ever remove
points, so a measured size is a lower bound of the true one, up to the
sensor's error.  A shape is therefore ruled out only when, in every
orientation, it is too small to produce what was seen: its nominal height or
one of its footprint spans, plus the error at the blob's distance z from the
camera taken from the Kinect model (:mod:`seeplan.scenes.sensor`), falls
short of the measured one.

* σz(z) axial noise (Nguyen et al.), ΔZ(z) = k z² one disparity step; σL(z)
  the lateral noise in pixels × z / f, and one pixel p(z) = z / f.
* Height is measured as the 99th percentile of the point heights, so it
  reads high by about 2.33 σz: it must be at most h + 2.33σz + 3σz + ΔZ.
* Footprint spans are the 1st–99th percentile extents along and across the
  principal axis: each of the two edges spreads by 2.33 σL plus a mixed
  pixel, so a span must be at most a·κ + 2(2.33σL + p) + 3σL, where κ = √2
  for a square footprint (its principal axis may run along the diagonal)
  and 1 otherwise.

Fitting any orientation, not only the perceived one, keeps the true shape a
candidate when bottom-up perception gets the orientation wrong; the checks
are still decided in the perceived orientation, as the plan is.  A standing
bolt (115 mm measured) then fits only the bolt, which blocks a reach; a
small object fits most of the catalogue and decides little.
"""

from __future__ import annotations

import math

import numpy as np

from seeplan.perception.localize import Blob
from seeplan.scenes.sensor import SensorModel, axial_sigma, lateral_sigma_px
from seeplan.world.catalogue import Catalogue
from seeplan.world.shapes import Orientation, Shape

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
    """Whether ``shape`` in some orientation is large enough to have produced
    the measured size."""
    sz, dz, sl, px = tol["sigma_z"], tol["step_z"], tol["sigma_l"], tol["pixel"]
    long_, short = max(extents_mm), min(extents_mm)
    for r in Orientation:
        if height_mm > shape.height(r) + (HEIGHT_BIAS_SIGMAS + SIGMAS) * sz + dz:
            continue
        a, b = sorted(shape.footprint(r), reverse=True)
        kappa = math.sqrt(2) if a == b else 1.0
        spread = 2 * (HEIGHT_BIAS_SIGMAS * sl + px) + SIGMAS * sl
        if long_ <= a * kappa + spread and short <= b * kappa + spread:
            return True
    return False


def blob_candidates(blob: Blob, camera_xyz: np.ndarray, fx: float, catalogue: Catalogue) -> tuple[Shape, ...]:
    z = float(np.linalg.norm(blob.centroid - camera_xyz))
    tol = tolerances(z, fx)
    ext = (blob.extents[0] * 1000, blob.extents[1] * 1000)
    return tuple(s for s in catalogue.shapes.values() if fits(s, blob.height * 1000, ext, tol))
