"""Task files: the task-relevant objects with where the task says they are,
the goal and the bound on the plan length; derived from an instance, and
shipped for the paper's three instances."""

from __future__ import annotations

from collections.abc import Iterable
from importlib import resources

import yaml

from seeplan.world.task import Problem


def task_objects(p: Problem, declared: Iterable[str] = ()) -> list[str]:
    """The task's objects: those the instance declares (``task: true``), and
    any object the goal names (never a name's prefix)."""
    named = set(declared) & set(p.objects)
    named |= {o for _, o in p.goal.below} | {o for o, _ in p.goal.at} | {o for o, _ in p.goal.orientation}
    named |= {loc for loc, _ in p.goal.below if loc in p.init.is_at}
    named |= {loc for _, loc in p.goal.at if loc in p.init.is_at}
    for o in list(named):  # a task object in a stack: the whole column is named (on: says its order)
        named |= {x for x in p.objects if p.init.table_cell(x) == p.init.table_cell(o)}
    return sorted(named)


def _on(p: Problem, o: str) -> dict:
    below = p.init.is_at[o]
    return {"on": below} if below in p.init.is_at else {}


def task_dict(p: Problem, declared: Iterable[str] = ()) -> dict:
    return {
        "name": p.name,
        "objects": {o: {"near": p.init.table_cell(o), **_on(p, o)} for o in task_objects(p, declared)},
        "goal": p.goal.to_list(),
        "max_steps": p.max_steps,
    }


def task_yaml(p: Problem, declared: Iterable[str] = ()) -> str:
    return yaml.safe_dump(task_dict(p, declared), sort_keys=False, default_flow_style=None)


def packaged_task(name: str) -> str | None:
    """The shipped task file of a packaged instance, if any."""
    res = resources.files("seeplan.world").joinpath("task_files", f"{name}.yaml")
    return res.read_text(encoding="utf-8") if res.is_file() else None
