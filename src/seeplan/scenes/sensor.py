"""The Kinect v1 depth error model (numpy only).

* axial noise, Nguyen, Izadi & Lovell (2012):
  σz(z, θ) = 0.0012 + 0.0019 (z − 0.4)² + 0.0001/√z · θ²/(π/2 − θ)²  metres;
* lateral noise σL = 0.8 + 0.035 θ/(π/2 − θ) pixels;
* disparity quantisation: steps of ΔZ ≈ 2.85e-3 · Z² (constant steps in 1/Z);
* no depth closer than 0.5 m; no depth at grazing incidence;
* depth rounded to millimetres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SensorModel:
    """Every effect can be switched off: ``SensorModel.ideal()``."""

    axial_noise: bool = True
    lateral_noise: bool = True
    quantise: bool = True
    shadows: bool = True
    grazing_cutoff_deg: float | None = 82.0
    min_range: float | None = 0.5
    material_dropout: bool = True
    color_noise: float = 2.0  # σ in 8-bit levels
    baseline: float = 0.075  # projector–camera distance along camera x, metres
    disparity_k: float = 2.85e-3

    @staticmethod
    def ideal() -> SensorModel:
        return SensorModel(False, False, False, False, None, None, False, 0.0)


def axial_sigma(z: np.ndarray, theta: np.ndarray) -> np.ndarray:
    theta = np.clip(theta, 0.0, np.radians(89.0))
    angular = 0.0001 / np.sqrt(np.maximum(z, 1e-6)) * theta**2 / (np.pi / 2 - theta) ** 2
    return 0.0012 + 0.0019 * (z - 0.4) ** 2 + angular


def lateral_sigma_px(theta: np.ndarray) -> np.ndarray:
    theta = np.clip(theta, 0.0, np.radians(89.0))
    return 0.8 + 0.035 * theta / (np.pi / 2 - theta)


def quantise_disparity(z: np.ndarray, k: float = 2.85e-3) -> np.ndarray:
    """Round depth to the Kinect's disparity steps (ΔZ ≈ k Z²)."""
    out = np.zeros_like(z)
    ok = z > 0
    out[ok] = 1.0 / (np.round((1.0 / z[ok]) / k) * k)
    return out


def to_millimetres(z: np.ndarray) -> np.ndarray:
    """Depth in metres to uint16 millimetres (0 = no measurement)."""
    mm = np.round(np.nan_to_num(z, nan=0.0) * 1000.0)
    return np.clip(mm, 0, 65535).astype(np.uint16)
