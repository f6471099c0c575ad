"""Recognition accuracy on rendered scenes: shared by the tests and `make bench`."""

from __future__ import annotations

import json
import tempfile
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from seeplan.perception.io import read_scene_folder
from seeplan.perception.models import ModelDatabase
from seeplan.perception.perceive import perceive
from seeplan.perception.recognize import Recognition, recognise
from seeplan.scenes.scene import render_to_folder
from seeplan.world.shapes import CATALOGUE
from seeplan.world.task import Problem


@dataclass
class Trial:
    truth_shape: str
    truth_orientation: str
    bottom_up_orientation: str
    recognition: Recognition


@dataclass
class Evaluation:
    trials: list[Trial] = field(default_factory=list)

    def accuracy(self, which: str = "combined") -> float:
        def pick(t: Trial) -> str:
            if which == "combined":
                return t.recognition.shape
            sc = t.recognition.scores
            return max(sorted(sc), key=lambda s: sc[s][which]) if sc else t.recognition.shape

        return float(np.mean([pick(t) == t.truth_shape for t in self.trials]))

    def orientation_accuracy(self) -> tuple[float, float]:
        """(bottom-up alone, refined by recognition where it is sure)."""
        bu = np.mean([t.bottom_up_orientation == t.truth_orientation for t in self.trials])
        ref = np.mean([
            (t.recognition.orientation.value if t.recognition.orientation else t.bottom_up_orientation)
            == t.truth_orientation for t in self.trials
        ])
        return float(bu), float(ref)

    def times(self) -> np.ndarray:
        return np.array([t.recognition.time_s for t in self.trials])

    def confusion(self) -> tuple[list[str], np.ndarray]:
        names = sorted(CATALOGUE)
        m = np.zeros((len(names), len(names)), int)
        for t in self.trials:
            m[names.index(t.truth_shape), names.index(t.recognition.shape)] += 1
        return names, m


def evaluate(
    db: ModelDatabase,
    problems: Iterable[Problem],
    noise_seed: int = 50_000,
    progress: Callable[[int], None] | None = None,
) -> Evaluation:
    """Render each problem, perceive it, recognise every object found in a true cell."""
    ev = Evaluation()
    with tempfile.TemporaryDirectory() as tmp:
        for k, p in enumerate(problems):
            d = Path(tmp) / f"{k}"
            render_to_folder(p, d, seed=noise_seed + k)
            truth = {t["cell"]: t for t in json.loads((d / "truth.json").read_text())["objects"].values()}
            result = perceive(read_scene_folder(d))
            vp = result.support.frame_from_camera[:3, 3]
            for b in result.objects:
                t = truth.get(b.cell)
                if t is None:
                    continue
                rec = recognise(db, result.support.points[b.indices], result.cloud.rgb[b.indices], vp, b.name)
                ev.trials.append(Trial(t["shape"], t["orientation"], b.orientation.value, rec))
            if progress:
                progress(k)
    return ev


def save_confusion_png(ev: Evaluation, path: Path, title: str = "") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names, m = ev.confusion()
    short = [n.replace("aluprofil_", "").replace("_100", "") for n in names]
    fig, ax = plt.subplots(figsize=(7, 6), dpi=110)
    ax.imshow(m, cmap="Blues")
    for i in range(len(names)):
        for j in range(len(names)):
            if m[i, j]:
                ax.text(j, i, str(m[i, j]), ha="center", va="center",
                        color="white" if m[i, j] > m.max() / 2 else "black")
    ax.set_xticks(range(len(names)), short, rotation=45, ha="right")
    ax.set_yticks(range(len(names)), short)
    ax.set_xlabel("recognised")
    ax.set_ylabel("true shape")
    ax.set_title(title or f"recognition on {len(ev.trials)} objects: {ev.accuracy():.1%} correct")
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
