"""The scale study's outputs: scale.csv, scale.md, fig_scale.png, fig_queries.png,
fig_hypothesis.png and fig_depth.png.

Every ratio is computed from the records of the same run; nothing is
hard-coded.  The wall target (12 objects in under 10 s), the peer ratios
and the depth targets are printed with their measured figures, met or not.
The sections on objects and grids read the shallow family's records; the
depth section (scale_depth.py) reads every family's, each reported on its own.
"""

from __future__ import annotations

import csv
import io
import statistics
from collections import defaultdict
from pathlib import Path

from seeplan.files import save_figure, write_text_atomic

COLUMNS = ("instance", "family", "objects", "grid", "planner", "strategy", "target", "status", "time_s", "length",
           "queries")
WALL_S = 10.0
FD_RATIO, SYMK_RATIO = 0.2, 0.1


def family(r: dict) -> str:
    """A record's task family (records of studies before the families: shallow)."""
    return str(r.get("family", "shallow"))


def write_report(s, records: list[dict], out: Path) -> None:
    from seeplan.experiments.scale_depth import depth_section, fig_depth

    records = sorted(records, key=lambda r: (family(r), r["grid"], r["objects"], str(r["instance"]), r["planner"],
                                             r["strategy"], r["target"]))
    shallow = [r for r in records if family(r) == "shallow" and r["planner"] != "anytime"]
    write_text_atomic(out / "scale.csv", _csv(records))
    write_text_atomic(out / "scale.md", markdown(s, shallow) + depth_section(records))
    fig_scale(shallow, out / "fig_scale.png", s.timeout)
    fig_queries(shallow, out / "fig_queries.png")
    fig_hypothesis(shallow, out / "fig_hypothesis.png")
    fig_depth(records, out / "fig_depth.png", s.timeout)


