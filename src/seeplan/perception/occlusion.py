"""What a taller part hides from the camera: a point is hidden behind a part when the line of
sight from the camera to it passes through the part's footprint below the part's top.

Input: a calibrated look (``Perception``: its camera), parts of it, a point in the table frame.
Output: the nearest part that hides it, or None.  Used by tracking: a small blob where an object
was is taken for a piece of it only when a taller part hides the rest
(:func:`seeplan.perception.track.track`).
"""

from __future__ import annotations

import numpy as np

from seeplan.perception.localize import Blob
from seeplan.perception.perceive import Perception

MARGIN_M = 0.01  # around a part's footprint


def hidden_by(p: Perception, point: np.ndarray, parts: list[Blob]) -> Blob | None:
    """The one of ``parts`` (of the look ``p``) nearest the camera whose footprint (its longer
    extent across, about its centre) the line of sight to ``point`` crosses below its top; None
    when none hides it, or the look has no camera."""
    if p.cloud.camera is None:
        return None
    eye = p.cloud.camera.position
    ray = np.asarray(point, float) - eye
    flat = float(ray[:2] @ ray[:2])
    if flat <= 0:
        return None
    best: tuple[float, Blob] | None = None
    for x in parts:
        t = float(np.clip((np.asarray(x.centroid[:2]) - eye[:2]) @ ray[:2] / flat, 0.0, 1.0))
        at = eye + t * ray
        near = float(np.linalg.norm(at[:2] - x.centroid[:2])) < max(x.extents) / 2 + MARGIN_M
        if 0.0 < t < 1.0 and near and at[2] < x.height and (best is None or t < best[0]):
            best = (t, x)
    return best[1] if best else None
