"""Replans at depth: PRE and INT on the states the loop's robot replanned from when a replan ran
long (benchmarks/replans/*.yaml: the believed state and shapes, written from the loop study's
episodes; today two towers among 20 objects, the family whose replans time out).

Each instance is planned by PRE (the baseline) and INT, alternately, in this process, under the
packaged physics relation (what the episode's robot had learned of it is left out); a time is the
best of ``--reps`` runs, a timeout ``--timeout`` seconds.  INT/PRE is their ratio on the
same instance.  Issue #34's replan targets (median under 5 s, worst under 20 s) are printed with
the measured figure for INT, the loop's strategy, and for PRE.

    python benchmarks/bench_replans.py [--reps 1] [--timeout 60]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from bench_depth import measure as depth_measure  # this script's folder is on the path
from seeplan.world.loader import load_instance
from seeplan.world.stability import packaged_relation

HERE = Path(__file__).resolve().parent / "replans"
MEDIAN_S, WORST_S = 5.0, 20.0


def measure(path: Path, reps: int, timeout: float) -> dict:
    """bench_depth's measure (best of ``reps`` alternating PRE and INT runs) on one replan."""
    inst = load_instance(str(path))
    inst = inst.under(packaged_relation(inst.catalogue))
    return {**depth_measure(inst, reps, timeout, None), "instance": path.stem, "objects": len(inst.problem.objects)}


def _s(x: float, unit: str = "") -> str:
    return "timeout" if x == float("inf") else f"{x:.2f}{unit}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=60.0)
    a = ap.parse_args()
    files = sorted(HERE.glob("*.yaml"))
    if not files:
        print(f"no replans in {HERE}", file=sys.stderr)
        return 2
    rows = [measure(f, a.reps, a.timeout) for f in files]
    con = Console()
    t = Table(title="Replans at depth (best of runs, s)")
    for c in ("instance", "objects", "PRE", "INT", "INT/PRE", "lengths"):
        t.add_column(c)
    for r in rows:
        ratio = r["int_s"] / r["pre_s"] if r["pre_s"] not in (0, float("inf")) and r["int_s"] != float("inf") else None
        t.add_row(r["instance"], str(r["objects"]), _s(r["pre_s"]), _s(r["int_s"]),
                  "–" if ratio is None else f"{ratio:.2f}", f"{r['pre_length']} / {r['int_length']}")
    con.print(t)
    for st in ("int", "pre"):
        xs = [r[f"{st}_s"] for r in rows]
        med, worst = statistics.median(xs), max(xs)
        con.print(f"{st.upper()}: median {_s(med, ' s')} (target < {MEDIAN_S:g} s: {'met' if med < MEDIAN_S else 'missed'}), "
                  f"worst {_s(worst, ' s')} (target < {WORST_S:g} s: {'met' if worst < WORST_S else 'missed'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
