"""A perceived scene as a planning problem: bottom-up perception of a scene
folder with its task file gives the initial state, shapes unknown.

When the folder holds ``truth.json`` (rendered scenes do), the true shapes
are read by cell for evaluation only (the truth judge, validation);
strategies never see them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from seeplan.perception.associate import TaskSpec, load_task
from seeplan.perception.io import PerceptionError, calibrated, read_input
from seeplan.perception.perceive import Perception, perceive, to_problem
from seeplan.perception.rosbag import is_bag
from seeplan.world.catalogue import Catalogue, packaged_catalogue
from seeplan.world.shapes import Shape
from seeplan.world.stability import StabilityRelation
from seeplan.world.task import Problem
from seeplan.world.tasks import packaged_task


@dataclass
class ScenePlanning:
    problem: Problem
    perception: Perception
    task: TaskSpec
    truth: dict[str, Shape] | None  # the true shapes, when the scene says (evaluation only)

    @property
    def has_truth(self) -> bool:
        return self.truth is not None


def default_task_path(scene: Path) -> Path:
    return scene / "task.yaml"


def truth_shapes(scene: Path, perception: Perception, catalogue: Catalogue) -> dict[str, Shape] | None:
    """True shapes by perceived name, matched by cell, from truth.json (names of ``catalogue``)."""
    path = scene / "truth.json"
    if not path.is_file():
        return None
    try:
        objects = json.loads(path.read_text(encoding="utf-8"))["objects"]
        by_cell = {t["cell"]: catalogue.shape(t["shape"]) for t in objects.values()}
    except (ValueError, KeyError, TypeError):
        return None
    shapes = {b.name: by_cell[b.cell] for b in perception.objects if b.cell in by_cell}
    return shapes if len(shapes) == len(perception.objects) else None


def scene_problem(
    scene: Path,
    task_path: Path | None = None,
    *,
    topic: str | None = None,
    index: int | None = None,
    camera: Path | None = None,
    catalogue: Catalogue | None = None,
    stability: StabilityRelation | None = None,
) -> ScenePlanning:
    """Perceive a scene folder (or a frame of a ROS bag, calibrated by a
    ``camera.json``) and turn it into a planning problem of ``catalogue``'s
    shapes (default: the packaged ones), its stack checks decided by
    ``stability`` (default: the catalogue's)."""
    catalogue = catalogue or packaged_catalogue()
    bag = is_bag(scene)
    if not scene.is_dir() and not bag:
        raise PerceptionError(f"{scene}: not a scene folder or a ROS bag")
    if bag and camera is None:
        raise PerceptionError(f"{scene}: planning from a bag needs --camera camera.json (the table and grid)")
    if bag and task_path is None:
        raise PerceptionError(f"{scene}: planning from a bag needs --task")
    task_path = task_path or default_task_path(scene)
    if not task_path.is_file() and packaged_task(str(task_path)) is None:
        raise PerceptionError(f"{task_path}: missing task file (give --task)")
    task = load_task(task_path)
    cloud = read_input(scene, topic, index)
    if bag:
        cloud = calibrated(cloud, camera)  # type: ignore[arg-type]
    perception = perceive(cloud, task, catalogue)
    problem = to_problem(perception, task, str(scene), catalogue)
    problem = problem.under(stability) if stability is not None else problem
    return ScenePlanning(problem, perception, task, truth_shapes(scene, perception, catalogue))
