"""Plans at depth: PRE and INT on the shallow and the deep task families
(seeplan.world.families), the default configuration (levers on, physics
stability), each family reported on its own.

For every instance, PRE and INT run alternately, ``--reps`` times each, in
this process; a time is the best of its runs (the machine's noise only adds).
INT/PRE is the ratio of the two on the same instance, PRE the baseline.
``--anytime`` adds PRE and INT with ``anytime=True`` and ``--anytime-timeout``
(default 5 s): the time to their first feasible plan and whether the
shortest was found (its length equals the exact run's) within the limit.
Each target of issue #33 is printed with its measured figure, met or not.

``--reach physics`` (the default, as of every command that plans) decides the reach checks by
the measured relation; ``--reach rule`` by the paper's rule (the figures before 2026-12-24).

    python benchmarks/bench_depth.py [--runs 3] [--reps 3] [--timeout 60] [--anytime] [--reach physics|rule] [--quick]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import defaultdict

from rich.console import Console
from rich.progress import track
from rich.table import Table

from seeplan.endtoend.instance import plan_instance
from seeplan.physics.reach import physics_reach
from seeplan.strategies import Options
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.families import DEEP, Variant, family_instance
from seeplan.world.reach import RULE
from seeplan.world.stability import packaged_relation

SHALLOW = (Variant("shallow", 5, 3, 12), Variant("shallow", 8, 6, 16), Variant("shallow", 8, 6, 20))
QUICK = {"shallow": (Variant("shallow", 5, 3, 12),), "towers": (DEEP["towers"][1],), "crowded": DEEP["crowded"],
         "rearrange": (DEEP["rearrange"][0],)}
WALL_S, PRE_MEDIAN_S, INT_PRE, DEEP8_S, FIRST_S, SHORTEST_SHARE = 10.0, 1.0, 1.5, 30.0, 1.0, 0.9


def depth_parser(doc: str, runs: int, reps: int, timeout: float, quick: str) -> argparse.ArgumentParser:
    """The arguments every depth benchmark (this one, bench_reach, bench_settle) takes."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--runs", type=int, default=runs, help="instances per variant")
    ap.add_argument("--reps", type=int, default=reps, help="runs of each planner per instance (best taken)")
    ap.add_argument("--timeout", type=float, default=timeout)
    ap.add_argument("--quick", action="store_true", help=quick)
    return ap


def family_instances(variants: dict, runs: int, cat, stability, reach) -> list:
    """(family, instance) for ``runs`` seeds of every variant: the instances every depth benchmark
    (this one, bench_reach, bench_settle) plans, under ``reach``."""
    return [(fam, family_instance(v, 1000 * v.objects + s if not v.deep else s, cat, stability).under(reach))
            for fam, vs in variants.items() for v in vs for s in range(runs)]


def _timed(inst, strategy: str, options: Options) -> tuple[float, object]:
    start = time.perf_counter()
    r = plan_instance(inst, strategy, options)
    return time.perf_counter() - start, r


def measure(inst, reps: int, timeout: float, anytime: float | None) -> dict:
    """Best-of-``reps`` times of PRE and INT (alternating), their lengths and INT's queries; with
    ``anytime`` seconds, the anytime runs' first-plan times and whether they reached the shortest."""
    best = {"pre": float("inf"), "int": float("inf")}
    row: dict = {"instance": inst.name}
    for _ in range(reps):
        for st in ("pre", "int"):
            t, r = _timed(inst, st, Options(timeout=timeout))
            best[st] = min(best[st], t) if r.status.value == "solved" else float("inf")
            row[f"{st}_status"] = r.status.value
            row[f"{st}_length"] = len(r.plans[0].plan) if r.plans else None
            row[f"{st}_queries"] = r.perception_queries
    row.update({f"{st}_s": v for st, v in best.items()})
    if anytime is not None:
        for st in ("pre", "int"):
            _, r = _timed(inst, st, Options(timeout=anytime, anytime=True))
            found = r.anytime.found
            row[f"{st}_first_s"] = found[0].time_s if found else None
            row[f"{st}_reached"] = bool(found) and len(found[-1].plan) == row["pre_length"]
    return row


def _med(xs: list[float]) -> str:
    xs = [x for x in xs if x != float("inf")]
    return f"{statistics.median(xs):.2f}" if xs else "–"


