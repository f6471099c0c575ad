"""The stability rule against MuJoCo, pair by pair.

For every (upper shape, orientation) on (lower shape, orientation) of the
catalogue: the lower stands alone on the table, the upper is placed as the
planner would place it, centred on the lower's footprint with its contact
face down, with a seeded placement error; the world runs for a while, and
physics calls the pair stable when in enough trials the upper ends near its
placed pose and still rests on the lower.  The parameters are fixed here and
stated in the help text; they are never tuned to agree with the rule.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from itertools import product
from pathlib import Path

import numpy as np

from seeplan.cache import cached_path, content_key, fetch
from seeplan.files import load_json, write_atomic
from seeplan.physics.models import build
from seeplan.physics.tolerance import GAP_M, SHIFT_MM, TURN_DEG
from seeplan.pool import run_all
from seeplan.scenes.placement import object_pose, placed_on
from seeplan.world.catalogue import Catalogue
from seeplan.world.geometry import stable
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.stability import (
    FORMAT,
    StabilityRelation,
    needed,
    packaged_relation,
    packaged_relation_text,
    parse_relation,
)

PARAMETERS_TRIALS = 20

VERSION = 2


@dataclass(frozen=True)
class Parameters:
    trials: int = 20
    offset_mm: float = 5.0  # placement error, uniform in ±offset per axis from the support's centre
    yaw_deg: float = 5.0  # and in ±yaw about the vertical
    duration_s: float = 2.0
    max_shift_mm: float = SHIFT_MM  # the upper ends within this of its placed pose ...
    max_turn_deg: float = TURN_DEG  # ... and this rotation, still resting on the lower (physics/tolerance)
    min_share: float = 0.95  # in at least this share of the trials
    friction: float = 0.5
    timestep_s: float = 0.001
    gap_mm: float = GAP_M * 1000  # released this far above its support
    seed: int = 0

    @property
    def min_stable(self) -> int:
        return needed(self.trials, self.min_share)


PARAMETERS = Parameters()


@dataclass(frozen=True)
class PairResult:
    upper: str
    upper_orientation: str
    lower: str
    lower_orientation: str
    rule: bool
    physics: bool
    trials_stable: int
    max_displacement_mm: float
    trials: int = PARAMETERS_TRIALS

    @property
    def agrees(self) -> bool:
        return self.rule == self.physics


def items(catalogue: Catalogue) -> list[tuple[Shape, Orientation]]:
    """Every (shape, orientation) of the catalogue (24 for the packaged one)."""
    return [(catalogue.shape(s), r) for s in catalogue.names for r in Orientation]


def pairs(catalogue: Catalogue) -> list[tuple[Shape, Orientation, Shape, Orientation]]:
    """The n × n (shape, orientation) pairs, upper first (576 for the packaged catalogue)."""
    every = items(catalogue)
    return [(u, ru, lo, rl) for (u, ru), (lo, rl) in product(every, every)]


def rotation_deg(a: np.ndarray, b: np.ndarray) -> float:
    c = (np.trace(a.T @ b) - 1) / 2
    return math.degrees(math.acos(float(np.clip(c, -1.0, 1.0))))


def touching(model, data, b1: int, b2: int) -> bool:
    for i in range(data.ncon):
        c = data.contact[i]
        bodies = {int(model.geom_bodyid[c.geom1]), int(model.geom_bodyid[c.geom2])}
        if bodies == {b1, b2}:
            return True
    return False


def run_pair(upper: Shape, r_u: Orientation, lower: Shape, r_l: Orientation,
             p: Parameters = PARAMETERS) -> PairResult:
    import mujoco  # lazy: MuJoCo is the optional physics extra

    rng = np.random.default_rng([p.seed, *(ord(c) for c in f"{upper.name}{r_u}{lower.name}{r_l}")])
    lower_pose = object_pose(lower, r_l, np.zeros(2), 0.0, 0.0)
    ok, worst = 0, 0.0
    for _ in range(p.trials):
        offset = rng.uniform(-1, 1, 2) * p.offset_mm / 1000
        yaw = float(rng.uniform(-1, 1) * p.yaw_deg)
        pose = placed_on(lower, r_l, lower_pose, upper, r_u, offset, yaw, p.gap_mm / 1000)
        model, data = build([("lower", lower, lower_pose), ("upper", upper, pose)])
        model.opt.timestep = p.timestep_s
        mujoco.mj_forward(model, data)
        ub, lb = model.body("upper").id, model.body("lower").id
        start_pos, start_rot = data.xipos[ub].copy(), data.ximat[ub].reshape(3, 3).copy()
        mujoco.mj_step(model, data, nstep=int(round(p.duration_s / p.timestep_s)))
        shift = float(np.linalg.norm(data.xipos[ub] - start_pos)) * 1000
        turn = rotation_deg(start_rot, data.ximat[ub].reshape(3, 3))
        worst = max(worst, shift)
        ok += shift <= p.max_shift_mm and turn <= p.max_turn_deg and touching(model, data, ub, lb)
    return PairResult(upper.name, r_u.value, lower.name, r_l.value, stable(upper, r_u, lower, r_l),
                      ok >= p.min_stable, ok, round(worst, 2), p.trials)


def _content(catalogue: Catalogue, p: Parameters) -> dict:
    return {"v": VERSION, "p": asdict(p), "catalogue": catalogue.content_hash}


def cache_key(catalogue: Catalogue, p: Parameters = PARAMETERS) -> str:
    return content_key(**_content(catalogue, p))


def cache_path(catalogue: Catalogue, p: Parameters = PARAMETERS) -> Path:
    return cached_path("physics", ".json", **_content(catalogue, p))


def _job(u: Shape, ru: Orientation, lo: Shape, rl: Orientation, p: Parameters) -> dict:
    return asdict(run_pair(u, ru, lo, rl, p))


def quick_pairs(catalogue: Catalogue) -> list[tuple[Shape, Orientation, Shape, Orientation]]:
    """n of the pairs: every (shape, orientation) once as the upper, on a lower spread over the rest."""
    every, n = pairs(catalogue), len(items(catalogue))
    return [every[i * n + (i * 7) % n] for i in range(n)]


def compute(catalogue: Catalogue, progress: Callable[[int, int], None] | None = None, workers: int | None = None,
            subset: list | None = None, p: Parameters = PARAMETERS) -> list[PairResult]:
    """Every pair (or ``subset``), in a process pool; ``progress(done, total)`` after each.
    The workers get the shapes themselves (meshes included), never a file name."""
    jobs = [(*pair, p) for pair in (subset or pairs(catalogue))]
    out: list[PairResult] = []
    for k, rec in enumerate(run_all(_job, jobs, workers, ordered=True)):
        out.append(PairResult(**rec))
        if progress:
            progress(k + 1, len(jobs))
    return out


def relation_json(results: list[PairResult], catalogue: Catalogue, p: Parameters = PARAMETERS) -> dict:
    """The results as a ``relation.json`` (:mod:`seeplan.world.stability`), the rule's verdict beside each."""
    return {"format": FORMAT, "catalogue": {"name": catalogue.name, "content_hash": catalogue.content_hash},
            "parameters": {**asdict(p), "version": VERSION},
            "pairs": [{"upper": r.upper, "upper_orientation": r.upper_orientation, "lower": r.lower,
                       "lower_orientation": r.lower_orientation, "trials": r.trials, "stood": r.trials_stable,
                       "stands": r.physics, "rule": r.rule, "max_displacement_mm": r.max_displacement_mm}
                      for r in results]}


