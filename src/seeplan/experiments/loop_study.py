"""The loop study: task success of the robot's loop under faults, closed
loop against the open-loop baseline, under each stability relation, per
task family.

Episode k draws its task from the families of the settings in turn
(``--tasks``): ``shallow``, seeded random task instances (3–8 objects; goals
that stack or place, so clearing and stacking are needed), and the deep
families of :mod:`seeplan.world.families` at the loop's sizes (towers of 3–5
among 16, two towers, a crowded tower, rearrangements of 4 and 6).  Each runs
at each fault level, as a closed-loop and an open-loop episode.  Resumable
like the other studies: one line per finished episode in ``runs.jsonl``; then
``runs.csv``, ``summary.md`` and ``fig_success.png``
(:mod:`seeplan.experiments.loop_report`).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import clingo

from seeplan.cache import cached_path, fetch
from seeplan.endtoend.faults import Faults, parse_faults
from seeplan.endtoend.loop import run_episode
from seeplan.endtoend.record import LoopSettings
from seeplan.experiments.loop_report import LEVELS, write_report
from seeplan.experiments.store import RunStore, claim_folder, folder_lock
from seeplan.feasibility.judge import truth_decide
from seeplan.files import write_atomic
from seeplan.perception import models
from seeplan.planning.facts import failing_check_atoms, problem_facts
from seeplan.planning.levers import allow_idle, spare_facts
from seeplan.planning.planner import Planner, read_encoding
from seeplan.world.catalogue import Catalogue, packaged_catalogue
from seeplan.world.families import DEEP, FAMILIES, Variant, family_instance
from seeplan.world.random_instances import random_task_instance
from seeplan.world.reach import RULE as REACH_RULE
from seeplan.world.reach import ReachRelation
from seeplan.world.stability import RULE, StabilityRelation
from seeplan.world.task import Instance, Plan

LOOP_SEED = 500_000  # far from the other studies' instance seeds
# the deep variants the loop runs: towers of 3-5 among 16, two towers, a crowded tower, rearrangements of 4 and 6
LOOP_VARIANTS: dict[str, tuple[Variant, ...]] = {
    "towers": DEEP["towers"][:3], "two-towers": DEEP["two-towers"], "crowded": DEEP["crowded"],
    "rearrange": DEEP["rearrange"][:2]}


class LoopStudyError(ValueError):
    """Bad settings or output folder (one line)."""


@dataclass(frozen=True)
class LoopStudySettings:
    episodes: int = 200  # per fault level and relation
    levels: tuple[str, ...] = LEVELS
    relations: tuple[StabilityRelation, ...] = ()
    strategy: str = "int"
    objects: tuple[int, int] = (3, 8)  # of the shallow tasks
    timeout: float = 120.0  # per episode
    catalogue: Catalogue | None = None
    tasks: tuple[str, ...] = FAMILIES  # the families, drawn in turn
    reach: ReachRelation = REACH_RULE  # what decides the reach checks of every episode

    def faults(self) -> list[Faults]:
        return [parse_faults(x) for x in self.levels]

    def to_json(self) -> dict:
        cat = self.catalogue or packaged_catalogue()
        return {"episodes": self.episodes, "levels": [f.label() for f in self.faults()],
                "relations": [r.label() for r in self.relations], "strategy": self.strategy,
                "objects": list(self.objects), "timeout": self.timeout, "catalogue": cat.content_hash,
                "tasks": list(self.tasks), "reach": self.reach.label()}

    def family(self, k: int) -> tuple[str, int]:
        """Episode k's family, and its index among that family's episodes."""
        return self.tasks[k % len(self.tasks)], k // len(self.tasks)


def record_key(rec: dict) -> tuple | None:
    try:
        return (str(rec["instance"]), str(rec["faults"]), str(rec["stability"]), str(rec["loop"]), int(rec["seed"]))
    except (KeyError, TypeError, ValueError):
        return None


@lru_cache(maxsize=4)
def _db(catalogue: Catalogue) -> models.ModelDatabase:
    return models.get(catalogue)  # once per worker process: loading it takes a second


SOLVABLE_CONFLICTS = 200_000  # the budget of the search for some plan (deep tasks: seconds)


def solvable(inst: Instance) -> bool:
    """Some plan of at most ``max_steps`` moves under the true shapes, found by clingo within a
    conflict budget: a count, not a time, so the instances a study draws never depend on the
    machine's speed or load.  The verdict is cached (:mod:`seeplan.cache`) under everything
    clingo is given: a resumed or repeated study draws its instances without searching again
    (a deep draw can take minutes)."""
    p = inst.problem
    settled = failing_check_atoms(truth_decide(inst), p.objects, model=p.check_model)

    def search() -> bool:
        planner = Planner(p, seed=0, settled=settled)
        allow_idle(planner, True)
        return isinstance(planner.attempt(p.max_steps, SOLVABLE_CONFLICTS), Plan)

    path = cached_path("solvable", ".json", encodings=_encodings(), facts=problem_facts(p), spare=spare_facts(p),
                       settled=[str(a) for a in settled], budget=SOLVABLE_CONFLICTS, clingo=clingo.__version__)
    verdict, _, _ = fetch(path, _read_verdict, search, _write_verdict)
    return verdict


@lru_cache(maxsize=1)
def _encodings() -> str:
    """Every encoding the package ships (a change to any one draws afresh)."""
    return "\n".join(read_encoding(f.name) for f in sorted(resources.files("seeplan.planning").joinpath("encodings")
                                                           .iterdir(), key=lambda f: f.name) if f.name.endswith(".lp"))


def _write_verdict(verdict: bool, path: Path) -> None:
    write_atomic(path, lambda f: f.write(json.dumps({"solvable": verdict}).encode()))


def _read_verdict(path: Path) -> bool | None:
    try:
        v = json.loads(path.read_text()).get("solvable")
    except (OSError, ValueError, AttributeError):
        return None
    return v if isinstance(v, bool) else None


@lru_cache(maxsize=8)
def study_instance(k: int, s: LoopStudySettings) -> Instance:
    """The study's k-th instance (drawn once per process: each level and loop of an episode shares it), of its family (:meth:`LoopStudySettings.family`): the first of
    its seeds whose goal does not hold at the start and has a plan under every relation of the
    study (by the true shapes, :func:`solvable`), so that a failure is the loop's, never the
    task's.  A shallow task's seeds are ``LOOP_SEED + 1000 j + i``; a deep one's variant is the
    family's j-th in turn."""
    family, j = s.family(k)
    for i in range(1000 if family == "shallow" else 20):
        if family == "shallow":
            inst = random_task_instance(LOOP_SEED + 1000 * j + i, n_objects=s.objects, max_steps=6,
                                        catalogue=s.catalogue)
        else:
            variants = LOOP_VARIANTS[family]
            inst = family_instance(variants[j % len(variants)], LOOP_SEED + 1000 * j + i, s.catalogue,
                                   s.relations[0] if s.relations else RULE)
        inst = inst.under(s.reach)
        if inst.problem.goal.holds(inst.problem.init):
            continue
        if all(solvable(inst.under(r)) for r in s.relations or (RULE,)):
            return inst
    raise LoopStudyError(f"no solvable {family} instance among the seeds for episode {k}")


