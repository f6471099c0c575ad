"""Strategy benchmark in the layout of the paper's Table 1.

For each instance, strategy and target (first feasible plan, 100 feasible
plans): the median over seeds of perception queries, feasible plans,
infeasible plans, planning time and total time.  Run once per query latency
(default 0 s and 0.5 s).  Also prints INT's planning time as a ratio to PRE's.

    python benchmarks/bench_strategies.py [--seeds 5] [--latency 0 --latency 0.5] [--timeout 600]
"""

from __future__ import annotations

import argparse
import statistics
import sys

from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from seeplan.feasibility import GroundTruth, Oracle, TruthJudge
from seeplan.strategies import Options, run_strategy
from seeplan.world.loader import load_instance, packaged_instances

VARIANTS = [("none", False), ("filt", False), ("pre", False), ("repl", False), ("repl", True), ("int", False)]
TARGETS = (1, 100)
METRICS = ("# perception queries", "# feasible plans", "# infeasible plans", "planning s", "total s")


def label(name: str, restart: bool) -> str:
    return f"{name.upper()}{'-r' if restart else ''}"


def measure(instance: str, variant, n_plans: int, seeds: int, latency: float, timeout: float):
    inst = load_instance(instance)
    rows = []
    for seed in range(seeds):
        oracle = Oracle(GroundTruth(inst.shapes, latency=latency))
        r = run_strategy(
            variant[0], inst.problem, oracle,
            Options(n_plans=n_plans, seed=seed, timeout=timeout, restart=variant[1]),
            TruthJudge(inst.problem, inst.shapes),
        )
        rows.append(
            (r.perception_queries, r.feasible_plans, r.infeasible_plans, r.time_planning, r.time_total, r.timed_out)
        )
    med = [statistics.median(col) for col in list(zip(*rows, strict=True))[:5]]
    return med, sum(r[5] for r in rows)


def fmt(metric: int, value: float, timeouts: int) -> str:
    text = f"{value:.1f}" if metric < 3 else f"{value:.3f}"
    return text + ("*" if timeouts and metric >= 3 else "")


def run(latency: float, seeds: int, timeout: float, console: Console) -> None:
    instances = packaged_instances()
    cells = {}
    jobs = [(i, v, n) for i in instances for n in TARGETS for v in VARIANTS]
    with Progress(console=console, transient=True) as progress:
        task = progress.add_task(f"latency {latency} s", total=len(jobs))
        for inst, v, n in jobs:
            progress.update(task, description=f"{inst} {label(*v)} n={n}")
            cells[inst, v, n] = measure(inst, v, n, seeds, latency, timeout)
            progress.advance(task)
    for inst in instances:
        table = Table(title=f"{inst} — query latency {latency} s — median of {seeds} seeds")
        table.add_column("")
        for n in TARGETS:
            for v in VARIANTS:
                table.add_column(f"{label(*v)}\n{'FIRST' if n == 1 else n}", justify="right")
        for m, metric in enumerate(METRICS):
            table.add_row(
                metric,
                *[fmt(m, cells[inst, v, n][0][m], cells[inst, v, n][1]) for n in TARGETS for v in VARIANTS],
            )
        console.print(table)
        for n in TARGETS:
            pre = cells[inst, ("pre", False), n][0][3]
            lazy = cells[inst, ("int", False), n][0][3]
            ratio = lazy / pre if pre > 0 else float("nan")
            console.print(f"  INT/PRE planning time, {'FIRST' if n == 1 else n}: {ratio:.2f}")
    console.print("  (* = at least one seed hit the timeout)\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--latency", type=float, action="append")
    ap.add_argument("--timeout", type=float, default=600.0)
    args = ap.parse_args(argv)
    console = Console(width=max(Console().width, 150))  # the paper's wide table layout
    for latency in args.latency or [0.0, 0.5]:
        run(latency, args.seeds, args.timeout, console)
    return 0


if __name__ == "__main__":
    sys.exit(main())
