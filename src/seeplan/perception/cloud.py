"""A frame of RGB-D input as points, and the error of bad perception input.

Errors are :class:`PerceptionError`, whose message is one line naming the
file and what is wrong with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seeplan.scenes.camera import Camera
from seeplan.world.grid import Grid


class PerceptionError(ValueError):
    """Bad perception input, or a scene that cannot be perceived."""


@dataclass
class Cloud:
    """Points in the camera frame (NaN where there is no depth), their colours
    in 0..1, the image shape when organized, and the calibration if known."""

    xyz: np.ndarray  # (N, 3)
    rgb: np.ndarray  # (N, 3)
    image_shape: tuple[int, int] | None
    camera: Camera | None
    grid: Grid | None
    source: str

    @property
    def calibrated(self) -> bool:
        return self.camera is not None

    @property
    def organized(self) -> bool:
        return self.image_shape is not None

    def valid(self) -> np.ndarray:
        return np.all(np.isfinite(self.xyz), axis=1) & (self.xyz[:, 2] > 0)
