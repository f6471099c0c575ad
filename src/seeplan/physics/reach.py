"""The reach relation, measured: does the hand, reaching a part, touch a
neighbour?

For every (neighbour shape, orientation) × (target shape, orientation) and
every neighbouring cell that could matter (:data:`seeplan.world.reach.SIDES`:
the cell in front, the front diagonals, left and right, in the approach
frame), ``trials`` seeded placements: the target stands in its cell, the
neighbour in the other, each placed with the stability table's error
(±5 mm, ±5 degrees) about its cell's centre on the table, settled; then
the hand reaches the target along its path, closes, and leaves with it
(:mod:`seeplan.physics.gripper`).  A trial touches when the hand, or the part
it carries, comes into contact with the neighbour (MuJoCo contacts: a
penetration, so a force); how far the neighbour moved is recorded beside it,
never counted (a lying round part rolls by itself).  The approach
runs along the grid's x axis (``horiz_x`` along it), or along the diagonal
between x and y for the diagonal sides.  A configuration whose neighbour
lies beside all that the hand sweeps, by more than ``skip_gap_mm``, is
recorded clear without a trial (:mod:`seeplan.physics.sweep`): about half of
them.  Within a trial, boxes that hold the hand and the part it carries are
laid along the path (:func:`seeplan.physics.sweep.hand_boxes`): a trial whose
neighbour, as placed, keeps farther than ``skip_gap_mm`` from all of them
touches nothing without a step, and where the hand is that far from every
part it moves without stepping the world (the world is at rest; a part that
rolls by itself rolls less, which the margin holds).  The full measurement
with these steps differs from the one without them in the touched count of
10 of its 28 800 reaches and in the verdict of 1 physical reach (a lying tube
raised diagonally, 1 of 10 to 0 of 10), and in none on the table, and takes
13 minutes on 2 cores instead of 28.  Every configuration is measured with the
neighbour on the table and raised on a pedestal (a box of its footprint, part of the table, so the hand
touching it is not counted) to each level of :data:`seeplan.world.reach.LEVELS`,
in each trial to a height drawn over the level's range for the catalogue
(:func:`level_ranges_mm`): the pedestal stands in for the parts under the
neighbour, whose own reaches are measured at their levels.  Blocking is not
monotone in height (a part raised far enough passes above the hand's path),
so a level is measured over its whole range, never at one end of it.  Written as ``reach.json`` (:mod:`seeplan.world.reach`).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass
from itertools import product
from pathlib import Path

import numpy as np

from seeplan.cache import cached_path, fetch
from seeplan.files import write_atomic
from seeplan.physics.carry import CLEAR_M
from seeplan.physics.gripper import HandDriver, hand_xml, path
from seeplan.physics.models import build
from seeplan.physics.sweep import hand_boxes, lateral_gap_mm, mesh_box, near_route
from seeplan.physics.towers import twin_key
from seeplan.pool import run_all
from seeplan.scenes.placement import footprint_centre, object_pose, vertical_span
from seeplan.world.catalogue import Catalogue
from seeplan.world.geometry import blocks
from seeplan.world.grid import COMPASS
from seeplan.world.hand import Hand, grasp, packaged_hand
from seeplan.world.reach import (
    FORMAT,
    FRONTS,
    LEVELS,
    SIDES,
    ReachRelation,
    needed,
    packaged_reach,
    parse_reach,
)
from seeplan.world.shapes import Orientation, Shape

VERSION = 4  # 2: the diagonal approaches measured (and since, reaches beside the hand's sweep unsimulated: same
# counts); 3: raised neighbours (the table's reaches as before, trial for trial); 4: a trial whose neighbour is
# clear of every box the hand passes through needs no step, and far from every part the hand moves without stepping
PITCH_M = 0.12  # the packaged grid's cell pitch


@dataclass(frozen=True)
class Parameters:
    trials: int = 10
    offset_mm: float = 5.0  # placement error of both parts about their cells' centres, per axis
    yaw_deg: float = 5.0  # and about the vertical
    settle_s: float = 0.3  # before the hand moves
    timestep_s: float = 0.002
    min_share: float = 0.95  # a reach is clear when at least this share of its trials touched nothing
    pitch_m: float = PITCH_M
    seed: int = 0
    skip_gap_mm: float = 20.0  # a neighbour this far beside all the hand sweeps is clear unsimulated (physics.sweep)


PARAMETERS = Parameters()


@dataclass(frozen=True)
class ReachResult:
    neighbour: str
    neighbour_orientation: str
    target: str
    target_orientation: str
    side: str
    trials: int
    touched: int  # trials in which the hand or the part touched the neighbour
    max_moved_mm: float | None  # the neighbour's largest displacement over the trials (a trial stops at its
    # first touch); None when not simulated
    rule: bool  # the paper's rule: the neighbour, in front, stands taller than 60 mm
    simulated: bool = True  # False: the neighbour lies beside all the hand sweeps, so no trial can touch it
    level: int = 0  # the neighbour's height, an index into Parameters.levels_mm

    def clear(self, min_share: float) -> bool:
        return self.trials - self.touched >= needed(self.trials, min_share)


def items(catalogue: Catalogue) -> list[tuple[Shape, Orientation]]:
    return [(catalogue.shape(s), r) for s in catalogue.names for r in Orientation]


Configuration = tuple[Shape, Orientation, Shape, Orientation, str, int]


def configurations(catalogue: Catalogue) -> list[Configuration]:
    """(neighbour, its orientation, target, its orientation, side, level): 24 × 24 × 10 × 5 for the
    packaged catalogue."""
    every = items(catalogue)
    return [(n, rn, t, rt, side, k) for k in range(len(LEVELS)) for (n, rn), (t, rt), side in
            product(every, every, SIDES)]


MAX_BELOW = 4  # the parts a neighbour at the top level may rest on, at most (a tower of five)


def level_ranges_mm(catalogue: Catalogue) -> list[tuple[float, float]]:
    """The heights a part at each level (:data:`seeplan.world.reach.LEVELS`) may rest at, from the
    catalogue's heights lying and standing: the table; one lying part; one standing; two lying; two
    parts up to :data:`MAX_BELOW` of any."""
    lying = [catalogue.shape(s).height(r) for s in catalogue.names for r in Orientation if r is not Orientation.VERT]
    standing = [catalogue.shape(s).height(Orientation.VERT) for s in catalogue.names]
    low, high = min(lying + standing), max(lying + standing)
    return [(0.0, 0.0), (min(lying), max(lying)), (min(standing), max(standing)),
            (2 * min(lying), 2 * max(lying)), (2 * low, MAX_BELOW * high)]


def _approach(side: str) -> int:
    """The measured approach's direction (:data:`seeplan.world.grid.COMPASS`): along the x axis,
    or the diagonal between x and y."""
    return 1 if SIDES[side][0] else 0


def _offset(side: str, pitch: float) -> np.ndarray:
    dx, dy = COMPASS[(_approach(side) + 4 + SIDES[side][1]) % 8]
    return np.array([dx * pitch, dy * pitch])


def _pedestal(shape: Shape, r: Orientation, xy: np.ndarray, height_m: float) -> str:
    """A box of the neighbour's footprint from the table up to ``height_m``, part of the table."""
    fx, fy = shape.footprint(r)
    return (f'<geom name="pedestal" type="box" pos="{xy[0]:.5f} {xy[1]:.5f} {height_m / 2:.5f}" '
            f'size="{fx / 2000:.5f} {fy / 2000:.5f} {height_m / 2:.5f}"/>')


