"""The loop study: task success of the robot's loop under faults, closed
loop against the open-loop baseline, under each stability relation.

Seeded random task instances (3–8 objects; goals that stack or place, so
clearing and stacking are needed) run at each fault level of the settings,
each as a closed-loop and an open-loop episode.  Resumable like the other
studies: one line per finished episode in ``runs.jsonl``; then ``runs.csv``,
``summary.md`` and ``fig_success.png``.
"""

from __future__ import annotations

import csv
import io
import statistics
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from seeplan.endtoend.faults import Faults, parse_faults
from seeplan.endtoend.instance import plan_instance
from seeplan.endtoend.loop import LoopSettings, run_episode
from seeplan.experiments.store import RunStore, claim_folder, folder_lock
from seeplan.files import save_figure, write_text_atomic
from seeplan.perception import models
from seeplan.strategies import Options
from seeplan.world.catalogue import Catalogue, packaged_catalogue
from seeplan.world.random_instances import random_task_instance
from seeplan.world.stability import StabilityRelation
from seeplan.world.task import Instance

LOOP_SEED = 500_000  # far from the other studies' instance seeds
LEVELS = ("none", "recognition=0.05,placement=5,knock=1", "recognition=0.2,placement=8,knock=2,drop=0.1")
TARGETS = {LEVELS[0]: 1.00, LEVELS[1]: 0.97, LEVELS[2]: 0.90}


class LoopStudyError(ValueError):
    """Bad settings or output folder (one line)."""


@dataclass(frozen=True)
class LoopStudySettings:
    episodes: int = 200  # per fault level and relation
    levels: tuple[str, ...] = LEVELS
    relations: tuple[StabilityRelation, ...] = ()
    strategy: str = "int"
    objects: tuple[int, int] = (3, 8)
    timeout: float = 120.0  # per episode
    catalogue: Catalogue | None = None

    def faults(self) -> list[Faults]:
        return [parse_faults(x) for x in self.levels]

    def to_json(self) -> dict:
        cat = self.catalogue or packaged_catalogue()
        return {"episodes": self.episodes, "levels": [f.label() for f in self.faults()],
                "relations": [r.label() for r in self.relations], "strategy": self.strategy,
                "objects": list(self.objects), "timeout": self.timeout, "catalogue": cat.content_hash}


def record_key(rec: dict) -> tuple | None:
    try:
        return (str(rec["instance"]), str(rec["faults"]), str(rec["stability"]), str(rec["loop"]), int(rec["seed"]))
    except (KeyError, TypeError, ValueError):
        return None


@lru_cache(maxsize=4)
def _db(catalogue: Catalogue) -> models.ModelDatabase:
    return models.get(catalogue)  # once per worker process: loading it takes a second


def study_instance(k: int, s: LoopStudySettings) -> Instance:
    """The study's k-th instance: the first of the seeds ``LOOP_SEED + 1000 k + j`` whose goal does
    not hold at the start and has a plan under every relation of the study (by the true shapes), so
    that a failure is the loop's, never the task's."""
    for j in range(1000):
        inst = random_task_instance(LOOP_SEED + 1000 * k + j, n_objects=s.objects, max_steps=6,
                                    catalogue=s.catalogue)
        if inst.problem.goal.holds(inst.problem.init):
            continue
        if all(plan_instance(inst.under(r), "pre", Options(timeout=20)).plans for r in s.relations):
            return inst
    raise LoopStudyError(f"no solvable instance among 1000 seeds for episode {k}")


def episode_job(k: int, faults: Faults, relation: StabilityRelation, closed: bool, s: LoopStudySettings) -> dict:
    """One episode of the study (in a worker; never raises: an error is a record)."""
    inst = study_instance(k, s).under(relation)
    seed = LOOP_SEED + k
    settings = LoopSettings(strategy=s.strategy, faults=faults, seed=seed, closed=closed, timeout=s.timeout)
    base = {"instance": f"episode{k}", "task": inst.name, "faults": faults.label(), "stability": relation.label(),
            "loop": "closed" if closed else "open", "seed": seed, "objects": len(inst.problem.objects)}
    try:
        ep = run_episode(inst, settings, _db(inst.catalogue))
    except Exception as e:  # recorded, never lost
        return {**base, "success": False, "reason": f"error: {type(e).__name__}: {e}", "error": True}
    j = ep.to_json()
    return {**base, **{k: j[k] for k in ("success", "reason", "moves", "replans", "queries", "looks", "first_plan")},
            "wrong_recognitions": len(j["wrong_recognitions"]), "time_s": round(sum(j["time_s"].values()), 3),
            **{f"t_{k}": v for k, v in j["time_s"].items()}}


