"""One run: an instance × strategy × target × seed, in a worker process.

A scene run plans as ``seeplan solve`` does (its correction loop included),
an oracle run as ``seeplan plan`` does.  Two bounded caches, keyed by the
catalogue's content (and the scene's folder), keep the model database and
each perceived scene for the worker's next runs.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import replace
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

from seeplan.endtoend.instance import plan_instance
from seeplan.experiments.config import RunSpec, Settings
from seeplan.feasibility.priors import simple_prior
from seeplan.strategies import Options
from seeplan.world.catalogue import Catalogue
from seeplan.world.loader import load_instance
from seeplan.world.stability import StabilityRelation

if TYPE_CHECKING:  # the perceived runs' machinery (Open3D) is loaded only by a run that perceives
    from seeplan.perception.models import ModelDatabase
    from seeplan.perception.scene import ScenePlanning


@lru_cache(maxsize=4)
def _db(catalogue: Catalogue) -> ModelDatabase:
    """The catalogue's model database (a Catalogue hashes by its content)."""
    from seeplan.perception import models

    return models.get(catalogue)


@lru_cache(maxsize=32)
def _scene(scene_dir: str, catalogue: Catalogue, stability: StabilityRelation) -> tuple[ScenePlanning, float]:
    """The perceived scene of a folder, and how long bottom-up perception took."""
    from seeplan.perception.scene import scene_problem

    start = time.perf_counter()
    sp = scene_problem(Path(scene_dir), catalogue=catalogue, stability=stability)
    return sp, time.perf_counter() - start


def execute(spec: RunSpec, settings: Settings, scene_dir: str | None) -> dict:
    """Run one cell's seed; never raises: failures are recorded."""
    rec: dict = {"instance": spec.instance, "strategy": spec.strategy, "target": spec.target,
                 "seed": spec.seed, "perception": settings.perception, "prior": settings.prior,
                 "status": "error",
                 "stats": None, "error": None}
    start = time.perf_counter()
    try:
        if settings.perception == "scene":
            from seeplan.endtoend.solve import solve_perceived

            sp, bottom_up = _scene(str(scene_dir), settings.catalogue, settings.stability)
            sp = replace(sp, problem=sp.problem.under(settings.reach))
            options = Options(n_plans=spec.target, timeout=settings.timeout, seed=spec.seed)
            solved = solve_perceived(sp, spec.strategy, options, _db, settings.prior)
            result = solved.result
            rec["bottom_up_s"] = round(bottom_up, 4)
            rec["corrections"] = [c.to_json() for c in solved.corrections]
        else:
            options = Options(n_plans=spec.target, timeout=settings.timeout, seed=spec.seed,
                              prior=simple_prior(settings.prior))
            inst = load_instance(spec.instance, settings.catalogue).under(settings.stability).under(settings.reach)
            result = plan_instance(inst, spec.strategy, options, settings.query_latency)
        rec["status"] = result.status.value
        rec["stats"] = result.stats_dict()
        rec["plan_lengths"] = sorted({len(jp.plan) for jp in result.plans})
    except Exception as e:  # a failing run is recorded, the others go on
        rec["error"] = f"{type(e).__name__}: {e}"
        rec["traceback"] = traceback.format_exc(limit=5)
    rec["wall_s"] = round(time.perf_counter() - start, 4)
    return rec
