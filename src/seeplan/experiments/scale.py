"""The scale study: clingo against Fast Downward and SymK, and the
strategies' perception queries, as objects, grids and plans grow.

Its instances come from the task families (:mod:`seeplan.world.families`):
the shallow ones (:func:`seeplan.world.random_instances.scale_instance`, one
to four objects moved) for every object count and grid, and the deep ones
(towers, two towers, a crowded tower, rearrangements) at their own sizes.
Each is measured in the same run on every row of :data:`ROWS` (the deep
ones on :data:`DEEP_ROWS`): (planner, strategy, target).  ``first``: time to
the first shortest plan; ``100``: time to 100 plans (all of them when there
are fewer); the ``anytime`` rows: PRE and INT with ``anytime=True``, the time
to their first feasible plan and whether they proved the shortest.  Runs go
through the resumable store (``runs.jsonl``, one line per finished run) and
the local or Dask executors: a killed study resumes where it stopped.
"""

from __future__ import annotations

import atexit
import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from functools import lru_cache
from multiprocessing.util import Finalize
from pathlib import Path

from seeplan.endtoend.instance import plan_instance
from seeplan.experiments.scale_report import write_report
from seeplan.experiments.store import RunStore, claim_folder, folder_lock
from seeplan.feasibility.judge import truth_decide
from seeplan.feasibility.priors import CataloguePrior
from seeplan.planning.bound import BoundTimeout
from seeplan.planning.hitting import least_queries_hitting
from seeplan.planning.peers import PeerPool, run_peer
from seeplan.planning.status import Status, status_of
from seeplan.strategies import Options
from seeplan.world.catalogue import Catalogue, packaged_catalogue
from seeplan.world.families import DEEP, FAMILIES, FamilyError, Variant, family_instance
from seeplan.world.lower_bound import lower_bound
from seeplan.world.reach import RULE as REACH_RULE
from seeplan.world.reach import ReachRelation
from seeplan.world.stability import RULE, StabilityRelation
from seeplan.world.task import Instance

ROWS: tuple[tuple[str, str, str], ...] = (
    ("clingo", "none", "first"), ("clingo-bare", "none", "first"), ("fd", "none", "first"),
    ("clingo", "pre", "first"), ("clingo-bare", "pre", "first"), ("fd", "pre", "first"),
    ("clingo", "none", "100"), ("symk", "none", "100"),
    ("clingo", "pre", "100"), ("symk", "pre", "100"),
    ("clingo", "repl", "first"), ("clingo", "int", "first"), ("bound", "bound", "first"),
    ("anytime", "pre", "first"), ("anytime", "int", "first"),
)
# at depth: no 100-plan rows (SymK finds 100 plans of no shallow instance of 12 objects or more)
DEEP_ROWS = tuple(r for r in ROWS if r[2] == "first")
PEERS = ("fd", "symk")


class ScaleError(ValueError):
    """Bad study settings; ``str()`` is one line."""


@dataclass(frozen=True)
class ScaleSettings:
    objects: tuple[int, ...] = (4, 6, 8, 10, 12, 16, 20)  # 16 and 20 do not fit 5x3 (15 cells): 8x6 only
    grids: tuple[str, ...] = ("5x3", "8x6")
    runs: int = 5
    timeout: float = 30.0
    planners: tuple[str, ...] = ("clingo", "clingo-bare", "fd", "symk", "bound", "anytime")
    max_steps: int = 10
    catalogue: Catalogue = field(default_factory=packaged_catalogue)  # travels to the workers by value
    stability: StabilityRelation = RULE  # what decides the instances' stack checks
    reach: ReachRelation = REACH_RULE  # ... and their reach checks
    tasks: tuple[str, ...] = FAMILIES  # the task families measured
    deep: tuple[Variant, ...] | None = None  # the deep families' sizes (None: seeplan.world.families.DEEP)

    def instances(self) -> list[tuple[Variant, int]]:
        """(variant, seed) of every instance: the shallow ones for each grid and object count (counts
        that do not fit a grid left out), then each deep variant of the families asked for."""
        out = []
        if "shallow" in self.tasks:
            for g in self.grids:
                rows, cols = _grid(g)
                for n in self.objects:
                    if n <= rows * cols:
                        out += [(Variant("shallow", rows, cols, n), 1000 * n + r) for r in range(self.runs)]
        deep = self.deep if self.deep is not None else tuple(v for vs in DEEP.values() for v in vs)
        for v in deep:
            if v.family in self.tasks:
                out += [(v, r) for r in range(self.runs)]
        return out

    def rows(self, variant: Variant | None = None) -> list[tuple[str, str, str]]:
        """The rows of the planners asked for (of an instance of ``variant``: the deep rows at depth)."""
        rows = DEEP_ROWS if variant is not None and variant.deep else ROWS
        return [r for r in rows if r[0] in self.planners or (r[0] == "clingo" and "clingo" in self.planners)]

    def to_json(self) -> dict:
        skip = ("catalogue", "stability", "reach", "deep")
        d = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in skip}
        return {**d, "catalogue": f"{self.catalogue.name} {self.catalogue.content_hash}",
                "stability": self.stability.label(), "reach": self.reach.label(),
                "deep": [v.label for v in self.deep] if self.deep is not None else "all"}