def planned(s: LoopStudySettings) -> list[tuple]:
    return [(k, f, r, closed) for f in s.faults() for r in s.relations for closed in (True, False)
            for k in range(s.episodes)]


def _key(s: LoopStudySettings, job: tuple) -> tuple:
    k, f, r, closed = job
    return (f"episode{k}", f.label(), r.label(), "closed" if closed else "open", LOOP_SEED + k)


def run_study(s: LoopStudySettings, out: Path, executor,
              on_result: Callable[[dict, int, int], None] | None = None) -> list[dict]:
    """Every episode not yet in ``out/runs.jsonl``, appended as it ends; then the report."""
    if s.episodes < 1:
        raise LoopStudyError("--episodes must be at least 1")
    claim_folder(out, s.to_json(), ("levels", "relations", "strategy", "objects", "timeout", "catalogue"),
                 LoopStudyError)
    with folder_lock(out, LoopStudyError):
        jobs = planned(s)
        records = RunStore(out / "runs.jsonl", key=record_key).run_missing(
            executor, episode_job, jobs, [_key(s, j) for j in jobs], (s,), on_result)
    write_report(s, records, out)
    return records


COLUMNS = ("instance", "task", "objects", "faults", "stability", "loop", "seed", "success", "reason", "moves",
           "first_plan", "replans", "queries", "looks", "wrong_recognitions", "time_s", "t_render",
           "t_perception", "t_recognition", "t_planning", "t_simulation")