def _results(data: dict) -> list[PairResult]:
    return [PairResult(r["upper"], r["upper_orientation"], r["lower"], r["lower_orientation"], r["rule"],
                       r["stands"], r["stood"], r["max_displacement_mm"], r["trials"]) for r in data["pairs"]]


def _same_parameters(data: dict, p: Parameters) -> bool:
    return data.get("parameters") == {**asdict(p), "version": VERSION}


def load(catalogue: Catalogue, p: Parameters = PARAMETERS, path: Path | None = None) -> list[PairResult] | None:
    """The cached table of ``catalogue`` at ``p``, or None if missing, stale or not a whole relation."""
    path = path or cache_path(catalogue, p)
    try:
        text = path.read_text(encoding="utf-8")
        parse_relation(text, str(path), catalogue)  # whole, of this catalogue, every pair
        data = load_json(text)
        return _results(data) if _same_parameters(data, p) else None
    except (OSError, ValueError, KeyError, TypeError):
        return None


def save(results: list[PairResult], catalogue: Catalogue, p: Parameters = PARAMETERS,
         path: Path | None = None) -> None:
    blob = json.dumps(relation_json(results, catalogue, p), indent=0)
    write_atomic(path or cache_path(catalogue, p), lambda f: f.write(blob.encode()))


def table(catalogue: Catalogue, progress: Callable[[int, int], None] | None = None, use_cache: bool = True,
          p: Parameters = PARAMETERS, workers: int | None = None) -> tuple[list[PairResult], bool]:
    """The table: the packaged one, or from the cache when there, else
    computed (on ``workers`` processes) and cached (second value: it was not computed now)."""
    if use_cache:
        if p == PARAMETERS and packaged_relation(catalogue) is not None:
            return _results(json.loads(packaged_relation_text())), True
    results, cached, _ = fetch(cache_path(catalogue, p), (lambda path: load(catalogue, p, path)) if use_cache
                               else (lambda path: None), lambda: compute(catalogue, progress, workers, p=p),
                               lambda results, path: save(results, catalogue, p, path))
    return results, cached


def physics_relation(catalogue: Catalogue, progress: Callable[[int, int], None] | None = None,
                     p: Parameters = PARAMETERS) -> StabilityRelation:
    """The measured relation of ``catalogue`` (the packaged file, the cache, or computed now)."""
    if p == PARAMETERS:
        shipped = packaged_relation(catalogue)
        if shipped is not None:
            return shipped
    results, _ = table(catalogue, progress, p=p)
    return parse_relation(json.dumps(relation_json(results, catalogue, p)), "physics", catalogue, name="physics")