def _grid(text: str) -> tuple[int, int]:
    try:
        rows, cols = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise ScaleError(f"--grids: {text!r} is not ROWSxCOLS (like 5x3)") from None
    if not (1 <= rows <= 20 and 1 <= cols <= 20):
        raise ScaleError(f"--grids: {text!r}: rows and columns must be 1..20")
    if rows * cols < 2:
        raise ScaleError(f"--grids: {text!r}: a task needs at least 2 cells (nothing could move)")
    return rows, cols


def make_instance(variant: Variant, seed: int, max_steps: int, catalogue: Catalogue,
                  stability: StabilityRelation = RULE, reach: ReachRelation = REACH_RULE) -> Instance:
    return family_instance(variant, seed, catalogue, stability, max_steps).under(reach)


def record_key(rec: dict) -> tuple | None:
    try:
        return (str(rec["instance"]), str(rec["planner"]), str(rec["strategy"]), str(rec["target"]))
    except (KeyError, TypeError):
        return None


def execute(variant: Variant, seed: int, row: tuple[str, str, str], timeout: float, max_steps: int,
            catalogue: Catalogue, stability: StabilityRelation = RULE, peers: PeerPool | None = None,
            reach: ReachRelation = REACH_RULE) -> dict:
    """One row of one instance; never raises (a failure is an ``error`` record).  ``peers``:
    warm peer children to use (None: this worker process's own, :func:`worker_peers`)."""
    planner, strategy, target = row
    rec = {"instance": None, "family": variant.family, "variant": variant.label, "objects": variant.objects,
           "grid": f"{variant.rows}x{variant.cols}", "seed": seed, "planner": planner, "strategy": strategy,
           "target": target, "status": "error", "time_s": None, "length": None, "queries": None, "plans": 0,
           "stability": stability.to_json(), "reach": reach.to_json()}
    try:
        inst = make_instance(variant, seed, max_steps, catalogue, stability, reach)
        rec["instance"] = inst.problem.name
        rec["lower_bound"] = lower_bound(inst.problem)
        if planner == "anytime":
            rec.update(_anytime(inst, strategy, timeout))
        elif planner in PEERS:
            rec.update(_peer(inst, planner, strategy, target, timeout, peers if peers is not None else worker_peers()))
        elif planner == "bound":
            rec.update(_bound(inst, timeout))
        elif strategy in ("none", "pre"):
            rec.update(_clingo(inst, strategy, target, timeout, planner != "clingo-bare"))
        else:
            rec.update(_strategy(inst, strategy, timeout))
    except Exception as e:  # recorded, never lost
        rec["message"] = f"{type(e).__name__}: {e}"
    return rec


@lru_cache(maxsize=1)
def worker_peers() -> PeerPool:
    """The warm peer children of this process, made at its first peer row and stopped when it
    exits (a pool's worker ends through multiprocessing's finalizers, not atexit; a killed one's
    children are ended by their watchdogs).  A cold child costs 5 to 9 s of imports a row."""
    pool = PeerPool()
    Finalize(pool, pool.close, exitpriority=10)
    atexit.register(pool.close)
    return pool


def _n(target: str) -> int:
    return 1 if target == "first" else int(target)


def _clingo(inst, strategy: str, target: str, timeout: float, levers: bool) -> dict:
    """clingo's none or pre (the strategies themselves), instrumented: grounding and search time,
    ground size, horizon."""
    r = plan_instance(inst, strategy, Options(n_plans=_n(target), timeout=timeout, levers=levers))
    return {"status": r.status.value, "time_s": round(r.time_total, 4),
            "length": len(r.plans[0].plan) if r.plans else None, "queries": r.perception_queries,
            "plans": len(r.plans), "ground_s": round(r.time_ground, 4), "search_s": round(r.time_search, 4),
            "atoms": r.atoms, "horizon": r.horizon, "from_horizon": r.from_horizon}