def trial(hand: Hand, target: Shape, r_t: Orientation, neighbour: Shape | None, r_n: Orientation | None,
          side: str, rng: np.random.Generator, p: Parameters = PARAMETERS,
          raised_mm: tuple[float, float] = (0.0, 0.0)) -> tuple[bool, float, list[str]]:
    """One reach: (touched the neighbour, how far it moved in mm, the bodies touched); the
    neighbour raised to a height drawn over ``raised_mm``.  A neighbour clear of every box the
    hand passes through (:func:`seeplan.physics.sweep.near_route`) is not touched, with no step."""
    import mujoco  # lazy: MuJoCo is the optional physics extra

    def placed(shape: Shape, r: Orientation, xy: np.ndarray, base: float = 0.0) -> np.ndarray:
        err = rng.uniform(-1, 1, 2) * p.offset_mm / 1000
        return object_pose(shape, r, xy + err, base + 0.0005, float(rng.uniform(-1, 1) * p.yaw_deg))

    bodies = [("target", target, placed(target, r_t, np.zeros(2)))]
    extra = hand_xml(hand)
    if neighbour is not None and r_n is not None:
        raised = (raised_mm[0] + (raised_mm[1] - raised_mm[0]) * float(rng.random())) / 1000 if raised_mm[1] else 0.0
        bodies.append(("neighbour", neighbour, placed(neighbour, r_n, _offset(side, p.pitch_m), raised)))
        if raised > 0:
            centre = footprint_centre(neighbour, bodies[-1][2])
            extra = _pedestal(neighbour, r_n, centre, raised) + extra
    g = grasp(hand, target, r_t)
    heading = 45.0 * _approach(side)
    centre = footprint_centre(target, bodies[0][2])
    jaw = np.array([centre[0], centre[1], g.height_mm / 1000])
    route = path(hand, jaw, heading, p.timestep_s)
    part = mesh_box(target, bodies[0][2])
    boxes = hand_boxes(hand, target, r_t, heading, (part[0] - jaw, part[1] - jaw))
    near = near_route(boxes, route, part, p.skip_gap_mm / 1000)
    for _, shape, pose in bodies[1:]:
        reaching = near_route(boxes, route, mesh_box(shape, pose), p.skip_gap_mm / 1000)
        if not reaching.any():  # the neighbour is clear of every box the hand and its part pass through
            return False, 0.0, []
        near |= reaching
    model, data = build(bodies, extra=extra)
    model.opt.timestep = p.timestep_s
    driver = HandDriver(model, data, hand, g, heading)
    driver.pose_at(route[0], g.opening_mm)
    mujoco.mj_forward(model, data)
    mujoco.mj_step(model, data, nstep=int(p.settle_s / p.timestep_s))
    driver.ceiling = max(vertical_span(shape, pose)[1] for _, shape, pose in bodies) + CLEAR_M
    driver.hang_m = g.height_mm / 1000  # above every part, the hand moves without stepping the world
    tid = model.body("target").id
    nid = model.body("neighbour").id if neighbour is not None else None
    start = data.xipos[nid].copy() if nid is not None else None
    moved = 0.0

    def run(points: list[np.ndarray], gap: float) -> bool:
        """Step along ``points``; False once the neighbour was touched (the trial has its answer)."""
        nonlocal moved
        for k in range(0, len(points), 25):
            driver.run(points[k:k + 25], gap, tid)
            if nid is not None and start is not None:
                moved = max(moved, float(np.linalg.norm(data.xipos[nid] - start)) * 1000)
            if "neighbour" in driver.touches.steps:
                return False
        return True

    inbound = [x for x, n in zip(route, near, strict=True) if n]
    if run(inbound, g.opening_mm):
        driver.close(tid, g.across_mm)
        run(inbound[::-1], g.across_mm)
    touched = "neighbour" in driver.touches.steps
    return touched, moved, driver.touches.names


