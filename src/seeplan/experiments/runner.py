"""One run: an instance × strategy × target × seed, in a worker process.

Module-level caches keep the model database and each instance's perceived
scene for the worker's lifetime.
"""

from __future__ import annotations

import time
import traceback
from pathlib import Path

from seeplan.endtoend.instance import plan_instance
from seeplan.endtoend.solve import scene_prior
from seeplan.experiments.config import RunSpec, Settings
from seeplan.feasibility.judge import TruthJudge
from seeplan.feasibility.oracle import Oracle
from seeplan.feasibility.priors import simple_prior
from seeplan.feasibility.recognition import RecognitionSource
from seeplan.perception import models
from seeplan.perception.models import ModelDatabase
from seeplan.perception.scene import ScenePlanning, scene_problem
from seeplan.strategies import Options, run_strategy
from seeplan.world.catalogue import Catalogue
from seeplan.world.loader import load_instance

_DBS: dict[str, ModelDatabase] = {}
_SCENES: dict[tuple[str, str], tuple[ScenePlanning, float]] = {}


def _db(catalogue: Catalogue) -> ModelDatabase:
    if catalogue.content_hash not in _DBS:
        _DBS[catalogue.content_hash] = models.get(catalogue)
    return _DBS[catalogue.content_hash]


def _scene(scene_dir: Path, catalogue: Catalogue) -> tuple[ScenePlanning, float]:
    key = (str(scene_dir), catalogue.content_hash)
    if key not in _SCENES:
        start = time.perf_counter()
        sp = scene_problem(scene_dir, catalogue=catalogue)
        _SCENES[key] = (sp, time.perf_counter() - start)
    return _SCENES[key]


def execute(spec: RunSpec, settings: Settings, scene_dir: str | None) -> dict:
    """Run one cell's seed; never raises: failures are recorded."""
    rec: dict = {"instance": spec.instance, "strategy": spec.strategy, "target": spec.target,
                 "seed": spec.seed, "perception": settings.perception, "prior": settings.prior,
                 "status": "error",
                 "stats": None, "error": None}
    start = time.perf_counter()
    try:
        if settings.perception == "scene":
            sp, bottom_up = _scene(Path(str(scene_dir)), settings.catalogue)
            options = Options(n_plans=spec.target, timeout=settings.timeout, seed=spec.seed,
                              prior=scene_prior(settings.prior, sp))
            oracle = Oracle(RecognitionSource(sp.perception, _db(settings.catalogue)))
            problem = sp.problem.under(settings.stability)
            judge = TruthJudge(problem, sp.truth) if sp.truth is not None else None
            result = run_strategy(spec.strategy, problem, oracle, options, judge)
            rec["bottom_up_s"] = round(bottom_up, 4)
        else:
            options = Options(n_plans=spec.target, timeout=settings.timeout, seed=spec.seed,
                              prior=simple_prior(settings.prior))
            inst = load_instance(spec.instance, settings.catalogue).under(settings.stability)
            result = plan_instance(inst, spec.strategy, options, settings.query_latency)
        rec["status"] = result.status.value
        rec["stats"] = result.stats_dict()
        rec["plan_lengths"] = sorted({len(jp.plan) for jp in result.plans})
    except Exception as e:  # a failing run is recorded, the others go on
        rec["error"] = f"{type(e).__name__}: {e}"
        rec["traceback"] = traceback.format_exc(limit=5)
    rec["wall_s"] = round(time.perf_counter() - start, 4)
    return rec
