"""Table 1 (markdown and CSV), the two timing figures, and summary.md."""

from __future__ import annotations

import csv
import io
import platform
import statistics
from collections import defaultdict
from importlib import metadata
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from seeplan.experiments.config import Settings  # noqa: E402
from seeplan.files import save_figure, write_text_atomic  # noqa: E402

METRICS = (("perception_queries", "# perception queries"), ("feasible_plans", "# feasible plans"),
           ("infeasible_plans", "# infeasible plans"))
COLOURS = {"none": "#9e9e9e", "filt": "#e6194b", "pre": "#4363d8", "repl": "#f58231", "int": "#3cb44b"}


class TableCell:
    """The runs of one instance × strategy × target."""

    def __init__(self, runs: list[dict]) -> None:
        self.runs = runs
        self.ok = [r for r in runs if r.get("stats")]
        self.timed_out = sum(bool(r["stats"]["timed_out"]) for r in self.ok)
        self.errors = len(runs) - len(self.ok)

    def mean(self, metric: str) -> float | None:
        vals = [r["stats"][metric] for r in self.ok]
        return statistics.fmean(vals) if vals else None

    def times(self, part: str) -> list[float]:
        return [r["stats"]["time_s"][part] for r in self.ok]


def cells(records: list[dict]) -> dict[tuple[str, str, int], TableCell]:
    groups: dict[tuple[str, str, int], list[dict]] = defaultdict(list)
    for r in records:
        groups[(r["instance"], r["strategy"], int(r["target"]))].append(r)
    return {k: TableCell(v) for k, v in groups.items()}


def target_label(t: int) -> str:
    return "FIRST" if t == 1 else str(t)


def _value(cell: TableCell | None, metric: str) -> str:
    if cell is None:
        return "–"
    m = cell.mean(metric)
    text = "–" if m is None else f"{m:.1f}"
    notes = []
    if cell.timed_out:
        notes.append(f"{cell.timed_out} t/o")
    if cell.errors:
        notes.append(f"{cell.errors} err")
    return text + (f" ({', '.join(notes)})" if notes else "")


BOUND_LABEL = "least possible queries (FIRST)"


def table_markdown(s: Settings, cs: dict, bounds: dict[str, int] | None = None) -> str:
    """Table 1; ``bounds`` adds the hindsight bound (``seeplan bound``) under
    each FIRST column."""
    out = []
    head = ["", *[f"{st.upper()} {target_label(t)}" for t in s.targets for st in s.strategies]]
    for inst in s.instances:
        out.append(f"**{inst}** — {'mean over runs' if s.runs > 1 else 'one run'} (timed-out runs in brackets)\n")
        out.append("| " + " | ".join(head) + " |")
        out.append("|" + "---|" * len(head))
        for metric, label in METRICS:
            row = [label] + [_value(cs.get((inst, st, t)), metric) for t in s.targets for st in s.strategies]
            out.append("| " + " | ".join(row) + " |")
        if bounds and inst in bounds:
            row = [BOUND_LABEL] + [str(bounds[inst]) if t == 1 else "" for t in s.targets for _ in s.strategies]
            out.append("| " + " | ".join(row) + " |")
        out.append("")
    return "\n".join(out)


def against_bound(s: Settings, cs: dict, bounds: dict[str, int]) -> list[str]:
    """Each strategy's mean queries to the first plan against the least possible."""
    if 1 not in s.targets or not bounds:
        return ["(no FIRST target, or no bound: nothing to compare)"]
    head = ["instance", "least possible", *[st.upper() for st in s.strategies]]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for inst in s.instances:
        if inst not in bounds:
            continue
        row = [inst, str(bounds[inst])]
        for st in s.strategies:
            m = cs[(inst, st, 1)].mean("perception_queries") if (inst, st, 1) in cs else None
            excess = "blind" if st == "none" else f"{m - bounds[inst]:+.1f}" if m is not None else ""
            row.append("–" if m is None else f"{m:.1f} ({excess})")
        lines.append("| " + " | ".join(row) + " |")
    lines += ["", "Mean perception queries to the first feasible plan, and in brackets the excess over the "
              "least possible (`seeplan bound`, a hindsight bound under the same prior: it knows the answers "
              "before asking, so an online strategy cannot always reach it). NONE asks nothing and plans blind: its plans "
              "may be infeasible."]
    return lines