def _peer(inst, planner: str, strategy: str, target: str, timeout: float, peers: PeerPool | None) -> dict:
    fails = truth_decide(inst) if strategy == "pre" else None
    r = run_peer(inst.problem, planner, _n(target), fails, timeout, peers)
    out = {"status": r.status.value, "time_s": round(r.time_s, 4), "plans": len(r.plans),
           "length": len(r.plans[0]) if r.plans else None, "queries": len(inst.problem.objects) if strategy == "pre" else 0}
    return {**out, "message": r.message} if r.message else out


def _strategy(inst, strategy: str, timeout: float) -> dict:
    r = plan_instance(inst, strategy, Options(timeout=timeout))
    return {"status": r.status.value, "time_s": round(r.time_total, 4), "queries": r.perception_queries,
            "length": len(r.plans[0].plan) if r.plans else None, "plans": len(r.plans),
            "infeasible": r.infeasible_plans, "ground_s": round(r.time_ground, 4), "search_s": round(r.time_search, 4),
            "solver_calls": r.solver_calls, "from_horizon": lower_bound(inst.problem)}


def _anytime(inst, strategy: str, timeout: float) -> dict:
    """An anytime run: its first plan's time and length, its last plan's, and whether it proved it shortest."""
    r = plan_instance(inst, strategy, Options(timeout=timeout, anytime=True))
    a = r.anytime
    assert a is not None
    first = a.found[0] if a.found else None
    return {"status": r.status.value, "time_s": round(r.time_total, 4), "queries": r.perception_queries,
            "length": len(a.found[-1].plan) if a.found else None, "plans": len(a.found),
            "first_s": first.time_s if first else None, "first_length": len(first.plan) if first else None,
            "last_s": a.found[-1].time_s if a.found else None, "optimal": a.optimal,
            "proven_lower_bound": a.lower_bound}


def _bound(inst, timeout: float) -> dict:
    start = time.perf_counter()
    try:
        b = least_queries_hitting(inst, CataloguePrior(), timeout)
    except BoundTimeout:
        return {"status": Status.TIMEOUT.value, "time_s": round(time.perf_counter() - start, 4)}
    return {"status": status_of(b.shortest is not None, False).value, "time_s": round(time.perf_counter() - start, 4),
            "queries": b.bound, "length": b.shortest}


def planned_runs(s: ScaleSettings) -> list[tuple]:
    """(variant, seed, row) of every run of the study, in order."""
    runs = []
    for v, seed in s.instances():
        runs += [(v, seed, row) for row in s.rows(v)]
    return runs


def prepare(s: ScaleSettings, out: Path) -> None:
    """Create ``out``; refuse to mix results of another timeout or step bound."""
    claim_folder(out, s.to_json(), ("timeout", "max_steps", "catalogue", "stability", "reach"), ScaleError,
                 legacy={"reach": "rule"})


def run_study(s: ScaleSettings, out: Path, executor, on_result: Callable[[dict, int, int], None] | None = None
              ) -> list[dict]:
    """Every run not yet in ``out/runs.jsonl``, appended as it finishes; then the report."""
    prepare(s, out)
    with folder_lock(out, ScaleError):
        return _run(s, out, executor, on_result)


def _run(s: ScaleSettings, out: Path, executor, on_result: Callable[[dict, int, int], None] | None) -> list[dict]:
    store = RunStore(out / "runs.jsonl", key=record_key)
    runs = planned_runs(s)
    try:
        names = {(v, seed): make_instance(v, seed, s.max_steps, s.catalogue, s.stability, s.reach).problem.name
                 for v, seed in s.instances()}
    except FamilyError as e:
        raise ScaleError(str(e)) from None
    keys = [(names[(v, seed)], *row) for v, seed, row in runs]
    with PeerPool() as pool:  # warm peer children for the runs of this process (a worker's are its own)
        shared = pool if getattr(executor, "in_process", False) else None
        records = store.run_missing(executor, execute, runs, keys,
                                    (s.timeout, s.max_steps, s.catalogue, s.stability, shared, s.reach), on_result)
    write_report(s, records, out)
    return records