def measure(neighbour: Shape, r_n: Orientation, target: Shape, r_t: Orientation, side: str,
            hand: Hand, p: Parameters = PARAMETERS, level: int = 0,
            raised_mm: tuple[float, float] = (0.0, 0.0)) -> ReachResult:
    """One configuration over its trials, seeded by its names (and a raised one by its level); none
    simulated when the neighbour lies farther than ``p.skip_gap_mm`` beside all the hand sweeps
    (:mod:`seeplan.physics.sweep`: the band holds at any height)."""
    rule = side in FRONTS and level == 0 and blocks(neighbour, r_n)
    gap = lateral_gap_mm(hand, target, r_t, neighbour, r_n, _offset(side, p.pitch_m), 45.0 * _approach(side),
                         p.offset_mm, p.yaw_deg)
    if gap > p.skip_gap_mm:
        return ReachResult(neighbour.name, r_n.value, target.name, r_t.value, side, p.trials, 0, None, rule, False,
                           level)
    tag = f"{neighbour.name}{r_n}{target.name}{r_t}{side}" + (f"@{level}" if level else "")
    rng = np.random.default_rng([p.seed, *(ord(c) for c in tag)])
    touched, worst = 0, 0.0
    for _ in range(p.trials):
        hit, moved, _names = trial(hand, target, r_t, neighbour, r_n, side, rng, p, raised_mm)
        touched += hit
        worst = max(worst, moved)
    return ReachResult(neighbour.name, r_n.value, target.name, r_t.value, side, p.trials, touched,
                       round(worst, 2), rule, True, level)