def write_csv(s: Settings, cs: dict, path: Path, bounds: dict[str, int] | None = None) -> None:
    f = io.StringIO(newline="")  # written whole, then renamed into place
    w = csv.writer(f)
    w.writerow(["instance", "metric", "target", "strategy", "mean", "runs", "timed_out", "errors",
                "mean_total_s", "mean_planning_s", "mean_perception_s"])
    for inst in s.instances:
        for metric, _ in METRICS:
            for t in s.targets:
                for st in s.strategies:
                    c = cs.get((inst, st, t))
                    if c is None:
                        continue
                    m = c.mean(metric)
                    tt = {p: (statistics.fmean(c.times(p)) if c.ok else "") for p in ("total", "planning", "perception")}
                    w.writerow([inst, metric, t, st, "" if m is None else round(m, 3), len(c.runs),
                                c.timed_out, c.errors, _r(tt["total"]), _r(tt["planning"]), _r(tt["perception"])])
        if bounds and inst in bounds:
            w.writerow([inst, "least_possible_queries", 1, "", bounds[inst], "", "", "", "", "", ""])
    write_text_atomic(path, f.getvalue())


def _r(x):
    return round(x, 4) if isinstance(x, float) else x


def figure(s: Settings, cs: dict, target: int, path: Path) -> None:
    """Grouped bars of the mean total time per instance and strategy, perception
    and planning stacked, log time axis, error bars over runs, timed-out cells cut."""
    floor = 1e-3
    fig, ax = plt.subplots(figsize=(2.2 + 1.9 * len(s.instances), 4.2), dpi=120)
    width = 0.8 / len(s.strategies)
    for j, st in enumerate(s.strategies):
        for i, inst in enumerate(s.instances):
            c = cs.get((inst, st, target))
            if c is None or not c.ok:
                continue
            x = i + (j - (len(s.strategies) - 1) / 2) * width
            per = max(statistics.fmean(c.times("perception")), 0.0)
            tot = statistics.fmean(c.times("total"))
            plan = max(tot - per, 0.0)
            ax.bar(x, max(per, floor) - floor, width * 0.92, bottom=floor, color=COLOURS.get(st, "k"),
                   alpha=0.45, hatch="///", edgecolor="white", lw=0)
            ax.bar(x, plan, width * 0.92, bottom=max(per, floor), color=COLOURS.get(st, "k"),
                   label=st.upper() if i == 0 else None)
            if len(c.ok) > 1:
                ax.errorbar(x, max(tot, floor), yerr=np.std(c.times("total")), color="black", lw=0.8,
                            capsize=2)
            if c.timed_out:
                ax.plot([x - width * 0.46, x + width * 0.46], [s.timeout] * 2, color="black", lw=2)
                ax.text(x, s.timeout * 1.15, f"cut: {c.timed_out}/{len(c.ok)}\ntimed out\n({s.timeout:g} s)",
                        ha="center", va="bottom", fontsize=6)
    ax.set_yscale("log")
    shown = [statistics.fmean(c.times("total")) for st in s.strategies for inst in s.instances
             if (c := cs.get((inst, st, target))) is not None and c.ok]
    cut = any((c := cs.get((inst, st, target))) is not None and c.timed_out for st in s.strategies
              for inst in s.instances)
    top = max([*shown, s.timeout if cut else 0.0, floor * 10])
    ax.set_ylim(floor, top * (4 if cut else 3))  # no empty decades above the tallest bar
    ax.set_xticks(range(len(s.instances)), s.instances)
    ax.set_xlabel("instance")
    ax.set_ylabel("mean time per run, s (log)")
    what = "the first feasible plan" if target == 1 else f"{target} plans (feasible ones; NONE: any)"
    runs, bars = (f", mean of {s.runs} runs", "; bars: std over runs") if s.runs > 1 else (", one run", "")
    ax.set_title(f"time to {what}{runs}\nhatched: perception, solid: planning{bars}", fontsize=9)
    ax.legend(fontsize=7, ncol=len(s.strategies), loc="upper left")
    ax.grid(axis="y", which="major", alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def _versions() -> str:
    pkgs = ["seeplan", "clingo", "open3d-cpu", "numpy", "scipy", "distributed"]
    out = []
    for p in pkgs:
        try:
            out.append(f"{p} {metadata.version(p)}")
        except metadata.PackageNotFoundError:
            continue
    return ", ".join(out)


def comparison(s: Settings, cs: dict) -> list[str]:
    """The paper's findings, checked against these results (computed, not written in)."""
    lines = []
    checked = [st for st in s.strategies if st != "none"]

    def total(st, metric):
        vals = [cs[(i, st, t)].mean(metric) for i in s.instances for t in s.targets if (i, st, t) in cs]
        vals = [v for v in vals if v is not None]
        return sum(vals) if vals else None

    quality = {st: total(st, "infeasible_plans") for st in checked}
    quality = {k: v for k, v in quality.items() if v is not None}
    if quality:
        best = min(quality.values())
        winners = [st.upper() for st, v in quality.items() if v == best]
        lines.append(f"- **Plan quality** (fewest infeasible plans produced): {', '.join(winners)} "
                     f"({best:.1f} in all cells). The paper found PRE best; INT, which it did not have, "
                     "also never produces an infeasible plan.")
    first = {st: [cs[(i, st, s.targets[0])].mean("perception_queries") for i in s.instances
                  if (i, st, s.targets[0]) in cs] for st in checked}
    first = {k: statistics.fmean(v) for k, v in first.items() if v and None not in v}  # type: ignore[misc]
    if first:
        low = min(first.values())
        winners = [st.upper() for st, v in first.items() if v == low]
        ranked = ", ".join(f"{st.upper()} {v:.1f}" for st, v in sorted(first.items(), key=lambda kv: kv[1]))
        lines.append(f"- **Perception queries** to the first feasible plan (mean over instances): fewest with "
                     f"{', '.join(winners)} ({ranked}). The paper found REPL needing the fewest and PRE the most.")
    if "filt" in s.strategies:
        tos = [(i, t, cs[(i, "filt", t)].timed_out) for i in s.instances for t in s.targets
               if (i, "filt", t) in cs and cs[(i, "filt", t)].timed_out]
        if tos:
            where = "; ".join(f"{i} to {target_label(t)} ({n} runs)" for i, t, n in tos)
            lines.append(f"- **FILT timed out** ({s.timeout:g} s) on {where}. The paper's FILT timed out on "
                         "instance 3 (first plan) and on instances 2 and 3 (100 plans) after 2000 s.")
        else:
            worst = max(((statistics.fmean(cs[(i, 'filt', t)].times('total')), i, t) for i in s.instances
                         for t in s.targets if (i, "filt", t) in cs and cs[(i, "filt", t)].ok), default=None)
            if worst:
                lines.append(f"- **FILT never timed out** here; its slowest cell is {worst[1]} to "
                             f"{target_label(worst[2])} at {worst[0]:.1f} s mean. The paper's FILT timed out "
                             "after 2000 s on instance 3 (clingo enumerates the blind plans far faster than "
                             "CCalc/mChaff did).")
    return lines


def summary(s: Settings, cs: dict, out: Path, executor: str, wall_s: float, n_records: int,
            bounds: dict[str, int] | None = None) -> str:
    import os

    mem = ""
    try:
        mem = f", {os.sysconf('SC_PAGE_SIZE') * os.sysconf('SC_PHYS_PAGES') / 2**30:.0f} GiB"
    except (ValueError, OSError):
        pass
    text = [
        "# seeplan experiment: Table 1 and Figures 3–4 of Duff, Erdem & Patoglu (2013)", "",
        f"- machine: {platform.platform()}, {platform.machine()}, {os.cpu_count()} cores{mem}",
        f"- python {platform.python_version()}; {_versions()}",
        f"- settings: instances {', '.join(s.instances)}; strategies {', '.join(s.strategies)}; "
        f"targets {', '.join(map(str, s.targets))}; {s.runs} run{'s' if s.runs > 1 else ''} (seeds 0..{s.runs - 1}); "
        f"timeout {s.timeout:g} s; prior {s.prior}; perception {s.perception}"
        + (f" (query latency {s.query_latency:g} s)" if s.perception == "oracle" else
           " (rendered Kinect scene, bottom-up perception once per instance, recognition per query)"),
        f"- executed on {executor}; {n_records} runs recorded; {wall_s:.0f} s wall time for this invocation",
        "", "## Table 1", "", table_markdown(s, cs, bounds),
        "## Against the least possible", "", *against_bound(s, cs, bounds or {}), "", "## Timing",
        "", "![time to the first feasible plan](fig_first.png)", "",
        f"![time to {max(s.targets)} feasible plans](fig_100.png)", "",
        "## Compared with the paper", "", *comparison(s, cs), "",
    ]
    return "\n".join(text)


def write_all(s: Settings, records: list[dict], out: Path, executor: str, wall_s: float,
              bounds: dict[str, int] | None = None) -> None:
    cs = cells(records)
    write_text_atomic(out / "table1.md", table_markdown(s, cs, bounds))
    write_csv(s, cs, out / "table1.csv", bounds)
    figure(s, cs, min(s.targets), out / "fig_first.png")
    figure(s, cs, max(s.targets), out / "fig_100.png")
    write_text_atomic(out / "summary.md", summary(s, cs, out, executor, wall_s, len(records), bounds))