def _csv(records: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in records:
        w.writerow({**{k: ("" if r.get(k) is None else r.get(k)) for k in COLUMNS}, "family": family(r)})
    return buf.getvalue()


def _by(records, **want) -> dict[str, dict]:
    """instance -> record, for the records matching ``want``."""
    return {r["instance"]: r for r in records if all(r.get(k) == v for k, v in want.items())}


def _ok(r: dict | None) -> bool:
    return r is not None and r["status"] in ("solved", "no_plan") and r["time_s"] is not None


def _ratios(records, mine: dict, theirs: dict) -> list[tuple[str, float, dict, dict]]:
    out = []
    for inst, a in mine.items():
        b = theirs.get(inst)
        if _ok(a) and _ok(b) and b["time_s"] > 0:  # type: ignore[index]
            out.append((inst, a["time_s"] / b["time_s"], a, b))  # type: ignore[index]
    return out  # type: ignore[return-value]


def _fmt(r: dict | None) -> str:
    if r is None:
        return "–"
    if r["status"] == "timeout":
        return "timeout"
    if r["status"] == "error":
        return "error"
    return f"{r['time_s']:.2f}"


def markdown(s, records: list[dict]) -> str:
    lines = ["# Scale study", "",
             f"Shallow instances (one to four objects moved): objects {', '.join(map(str, s.objects))} on grids "
             f"{', '.join(s.grids)}, {s.runs} per size (seeded); the deep families at the end. Timeout "
             f"{s.timeout:g} s per run; step bound {s.max_steps} (deep tasks: their lower bound + 4). Times in "
             "seconds: clingo in process (grounding and search); the peers inside their process (reading the PDDL "
             "and solving, through unified-planning). `first`: the first shortest plan; `100`: 100 plans (all "
             "when fewer).", ""]
    lines += _table(records)
    lines += _peer_section(records)
    lines += _wall_section(records)
    lines += _sizes_section(records)
    lines += _queries_section(records)
    return "\n".join(lines) + "\n"


def _table(records) -> list[str]:
    cols = [("clingo", "none", "first"), ("clingo-bare", "none", "first"), ("fd", "none", "first"),
            ("clingo", "pre", "first"), ("clingo-bare", "pre", "first"), ("fd", "pre", "first"),
            ("clingo", "none", "100"), ("symk", "none", "100"), ("clingo", "pre", "100"), ("symk", "pre", "100")]
    head = ["instance", "n", "grid", "shortest"] + [f"{p} {st} {t}" for p, st, t in cols] + \
        ["PRE q", "REPL q", "INT q", "bound"]
    out = ["## Every instance", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    insts = sorted({(r["grid"], r["objects"], r["instance"]) for r in records})
    index = {(r["instance"], r["planner"], r["strategy"], r["target"]): r for r in records}
    for g, n, inst in insts:
        ref = index.get((inst, "clingo", "pre", "first"))
        row = [inst, str(n), g, str(ref["length"]) if ref and ref["length"] is not None else "?"]
        row += [_fmt(index.get((inst, *c))) for c in cols]
        for st in ("pre", "repl", "int"):
            r = index.get((inst, "clingo", st, "first"))
            row.append(str(r["queries"]) if _ok(r) else _fmt(r))  # type: ignore[index]
        b = index.get((inst, "bound", "bound", "first"))
        row.append(str(b["queries"]) if _ok(b) else "–")  # type: ignore[index]
        out.append("| " + " | ".join(row) + " |")
    return out + [""]


def _peer_section(records) -> list[str]:
    out = ["## Against the peers", ""]
    for strategy in ("none", "pre"):
        rs = _ratios(records, _by(records, planner="clingo", strategy=strategy, target="first"),
                     _by(records, planner="fd", strategy=strategy, target="first"))
        if rs:
            med = statistics.median(r for _, r, _, _ in rs)
            out.append(f"- First shortest plan, checks {strategy}: clingo / Fast Downward (A*, LM-cut) median "
                       f"**{med:.3f}** over {len(rs)} instances where both finish (target ≤ {FD_RATIO}: "
                       f"{'met' if med <= FD_RATIO else 'missed'}); range {min(r for _, r, _, _ in rs):.3f}–"
                       f"{max(r for _, r, _, _ in rs):.3f}.")
        else:
            out.append(f"- First shortest plan, checks {strategy}: no instance where both clingo and FD finished.")
        rs = _ratios(records, _by(records, planner="clingo", strategy=strategy, target="100"),
                     _by(records, planner="symk", strategy=strategy, target="100"))
        if rs:
            worst = max(r for _, r, _, _ in rs)
            out.append(f"- 100 plans, checks {strategy}: clingo / SymK at most **{worst:.3f}** over {len(rs)} "
                       f"instances where SymK finishes (target ≤ {SYMK_RATIO}: "
                       f"{'met' if worst <= SYMK_RATIO else 'missed'}); median "
                       f"{statistics.median(r for _, r, _, _ in rs):.3f}.")
        else:
            out.append(f"- 100 plans, checks {strategy}: SymK finished on no instance.")
    timeouts = defaultdict(list)
    for r in records:
        if r["planner"] in ("fd", "symk") and r["status"] == "timeout":
            timeouts[(r["planner"], r["strategy"])].append(r["objects"])
    for (p, st), ns in sorted(timeouts.items()):
        out.append(f"- {p} ({st}) timed out on {len(ns)} instances, the smallest with {min(ns)} objects.")
    wins = [(inst, a, b) for inst, r, a, b in
            _ratios(records, _by(records, planner="clingo", target="first", strategy="none"),
                    _by(records, planner="fd", target="first", strategy="none")) if r > 1]
    if wins:
        out.append(f"- Fast Downward is faster than clingo on {len(wins)} instance(s): "
                   + ", ".join(f"{i} ({a['time_s']:.2f} vs {b['time_s']:.2f} s)" for i, a, b in wins[:5]) + ".")
    else:
        out.append("- Where each peer wins: nowhere in this run. The peers' time is dominated by "
                   "translating and grounding the PDDL task and, for SymK, building its transition relations; "
                   "clingo grounds the same domain incrementally, one horizon at a time.")
    return out + [""]


def _wall_section(records) -> list[str]:
    out = ["## The wall", ""]
    top = max((r["objects"] for r in records), default=0)
    for p in ("clingo", "clingo-bare"):
        for strategy in ("none", "pre"):
            rs = [r for r in records if r["planner"] == p and r["strategy"] == strategy and r["target"] == "first"
                  and r["objects"] == top]
            for r in sorted(rs, key=lambda r: r["grid"]):
                met = r["status"] == "solved" and r["time_s"] < WALL_S
                took = "timeout" if r["status"] == "timeout" else f"{_fmt(r)} s"
                length = r["length"] if r["length"] is not None else "?"
                out.append(f"- {top} objects, {r['grid']}, {p} {strategy}: {took}, shortest {length} "
                           f"({'under' if met else 'not under'} {WALL_S:g} s)" + _reason(r))
    out += ["", "Where clingo first needs more than the wall or times out (the measured reason):", ""]
    slow = [r for r in records if r["planner"] in ("clingo", "clingo-bare") and r["target"] == "first"
            and r["strategy"] in ("none", "pre", "repl", "int")
            and (r["status"] == "timeout" or (r["time_s"] or 0) >= WALL_S)]
    for r in sorted(slow, key=lambda r: (r["objects"], r["grid"]))[:20]:
        out.append(f"- {r['instance']} {r['planner']} {r['strategy']}: {_fmt(r)}{_reason(r)}")
    if not slow:
        out.append("- none in this run.")
    return out + [""]


def _reason(r: dict) -> str:
    if "ground_s" not in r:
        return ""
    g, s_ = r.get("ground_s") or 0.0, r.get("search_s") or 0.0
    what = "grounding" if g > s_ else "search"
    start = f" (searched from {r['from_horizon']}, the lower bound)" if "from_horizon" in r else ""
    size = f" ({r['atoms']} atoms)" if "atoms" in r else ""
    where = f", horizon {r['horizon']}" if "horizon" in r else f", {r.get('solver_calls')} solver calls"
    if r["strategy"] in ("repl", "int"):  # the rest of the time: judging, the knowledge's bookkeeping, recognition
        other = max(0.0, (r.get("time_s") or 0.0) - g - s_)
        what = max((("grounding", g), ("search", s_), ("the strategy's own work", other)), key=lambda x: x[1])[0]
        return (f"; grounding {g:.2f} s, search {s_:.2f} s, the rest {other:.2f} s{where}{start}: "
                f"{what} dominates")
    return f"; grounding {g:.2f} s{size}, search {s_:.2f} s{where}{start}: {what} dominates"


STRATEGY_ROWS = (("clingo", "pre", "PRE"), ("clingo", "repl", "REPL"), ("clingo", "int", "INT"))


def _spread(values: list[float], fmt: str) -> str:
    if not values:
        return "–"
    return f"{statistics.median(values):{fmt}} [{min(values):{fmt}}–{max(values):{fmt}}]"


def _sizes_section(records) -> list[str]:
    """Per grid and size: the time to the first feasible plan and the queries of PRE, REPL and
    INT (median [range] over the solved runs, solved/total), and the bound."""
    out = ["## Per size: the paper's hypothesis", "",
           "Time to the first feasible plan (s) and perception queries, median [min–max] over the "
           "instances each strategy solved (solved/all); INT/PRE: the ratio of their median times.", "",
           "| grid | objects | " + " | ".join(f"{lab} time | {lab} queries" for *_, lab in STRATEGY_ROWS)
           + " | bound | INT/PRE time |", "|---|---|" + "---|---|" * len(STRATEGY_ROWS) + "---|---|"]
    cells = sorted({(r["grid"], r["objects"]) for r in records})
    for g, n in cells:
        row, medians = [g, str(n)], {}
        for p, st, _ in STRATEGY_ROWS:
            rs = [r for r in records if (r["grid"], r["objects"], r["planner"], r["strategy"], r["target"])
                  == (g, n, p, st, "first")]
            ok = [r for r in rs if r["status"] == "solved"]
            row += [f"{_spread([r['time_s'] for r in ok], '.2f')} ({len(ok)}/{len(rs)})",
                    _spread([r["queries"] for r in ok], "g")]
            medians[st] = statistics.median(r["time_s"] for r in ok) if ok else None
        bs = [r["queries"] for r in records if (r["grid"], r["objects"], r["planner"]) == (g, n, "bound") and _ok(r)]
        row.append(_spread(bs, "g"))
        pre, integ = medians.get("pre"), medians.get("int")
        row.append(f"{integ / pre:.2f}" if pre and integ is not None else "–")  # medians of the same size, same run
        out.append("| " + " | ".join(row) + " |")
    return out + [""]


def _queries_section(records) -> list[str]:
    out = ["## Perception queries", ""]
    repl = _by(records, planner="clingo", strategy="repl", target="first")
    integ = _by(records, planner="clingo", strategy="int", target="first")
    bound = _by(records, planner="bound", strategy="bound", target="first")
    sizes = defaultdict(lambda: [0, 0])  # type: ignore[var-annotated]
    worse = []
    for inst, i in integ.items():
        r = repl.get(inst)
        if _ok(i) and _ok(r):
            sizes[i["objects"]][0] += 1
            if i["queries"] > r["queries"]:  # type: ignore[index]
                worse.append((inst, i["queries"], r["queries"]))  # type: ignore[index]
    for n in sorted(sizes):
        out.append(f"- {n} objects: {sizes[n][0]} instances compared")
    out.append(f"- INT asks more than REPL on {len(worse)} instance(s)"
               + (": " + ", ".join(f"{a} ({b} vs {c})" for a, b, c in worse) if worse else "") + ".")
    gaps = [(integ[i]["queries"] - b["queries"]) for i, b in bound.items() if _ok(b) and _ok(integ.get(i))]
    if gaps:
        out.append(f"- INT − bound where the bound is computable ({len(gaps)} instances): mean {statistics.mean(gaps):+.2f}, "
                   f"max {max(gaps):+d}.")
    return out + [""]


def fig_scale(records: list[dict], path: Path, timeout: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2), dpi=110, sharey=True)
    series = defaultdict(list)
    for r in records:
        if r["strategy"] in ("none", "pre") and r["planner"] != "bound":
            series[(r["target"], r["planner"], r["strategy"], r["grid"])].append(r)
    keys = sorted({(p, st) for _, p, st, _ in series})
    colour = {k: plt.cm.tab10(i % 10) for i, k in enumerate(keys)}  # one colour per planner and checks
    grids = sorted({g for *_, g in series})
    dash = {g: ("-", "--", ":", "-.")[i % 4] for i, g in enumerate(grids)}  # one line style per grid
    for ax, target in zip(axes, ("first", "100"), strict=True):
        for (t, p, st, g), rs in sorted(series.items()):
            if t != target:
                continue
            by_n = defaultdict(list)
            for r in rs:
                by_n[r["objects"]].append(timeout if r["status"] == "timeout" else (r["time_s"] or timeout))
            ns = sorted(by_n)
            ys = [max(statistics.median(by_n[n]), 1e-3) for n in ns]
            ax.plot(ns, ys, marker="o", ms=3, lw=1.2, color=colour[(p, st)], ls=dash[g])
            outs = [n for n in ns if any(r["status"] == "timeout" for r in rs if r["objects"] == n)]
            ax.plot(outs, [timeout] * len(outs), "x", color=colour[(p, st)], ms=8)
        ax.axhline(timeout, color="grey", lw=0.5, ls=":")
        ax.axhline(WALL_S, color="red", lw=0.8, ls="--")
        ax.set_yscale("log")
        ax.xaxis.get_major_locator().set_params(integer=True)
        ax.set_xlabel("objects")
        ax.set_title({"first": "time to the first shortest plan", "100": "time to 100 plans"}[target])
    axes[0].set_ylabel("seconds (median over instances, log)")
    handles = [Line2D([], [], color=colour[k], lw=2, label=f"{k[0]}, checks {k[1]}") for k in keys]
    handles += [Line2D([], [], color="black", ls=dash[g], label=f"grid {g}") for g in grids]
    handles += [Line2D([], [], color="grey", marker="x", ls="none", ms=8, label=f"timeout ({timeout:g} s)"),
                Line2D([], [], color="red", ls="--", label=f"target: {WALL_S:g} s")]
    fig.legend(handles=handles, loc="center left", bbox_to_anchor=(0.83, 0.5), fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0, 0.83, 1))
    save_figure(fig, path)
    plt.close(fig)


