"""The scale study at depth: every task family on its own (scale.md's last
sections) and time against plan length per strategy (fig_depth.png).

The targets of plans at depth are printed with their measured figures, met
or not; every figure comes from the records of the run.
"""

from __future__ import annotations

import statistics
from collections import defaultdict
from pathlib import Path

from seeplan.files import save_figure

WALL_S, PRE_MEDIAN_S, INT_PRE, DEEP8_S = 10.0, 1.0, 1.5, 30.0
FIRST_S, ANYTIME_LIMIT_S, SHORTEST_SHARE = 1.0, 5.0, 0.9
# (planner, strategy, target) -> label, for the table and the figure; anytime: the time to its first plan
SERIES = {("clingo", "pre", "first"): "PRE", ("clingo", "int", "first"): "INT", ("clingo", "repl", "first"): "REPL",
          ("clingo", "none", "first"): "NONE", ("clingo-bare", "pre", "first"): "PRE, bare encoding",
          ("fd", "pre", "first"): "PRE, Fast Downward", ("anytime", "pre", "first"): "PRE anytime: first plan",
          ("anytime", "int", "first"): "INT anytime: first plan"}


def _family(r: dict) -> str:
    return str(r.get("family", "shallow"))


def _solved(r: dict | None) -> bool:
    return r is not None and r["status"] == "solved" and r["time_s"] is not None


def _index(records: list[dict]) -> dict[tuple, dict]:
    return {(r["instance"], r["planner"], r["strategy"], r["target"]): r for r in records}


def _cell(rs: list[dict], key: str = "time_s") -> str:
    """median [max] of the solved runs, (solved/all)."""
    ok = [r[key] for r in rs if _solved(r) and r.get(key) is not None]
    if not ok:
        return f"– (0/{len(rs)})"
    return f"{statistics.median(ok):.2f} [{max(ok):.2f}] ({len(ok)}/{len(rs)})"


def _int_over_pre(pre: list[dict], idx: dict[tuple, dict]) -> list[float]:
    """INT's time over PRE's on each instance where both solved."""
    out = []
    for p in pre:
        i = idx.get((p["instance"], "clingo", "int", "first"))
        if _solved(p) and i is not None and _solved(i) and p["time_s"] > 0:
            out.append(i["time_s"] / p["time_s"])
    return out


def _variants(records: list[dict]) -> dict[str, list[dict]]:
    by: dict[str, list[dict]] = defaultdict(list)
    for r in records:
        by[str(r.get("variant") or f"shallow-{r['grid']}-n{r['objects']}")].append(r)
    return dict(sorted(by.items(), key=lambda kv: (kv[1][0].get("family", "shallow") != "shallow", kv[0])))


