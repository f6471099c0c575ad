"""Plans replayed in MuJoCo.

1. Every shortest feasible plan of the paper's three instances, and up to
   ``--per-instance`` of each of ``--random`` random task instances, replayed:
   how many match the states the plan predicts (target: all).
2. The blind plans FILT rejects as ``unstackable`` (a blind plan whose first
   failing check, in step order, is a stack check), up to ``--blind`` of them:
   how many show a fall in simulation at or after that step (target ≥ 90 %).

    python benchmarks/bench_physics.py [--random 20] [--per-instance 10] [--blind 200] [--quick] [--workers N]
"""

from __future__ import annotations

import argparse
import sys

from rich.console import Console
from rich.progress import track

from seeplan.feasibility.judge import truth_failures
from seeplan.physics.replay import replay_job
from seeplan.planning.planner import plan_problem
from seeplan.pool import run_all
from seeplan.world.checks import StackCheck
from seeplan.world.loader import load_instance
from seeplan.world.random_instances import random_task_instance


def feasible_jobs(n_random: int, per_instance: int, cap_paper: bool = False) -> list:
    insts = [load_instance(f"instance{i}") for i in (1, 2, 3)]
    seed = 0
    while len(insts) < 3 + n_random:
        inst = random_task_instance(seed)
        seed += 1
        if plan_problem(inst.problem, inst.shapes, timeout=30).plans:
            insts.append(inst)
    jobs = []
    for k, inst in enumerate(insts):
        first = plan_problem(inst.problem, inst.shapes)
        cap = per_instance if cap_paper or k >= 3 else 10**6
        plans = plan_problem(inst.problem, inst.shapes, n_plans=cap, max_steps=len(first.plans[0])).plans
        jobs += [(inst, p, 0) for p in plans]
    return jobs


def blind_jobs(n_random: int, limit: int) -> list:
    insts = [load_instance(f"instance{i}") for i in (1, 3)] + [random_task_instance(s) for s in range(n_random)]
    jobs = []
    for inst in insts:
        feasible = plan_problem(inst.problem, inst.shapes, timeout=30).plans
        if not feasible:
            continue
        for plan in plan_problem(inst.problem, None, n_plans=200, max_steps=len(feasible[0]), timeout=30).plans:
            fails = truth_failures(inst.problem, plan, inst.shapes).failures
            if fails and isinstance(fails[0][1], StackCheck):
                jobs.append((inst, plan, fails[0][0]))
    return jobs[:limit]


def run(jobs, what: str, console: Console, workers: int | None) -> list:
    return list(track(run_all(replay_job, [(j,) for j in jobs], workers, ordered=True), total=len(jobs),
                      description=what, console=console, transient=True))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--random", type=int, default=20)
    ap.add_argument("--per-instance", type=int, default=10)
    ap.add_argument("--blind", type=int, default=200)
    ap.add_argument("--quick", action="store_true", help="2 plans of each paper instance and of 2 random ones, 10 blind plans")
    ap.add_argument("--workers", type=int, default=None, help="processes (default: one per core; 1: in this process)")
    args = ap.parse_args(argv)
    if args.quick:
        args.random, args.per_instance, args.blind = 2, 2, 10
    console = Console()
    feas = run(feasible_jobs(args.random, args.per_instance, args.quick), "replay feasible plans", console, args.workers)
    by_inst: dict[str, list[bool]] = {}
    for name, matches, _ in feas:
        by_inst.setdefault(name, []).append(matches)
    bad = {n: v.count(False) for n, v in by_inst.items() if not all(v)}
    console.print(f"feasible plans replayed: {len(feas)} of {len(by_inst)} instances; "
                  f"matching the predicted states: {sum(m for _, m, _ in feas)} (target: all); "
                  f"instances with a mismatch: {bad or 'none'}")
    blind = run(blind_jobs(args.random, args.blind), "replay blind unstackable plans", console, args.workers)
    falls = sum(f for _, _, f in blind)
    share = falls / len(blind) if blind else float("nan")
    console.print(f"blind plans FILT rejects as unstackable: {len(blind)}; showing a fall in simulation: "
                  f"{falls} ({share:.0%}, target ≥ 90%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