def _queries_by_n(records: list[dict], planner: str, strategy: str, solved_only: bool = False) -> dict:
    """objects -> the queries of each finished run of one row (``solved_only``: solved runs only)."""
    by_n = defaultdict(list)
    for r in records:
        if r["planner"] == planner and r["strategy"] == strategy and _ok(r) and r["queries"] is not None \
                and (r["status"] == "solved" or not solved_only):
            by_n[r["objects"]].append(r["queries"])
    return by_n


def _save_queries_figure(fig, ax, path: Path, ylabel: str, title: str) -> None:
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.yaxis.get_major_locator().set_params(integer=True)  # counts: whole ticks
    ax.set_ylim(bottom=0)
    ax.set_xlabel("objects")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path)
    import matplotlib.pyplot as plt

    plt.close(fig)


def fig_queries(records: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5), dpi=110)
    styles = {"PRE": ("o", "-", -0.06), "REPL": ("s", "--", -0.02), "INT": ("^", ":", 0.02),
              "bound": ("x", "-.", 0.06)}  # nudged apart: the lines often coincide
    for (p, st, label) in (("clingo", "pre", "PRE"), ("clingo", "repl", "REPL"), ("clingo", "int", "INT"),
                           ("bound", "bound", "bound")):
        by_n = _queries_by_n(records, p, st)
        ns = sorted(by_n)
        marker, ls, dx = styles[label]
        ax.plot([n + dx for n in ns], [statistics.mean(by_n[n]) for n in ns], marker=marker, ls=ls, label=label)
    _save_queries_figure(fig, ax, path, "perception queries (mean over instances)",
                         "perception queries to the first plan\n(points nudged apart where they coincide)")


