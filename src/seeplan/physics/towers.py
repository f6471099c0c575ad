"""What a stack carries: the load relation, measured over towers in MuJoCo.

The pair relation (:mod:`seeplan.physics.table`) says whether one object
stands on another alone.  A tower is more: a standing bolt on a standing
profile holds, but a wide profile laid on top brings it down.  So for every
*stack* the pair relation lets stand, an object X lying r_X on a support Y
lying r_Y (or on the table), and for each load k = 1 .. :data:`MAX_LOAD`,
this module builds ``trials`` seeded towers: Y on the table, X placed on
it, then k more objects, each drawn at random among those the relation
allows there (it stands on the one below and carries the ones above it by
the earlier rounds' capacities: loads are measured in rounds, 1 first),
every placement with the stability table's error, settled 1 s.

An object stayed when it still lies as placed: its orientation, its base
within ``tolerance.REST_M`` of its release height, touching the one below.
A trial counts against X on Y when the lowest object that did not stay is
Y, X or the one placed on X; a fall higher up is the upper stacks' (the
check judges each by its own load).  X on Y **carries** k when at least
``min_share`` of its trials did not count against it; its capacity is the
largest k it carries with every smaller one (measurement stops at the
first load it does not carry; a load no allowed objects make is not
carried).  A capacity of MAX_LOAD means "carried MAX_LOAD, more not
measured": the check allows any load then (stated in ``relation.json``).

Shapes that differ only in colour (the grey and black profiles) are
physically one body: each physical stack is measured once per round and its
result given to every twin.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import asdict, dataclass
from itertools import product

import numpy as np

from seeplan.physics.models import build
from seeplan.physics.replay import SETTLE_S, TIMESTEP_S, pose_of, set_pose
from seeplan.physics.table import PARAMETERS, Parameters, touching
from seeplan.physics.tolerance import GAP_M, REST_M
from seeplan.pool import run_all
from seeplan.scenes.placement import object_pose, orientation_of, placed_on
from seeplan.world.catalogue import Catalogue
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.stability import MAX_LOAD, StabilityRelation, Stack, needed

TRIALS = 20  # as the pair relation's; a stack carries a load when 19 of 20 towers carry it
PARK = np.array([5.0, 5.0])  # where the parts not placed yet wait, far from the tower


@dataclass(frozen=True)
class LoadResult:
    lower: str  # X, the object whose load is measured
    lower_orientation: str
    support: str | None  # Y, or None: the table
    support_orientation: str | None
    trials: int
    stood: list[int]  # trials that carried load 1, 2, ... (up to the first load not carried)
    carries: int  # the capacity


def twin_key(shape: Shape) -> tuple:
    """What physics sees of a shape: shapes with one key are one body."""
    return (shape.length, shape.width, shape.depth, shape.round, shape.top, shape.body, shape.density)


def _lowest_fallen(chain: list[tuple[Shape, Orientation]], rng: np.random.Generator, p: Parameters) -> int | None:
    """Build ``chain`` (bottom first, the first on the table) with placement
    error: the index of the lowest object not lying as placed, or None."""
    import mujoco  # lazy: MuJoCo is the optional physics extra

    bodies = [(f"b{i}", s, object_pose(s, r, PARK + [0.4 * i, 0.0], 0.0, 0.0)) for i, (s, r) in enumerate(chain)]
    model, data = build(bodies)
    model.opt.timestep = TIMESTEP_S
    ids = [model.body(name).id for name, _, _ in bodies]
    base = object_pose(chain[0][0], chain[0][1], np.zeros(2), 0.0, 0.0)
    set_pose(model, data, ids[0], base)
    mujoco.mj_forward(model, data)
    released = {0: float(base[2, 3])}
    for i in range(1, len(chain)):
        offset = rng.uniform(-1, 1, 2) * p.offset_mm / 1000
        yaw = float(rng.uniform(-1, 1) * p.yaw_deg)
        (lo, r_lo), (up, r_up) = chain[i - 1], chain[i]
        pose = placed_on(lo, r_lo, pose_of(data, ids[i - 1]), up, r_up, offset, yaw, GAP_M)
        set_pose(model, data, ids[i], pose)
        mujoco.mj_forward(model, data)
        released[i] = float(pose[2, 3])
        mujoco.mj_step(model, data, nstep=int(SETTLE_S / TIMESTEP_S))
    for i in range(len(chain)):
        pose = pose_of(data, ids[i])
        if (orientation_of(pose) is not chain[i][1] or abs(float(pose[2, 3]) - released[i]) > REST_M
                or (i > 0 and not touching(model, data, ids[i], ids[i - 1]))):
            return i
    return None


Capacities = dict[Stack, int]  # the loads each stack is known to carry so far (rounds before this one)


def _key(shape: Shape, r: Orientation, under: tuple[Shape, Orientation] | None) -> Stack:
    return (shape.name, r.value, under[0].name if under else None, under[1].value if under else None)


def _load(x: tuple[Shape, Orientation], k: int, every: list[tuple[Shape, Orientation]],
          relation: StabilityRelation, known: Capacities, rng: np.random.Generator) -> list[tuple[Shape, Orientation]]:
    """k objects to put on ``x``, bottom first, each standing on the one below
    and carrying the ones above it by what earlier rounds measured; [] when none can."""
    out, top = [], x
    for above in range(k - 1, -1, -1):
        allowed = [(u, r_u) for u, r_u in every if relation.stands(u.name, r_u, top[0].name, top[1])
                   and known.get(_key(u, r_u, top), 0) >= above]
        if not allowed:
            return []
        top = allowed[int(rng.integers(len(allowed)))]
        out.append(top)
    return out


def measure_load(x: Shape, r_x: Orientation, y: Shape | None, r_y: Orientation | None, k: int,
                 relation: StabilityRelation, catalogue: Catalogue, known: Capacities, trials: int = TRIALS,
                 p: Parameters = PARAMETERS) -> int:
    """In how many of ``trials`` towers X lying r_x on Y lying r_y (Y None: the
    table) carried k objects above it: X (and Y) stayed as placed and so did
    the object placed on X; a fall higher up is the upper stacks' (each
    judged by its own load).  0 when no such load is allowed."""
    every = [(catalogue.shape(s), r) for s in catalogue.names for r in Orientation]
    tag = f"{x.name}{r_x}{y.name if y else 'table'}{r_y}{k}"
    rng = np.random.default_rng([p.seed, 0x70AD, *(ord(c) for c in tag)])
    base = [(x, r_x)] if y is None or r_y is None else [(y, r_y), (x, r_x)]
    ok, first_load = 0, len(base)
    for _ in range(trials):
        load = _load((x, r_x), k, every, relation, known, rng)
        fell = _lowest_fallen(base + load, rng, p) if load else 0
        ok += fell is None or fell > first_load  # X held, and its load stayed on it
    return ok


def stacks(relation: StabilityRelation, catalogue: Catalogue) -> list[Stack]:
    """Every stack whose load is measured: each (shape, orientation) on the
    table, and on each support the pair relation lets it stand on."""
    items = [(s, r) for s in catalogue.names for r in Orientation]
    out: list[Stack] = [(x, r.value, None, None) for x, r in items]
    out += [(x, rx.value, y, ry.value) for (x, rx), (y, ry) in product(items, items)
            if relation.stands(x, rx, y, ry)]
    return out


def _job(stack: Stack, k: int, relation: StabilityRelation, catalogue: Catalogue, known: Capacities, trials: int,
         p: Parameters) -> int:
    x, rx, y, ry = stack
    return measure_load(catalogue.shape(x), Orientation(rx), catalogue.shape(y) if y else None,
                        Orientation(ry) if ry else None, k, relation, catalogue, known, trials, p)


def _physical(stack: Stack, catalogue: Catalogue) -> tuple:
    x, rx, y, ry = stack
    return (twin_key(catalogue.shape(x)), rx, twin_key(catalogue.shape(y)) if y else None, ry)


def compute_loads(relation: StabilityRelation, catalogue: Catalogue, trials: int = TRIALS,
                  progress: Callable[[int, int], None] | None = None, workers: int | None = None,
                  p: Parameters = PARAMETERS, subset: list[Stack] | None = None,
                  max_load: int = MAX_LOAD) -> list[LoadResult]:
    """Every stack's capacity (or ``subset``'s, up to ``max_load``: a smoke
    test, not a relation), in rounds of load 1, 2, .. (a round draws its loads
    from what the earlier ones measured; only the stacks that carried every
    smaller load go on), each physical stack measured once per round, in a
    process pool; ``progress(done, total)`` after each job."""
    wanted = subset if subset is not None else stacks(relation, catalogue)
    twins: dict[tuple, list[Stack]] = {}
    for s in wanted:
        twins.setdefault(_physical(s, catalogue), []).append(s)
    stood: dict[tuple, list[int]] = {key: [] for key in twins}
    known: Capacities = {s: 0 for s in wanted}
    done, total = 0, len(twins)
    for k in range(1, max_load + 1):
        going = [key for key in twins if len(stood[key]) == k - 1 and all(n >= needed(trials, p.min_share)
                                                                             for n in stood[key])]
        jobs = [(twins[key][0], k, relation, catalogue, known, trials, p) for key in going]
        total += len(jobs) if k > 1 else 0
        for key, n in zip(going, run_all(_job, jobs, workers, ordered=True), strict=True):
            stood[key].append(n)
            done += 1
            if progress:
                progress(done, total)
        for key in going:
            if stood[key][-1] >= needed(trials, p.min_share):
                for s in twins[key]:
                    known[s] = k
    out = []
    for key, members in twins.items():
        for x, rx, y, ry in members:
            out.append(LoadResult(x, rx, y, ry, trials, stood[key], known[(x, rx, y, ry)]))
    order = {s: i for i, s in enumerate(wanted)}
    return sorted(out, key=lambda r: order[(r.lower, r.lower_orientation, r.support, r.support_orientation)])


def loads_json(results: list[LoadResult], trials: int, p: Parameters = PARAMETERS) -> dict:
    """The ``loads`` section of ``relation.json`` (:mod:`seeplan.world.stability`)."""
    return {"parameters": {"trials": trials, "min_share": p.min_share, "max_load": MAX_LOAD,
                           "offset_mm": p.offset_mm, "yaw_deg": p.yaw_deg, "settle_s": SETTLE_S,
                           "rest_mm": REST_M * 1000, "seed": p.seed,
                           "beyond": f"a capacity of {MAX_LOAD} carries any load (not measured further)"},
            "stacks": [asdict(r) for r in results]}


def relation_with_loads(catalogue: Catalogue, results: list[LoadResult], trials: int,
                        p: Parameters = PARAMETERS) -> dict:
    """The catalogue's measured pair relation (``relation.json``) with these loads."""
    from seeplan.physics.table import relation_json, table  # the pairs: packaged, cached or measured

    pairs, _ = table(catalogue)
    return {**relation_json(pairs, catalogue), "loads": loads_json(results, trials, p)}


def summary(results: list[LoadResult]) -> str:
    """How many stacks carry each load, and what each part carries on the table."""
    counts = Counter(r.carries for r in results)
    lines = [f"{len(results)} stacks: " + ", ".join(
        f"{counts[k]} carry {'any load' if k == MAX_LOAD else k}" for k in range(MAX_LOAD + 1) if counts[k])]
    lines.append("on the table (object, orientation: capacity; towers that stood per load):")
    for r in results:
        if r.support is None:
            cap = "any" if r.carries >= MAX_LOAD else str(r.carries)
            lines.append(f"  {r.lower:<26} {r.lower_orientation:<8} {cap:>3}   {r.stood}")
    return "\n".join(lines)
