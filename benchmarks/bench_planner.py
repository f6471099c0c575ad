"""Planner benchmark: time to the first plan and to 100 plans for each packaged
instance, with and without the feasibility checks (median of several runs)."""

from __future__ import annotations

import statistics
import sys

from rich.console import Console
from rich.table import Table

from seeplan.planning.planner import plan_problem
from seeplan.world.loader import load_instance, packaged_instances

RUNS = 5


def median_time(inst, checks: bool, n_plans: int) -> tuple[float, int]:
    times, found = [], 0
    for seed in range(RUNS):
        r = plan_problem(inst.problem, inst.shapes if checks else None, n_plans=n_plans, seed=seed)
        times.append(r.time_s)
        found = len(r.plans)
    return statistics.median(times), found


def main() -> int:
    table = Table(title=f"planner: median wall time over {RUNS} seeds")
    for col in ("instance", "checks", "first plan (ms)", "100 plans (ms)", "plans found"):
        table.add_column(col, justify="right")
    for name in packaged_instances():
        p = load_instance(name)
        for checks in (False, True):
            t1, _ = median_time(p, checks, 1)
            t100, n = median_time(p, checks, 100)
            table.add_row(name, "all" if checks else "none", f"{t1 * 1e3:.1f}", f"{t100 * 1e3:.1f}", str(n))
    Console().print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