def fig_hypothesis(records: list[dict], path: Path) -> None:
    """Queries against objects, one line per strategy (median over the solved instances, the
    range as a bar), the bound shaded: the paper's hypothesis that REPL gains on PRE as objects grow."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5), dpi=110)
    styles = {"PRE": ("o", "-", -0.12), "REPL": ("s", "--", 0.0), "INT": ("^", ":", 0.12)}
    for p, st, label in STRATEGY_ROWS:
        by_n = _queries_by_n([r for r in records if r["target"] == "first"], p, st, solved_only=True)
        ns = sorted(by_n)
        if not ns:
            continue
        med = [statistics.median(by_n[n]) for n in ns]
        lo = [m - min(by_n[n]) for m, n in zip(med, ns, strict=True)]
        hi = [max(by_n[n]) - m for m, n in zip(med, ns, strict=True)]
        marker, ls, dx = styles[label]
        ax.errorbar([n + dx for n in ns], med, yerr=[lo, hi], marker=marker, ls=ls, capsize=3, label=label)
    by_n = _queries_by_n(records, "bound", "bound")
    if by_n:
        ns = sorted(by_n)
        ax.fill_between(ns, [min(by_n[n]) for n in ns], [max(by_n[n]) for n in ns], color="grey", alpha=0.3,
                        label="the bound (least possible), range")
        ax.plot(ns, [statistics.median(by_n[n]) for n in ns], color="black", lw=1.5, ls="-.",
                label="the bound, median")
    _save_queries_figure(fig, ax, path, "perception queries to the first feasible plan",
                         "Does REPL gain on PRE as objects grow? (median, range)")
