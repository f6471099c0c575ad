"""Recognition accuracy on rendered scenes: shared by the tests and `make bench`."""

from __future__ import annotations

import json
import tempfile
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from seeplan.files import save_figure  # noqa: E402
from seeplan.perception.io import read_scene_folder
from seeplan.perception.models import ModelDatabase
from seeplan.perception.perceive import perceive
from seeplan.perception.recognize import Recognition, recognise
from seeplan.scenes.scene import render_to_folder
from seeplan.world.catalogue import Catalogue, packaged_catalogue
from seeplan.world.shapes import Orientation
from seeplan.world.task import Instance


@dataclass
class Trial:
    truth_shape: str
    truth_orientation: str
    bottom_up_orientation: str
    recognition: Recognition


@dataclass
class Evaluation:
    catalogue: Catalogue  # the recognised shapes' (the model database's)
    trials: list[Trial] = field(default_factory=list)

    def accuracy(self, which: str = "combined") -> float:
        def pick(t: Trial) -> str:
            if which == "combined":
                return t.recognition.shape
            sc = t.recognition.scores
            return max(sorted(sc), key=lambda s: sc[s][which]) if sc else t.recognition.shape

        return float(np.mean([pick(t) == t.truth_shape for t in self.trials]))

    def orientation_accuracy(self) -> tuple[float, float]:
        """(bottom-up alone, refined by recognition where it is sure); an
        orientation that looks alike the true one (a cube's) is right."""
        def right(t: Trial, said: str) -> bool:
            shape = self.catalogue.shape(t.truth_shape)
            return shape.looks_alike(Orientation(said), Orientation(t.truth_orientation))

        bu = np.mean([right(t, t.bottom_up_orientation) for t in self.trials])
        ref = np.mean([
            right(t, t.recognition.orientation.value if t.recognition.orientation else t.bottom_up_orientation)
            for t in self.trials
        ])
        return float(bu), float(ref)

    def times(self) -> np.ndarray:
        return np.array([t.recognition.time_s for t in self.trials])

    def confusion(self) -> tuple[list[str], np.ndarray]:
        names = self.catalogue.names
        m = np.zeros((len(names), len(names)), int)
        for t in self.trials:
            m[names.index(t.truth_shape), names.index(t.recognition.shape)] += 1
        return names, m


def evaluate(
    db: ModelDatabase,
    instances: Iterable[Instance],
    noise_seed: int = 50_000,
    progress: Callable[[int], None] | None = None,
) -> Evaluation:
    """Render each instance, perceive it, recognise every object found in a true cell."""
    ev = Evaluation(db.catalogue)
    with tempfile.TemporaryDirectory() as tmp:
        for k, p in enumerate(instances):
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
    save_figure(fig, path)
    plt.close(fig)


@dataclass
class BottomUpScore:
    """Bottom-up perception against truth.json: objects matched by position."""

    catalogue: Catalogue = field(default_factory=packaged_catalogue)  # the scenes' shapes
    total: int = 0
    found: int = 0
    cell_ok: int = 0
    orientation_ok: int = 0
    false: int = 0
    ambiguous: int = 0
    times: list[float] = field(default_factory=list)

    def add(self, result, truth_objects: dict, match_radius: float = 0.06) -> None:
        """Score one scene (``result`` a Perception, ``truth_objects`` truth.json's objects)."""
        self.times.append(result.time_s)
        self.ambiguous += len(result.ambiguous)
        free = list(result.objects)
        for t in truth_objects.values():
            self.total += 1
            T = np.asarray(t["table_from_object"])
            shape = self.catalogue.shape(t["shape"])
            centre = (T @ np.array([0, 0, shape.length / 2000, 1.0]))[:2]
            dist = [float(np.linalg.norm(b.centroid[:2] - centre)) for b in free]
            if not dist or min(dist) > match_radius:
                continue
            b = free.pop(int(np.argmin(dist)))
            self.found += 1
            self.cell_ok += b.cell == t["cell"]
            self.orientation_ok += shape.looks_alike(b.orientation, Orientation(t["orientation"]))
        self.false += len(free)


def score_bottom_up(folders: Iterable[Path], catalogue: Catalogue | None = None) -> BottomUpScore:
    """Perceive each rendered scene folder (of ``catalogue``'s shapes) and score it against its truth."""
    score = BottomUpScore(catalogue or packaged_catalogue())
    for d in folders:
        truth = json.loads((d / "truth.json").read_text())["objects"]
        score.add(perceive(read_scene_folder(d)), truth)
    return score
