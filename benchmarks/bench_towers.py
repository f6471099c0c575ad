"""Whole towers in MuJoCo: the pair relation alone against the relation with its loads.

The physics study's towers (120 of three or four objects) and the deep
family's (towers of 3-6 among 16 objects on 8x6, ``--seeds`` each), planned
under each relation and replayed with the study's placement error and seeds:
plans found, plans that replay as predicted, planning time (median, worst,
the loads' time as a ratio to the pairs' in this process).  ``--golden``
writes the pair relation's study plans with their replay (the tower check's
unit test reads them: tests/golden/study_towers.json).

    python benchmarks/bench_towers.py [--seeds 6] [--golden] [--quick]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

from rich.console import Console

from seeplan.experiments.physics_study import REPLAY_SEED, StudySettings, study_instances, tower_height
from seeplan.physics.replay import replay
from seeplan.planning.planner import plan_problem
from seeplan.pool import run_all
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.families import DEEP, family_instance
from seeplan.world.stability import StabilityRelation, packaged_relation

GOLDEN = Path(__file__).resolve().parents[1] / "tests" / "golden" / "study_towers.json"


def pairs_only(rel: StabilityRelation) -> StabilityRelation:
    """The same measured relation without its loads: stacks judged pair by pair."""
    return replace(rel, name="pairs", capacity=None, content_hash=f"{rel.content_hash}-pairs")


def measure(inst, rel: StabilityRelation, seed: int, label: str, family: str) -> dict:
    under = inst.under(rel)
    start = time.perf_counter()
    found = plan_problem(under.problem, under.shapes, timeout=60)
    rec = {"label": label, "family": family, "relation": rel.name, "tower": tower_height(inst),
           "plan_s": round(time.perf_counter() - start, 4), "status": found.status.value, "plan": None}
    if found.plans:
        plan = found.plans[0]
        rec["plan"] = [[m.obj, m.to, m.orientation.value] for m in plan.moves]
        rec["replayed"] = replay(under, plan, (5.0, 5.0), seed).matches
    return rec


def jobs(relations: list[StabilityRelation], seeds: int, quick: bool) -> list[tuple]:
    out = []
    study = [(k, i) for k, i in enumerate(study_instances(StudySettings())) if tower_height(i) >= 3]
    for k, inst in study[:8] if quick else study:
        out += [(inst, rel, REPLAY_SEED + k, inst.name, "study") for rel in relations]
    cat = packaged_catalogue()
    for v in DEEP["towers"][:1] if quick else DEEP["towers"]:
        for seed in range(1 if quick else seeds):
            inst = family_instance(v, 700 + seed, cat, relations[-1])  # a goal the loads allow
            out += [(inst, rel, 9000 + seed, f"{v.label}/{seed}", v.label) for rel in relations]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=6, help="instances per deep tower variant")
    ap.add_argument("--golden", action="store_true", help="write the pair relation's study plans to " + str(GOLDEN))
    ap.add_argument("--quick", action="store_true", help="8 study towers and one deep instance")
    args = ap.parse_args(argv)
    console = Console()
    loads = packaged_relation(packaged_catalogue())
    if loads is None or not loads.has_loads:
        console.print("the packaged relation has no loads: nothing to compare")
        return 1
    relations = [pairs_only(loads), loads]
    recs = list(run_all(measure, jobs(relations, args.seeds, args.quick), 2, ordered=True))
    for family in dict.fromkeys(r["family"] for r in recs):
        for rel in relations:
            rs = [r for r in recs if r["family"] == family and r["relation"] == rel.name]
            found = [r for r in rs if r["plan"]]
            times = [r["plan_s"] for r in rs]
            console.print(f"{family:<22} {rel.name:<8} plans {len(found):>3} of {len(rs):>3}; replay as predicted "
                          f"{sum(r['replayed'] for r in found):>3}; plan time median {statistics.median(times):.3f} s, "
                          f"worst {max(times):.2f} s")
        pair_t = sum(r["plan_s"] for r in recs if r["family"] == family and r["relation"] == "pairs")
        load_t = sum(r["plan_s"] for r in recs if r["family"] == family and r["relation"] == loads.name)
        console.print(f"{'':<22} planning time, loads / pairs: {load_t / max(pair_t, 1e-9):.2f}")
    if args.golden:
        rows = [{"instance": r["label"], "plan": r["plan"], "replayed": r["replayed"]}
                for r in recs if r["family"] == "study" and r["relation"] == "pairs" and r["plan"]]
        GOLDEN.write_text(json.dumps(rows, indent=0) + "\n", encoding="utf-8")
        console.print(f"wrote {GOLDEN} ({len(rows)} plans)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
