"""Run an experiment: render the scenes, dispatch the runs not yet recorded,
append each result as it arrives, then write the table, figures and summary."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from seeplan.experiments.config import RunSpec, Settings, SettingsError, plan_runs
from seeplan.experiments.report import write_all
from seeplan.experiments.runner import execute
from seeplan.experiments.store import RunStore, claim_folder, folder_lock
from seeplan.feasibility.priors import simple_prior
from seeplan.planning.hitting import least_queries_hitting
from seeplan.world.loader import load_instance
from seeplan.world.task import Instance


def prepare(s: Settings, out: Path) -> None:
    """Create ``out``; refuse to mix results of different settings."""
    claim_folder(out, s.to_json(), ("timeout", "perception", "query_latency", "prior", "catalogue", "stability",
                                    "reach"), SettingsError, legacy={"reach": "rule"})


def render_scenes(s: Settings, out: Path) -> dict[str, str]:
    """One rendered scene per instance (seed 0), reused by every run."""
    if s.perception != "scene":
        return {}
    from seeplan.perception import models  # lazy, as below: only a run that perceives loads Open3D
    from seeplan.scenes.scene import render_to_folder

    models.get(s.catalogue)  # build the model database once, before the workers load it
    dirs = {}
    for inst in s.instances:
        d = out / "scenes" / inst
        if not (d / "depth.png").exists() or not (d / "task.yaml").exists():
            render_to_folder(load_instance(inst, s.catalogue), d, seed=0)
        dirs[inst] = str(d)
    return dirs


def instance_bounds(s: Settings, scenes: dict[str, str]) -> dict[str, int]:
    """The least possible queries to the first plan of each instance, under
    the experiment's prior (for a scene: its perceived state and prior)."""
    out = {}
    for inst in s.instances:
        if inst in scenes:
            from seeplan.adapters.priors import scene_prior
            from seeplan.perception.scene import scene_problem

            sp = scene_problem(Path(scenes[inst]), catalogue=s.catalogue)
            if sp.truth is None:
                continue
            truth = Instance(sp.problem.under(s.stability).under(s.reach), sp.truth)
            out[inst] = least_queries_hitting(truth, scene_prior(s.prior, sp.perception, sp.problem.catalogue)).bound
        else:
            out[inst] = least_queries_hitting(load_instance(inst, s.catalogue).under(s.stability).under(s.reach),
                                              simple_prior(s.prior)).bound
    return out


def run_experiment(
    s: Settings,
    out: Path,
    executor,
    on_result: Callable[[RunSpec, dict, int, int], None] | None = None,
) -> list[dict]:
    start = time.monotonic()
    prepare(s, out)
    with folder_lock(out, SettingsError):
        return _run(s, out, executor, on_result, start)


def _run(s: Settings, out: Path, executor, on_result, start: float) -> list[dict]:
    scenes = render_scenes(s, out)
    store = RunStore(out / "runs.jsonl")
    todo = [r for r in plan_runs(s) if r.key not in store]
    jobs = [(r, s, scenes.get(r.instance)) for r in todo]
    done = len(plan_runs(s)) - len(todo)
    specs = {r.key: r for r in todo}
    for rec in executor.run(execute, jobs):
        store.append(rec)
        done += 1
        if on_result:
            key = (rec["instance"], rec["strategy"], rec["target"], rec["seed"])
            on_result(specs[key], rec, done, len(plan_runs(s)))
    wanted = {r.key for r in plan_runs(s)}
    records = [rec for key, rec in store.records.items() if key in wanted]
    write_all(s, records, out, executor.name, time.monotonic() - start, instance_bounds(s, scenes))
    return records
