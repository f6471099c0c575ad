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

import hashlib
import json
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from itertools import product
from pathlib import Path

import numpy as np

from seeplan.cache import cache_dir
from seeplan.files import write_atomic
from seeplan.physics.models import build
from seeplan.pool import run_all
from seeplan.scenes.placement import footprint_centre, object_pose
from seeplan.world.catalogue import Catalogue
from seeplan.world.geometry import stable
from seeplan.world.shapes import Orientation, Shape

VERSION = 1


@dataclass(frozen=True)
class Parameters:
    trials: int = 5
    offset_mm: float = 3.0  # placement error, uniform in ±offset per axis
    yaw_deg: float = 5.0  # and in ±yaw about the vertical
    duration_s: float = 2.0
    max_shift_mm: float = 5.0  # the upper ends within this of its placed pose ...
    max_turn_deg: float = 10.0  # ... and this rotation, still resting on the lower
    min_stable: int = 4  # in at least this many trials
    friction: float = 0.5
    timestep_s: float = 0.001
    gap_mm: float = 0.5  # released this far above its support
    seed: int = 0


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


def placed_on(lower: Shape, r_l: Orientation, lower_pose: np.ndarray, upper: Shape, r_u: Orientation,
              offset: np.ndarray, yaw: float, gap: float) -> np.ndarray:
    """The upper's pose as the planner places it: centred on the lower's
    footprint, its contact face down on the lower's top."""
    centre = lower_pose[:2, 3] if r_l is Orientation.VERT else footprint_centre(lower, lower_pose)
    top = lower_pose[2, 3] + (lower.height(r_l) / 1000 if r_l is Orientation.VERT else lower.depth / 2000)
    return object_pose(upper, r_u, centre + offset, top + gap, yaw)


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
                      ok >= p.min_stable, ok, round(worst, 2))


def cache_key(catalogue: Catalogue, p: Parameters = PARAMETERS) -> str:
    blob = json.dumps({"v": VERSION, "p": asdict(p), "catalogue": catalogue.content_hash}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def cache_path(catalogue: Catalogue, p: Parameters = PARAMETERS) -> Path:
    return cache_dir() / f"physics-{cache_key(catalogue, p)}.json"


def _job(u: Shape, ru: Orientation, lo: Shape, rl: Orientation) -> dict:
    return asdict(run_pair(u, ru, lo, rl))


def quick_pairs(catalogue: Catalogue) -> list[tuple[Shape, Orientation, Shape, Orientation]]:
    """n of the pairs: every (shape, orientation) once as the upper, on a lower spread over the rest."""
    every, n = pairs(catalogue), len(items(catalogue))
    return [every[i * n + (i * 7) % n] for i in range(n)]


def compute(catalogue: Catalogue, progress: Callable[[int, int], None] | None = None, workers: int | None = None,
            subset: list | None = None) -> list[PairResult]:
    """Every pair (or ``subset``), in a process pool; ``progress(done, total)`` after each.
    The workers get the shapes themselves (meshes included), never a file name."""
    jobs = list(subset or pairs(catalogue))
    out: list[PairResult] = []
    for k, rec in enumerate(run_all(_job, jobs, workers, ordered=True)):
        out.append(PairResult(**rec))
        if progress:
            progress(k + 1, len(jobs))
    return out


def load(path: Path) -> list[PairResult] | None:
    try:
        return [PairResult(**r) for r in json.loads(path.read_text())["pairs"]]
    except (OSError, ValueError, KeyError, TypeError):
        return None


def save(results: list[PairResult], catalogue: Catalogue, path: Path | None = None) -> None:
    path = path or cache_path(catalogue)
    blob = json.dumps({"key": cache_key(catalogue), "pairs": [asdict(r) for r in results]})
    write_atomic(path, lambda f: f.write(blob.encode()))


def table(catalogue: Catalogue, progress: Callable[[int, int], None] | None = None,
          use_cache: bool = True) -> tuple[list[PairResult], bool]:
    """The table, from the cache when there (second value: it was cached)."""
    cached = load(cache_path(catalogue)) if use_cache else None
    if cached is not None and len(cached) == len(pairs(catalogue)):
        return cached, True
    results = compute(catalogue, progress)
    save(results, catalogue)
    return results, False
