"""Rendering benchmark: seconds per 640×480 frame (median of 5 seeds) per
instance, noisy and ideal, and the table-plane residual of the noisy frames."""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np
from rich.console import Console
from rich.table import Table

from seeplan.scenes.folder import backproject
from seeplan.scenes.scene import render_state
from seeplan.scenes.sensor import SensorModel
from seeplan.world.loader import load_instance, packaged_instances

SEEDS = 5


def table_rms(frame, cam) -> float:
    pts_c = backproject(frame.depth_mm / 1000.0, cam)
    T = cam.table_from_camera
    pts = pts_c @ T[:3, :3].T + T[:3, 3]
    on = (frame.object_ids == -1) & np.isfinite(pts[..., 2]) & (np.abs(pts[..., 2]) < 0.02)
    on &= (pts_c[..., 2] > 0.6) & (pts_c[..., 2] < 1.0)
    return float(np.sqrt(np.mean(pts[on][:, 2] ** 2)))


def main() -> int:
    table = Table(title=f"render: seconds per frame, median of {SEEDS} seeds")
    for col in ("instance", "noisy s", "ideal s", "table residual ⟂ (mm, 0.6–1 m)"):
        table.add_column(col, justify="right")
    for name in packaged_instances():
        p = load_instance(name)
        times = {True: [], False: []}
        rms = []
        for seed in range(SEEDS):
            for ideal in (False, True):
                t0 = time.perf_counter()
                frame, cam, _ = render_state(p, seed=seed, sensor=SensorModel.ideal() if ideal else None)
                times[ideal].append(time.perf_counter() - t0)
                if not ideal:
                    rms.append(table_rms(frame, cam) * 1000)
        table.add_row(name, f"{statistics.median(times[False]):.3f}", f"{statistics.median(times[True]):.3f}",
                      f"{statistics.median(rms):.2f}")
    Console().print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
