"""Bottom-up perception benchmark: accuracy on rendered scenes (the three
instances and 30 random seeded ones) and seconds per 640×480 frame; plus the
real Kinect frame from ../shared/data/pcl when present."""

from __future__ import annotations

import statistics
import sys
import tempfile
from pathlib import Path

from rich.console import Console
from rich.progress import track
from rich.table import Table

from seeplan.perception.evaluate import score_bottom_up
from seeplan.perception.io import read_input
from seeplan.perception.perceive import perceive
from seeplan.scenes.scene import render_to_folder
from seeplan.world.loader import load_instance
from seeplan.world.random_instances import random_instance

KINECT = Path(__file__).resolve().parents[2] / "shared/data/pcl/milk_cartoon_all_small_clorox.pcd"


def main() -> int:
    problems = [load_instance(f"instance{i}") for i in (1, 2, 3)]
    problems += [random_instance(900 + i) for i in range(30)]  # every shape in every orientation
    folders = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, p in enumerate(track(problems, description="render", transient=True)):
            d = Path(tmp) / p.name
            render_to_folder(p, d, seed=4000 + k)
            folders.append(d)
        sc = score_bottom_up(folders)
    n = sc.total
    t = Table(title=f"bottom-up perception on {len(problems)} rendered scenes")
    for col in ("objects", "found", "cell ok", "orientation ok", "false objects", "median s/frame", "max s/frame"):
        t.add_column(col, justify="right")
    t.add_row(str(n), f"{sc.found / n:.1%}", f"{sc.cell_ok / n:.1%}", f"{sc.orientation_ok / n:.1%}",
              str(sc.false), f"{statistics.median(sc.times):.3f}", f"{max(sc.times):.3f}")
    console = Console()
    console.print(t)
    if KINECT.is_file():
        cloud = read_input(KINECT)
        runs = [perceive(cloud) for _ in range(5)]
        hs = ", ".join(f"{b.height:.3f}" for b in runs[0].objects)
        console.print(f"real Kinect frame: {len(runs[0].objects)} objects, heights {hs} m, "
                      f"median {statistics.median(r.time_s for r in runs):.3f} s/frame")
    return 0


if __name__ == "__main__":
    sys.exit(main())
