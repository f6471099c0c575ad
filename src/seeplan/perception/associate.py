"""Data association: task objects by distance to the task specification,
every other object ``sco1, sco2, …``.

Task file (YAML or JSON)::

    name: instance1
    objects:                      # the task's objects, and where the task says they are
      obj1: {near: loc_0x1}
    goal:
      - below: [loc_2x1, obj1]
    max_steps: 3

Task objects are matched in name order, each to the nearest unclaimed object
within one pitch of its ``near`` cell.  The other objects are named in
reading order as the robot sees the table: front row first (increasing x),
and within a row from left to right (decreasing y); uncalibrated objects, by
distance from the camera.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from seeplan.files import TooLarge, read_bounded
from seeplan.perception.cloud import PerceptionError
from seeplan.perception.localize import Blob
from seeplan.world.catalogue import TEXT_LIMIT
from seeplan.world.errors import first_error
from seeplan.world.grid import Grid
from seeplan.world.loader import GoalSpec, InstanceError
from seeplan.world.tasks import packaged_task
from seeplan.world.yamlfile import DuplicateKey, load_yaml


class TaskObject(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    near: str


class TaskSpec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str = "perceived"
    objects: dict[str, TaskObject] = {}
    goal: list[GoalSpec] = []
    max_steps: Annotated[int, Field(ge=0, le=50)] = 3


def load_task(path: Path) -> TaskSpec:
    """A task file, or the shipped task of a packaged instance by name."""
    shipped = None if path.exists() else packaged_task(str(path))
    try:
        text = shipped if shipped is not None else read_bounded(path, TEXT_LIMIT).decode("utf-8")
        data = load_yaml(text)
    except TooLarge:
        raise InstanceError(str(path), "", f"larger than {TEXT_LIMIT // 2**20} MB: not a task file") from None
    except OSError as e:
        raise InstanceError(str(path), "", f"cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise InstanceError(str(path), "", "not a text file (expected a YAML task file)") from None
    except DuplicateKey as e:
        raise InstanceError(str(path), "", str(e)) from None
    except yaml.YAMLError:
        raise InstanceError(str(path), "", "not valid YAML") from None
    if not isinstance(data, dict):
        raise InstanceError(str(path), "", "expected a mapping with objects, goal, max_steps")
    try:
        return TaskSpec.model_validate(data)
    except ValidationError as e:
        raise InstanceError(str(path), *first_error(e)) from None


def name_objects(blobs: list[Blob], task: TaskSpec | None, grid: Grid | None) -> None:
    """Give every blob its name (in place)."""
    claimed: set[int] = set()
    for name in sorted(task.objects if task else {}):
        where = task.objects[name].near  # type: ignore[union-attr]
        cell = grid.cell(where) if grid else None
        if cell is None:
            raise PerceptionError(f"task: objects.{name}.near: {where!r} is not a cell of the grid")
        target = np.array(grid.centre(cell))  # type: ignore[union-attr]
        best, best_d = None, grid.pitch  # type: ignore[union-attr]
        for i, b in enumerate(blobs):
            d = float(np.linalg.norm(b.centroid[:2] - target))
            if i not in claimed and d <= best_d:
                best, best_d = i, d
        if best is None:
            raise PerceptionError(
                f"task: objects.{name}: no perceived object within {grid.pitch:.2f} m of {where}"  # type: ignore[union-attr]
            )
        claimed.add(best)
        blobs[best].name = name
    rest = [i for i in range(len(blobs)) if i not in claimed]
    if grid is not None:
        rest.sort(key=lambda i: (round(blobs[i].centroid[0] / grid.pitch), -blobs[i].centroid[1]))
    else:
        rest.sort(key=lambda i: float(np.linalg.norm(blobs[i].centroid)))
    for k, i in enumerate(rest, start=1):
        blobs[i].name = f"sco{k}"