def episode_job(k: int, faults: Faults, relation: StabilityRelation, closed: bool, s: LoopStudySettings) -> dict:
    """One episode of the study (in a worker; never raises: an error is a record)."""
    inst = study_instance(k, s).under(relation)
    seed = LOOP_SEED + k
    settings = LoopSettings(strategy=s.strategy, faults=faults, seed=seed, closed=closed, timeout=s.timeout)
    base = {"instance": f"episode{k}", "task": inst.name, "family": s.family(k)[0], "faults": faults.label(),
            "stability": relation.label(), "reach": s.reach.label(), "loop": "closed" if closed else "open",
            "seed": seed,
            "objects": len(inst.problem.objects)}
    try:
        ep = run_episode(inst, settings, _db(inst.catalogue))
    except Exception as e:  # recorded, never lost
        return {**base, "success": False, "reason": f"error: {type(e).__name__}: {e}", "error": True}
    j = ep.to_json()
    replans = [st["plan_s"] for st in j["steps"][1:] if st.get("replanned") and st.get("plan_s") is not None]
    return {**base, **{k: j[k] for k in ("success", "reason", "moves", "replans", "queries", "looks", "first_plan",
                                          "collisions")},
            "replan_s": [round(x, 3) for x in replans],
            "wrong_recognitions": len(j["wrong_recognitions"]), "time_s": round(sum(j["time_s"].values()), 3),
            **{f"t_{k}": v for k, v in j["time_s"].items()}}


def planned(s: LoopStudySettings) -> list[tuple]:
    """Every episode of the study, episode by episode across the cells: a study stopped part way
    has as many episodes in each cell, give or take one."""
    return [(k, f, r, closed) for k in range(s.episodes) for f in s.faults() for r in s.relations
            for closed in (True, False)]


def _key(s: LoopStudySettings, job: tuple) -> tuple:
    k, f, r, closed = job
    return (f"episode{k}", f.label(), r.label(), "closed" if closed else "open", LOOP_SEED + k)


def run_study(s: LoopStudySettings, out: Path, executor,
              on_result: Callable[[dict, int, int], None] | None = None) -> list[dict]:
    """Every episode not yet in ``out/runs.jsonl``, appended as it ends; then the report."""
    if s.episodes < 1:
        raise LoopStudyError("--episodes must be at least 1")
    claim_folder(out, s.to_json(), ("levels", "relations", "strategy", "objects", "timeout", "catalogue", "tasks",
                                    "reach"), LoopStudyError, legacy={"reach": "rule"})
    with folder_lock(out, LoopStudyError):
        jobs = planned(s)
        records = RunStore(out / "runs.jsonl", key=record_key).run_missing(
            executor, episode_job, jobs, [_key(s, j) for j in jobs], (s,), on_result)
    write_report(s.strategy, s.tasks, records, out)
    return records



