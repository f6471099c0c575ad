"""The physics study: do shortest plans stand up in MuJoCo, under the rule
and under the measured relation?

On seeded random task instances and tower instances (goals stacking three
or four objects), for each relation: the shortest feasible plan under the
true shapes (PRE's plan), its planning time, INT's queries, and the plan
replayed in MuJoCo with the placement error (seeds other than the table's).
Written to ``study.json`` (a record per instance and relation),
``study.md`` and ``fig_replay.png``.
"""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

from seeplan.endtoend.instance import plan_instance
from seeplan.files import save_figure, write_text_atomic
from seeplan.physics.replay import replay
from seeplan.planning.planner import plan_problem
from seeplan.pool import run_all
from seeplan.strategies import Options
from seeplan.world.loader import load_instance
from seeplan.world.random_instances import random_task_instance, tower_instance
from seeplan.world.stability import StabilityRelation
from seeplan.world.task import Instance

REPLAY_SEED = 900_000  # far from the table's seeds (0 and the pair names)
TARGET = 0.99


@dataclass(frozen=True)
class StudySettings:
    random: int = 200  # random task instances (goals of one or two objects)
    towers: int = 120  # tower instances (three or four objects stacked)
    error: tuple[float, float] = (5.0, 5.0)  # placement error, MM and DEG
    timeout: float = 60.0

    @staticmethod
    def quick() -> StudySettings:
        return StudySettings(random=4, towers=4)  # towers of both heights (3 + seed % 2)


def study_instances(s: StudySettings) -> list[Instance]:
    """The paper's three, ``random`` task instances and ``towers`` towers (heights 3 and 4)."""
    out = [load_instance(f"instance{i}") for i in (1, 2, 3)]
    out += [random_task_instance(seed) for seed in range(s.random)]
    out += [tower_instance(seed, height=3 + seed % 2) for seed in range(s.towers)]
    return out


def tower_height(inst: Instance) -> int:
    """How many objects the goal stacks on one another (1: none)."""
    above = {lower: upper for lower, upper in inst.problem.goal.below}
    cells = {c.name for c in inst.problem.grid.cells}
    best = 1
    for start in (lo for lo, _ in inst.problem.goal.below if lo in cells):
        n, o = 0, start
        while o in above:
            n, o = n + 1, above[o]
        best = max(best, n)
    return best


def measure(inst: Instance, relation: StabilityRelation, error: tuple[float, float], timeout: float,
            seed: int) -> dict:
    """One instance under one relation (in a worker; never raises)."""
    under = inst.under(relation)
    rec: dict = {"instance": inst.name, "relation": relation.name, "tower": tower_height(inst),
                 "length": None, "status": "error", "replayed": None, "fell": [], "plan_s": None,
                 "int_queries": None}
    try:
        start = time.perf_counter()
        found = plan_problem(under.problem, under.shapes, timeout=timeout)
        rec["plan_s"] = round(time.perf_counter() - start, 4)
        rec["status"] = found.status.value
        if found.plans:
            plan = found.plans[0]
            rec["length"] = len(plan)
            r = replay(under, plan, error, seed)
            rec["replayed"] = r.matches
            rec["fell"] = sorted({o for st in r.steps for o in st.fell})
            rec["int_queries"] = plan_instance(under, "int", Options(timeout=timeout)).perception_queries
    except Exception as e:  # recorded, never lost
        rec["message"] = f"{type(e).__name__}: {e}"
    return rec


def run_study(s: StudySettings, relations: list[StabilityRelation], out: Path, workers: int | None = None,
              progress: Callable[[int, int], None] | None = None) -> list[dict]:
    insts = study_instances(s)
    jobs = [(inst, rel, s.error, s.timeout, REPLAY_SEED + k) for k, inst in enumerate(insts) for rel in relations]
    records = []
    for i, rec in enumerate(run_all(measure, jobs, workers)):
        records.append(rec)
        if progress:
            progress(i + 1, len(jobs))
    records.sort(key=lambda r: (r["instance"], r["relation"]))
    write_text_atomic(out / "study.json", json.dumps({"settings": asdict(s), "records": records}, indent=1))
    write_text_atomic(out / "study.md", report(records, [r.name for r in relations], s))
    figure(records, [r.name for r in relations], out / "fig_replay.png")
    return records


def _share(recs: list[dict]) -> tuple[int, int]:
    replayed = [r for r in recs if r["replayed"] is not None]
    return sum(r["replayed"] for r in replayed), len(replayed)