def report(rows: list[dict], families: dict[str, list[dict]], anytime: bool, console: Console) -> None:
    table = Table(title="PRE and INT to the first shortest feasible plan, per family (best of the reps; s)")
    for col in ("family", "instances", "shortest", "PRE median", "PRE max", "INT median", "INT max",
                "INT/PRE median", "over 10 s", "INT queries"):
        table.add_column(col, justify="right")
    for fam, rs in families.items():
        lengths = [r["pre_length"] for r in rs if r["pre_length"] is not None]
        ratios = [r["int_s"] / r["pre_s"] for r in rs if r["pre_s"] < float("inf") and r["int_s"] < float("inf")]
        over = sum(r[f"{st}_s"] >= WALL_S for r in rs for st in ("pre", "int"))
        table.add_row(fam, str(len(rs)), f"{min(lengths, default=0)}–{max(lengths, default=0)}",
                      _med([r["pre_s"] for r in rs]), f"{max(r['pre_s'] for r in rs):.2f}",
                      _med([r["int_s"] for r in rs]), f"{max(r['int_s'] for r in rs):.2f}",
                      f"{statistics.median(ratios):.2f}" if ratios else "–", str(over),
                      f"{statistics.median(r['int_queries'] for r in rs):g}")
    console.print(table)
    deep = [r for f, rs in families.items() if f != "shallow" for r in rs]
    worst = max((r[f"{st}_s"] for r in deep for st in ("pre", "int")), default=0.0)
    pre_med = statistics.median(r["pre_s"] for r in deep) if deep else float("nan")
    ratios = [r["int_s"] / r["pre_s"] for r in deep if r["pre_s"] < float("inf") and r["int_s"] < float("inf")]
    ratio = statistics.median(ratios) if ratios else float("nan")
    longer = sum(r["int_length"] != r["pre_length"] for r in rows)
    print(f"deep: PRE and INT every instance < {WALL_S:g} s: worst {worst:.2f} s "
          f"({'met' if worst < WALL_S else 'missed'})")
    print(f"deep: PRE median < {PRE_MEDIAN_S:g} s: {pre_med:.2f} s ({'met' if pre_med < PRE_MEDIAN_S else 'missed'})")
    print(f"deep: INT/PRE median time <= {INT_PRE}: {ratio:.2f} ({'met' if ratio <= INT_PRE else 'missed'})")
    eight = [r for r in deep if r["instance"].startswith("rearrange-k8")]
    if eight:
        w = max(max(r["pre_s"], r["int_s"]) for r in eight)
        print(f"rearrangements of 8 among 20: worst {w:.2f} s (target < {DEEP8_S:g} s: "
              f"{'met' if w < DEEP8_S else 'missed'})")
    print(f"INT's plans longer than PRE's: {longer} of {len(rows)}")
    if anytime:
        firsts = [r[f"{st}_first_s"] for r in rows for st in ("pre", "int")]
        slow = sum(f is None or f > FIRST_S for f in firsts)
        reached = [r[f"{st}_reached"] for r in rows for st in ("pre", "int")]
        share = sum(reached) / len(reached) if reached else 0.0
        print(f"anytime: a first feasible plan within {FIRST_S:g} s: {len(firsts) - slow} of {len(firsts)} runs, "
              f"slowest {max((f for f in firsts if f is not None), default=float('nan')):.2f} s "
              f"({'met' if slow == 0 else 'missed'})")
        print(f"anytime: the shortest found within the limit: {share:.0%} of {len(reached)} runs "
              f"(target >= {SHORTEST_SHARE:.0%}: {'met' if share >= SHORTEST_SHARE else 'missed'})")


def main(argv: list[str] | None = None) -> int:
    ap = depth_parser(__doc__, 3, 3, 60.0, "one instance of four variants, one rep: the smoke test")
    ap.add_argument("--anytime", action="store_true", help="also the anytime runs")
    ap.add_argument("--anytime-timeout", type=float, default=5.0)
    ap.add_argument("--reach", choices=("physics", "rule"), default="physics", help="what decides the reach checks")
    a = ap.parse_args(argv)
    cat = packaged_catalogue()
    rel = packaged_relation(cat)
    reach = physics_reach(cat) if a.reach == "physics" else RULE
    variants = QUICK if a.quick else {"shallow": SHALLOW, **DEEP}
    runs, reps = (1, 1) if a.quick else (a.runs, a.reps)
    insts = family_instances(variants, runs, cat, rel, reach)
    print(f"reach: {reach.label()}")
    families: dict[str, list[dict]] = defaultdict(list)
    rows = []
    for fam, inst in track(insts, description="instances", console=Console(stderr=True)):
        row = measure(inst, reps, a.timeout, a.anytime_timeout if a.anytime or a.quick else None)
        families[fam].append(row)
        rows.append(row)
    report(rows, families, a.anytime or a.quick, Console(width=150))
    return 0


if __name__ == "__main__":
    sys.exit(main())