def depth_section(records: list[dict]) -> str:
    """The per-family table, the depth targets and where the wall stands, as markdown."""
    if not any(_family(r) != "shallow" for r in records):
        return ""
    idx = _index(records)
    out = ["## At depth: every task family", "",
           "Per variant (family, heights or k, grid, objects): the shortest plans' lengths, how often the lower "
           "bound was exact, and the time to the first shortest feasible plan, median [max] s over the solved "
           "instances (solved/all); INT/PRE: the median of the two's ratio on each instance; anytime: the "
           "slowest time to a first feasible plan, and the share of runs that proved the shortest.", "",
           "| variant | shortest | bound exact | PRE | INT | REPL | INT/PRE | PRE bare | PRE Fast Downward "
           "| anytime first PRE / INT | anytime proven | INT queries | least queries |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, rs in _variants(records).items():
        rows = {k: [r for r in rs if (r["planner"], r["strategy"], r["target"]) == k] for k in SERIES}
        pre = rows[("clingo", "pre", "first")]
        lengths = [r["length"] for r in pre if r["length"] is not None]
        exact = sum(r.get("lower_bound") == r["length"] for r in pre if r["length"] is not None)
        ratios = _int_over_pre(pre, idx)
        anyt = rows[("anytime", "pre", "first")] + rows[("anytime", "int", "first")]
        firsts = [max((r["first_s"] for r in rows[k] if r.get("first_s") is not None), default=None)
                  for k in (("anytime", "pre", "first"), ("anytime", "int", "first"))]
        iq = [r["queries"] for r in rows[("clingo", "int", "first")] if _solved(r)]
        bq = [r["queries"] for r in rs if r["planner"] == "bound" and _solved(r)]
        out.append("| " + " | ".join([
            label, f"{min(lengths)}–{max(lengths)}" if lengths else "–", f"{exact}/{len(lengths)}",
            _cell(pre), _cell(rows[("clingo", "int", "first")]), _cell(rows[("clingo", "repl", "first")]),
            f"{statistics.median(ratios):.2f}" if ratios else "–", _cell(rows[("clingo-bare", "pre", "first")]),
            _cell(rows[("fd", "pre", "first")]),
            " / ".join("–" if f is None else f"{f:.2f}" for f in firsts),
            f"{sum(bool(r.get('optimal')) for r in anyt)}/{len(anyt)}" if anyt else "–",
            f"{statistics.median(iq):g}" if iq else "–", f"{statistics.median(bq):g}" if bq else "–"]) + " |")
    return "\n".join(out + [""] + _targets(records, idx) + [""] + _wall(records, idx)) + "\n"


def _targets(records: list[dict], idx: dict[tuple, dict]) -> list[str]:
    deep = [r for r in records if _family(r) != "shallow"]
    big = [r for r in deep if 12 <= r["objects"] <= 20 and not str(r.get("variant", "")).startswith("rearrange-k8")]
    main = [r for r in big if (r["planner"], r["strategy"], r["target"]) in
            (("clingo", "pre", "first"), ("clingo", "int", "first"))]
    out = ["### The depth targets", ""]
    if main:
        worst = max(main, key=lambda r: r["time_s"] if _solved(r) else float("inf"))
        took = f"{worst['time_s']:.2f} s" if _solved(worst) else worst["status"]
        ok = all(_solved(r) and r["time_s"] < WALL_S for r in main)
        out.append(f"- PRE and INT, every deep instance of 12–20 objects (rearrangements up to 6): under "
                   f"{WALL_S:g} s: {'met' if ok else 'missed'}; the slowest {worst['instance']} "
                   f"{worst['strategy'].upper()} {took}.")
        pre = [r["time_s"] for r in main if r["strategy"] == "pre" and _solved(r)]
        if pre:
            med = statistics.median(pre)
            out.append(f"- PRE median under {PRE_MEDIAN_S:g} s: {med:.2f} s ({'met' if med < PRE_MEDIAN_S else 'missed'}).")
        ratios = _int_over_pre([r for r in main if r["strategy"] == "pre"], idx)
        if ratios:
            med = statistics.median(ratios)
            out.append(f"- INT/PRE median time at most {INT_PRE:g}: {med:.2f} over {len(ratios)} instances "
                       f"({'met' if med <= INT_PRE else 'missed'}).")
    eight = [r for r in deep if str(r.get("variant", "")).startswith("rearrange-k8")
             and r["planner"] == "clingo" and r["strategy"] in ("pre", "int")]
    if eight:
        ok = all(_solved(r) and r["time_s"] < DEEP8_S for r in eight)
        w = max((r["time_s"] for r in eight if _solved(r)), default=float("nan"))
        out.append(f"- Rearrangements of 8 among 20, PRE and INT: under {DEEP8_S:g} s: {'met' if ok else 'missed'} "
                   f"(the slowest {w:.2f} s).")
    anyt = [r for r in records if r["planner"] == "anytime"]
    if anyt:
        by_fam: dict[str, list[float]] = defaultdict(list)
        for r in anyt:
            by_fam[_family(r)].append(r["first_s"] if r.get("first_s") is not None else float("inf"))
        slow = {f: max(v) for f, v in by_fam.items()}
        out.append(f"- Anytime, a first feasible plan within {FIRST_S:g} s on every family: "
                   f"{'met' if all(v <= FIRST_S for v in slow.values()) else 'missed'}; the slowest per family: "
                   + ", ".join(f"{f} {v:.2f} s" for f, v in sorted(slow.items())) + ".")
        reached = [r.get("optimal") and r.get("last_s") is not None and r["last_s"] <= ANYTIME_LIMIT_S for r in anyt]
        share = sum(bool(x) for x in reached) / len(reached)
        out.append(f"- Anytime, the shortest found and proven within {ANYTIME_LIMIT_S:g} s: {share:.0%} of "
                   f"{len(reached)} runs (target at least {SHORTEST_SHARE:.0%}: "
                   f"{'met' if share >= SHORTEST_SHARE else 'missed'}).")
    return out


def _wall(records: list[dict], idx: dict[tuple, dict]) -> list[str]:
    """Where the time goes as plans lengthen: PRE's median time per shortest length, the slowest runs."""
    pre = [r for r in records if (r["planner"], r["strategy"], r["target"]) == ("clingo", "pre", "first")
           and _solved(r) and r["length"] is not None]
    by_len: dict[int, list[float]] = defaultdict(list)
    for r in pre:
        by_len[r["length"]].append(r["time_s"])
    out = ["### Where the wall stands", "",
           "PRE's median time to the first shortest plan by its length (instances of every family): "
           + ", ".join(f"{n} steps {statistics.median(v):.2f} s ({len(v)})" for n, v in sorted(by_len.items()))
           + "."]
    slow = sorted((r for r in records if r["planner"] in ("clingo", "anytime") and r.get("time_s") is not None
                   and _family(r) != "shallow"), key=lambda r: -r["time_s"])[:5]
    if slow:
        out += ["", "The slowest clingo runs at depth:", ""]
        for r in slow:
            g, sr = r.get("ground_s"), r.get("search_s")
            split = f"; grounding {g:.2f} s, search {sr:.2f} s" if g is not None and sr is not None else ""
            out.append(f"- {r['instance']} {r['planner']} {r['strategy']}: {r['status']} in {r['time_s']:.2f} s, "
                       f"{r['length']} steps (lower bound {r.get('lower_bound')}){split}.")
    return out


def fig_depth(records: list[dict], path: Path, timeout: float) -> None:
    """Time against the shortest plan's length, one colour per strategy (points, and their median line)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    idx = _index(records)
    shortest = {r["instance"]: r["length"] for r in records
                if (r["planner"], r["strategy"], r["target"]) == ("clingo", "pre", "first") and r["length"] is not None}
    fig, ax = plt.subplots(figsize=(10, 5.2), dpi=110)
    for k, (key, label) in enumerate(SERIES.items()):
        xs, ys, by_len = [], [], defaultdict(list)
        for inst, n in shortest.items():
            r = idx.get((inst, *key))
            if r is None:
                continue
            t = r.get("first_s") if key[0] == "anytime" else r.get("time_s")
            t = timeout if r["status"] == "timeout" and key[0] != "anytime" else t
            if t is None:
                continue
            xs.append(n + (k - len(SERIES) / 2) * 0.04)
            ys.append(max(t, 1e-3))
            by_len[n].append(max(t, 1e-3))
        if not xs:
            continue
        colour = plt.cm.tab10(k % 10)
        ax.scatter(xs, ys, s=9, alpha=0.45, color=colour)
        ns = sorted(by_len)
        ax.plot(ns, [statistics.median(by_len[n]) for n in ns], color=colour, lw=1.4, label=label,
                ls="--" if key[0] == "anytime" else "-")
    ax.axhline(timeout, color="grey", lw=0.6, ls=":")
    ax.text(ax.get_xlim()[0], timeout, f" the study's timeout, {timeout:g} s", va="bottom", fontsize=7, color="grey")
    ax.set_yscale("log")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("shortest plan (steps; every family)")
    ax.set_ylabel("seconds to the first shortest plan (log)")
    ax.set_title("Time against plan length: points per instance, lines their median", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
