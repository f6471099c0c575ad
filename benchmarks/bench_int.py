"""Perception-minimal INT against the hindsight bound, REPL and PRE.

Part 1 (ground-truth oracle): the paper's three instances and random task
instances of 3–5 objects where checks matter (a blind shortest plan is
infeasible, or the feasible plans are longer than the blind ones).  For each:
``seeplan bound`` under the catalogue prior, and the mean over seeds of the
perception queries of INT, REPL and PRE to the first plan; INT's planning
time as a ratio to PRE's, both measured here.

Part 2 (rendered scenes, recognition oracle): INT under ``--prior extents``
against ``--prior catalogue`` on the paper's instances and random ones:
queries, feasibility of every plan by the true shapes, and the number of
checks the extents prior decides wrongly (against the true shapes).

    python benchmarks/bench_int.py [--instances 40] [--seeds 5] [--scenes 50] [--quick]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from collections import Counter
from pathlib import Path

from rich.console import Console
from rich.progress import track
from rich.table import Table

from seeplan.feasibility import GroundTruth, Oracle, TruthJudge, simple_prior
from seeplan.planning.bound import least_queries
from seeplan.planning.planner import plan_problem
from seeplan.strategies import Options, run_strategy
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.checks import all_bases, decide, known
from seeplan.world.loader import load_instance
from seeplan.world.random_instances import random_task_instance
from seeplan.world.task import Instance


def checks_matter(inst: Instance) -> bool:
    """A feasible plan exists, and the checks change what is shortest or
    feasible: a blind plan of the blind shortest length is infeasible."""
    p = inst.problem
    feasible = plan_problem(p, inst.shapes, timeout=60)
    if not feasible.plans:
        return False
    blind = plan_problem(p, None, timeout=60)
    if len(blind.plans[0]) < len(feasible.plans[0]):
        return True
    judge = TruthJudge(p, inst.shapes)
    shortest = plan_problem(p, None, n_plans=5000, max_steps=len(blind.plans[0]), timeout=60)
    return any(not judge(x) for x in shortest.plans)


def instances(n: int) -> list[Instance]:
    out = [load_instance(f"instance{i}") for i in (1, 2, 3)]
    seed = 0
    while len(out) < n + 3:
        inst = random_task_instance(seed)
        seed += 1
        if checks_matter(inst):
            out.append(inst)
    return out


def run(inst: Instance, strategy: str, seed: int, prior: str = "catalogue"):
    oracle = Oracle(GroundTruth(inst.shapes))
    return run_strategy(strategy, inst.problem, oracle,
                        Options(seed=seed, timeout=300, prior=simple_prior(prior)),
                        TruthJudge(inst.problem, inst.shapes))


def part1(n: int, seeds: int, console: Console) -> None:
    rows = []
    for inst in track(instances(n), description="bound, INT, REPL, PRE", console=console, transient=True):
        b = least_queries(inst, simple_prior("catalogue"))
        res = {st: [run(inst, st, s) for s in range(seeds)] for st in ("int", "repl", "pre")}
        q = {st: statistics.fmean(r.perception_queries for r in rs) for st, rs in res.items()}
        t = {st: statistics.median(r.time_planning for r in rs) for st, rs in res.items()}
        bad = sum(r.infeasible_plans for r in res["int"])
        rows.append((inst, b, q, t, bad))
    table = Table(title=f"first plan, catalogue prior: mean queries over {seeds} seeds")
    for col in ("instance", "objects", "steps", "bound", "INT", "REPL", "PRE", "INT/PRE time"):
        table.add_column(col, justify="right")
    for inst, b, q, t, _ in rows:
        ratio = t["int"] / t["pre"] if t["pre"] > 0 else float("nan")
        table.add_row(inst.name, str(len(inst.problem.objects)), str(b.shortest), str(b.bound),
                      f"{q['int']:.1f}", f"{q['repl']:.1f}", f"{q['pre']:.1f}", f"{ratio:.2f}")
    console.print(table)
    rand = [r for r in rows if not r[0].name.startswith("instance")]
    gap = [r[2]["int"] - r[1].bound for r in rand]
    console.print(f"random instances: {len(rand)}; mean bound {statistics.fmean(r[1].bound for r in rand):.2f}, "
                  f"mean INT {statistics.fmean(r[2]['int'] for r in rand):.2f}: "
                  f"INT − bound {statistics.fmean(gap):.2f} on average (target ≤ 0.3)")
    console.print("distribution of INT − bound (mean over seeds, rounded to 0.2): "
                  + ", ".join(f"{k:+.1f}: {v}" for k, v in sorted(Counter(round(g * 5) / 5 for g in gap).items())))
    worse = [r[0] for r in rows if r[2]["int"] > r[2]["repl"] + 1e-9]
    console.print(f"instances where INT asks more than REPL: {len(worse)} {[i.name for i in worse]} (target 0)")
    for inst in worse:  # more seeds: a difference of solver choices, or of policy?
        more = {st: statistics.fmean(run(inst, st, s).perception_queries for s in range(40))
                for st in ("int", "repl")}
        console.print(f"  {inst.name} over 40 seeds: INT {more['int']:.2f}, REPL {more['repl']:.2f}")
    console.print(f"infeasible plans returned by INT: {sum(r[4] for r in rows)} (target 0)")
    ratios = [r[3]["int"] / r[3]["pre"] for r in rows if r[3]["pre"] > 0]
    console.print(f"INT/PRE planning time, median over instances: {statistics.median(ratios):.2f} "
                  f"(target ≤ 2; min {min(ratios):.2f}, max {max(ratios):.2f})")
    lows = [r for r in rows if r[2]["int"] < r[1].bound - 1e-9]
    console.print(f"instances where INT asks fewer than the bound (impossible): {len(lows)}")


def wrong_decisions(sp, prior) -> tuple[int, int]:
    """(checks the prior decides, of which wrongly) over every basis of the scene."""
    truth = known(sp.truth.__getitem__)
    th = sp.problem.thresholds
    decided = wrong = 0
    for b in all_bases(sp.problem.objects, model=sp.problem.check_model):
        d = decide(b, lambda o: prior.candidates(o, sp.problem.catalogue), th)
        if d is None:
            continue
        decided += 1
        wrong += d != decide(b, truth, th)
    return decided, wrong


def part2(n_scenes: int, console: Console) -> None:
    from seeplan.adapters.priors import scene_prior
    from seeplan.adapters.recognition import RecognitionSource
    from seeplan.perception import models
    from seeplan.perception.io import PerceptionError
    from seeplan.perception.scene import scene_problem
    from seeplan.scenes.scene import render_to_folder

    db = models.get(packaged_catalogue())
    insts = [load_instance(f"instance{i}") for i in (1, 2, 3)]
    insts += [random_task_instance(5000 + k) for k in range(n_scenes)]
    rows, skipped = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k, inst in enumerate(track(insts, description="render, perceive, INT", console=console,
                                       transient=True)):
            d = Path(tmp) / inst.name
            render_to_folder(inst, d, seed=6000 + k)
            try:
                sp = scene_problem(d)
            except PerceptionError as e:
                skipped.append(f"{inst.name}: {e}")
                continue
            if sp.truth is None:
                skipped.append(f"{inst.name}: objects not matched to the truth")
                continue
            out = {}
            for prior in ("catalogue", "extents"):
                pr = scene_prior(prior, sp.perception, sp.problem.catalogue)
                r = run_strategy("int", sp.problem, Oracle(RecognitionSource(sp.perception, db)),
                                 Options(timeout=300, prior=pr), TruthJudge(sp.problem, sp.truth))
                out[prior] = r
            rows.append((inst.name, out, wrong_decisions(sp, scene_prior("extents", sp.perception, sp.problem.catalogue))))
    q = {p: [r[1][p].perception_queries for r in rows] for p in ("catalogue", "extents")}
    more = [r[0] for r in rows if r[1]["extents"].perception_queries > r[1]["catalogue"].perception_queries]
    infeasible = sum(jp.feasible is False for r in rows for p in r[1].values() for jp in p.plans)
    unsolved = [f"{r[0]} ({'/'.join(x.status.value for x in r[1].values())})" for r in rows
                if any(x.status.value != "solved" for x in r[1].values())]
    decided = sum(r[2][0] for r in rows)
    wrong = sum(r[2][1] for r in rows)
    table = Table(title=f"INT on {len(rows)} rendered scenes (recognition oracle): extents against catalogue")
    for col in ("", "catalogue", "extents"):
        table.add_column(col, justify="right")
    table.add_row("mean queries", f"{statistics.fmean(q['catalogue']):.2f}", f"{statistics.fmean(q['extents']):.2f}")
    table.add_row("total queries", str(sum(q["catalogue"])), str(sum(q["extents"])))
    for name in ("instance1", "instance2", "instance3"):
        r = next((x for x in rows if x[0] == name), None)
        if r:
            table.add_row(f"{name} queries", str(r[1]["catalogue"].perception_queries),
                          str(r[1]["extents"].perception_queries))
    console.print(table)
    console.print(f"scenes where extents asks more than catalogue: {len(more)} {more} (target 0)")
    console.print(f"plans infeasible by the true shapes: {infeasible} (target 0); "
                  f"not solved (catalogue/extents): {unsolved}")
    console.print(f"checks the extents prior decides before any query: {decided}; wrongly: {wrong} (target 0)")
    if skipped:
        console.print(f"skipped {len(skipped)} scenes bottom-up perception could not turn into a state: "
                      + "; ".join(skipped[:5]))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=40, help="random instances where checks matter")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--scenes", type=int, default=50, help="random rendered scenes for --prior extents")
    ap.add_argument("--quick", action="store_true", help="4 instances, 2 seeds, 2 scenes (CI)")
    args = ap.parse_args(argv)
    if args.quick:
        args.instances, args.seeds, args.scenes = 4, 2, 2
    console = Console(width=max(Console().width, 110))
    part1(args.instances, args.seeds, console)
    part2(args.scenes, console)
    return 0


if __name__ == "__main__":
    sys.exit(main())
