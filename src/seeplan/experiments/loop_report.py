"""The loop study's report: ``runs.csv``, ``summary.md`` (each fault level,
relation and loop; then per task family, with how often the moves were the
first plan's and how long replanning took) and ``fig_success.png``."""

from __future__ import annotations

import csv
import io
import statistics
from pathlib import Path

from seeplan.endtoend.faults import parse_faults
from seeplan.files import save_figure, write_text_atomic

LEVELS = ("none", "recognition=0.05,placement=5,knock=1", "recognition=0.2,placement=8,knock=2,drop=0.1")
TARGETS = {LEVELS[0]: 1.00, LEVELS[1]: 0.97, LEVELS[2]: 0.90}  # closed loop, --stability physics

COLUMNS = ("instance", "task", "family", "objects", "faults", "stability", "loop", "seed", "success", "reason", "moves",
           "first_plan", "replans", "queries", "looks", "wrong_recognitions", "time_s", "t_render",
           "t_perception", "t_recognition", "t_planning", "t_simulation")


def _csv(records: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in sorted(records, key=lambda r: (r["faults"], r["stability"], r["loop"], r["seed"])):
        w.writerow({**r, "family": _family(r)})
    return buf.getvalue()


def cells(records: list[dict]) -> dict[tuple[str, str, str], dict]:
    """(faults, stability, loop) -> episodes, successes, and medians per success."""
    out: dict[tuple[str, str, str], dict] = {}
    for key in sorted({(r["faults"], r["stability"], r["loop"]) for r in records}):
        out[key] = _cell([r for r in records if (r["faults"], r["stability"], r["loop"]) == key])
    return out


def family_cells(records: list[dict]) -> dict[tuple[str, str, str, str], dict]:
    """(faults, stability, loop, family) -> the same figures per task family."""
    out: dict[tuple[str, str, str, str], dict] = {}
    for key in sorted({(r["faults"], r["stability"], r["loop"], _family(r)) for r in records}):
        out[key] = _cell([r for r in records if (r["faults"], r["stability"], r["loop"], _family(r)) == key])
    return out


def _family(r: dict) -> str:
    return str(r.get("family") or "shallow")


def _cell(rs: list[dict]) -> dict:
    ok = [r for r in rs if r["success"]]
    return {"episodes": len(rs), "successes": len(ok), "rate": len(ok) / len(rs),
            **{name: _median(ok, name) for name in ("moves", "replans", "queries")},
            **{f"mean_{name}": statistics.fmean(r.get(name) or 0 for r in ok) if ok else None
               for name in ("moves", "replans", "queries")},
            "extra_moves": statistics.median((r.get("moves") or 0) - (r.get("first_plan") or 0)
                                             for r in ok) if ok else None,
            "shortest": sum(1 for r in ok if r.get("moves") == r.get("first_plan")),
            "errors": sum(1 for r in rs if r.get("error"))}


def _median(records: list[dict], name: str) -> float | None:
    return statistics.median(r.get(name) or 0 for r in records) if records else None


def _target(f: str, rel: str, loop: str, rate: float) -> str:
    target = TARGETS.get(next((lv for lv in LEVELS if parse_faults(lv).label() == f), ""), None)
    if target is None or loop != "closed" or rel.split()[0] != "physics":
        return ""
    return f"≥ {target:.0%}" + (" (met)" if rate >= target else " (missed)")


def summary(strategy: str, tasks: tuple[str, ...], records: list[dict]) -> str:
    c = cells(records)
    lines = [f"# The robot's loop under faults ({strategy}, {len({r['instance'] for r in records})} instances "
             f"of the families {', '.join(tasks)})", "",
             "| faults | stability | loop | episodes | success | target | median moves / replans / queries per "
             "success | extra moves |", "|---|---|---|---|---|---|---|---|"]
    for (f, rel, loop), x in c.items():
        per = (f"{x['moves']:g} / {x['replans']:g} / {x['queries']:g}" if x["successes"] else "–")
        extra = f"{x['extra_moves']:g}" if x["extra_moves"] is not None else "–"
        lines.append(f"| {f} | {rel.split()[0]} | {loop} | {x['episodes']} | {x['successes']} ({x['rate']:.1%}) | "
                     f"{_target(f, rel, loop, x['rate'])} | {per} | {extra} |")
    lines += ["", "## Per task family", "",
              "| faults | stability | loop | family | episodes | success | target | moves = first plan |",
              "|---|---|---|---|---|---|---|---|"]
    for (f, rel, loop, fam), x in family_cells(records).items():
        short = f"{x['shortest']} of {x['successes']}" if x["successes"] else "–"
        lines.append(f"| {f} | {rel.split()[0]} | {loop} | {fam} | {x['episodes']} | {x['successes']} "
                     f"({x['rate']:.1%}) | {_target(f, rel, loop, x['rate'])} | {short} |")
    replans = [t for r in records for t in (r.get("replan_s") or [])]
    deep = [t for r in records if _family(r) != "shallow" for t in (r.get("replan_s") or [])]
    if replans:
        lines += ["", f"Replanning: {len(replans)} replans, median {statistics.median(replans):.2f} s, "
                      f"worst {max(replans):.2f} s" + (f"; on deep tasks {len(deep)}, median "
                                                        f"{statistics.median(deep):.2f} s, worst {max(deep):.2f} s "
                                                        "(targets < 5 s and < 20 s)" if deep else "") + "."]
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


def write_report(strategy: str, tasks: tuple[str, ...], records: list[dict], out: Path) -> None:
    write_text_atomic(out / "runs.csv", _csv(records))
    write_text_atomic(out / "summary.md", summary(strategy, tasks, records))
    if records:
        figure(records, out / "fig_success.png")


def figure(records: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = cells(records)
    levels = [f for f in dict.fromkeys(r["faults"] for r in sorted(records, key=lambda r: _level_rank(r["faults"])))]
    series = sorted({(rel, loop) for _, rel, loop in c})
    families = sorted({_family(r) for r in records}, key=lambda f: (f != "shallow", f))
    fig, axes = plt.subplots(1, 5, figsize=(19, 4.4), dpi=110, gridspec_kw={"width_ratios": [1.6, 1, 1, 1, 1.4]})
    _per_family(axes[4], records, levels, families)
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
                                "queries per success (mean)", "closed-loop success per task family"), strict=True):
        ax.set_xticks(range(len(levels)), [_short(f) for f in levels], fontsize=7)
        ax.set_xlim(-0.3, len(levels) - 0.7)
        ax.set_xlabel("fault level (--faults)", fontsize=8)
        ax.set_title(title, fontsize=9)
    for ax in axes[1:4]:
        ax.set_ylim(bottom=0)
    axes[4].set_xlim(-0.5, len(levels) - 0.5)
    fig.suptitle("The robot's loop in MuJoCo: closed loop (look after every move, replan) against open loop "
                 "(plan once, act blind)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def _per_family(ax, records: list[dict], levels: list[str], families: list[str]) -> None:
    """Closed-loop success per family at each level (the first relation), bars side by side."""
    rel = sorted({r["stability"] for r in records})[0]
    c = family_cells(records)
    width = 0.8 / max(1, len(families))
    for j, fam in enumerate(families):
        xs = [k - 0.4 + width * (j + 0.5) for k in range(len(levels))]
        rates = [100 * c[(f, rel, "closed", fam)]["rate"] if (f, rel, "closed", fam) in c else 0.0 for f in levels]
        bars = ax.bar(xs, rates, width * 0.9, label=fam)
        for bar, f in zip(bars, levels, strict=True):
            if (f, rel, "closed", fam) in c:
                ax.text(bar.get_x() + bar.get_width() / 2, bar.get_height() + 1,
                        str(c[(f, rel, "closed", fam)]["episodes"]), ha="center", fontsize=6)
    ax.set_ylim(0, 125)
    ax.set_yticks(range(0, 101, 20))
    ax.set_ylabel(f"closed-loop success (%), --stability {rel.split()[0]}", fontsize=8)
    ax.legend(fontsize=7, loc="upper center", ncol=len(families), title="family (the number on a bar: episodes)",
              title_fontsize=6, handlelength=1, columnspacing=0.8)


def _level_rank(label: str) -> tuple[int, str]:
    labels = [parse_faults(lv).label() for lv in LEVELS]
    return (labels.index(label) if label in labels else len(labels), label)


def _short(label: str) -> str:
    return label.replace("recognition=", "rec ").replace("placement=", "place ").replace(",", "\n") \
        .replace("knock=", "knock ").replace("drop=", "drop ")