def summary(records: list[dict], names: list[str]) -> dict:
    """The figures the README quotes: replay share (all, towers), rule cost, queries, planning time."""
    out: dict = {}
    by = {n: {r["instance"]: r for r in records if r["relation"] == n} for n in names}
    for n in names:
        recs = list(by[n].values())
        ok, total = _share(recs)
        tok, ttotal = _share([r for r in recs if r["tower"] >= 3])
        queries = [r["int_queries"] for r in recs if r["int_queries"] is not None]
        out[n] = {"replayed": ok, "plans": total, "towers_replayed": tok, "towers": ttotal,
                  "share": ok / total if total else float("nan"),
                  "int_queries_mean": statistics.fmean(queries) if queries else float("nan")}
    if "rule" in by and "physics" in by:
        both = [i for i in by["rule"] if i in by["physics"]]
        cheaper = [i for i in both if by["physics"][i]["length"] is not None and (
            by["rule"][i]["length"] is None or by["physics"][i]["length"] < by["rule"][i]["length"])]
        dearer = [i for i in both if by["rule"][i]["length"] is not None and (
            by["physics"][i]["length"] is None or by["rule"][i]["length"] < by["physics"][i]["length"])]
        timed = [i for i in both if by["rule"][i]["plan_s"] and by["physics"][i]["plan_s"]
                 and (i.startswith("instance") or i.startswith("task") and int(i[4:]) < 20)]
        out["rule_cost"] = {"instances": len(both), "physics_shorter_or_only": len(cheaper),
                            "rule_shorter_or_only": len(dearer),
                            "plan_time_ratio_median": statistics.median(
                                by["physics"][i]["plan_s"] / by["rule"][i]["plan_s"] for i in timed) if timed else None}
    return out


def report(records: list[dict], names: list[str], s: StudySettings) -> str:
    f = summary(records, names)
    lines = [f"# Plans replayed in MuJoCo ({len({r['instance'] for r in records})} instances, placement error "
             f"±{s.error[0]:g} mm, ±{s.error[1]:g}°)", "",
             "| relation | plans | replay as predicted | towers (3+) | as predicted | INT queries (mean) |",
             "|---|---|---|---|---|---|"]
    for n in names:
        x = f[n]
        share = "—" if x["plans"] == 0 else f"{x['share']:.1%}"  # no plan of this relation: no share, not nan%
        mean = "—" if x["int_queries_mean"] != x["int_queries_mean"] else f"{x['int_queries_mean']:.2f}"
        lines.append(f"| {n} | {x['plans']} | {x['replayed']} ({share}) | {x['towers']} | "
                     f"{x['towers_replayed']} | {mean} |")
    lines += ["", f"Target: at least {TARGET:.0%} of the plans replay as predicted under `physics`."]
    if "rule_cost" in f:
        c = f["rule_cost"]
        ratio = c["plan_time_ratio_median"]
        lines += ["", "## What the rule costs", "",
                  f"- On {c['instances']} instances, `physics` finds a strictly shorter shortest plan, or a plan "
                  f"where `rule` finds none, on {c['physics_shorter_or_only']} "
                  f"({c['physics_shorter_or_only'] / max(1, c['instances']):.1%}); the reverse on "
                  f"{c['rule_shorter_or_only']}.",
                  f"- Planning time (PRE's plan, true shapes), physics over rule, median over the paper's "
                  f"instances and 20 random ones: {ratio:.2f} (target ≤ 1.2)." if ratio else "- Planning time: n/a"]
    falls = [r for r in records if r["replayed"] is False]
    if falls:
        lines += ["", "## Plans that did not replay as predicted", ""]
        lines += [f"- {r['instance']} under {r['relation']} ({r['length']} steps, tower {r['tower']}): "
                  f"{', '.join(r['fell'])} not where predicted" for r in falls[:40]]
    return "\n".join(lines) + "\n"


def figure(records: list[dict], names: list[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = [("all plans", lambda r: True), ("no tower", lambda r: r["tower"] < 3),
              ("towers of 3+", lambda r: r["tower"] >= 3)]
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    width = 0.8 / len(names)
    for k, n in enumerate(names):
        shares, labels = [], []
        for _, keep in groups:
            ok, total = _share([r for r in records if r["relation"] == n and keep(r)])
            shares.append(100 * ok / total if total else 0)
            labels.append(f"{ok}/{total}")
        xs = [g + (k - (len(names) - 1) / 2) * width for g in range(len(groups))]
        bars = ax.bar(xs, shares, width, label=f"--stability {n}")
        for b, lab in zip(bars, labels, strict=True):
            ax.text(b.get_x() + b.get_width() / 2, b.get_height() + 1, lab, ha="center", fontsize=7)
    ax.axhline(100 * TARGET, color="black", lw=0.8, ls="--", label=f"target {100 * TARGET:g} %")
    ax.set_xticks(range(len(groups)), [g for g, _ in groups])
    ax.set_xlabel("shortest plans, by the tallest tower they build")
    ax.set_ylabel("shortest plans replaying as predicted (%)")
    ax.set_ylim(0, 118)  # the whole scale (a cut axis would make 95 % look like 50 %); room for the counts
    ax.set_yticks(range(0, 101, 20))
    ax.set_title("Shortest feasible plans replayed in MuJoCo with placement error", fontsize=9)
    ax.legend(fontsize=8, loc="upper left", ncol=len(names) + 1)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