def _job(n: Shape, rn: Orientation, t: Shape, rt: Orientation, side: str, level: int, hand: Hand,
         p: Parameters, ranges: list[tuple[float, float]]) -> dict:
    return asdict(measure(n, rn, t, rt, side, hand, p, level, ranges[level]))


def compute(catalogue: Catalogue, hand: Hand | None = None, p: Parameters = PARAMETERS,
            progress: Callable[[int, int], None] | None = None, workers: int | None = None,
            subset: list | None = None) -> list[ReachResult]:
    """Every configuration (or ``subset``), each physical one once (shapes that differ only in
    colour share their trials), in a process pool; ``progress(done, total)`` after each."""
    hand = hand or packaged_hand()
    wanted = subset if subset is not None else configurations(catalogue)
    ranges = level_ranges_mm(catalogue)
    twins: dict[tuple, list[tuple]] = {}
    for c in wanted:
        n, rn, t, rt, side, level = c
        twins.setdefault((twin_key(n), rn, twin_key(t), rt, side, level), []).append(c)
    jobs = [(*members[0], hand, p, ranges) for members in twins.values()]
    measured: dict[tuple, dict] = {}
    for k, (key, rec) in enumerate(zip(twins, run_all(_job, jobs, workers, ordered=True), strict=True)):
        measured[key] = rec
        if progress:
            progress(k + 1, len(jobs))
    out = [ReachResult(**{**measured[key], "neighbour": c[0].name, "target": c[2].name})
           for key, members in twins.items() for c in members]
    order = {(c[0].name, c[1].value, c[2].name, c[3].value, c[4], c[5]): i for i, c in enumerate(wanted)}
    return sorted(out, key=lambda r: order[(r.neighbour, r.neighbour_orientation, r.target,
                                            r.target_orientation, r.side, r.level)])


def reach_json(results: list[ReachResult], catalogue: Catalogue, hand: Hand, p: Parameters = PARAMETERS) -> dict:
    """The results as a ``reach.json`` (:mod:`seeplan.world.reach`), the rule's verdict beside each."""
    return {"format": FORMAT, "catalogue": {"name": catalogue.name, "content_hash": catalogue.content_hash},
            "hand": hand.to_json(), "parameters": {**asdict(p), "levels_mm": [list(x) for x in level_ranges_mm(catalogue)],
                                                       "version": VERSION},
            "reaches": [{**asdict(r), "clear": r.clear(p.min_share)} for r in results]}


def save(results: list[ReachResult], catalogue: Catalogue, path_: Path, hand: Hand,
         p: Parameters = PARAMETERS) -> None:
    blob = json.dumps(reach_json(results, catalogue, hand, p), indent=0)
    write_atomic(path_, lambda f: f.write(blob.encode()))


def quick_configurations(catalogue: Catalogue) -> list:
    """A smoke test's configurations: every (shape, orientation) once as the neighbour in front of a
    target spread over the rest."""
    every = items(catalogue)
    return [(n, rn, *every[(i * 7) % len(every)], "front", 0) for i, (n, rn) in enumerate(every)]



def cache_path(catalogue: Catalogue, hand: Hand, p: Parameters = PARAMETERS) -> Path:
    return cached_path("reach", ".json", v=VERSION, p=asdict(p), hand=hand.to_json(), catalogue=catalogue.content_hash)


def physics_reach(catalogue: Catalogue, progress: Callable[[int, int], None] | None = None,
                  hand: Hand | None = None, p: Parameters = PARAMETERS) -> ReachRelation:
    """The measured reach relation of ``catalogue``: the packaged file, the cache, or measured now
    (and cached)."""
    hand = hand or packaged_hand()
    if p == PARAMETERS and hand == packaged_hand():
        shipped = packaged_reach(catalogue)
        if shipped is not None:
            return shipped

    def cached(path: Path) -> str | None:  # a whole reach file of this catalogue, else measure again
        try:
            text = path.read_text(encoding="utf-8")
            parse_reach(text, str(path), catalogue)
            return text
        except (OSError, ValueError):
            return None

    def measured() -> str:
        return json.dumps(reach_json(compute(catalogue, hand, p, progress), catalogue, hand, p), indent=0)

    text, _, _ = fetch(cache_path(catalogue, hand, p), cached, measured,
                       lambda text, path: write_atomic(path, lambda f: f.write(text.encode())))
    return parse_reach(text, "physics", catalogue, name="physics")
