"""Recognition benchmark: global-only, local-only and combined accuracy on 30
rendered scenes covering every shape in every orientation, the orientation
refinement, the time per query, and a confusion matrix (docs/confusion.png)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from seeplan.perception import models
from seeplan.perception.evaluate import evaluate, save_confusion_png
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.random_instances import covering_instances

OUT = Path(__file__).resolve().parents[1] / "docs" / "confusion.png"


def main() -> int:
    console = Console()
    db = models.get(packaged_catalogue())
    problems = covering_instances(30, seed=3000)
    with Progress(console=console, transient=True) as bar:
        job = bar.add_task("render, perceive, recognise", total=len(problems))
        ev = evaluate(db, problems, progress=lambda k: bar.update(job, completed=k + 1))
    t = ev.times()
    bu, ref = ev.orientation_accuracy()
    table = Table(title=f"recognition: {len(ev.trials)} objects in {len(problems)} scenes")
    for col in ("global only", "local only", "combined", "orientation bottom-up", "orientation refined",
                "median s/query", "p90 s/query"):
        table.add_column(col, justify="right")
    table.add_row(f"{ev.accuracy('global'):.1%}", f"{ev.accuracy('local'):.1%}", f"{ev.accuracy():.1%}",
                  f"{bu:.1%}", f"{ref:.1%}", f"{np.median(t):.3f}", f"{np.percentile(t, 90):.3f}")
    console.print(table)
    save_confusion_png(ev, OUT)
    console.print(f"confusion matrix: {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