def _csv(records: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in sorted(records, key=lambda r: (r["faults"], r["stability"], r["loop"], r["seed"])):
        w.writerow(r)
    return buf.getvalue()


def cells(records: list[dict]) -> dict[tuple[str, str, str], dict]:
    """(faults, stability, loop) -> episodes, successes, and medians per success."""
    out: dict[tuple[str, str, str], dict] = {}
    for key in sorted({(r["faults"], r["stability"], r["loop"]) for r in records}):
        rs = [r for r in records if (r["faults"], r["stability"], r["loop"]) == key]
        ok = [r for r in rs if r["success"]]
        out[key] = {"episodes": len(rs), "successes": len(ok), "rate": len(ok) / len(rs),
                    **{name: _median(ok, name) for name in ("moves", "replans", "queries")},
                    **{f"mean_{name}": statistics.fmean(r.get(name) or 0 for r in ok) if ok else None
                       for name in ("moves", "replans", "queries")},
                    "extra_moves": statistics.median((r.get("moves") or 0) - (r.get("first_plan") or 0)
                                                     for r in ok) if ok else None,
                    "errors": sum(1 for r in rs if r.get("error"))}
    return out


def _median(records: list[dict], name: str) -> float | None:
    return statistics.median(r.get(name) or 0 for r in records) if records else None


def summary(s: LoopStudySettings, records: list[dict]) -> str:
    c = cells(records)
    lines = [f"# The robot's loop under faults ({s.strategy}, {len({r['instance'] for r in records})} instances "
             f"of {s.objects[0]}–{s.objects[1]} objects)", "",
             "| faults | stability | loop | episodes | success | target | median moves / replans / queries per "
             "success | extra moves |", "|---|---|---|---|---|---|---|---|"]
    for (f, rel, loop), x in c.items():
        target = TARGETS.get(next((lv for lv in LEVELS if parse_faults(lv).label() == f), ""), None)
        name = rel.split()[0]
        t = f"≥ {target:.0%}" if target is not None and loop == "closed" and name == "physics" else ""
        if t:
            t += " (met)" if x["rate"] >= target else " (missed)"
        per = (f"{x['moves']:g} / {x['replans']:g} / {x['queries']:g}" if x["successes"] else "–")
        extra = f"{x['extra_moves']:g}" if x["extra_moves"] is not None else "–"
        lines.append(f"| {f} | {name} | {loop} | {x['episodes']} | {x['successes']} ({x['rate']:.1%}) | {t} | "
                     f"{per} | {extra} |")
    fails: dict[str, int] = {}
    for r in records:
        if not r["success"] and r["loop"] == "closed":
            why = str(r["reason"]).split(":")[0]
            fails[why] = fails.get(why, 0) + 1
    if fails:
        lines += ["", "## Why closed-loop episodes failed", ""]
        lines += [f"- {why}: {n}" for why, n in sorted(fails.items(), key=lambda x: -x[1])]
    looks = [r["t_render"] + r["t_perception"] for r in records if r.get("looks")]
    per_look = [(r["t_render"] + r["t_perception"]) / r["looks"] for r in records if r.get("looks")]
    if looks:
        lines += ["", f"One look (render and bottom-up perception, VGA): median {statistics.median(per_look):.2f} s "
                      f"over {sum(r['looks'] for r in records if r.get('looks'))} looks."]
    return "\n".join(lines) + "\n"


def write_report(s: LoopStudySettings, records: list[dict], out: Path) -> None:
    write_text_atomic(out / "runs.csv", _csv(records))
    write_text_atomic(out / "summary.md", summary(s, records))
    if records:
        figure(records, out / "fig_success.png")


def figure(records: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = cells(records)
    levels = [f for f in dict.fromkeys(r["faults"] for r in sorted(records, key=lambda r: _level_rank(r["faults"])))]
    series = sorted({(rel, loop) for _, rel, loop in c})
    fig, axes = plt.subplots(1, 4, figsize=(15, 4.4), dpi=110, gridspec_kw={"width_ratios": [1.6, 1, 1, 1]})
    for rel, loop in series:
        name = rel.split()[0]
        style = {"ls": "-" if loop == "closed" else "--", "marker": "o" if name == "physics" else "s"}
        label = f"{loop} loop, --stability {name}"
        rates = [100 * c[(f, rel, loop)]["rate"] if (f, rel, loop) in c else float("nan") for f in levels]
        axes[0].plot(range(len(levels)), rates, label=label, **style)
        for k, what in enumerate(("mean_moves", "mean_replans", "mean_queries"), start=1):
            vals = [c[(f, rel, loop)][what] if (f, rel, loop) in c and c[(f, rel, loop)][what] is not None
                    else float("nan") for f in levels]
            axes[k].plot(range(len(levels)), vals, label=label, **style)
    labels = [parse_faults(lv).label() for lv in TARGETS]
    goals = [(k, 100 * TARGETS[LEVELS[labels.index(f)]]) for k, f in enumerate(levels) if f in labels]
    if goals:
        axes[0].plot(*zip(*goals, strict=True), ls="none", marker="_", ms=22, mew=2.5, color="black",
                     label="target, closed loop")
    axes[0].set_ylabel("task success (%)")
    axes[0].set_ylim(0, 105)
    axes[0].legend(fontsize=8, loc="lower left")
    for ax, title in zip(axes, ("success rate", "moves per success (mean)", "replans per success (mean)",
                                "queries per success (mean)"), strict=True):
        ax.set_xticks(range(len(levels)), [_short(f) for f in levels], fontsize=7)
        ax.set_xlim(-0.3, len(levels) - 0.7)
        ax.set_xlabel("fault level (--faults)", fontsize=8)
        ax.set_title(title, fontsize=9)
    for ax in axes[1:]:
        ax.set_ylim(bottom=0)
    fig.suptitle("The robot's loop in MuJoCo: closed loop (look after every move, replan) against open loop "
                 "(plan once, act blind)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def _level_rank(label: str) -> tuple[int, str]:
    labels = [parse_faults(lv).label() for lv in LEVELS]
    return (labels.index(label) if label in labels else len(labels), label)


def _short(label: str) -> str:
    return label.replace("recognition=", "rec ").replace("placement=", "place ").replace(",", "\n") \
        .replace("knock=", "knock ").replace("drop=", "drop ")
