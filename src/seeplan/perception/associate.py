"""Data association: task objects by distance to the task specification,
every other object ``sco1, sco2, …``.

Task file (YAML or JSON)::

    name: instance1
    objects:                      # the task's objects, and where the task says they are
      obj1: {near: loc_0x1}
      obj2: {near: loc_0x1, on: obj1}   # a stack at the start: obj2 rests on obj1
    goal:
      - below: [loc_2x1, obj1]
    max_steps: 3

Task objects are matched in name order, each to the foot of the nearest
unclaimed column within one pitch of its ``near`` cell, or (``on:``) to the
part the first look saw resting on the object it names.  The other objects are named in
reading order as the robot sees the table: front row first (increasing x),
and within a row from left to right (decreasing y); uncalibrated objects, by
distance from the camera.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Annotated

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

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
    on: str | None = None  # the task object it rests on, in a column at its cell


class TaskSpec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str = "perceived"
    objects: dict[str, TaskObject] = {}
    goal: list[GoalSpec] = []
    max_steps: Annotated[int, Field(ge=0, le=50)] = 3

    @model_validator(mode="after")
    def _stacks(self) -> TaskSpec:
        for name, t in self.objects.items():
            if t.on is None:
                continue
            below = self.objects.get(t.on)
            if below is None:
                raise ValueError(f"objects.{name}.on: {t.on!r} is not an object of the task")
            if below.near != t.near:
                raise ValueError(f"objects.{name}: on {t.on}, which is near {below.near}, not {t.near}")
            seen: set[str] = {name}
            x: str | None = t.on
            while x is not None:
                if x in seen:
                    raise ValueError(f"objects.{name}.on: the objects rest on one another in a cycle")
                seen.add(x)
                x = self.objects[x].on
            if sum(1 for u in self.objects.values() if u.on == t.on) > 1:
                raise ValueError(f"objects.{name}.on: two objects rest on {t.on}")
        return self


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


def named_near(task: TaskSpec | None) -> dict[str, int]:
    """cell -> how many task objects the task says are near it."""
    out: dict[str, int] = {}
    for t in (task.objects.values() if task else ()):
        out[t.near] = out.get(t.near, 0) + 1
    return out


def stack_questions(task: TaskSpec | None) -> list[str]:
    """Task objects near one cell that are not one chain of ``on:``: which is on which cannot be seen."""
    out = []
    by_cell: dict[str, list[str]] = {}
    for name, t in sorted(task.objects.items() if task else ()):
        by_cell.setdefault(t.near, []).append(name)
    for cell, names in sorted(by_cell.items()):
        roots = [n for n in names if task.objects[n].on is None]  # type: ignore[union-attr]
        if len(roots) > 1:
            out.append(f"{cell}: the task names {', '.join(roots)} near it, so they are stacked; "
                       f"say which rests on which (on:) in the task file")
    return out


def _column(b: Blob) -> int:
    k, x = 0, b
    while x.rests_on is not None:
        k, x = k + 1, x.rests_on
    return k


def name_objects(blobs: list[Blob], task: TaskSpec | None, grid: Grid | None) -> None:
    """Give every blob its name (in place): a task object at the foot of the column nearest its
    ``near`` cell, or on the part its ``on:`` names; the rest ``sco1, sco2, ...`` in reading order
    (bottom first in a column), never a name the task gives."""
    claimed: dict[str, int] = {}
    objects = task.objects if task else {}
    order = sorted(objects, key=lambda n: (_depth(objects, n), n))
    for name in order:
        where = objects[name].near
        cell = grid.cell(where) if grid else None
        if cell is None:
            raise PerceptionError(f"task: objects.{name}.near: {where!r} is not a cell of the grid")
        on = objects[name].on
        if on is not None:
            below = blobs[claimed[on]]
            best = next((i for i, b in enumerate(blobs) if b.rests_on is below and i not in claimed.values()), None)
            if best is None:
                raise PerceptionError(f"task: objects.{name}: on {on}, but no part is seen resting on {on}")
            claimed[name] = best
            blobs[best].name = name
            continue
        target = np.array(grid.centre(cell))  # type: ignore[union-attr]
        best, best_d = None, grid.pitch  # type: ignore[union-attr]
        for i, b in enumerate(blobs):
            d = float(np.linalg.norm(b.centroid[:2] - target))
            if i not in claimed.values() and b.rests_on is None and d <= best_d:
                best, best_d = i, d
        if best is None:
            question = next((q for q in stack_questions(task) if q.startswith(f"{where}:")), None)
            raise PerceptionError(f"task: {question}" if question else
                                  f"task: objects.{name}: no perceived object within {grid.pitch:.2f} m of {where}")  # type: ignore[union-attr]
        claimed[name] = best
        blobs[best].name = name
    rest = [i for i in range(len(blobs)) if i not in claimed.values()]
    if grid is not None:
        rest.sort(key=lambda i: (round(_foot(blobs[i]).centroid[0] / grid.pitch), -_foot(blobs[i]).centroid[1],
                                 _column(blobs[i])))
    else:
        rest.sort(key=lambda i: float(np.linalg.norm(blobs[i].centroid)))
    names = (f"sco{k}" for k in itertools.count(1) if f"sco{k}" not in objects)
    for i in rest:
        blobs[i].name = next(names)


def _depth(objects: dict[str, TaskObject], name: str) -> int:
    k, x = 0, objects[name].on
    while x is not None:
        k, x = k + 1, objects[x].on
    return k


def _foot(b: Blob) -> Blob:
    while b.rests_on is not None:
        b = b.rests_on
    return b
