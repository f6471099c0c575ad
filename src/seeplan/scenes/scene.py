"""Render a world state (an instance's initial state, or the state after a
plan) into a scene folder, with the matching task file ``task.yaml``."""

from __future__ import annotations

import shutil
import time
from dataclasses import replace
from pathlib import Path

from seeplan.files import commit_dir, staged_dir
from seeplan.scenes.camera import Camera
from seeplan.scenes.folder import write_scene
from seeplan.scenes.placement import place
from seeplan.scenes.render import Frame, render
from seeplan.scenes.sensor import SensorModel
from seeplan.world.loader import instance_to_dict
from seeplan.world.state import State
from seeplan.world.task import Instance
from seeplan.world.tasks import task_yaml


def render_state(
    instance: Instance,
    state: State | None = None,
    *,
    seed: int = 0,
    sensor: SensorModel | None = None,
    camera: Camera | None = None,
) -> tuple[Frame, Camera, list]:
    """A frame of ``state`` (default: the initial state), drawn with the true shapes."""
    problem = instance.problem
    state = state or problem.init
    camera = camera or Camera.default(problem.grid)
    sensor = sensor or SensorModel()
    placements = place(problem.grid, dict(instance.shapes), state, seed)
    return render(problem.grid, placements, camera, sensor, seed), camera, placements


def render_to_folder(
    instance: Instance,
    out: Path,
    *,
    state: State | None = None,
    seed: int = 0,
    ideal: bool = False,
    label: str = "initial state",
) -> float:
    """Render and write the scene folder; returns the rendering time in seconds."""
    problem = instance.problem
    sensor = SensorModel.ideal() if ideal else SensorModel()
    start = time.perf_counter()
    frame, camera, placements = render_state(instance, state, seed=seed, sensor=sensor)
    elapsed = time.perf_counter() - start
    as_dict = instance_to_dict(instance)
    if state is not None:
        as_dict["objects"] = {
            o: {**as_dict["objects"][o], "at": state.is_at[o], "orientation": state.ori_is[o].value}
            for o in problem.objects
        }
    meta = {"seed": seed, "ideal": ideal, "state": label}
    staged = staged_dir(out)  # written whole, then moved in: nothing half-written on failure
    try:
        write_scene(staged, frame, camera, problem.grid, as_dict, placements, meta)
        shown = problem if state is None else replace(problem, init=state)
        (staged / "task.yaml").write_text(task_yaml(shown, instance.task))
        commit_dir(staged, out)
    finally:
        shutil.rmtree(staged, ignore_errors=True)
    return elapsed
