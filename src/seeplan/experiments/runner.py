"""One run: an instance × strategy × target × seed, in a worker process.

Module-level caches keep the model database and each instance's perceived
scene for the worker's lifetime.
"""

from __future__ import annotations

import time
import traceback
from pathlib import Path

from seeplan.experiments.config import RunSpec, Settings

_DB = None
_SCENES: dict[str, object] = {}


def _db():
    global _DB
    if _DB is None:
        from seeplan.perception import models

        _DB = models.get()
    return _DB


def _scene(scene_dir: Path):
    from seeplan.perception.scene import scene_problem

    key = str(scene_dir)
    if key not in _SCENES:
        start = time.perf_counter()
        sp = scene_problem(scene_dir)
        _SCENES[key] = (sp, time.perf_counter() - start)
    return _SCENES[key]


def execute(spec: RunSpec, settings: Settings, scene_dir: str | None) -> dict:
    """Run one cell's seed; never raises: failures are recorded."""
    from seeplan.feasibility.judge import TruthJudge
    from seeplan.feasibility.oracle import GroundTruth, Oracle
    from seeplan.feasibility.priors import simple_prior
    from seeplan.strategies import Options, run_strategy
    from seeplan.world.loader import load_instance

    rec: dict = {"instance": spec.instance, "strategy": spec.strategy, "target": spec.target,
                 "seed": spec.seed, "perception": settings.perception, "prior": settings.prior,
                 "status": "error",
                 "stats": None, "error": None}
    start = time.perf_counter()
    try:
        if settings.perception == "scene":
            from seeplan.feasibility.recognition import RecognitionSource

            from seeplan.endtoend.solve import scene_prior

            sp, bottom_up = _scene(Path(scene_dir))
            problem, truth = sp.problem, sp.truth
            oracle = Oracle(RecognitionSource(sp.perception, _db()))
            prior = scene_prior(settings.prior, sp)
            rec["bottom_up_s"] = round(bottom_up, 4)
        else:
            inst = load_instance(spec.instance)
            problem, truth = inst.problem, inst.shapes
            oracle = Oracle(GroundTruth(inst.shapes, latency=settings.query_latency))
            prior = simple_prior(settings.prior)
        options = Options(n_plans=spec.target, timeout=settings.timeout, seed=spec.seed, prior=prior)
        judge = TruthJudge(problem, truth) if truth is not None else None
        result = run_strategy(spec.strategy, problem, oracle, options, judge)
        rec["status"] = result.status.value
        rec["stats"] = result.stats_dict()
        rec["plan_lengths"] = sorted({len(jp.plan) for jp in result.plans})
    except Exception as e:  # a failing run is recorded, the others go on
        rec["error"] = f"{type(e).__name__}: {e}"
        rec["traceback"] = traceback.format_exc(limit=5)
    rec["wall_s"] = round(time.perf_counter() - start, 4)
    return rec
