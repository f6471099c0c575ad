"""INT with shapes known before it starts (a replan of the loop, after an earlier look), its
planner settled against left open: the settled planner makes the bases that the knowledge
already decides facts (failing) or nothing (passing), as PRE's are, and keeps externals only
for the open ones (``KnowledgePlanner(settle=True)``, INT's default; it settles only when at
least half the bases are decided).

For every instance of the shallow and the deep families, INT runs with three amounts of
knowledge given before it starts (none, every other object's shape, every shape), once left
open (the baseline) and once settled, alternating in this process, best of ``--reps``.  The
ratio settled/open is printed per family and amount, and every run whose status, plan
length or queries differ between the two.

    python benchmarks/bench_settle.py [--runs 1] [--reps 1] [--timeout 120] [--quick]
"""

from __future__ import annotations

import statistics
import sys
import time
from collections import defaultdict

from rich.console import Console
from rich.progress import track
from rich.table import Table

import seeplan.strategies.integrated as integrated
from bench_depth import QUICK, SHALLOW, depth_parser, family_instances
from seeplan.endtoend.compose import plan_with
from seeplan.feasibility.oracle import GroundTruth
from seeplan.physics.reach import physics_reach
from seeplan.planning.knowing import KnowledgePlanner
from seeplan.strategies import Options
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.families import DEEP
from seeplan.world.stability import packaged_relation

AMOUNTS = ("none", "half", "all")


def _given(inst, amount: str) -> dict:
    objs = sorted(inst.problem.objects)
    keep = {"none": [], "half": objs[::2], "all": objs}[amount]
    return {o: inst.shapes[o] for o in keep}


def _int_run(inst, given: dict, settle: bool, timeout: float) -> tuple[float, tuple]:
    """One INT run with ``given`` shapes; its planner settled or left open."""

    class Planner(KnowledgePlanner):
        def __init__(self, *a, **kw) -> None:
            kw["settle"] = settle
            super().__init__(*a, **kw)

    integrated.KnowledgePlanner = Planner  # type: ignore[misc]  # this benchmark's one switch
    try:
        t = time.perf_counter()
        r = plan_with("int", inst.problem, GroundTruth(inst.shapes), Options(timeout=timeout), given=given,
                      truth=inst.shapes).result
        return time.perf_counter() - t, (r.status.value, len(r.plans[0].plan) if r.plans else None,
                                         r.perception_queries)
    finally:
        integrated.KnowledgePlanner = KnowledgePlanner  # type: ignore[misc]


def main(argv: list[str] | None = None) -> int:
    ap = depth_parser(__doc__, 1, 1, 120.0, "one instance of four families, one rep")
    a = ap.parse_args(argv)
    cat = packaged_catalogue()
    stab, reach = packaged_relation(cat), physics_reach(cat)
    variants = QUICK if a.quick else {"shallow": SHALLOW, **DEEP}
    runs, reps = (1, 1) if a.quick else (a.runs, a.reps)
    insts = family_instances(variants, runs, cat, stab, reach)
    ratios: dict[tuple[str, str], list[float]] = defaultdict(list)
    differ = []
    for fam, inst in track(insts, description="instances", console=Console(stderr=True)):
        for amount in AMOUNTS:
            best = {False: float("inf"), True: float("inf")}
            found = {}
            for _ in range(reps):
                for settle in (False, True):
                    s, found[settle] = _int_run(inst, _given(inst, amount), settle, a.timeout)
                    best[settle] = min(best[settle], s)
            ratios[(fam, amount)].append(best[True] / best[False])
            if found[True][:2] != found[False][:2] or found[True][2] != found[False][2]:
                differ.append((inst.name, amount, found[False], found[True]))
    table = Table(title="INT settled / left open, shapes given before it starts (time: best of the reps)")
    table.add_column("family")
    table.add_column("instances", justify="right")
    for amount in AMOUNTS:
        table.add_column(f"{amount} given", justify="right")
    for fam in variants:
        table.add_row(fam, str(len(ratios[(fam, "none")])),
                      *(f"{statistics.median(ratios[(fam, m)]):.2f}" for m in AMOUNTS))
    Console().print(table)
    for m in AMOUNTS:
        allr = [r for (_, mm), rs in ratios.items() if mm == m for r in rs]
        print(f"{m} given: settled/open median {statistics.median(allr):.2f}, worst {max(allr):.2f}")
    for name, amount, was, now in differ:
        print(f"{name} ({amount} given): left open {was}, settled {now}")
    runs_n = len(insts) * len(AMOUNTS)
    print(f"status, length and queries the same settled and left open in {runs_n - len(differ)} of {runs_n}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
