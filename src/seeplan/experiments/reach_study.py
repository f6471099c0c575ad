"""The physics study's reach side (issue #37): the measured reach relation
against the paper's rule, in the relation and in the world.

* **Agreement**, over every (neighbour, orientation) × (target, orientation) ×
  side the relation measured, axial and diagonal approaches: the rule's verdict
  (a neighbour standing taller than 60 mm in the cell in front blocks; nothing
  beside it does) against the relation's.
* On the paper's three instances and the shallow and deep task families, each
  reported on its own, under the measured stability relation:

  - the shortest plan under ``--reach physics`` and under ``--reach rule``
    (PRE's, true shapes), each carried out by the hand in MuJoCo
    (:mod:`seeplan.physics.carry`): does it touch nothing, and do its states
    come out as predicted?
  - the blind plan (NONE's first) that the relation rejects for a reach check,
    carried out by the hand: does it really collide at the move rejected?

Written as ``reach_study.json`` (a record per instance), ``reach_study.md``
and ``fig_reach.png`` beside the stability side's files.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

from seeplan.endtoend.instance import plan_instance
from seeplan.feasibility.judge import truth_decide
from seeplan.files import save_figure, write_text_atomic
from seeplan.physics.replay import SETTLE_S, replay
from seeplan.physics.table import PARAMETERS
from seeplan.planning.planner import plan_problem
from seeplan.pool import run_all
from seeplan.strategies import Options
from seeplan.world.catalogue import Catalogue
from seeplan.world.checks import ReachCheck, plan_checks
from seeplan.world.families import DEEP, Variant, family_instance
from seeplan.world.geometry import blocks
from seeplan.world.hand import packaged_hand
from seeplan.world.loader import load_instance
from seeplan.world.reach import FRONTS, RULE, SIDES, ReachRelation
from seeplan.world.shapes import Orientation
from seeplan.world.stability import StabilityRelation
from seeplan.world.task import Instance, Plan

CLEAN, REAL = 0.99, 0.90  # the targets: shortest plans touching nothing, rejections that really collide
SHALLOW = (Variant("shallow", 5, 3, 12), Variant("shallow", 8, 6, 16))
REPLAY_SEED = 910_000


@dataclass(frozen=True)
class ReachSettings:
    runs: int = 4  # instances per variant of each family
    families: tuple[str, ...] = ("shallow", *DEEP)
    variants: int | None = None  # the first this many variants of each family (None: all)
    paper: bool = True  # the paper's three instances too
    error: tuple[float, float] = (5.0, 5.0)  # placement error, MM and DEG (the stability side's)
    timeout: float = 60.0
    again: int = 4  # each blind rejection's plan carried out again this many times, to its rejected move, other seeds
    plans: int = 3  # the shortest plans under physics carried out per instance (the planner's first, then others)

    @staticmethod
    def quick() -> ReachSettings:
        return ReachSettings(runs=1, families=("shallow", "crowded"), variants=1, paper=False, plans=2, again=0)


def reach_instances(s: ReachSettings, catalogue: Catalogue | None,
                    stability: StabilityRelation) -> list[tuple[str, Instance]]:
    """(family, instance): the paper's three ("paper"), then ``runs`` of each variant of each family
    (the shallow family's seeds apart from the deep ones')."""
    out = [("paper", load_instance(f"instance{i}")) for i in (1, 2, 3)] if s.paper else []
    for fam in s.families:
        for v in (SHALLOW if fam == "shallow" else DEEP[fam])[: s.variants]:
            out += [(fam, family_instance(v, REPLAY_SEED + (1000 * v.objects if not v.deep else 0) + k,
                                          catalogue, stability)) for k in range(s.runs)]
    return out


def agreement(relation: ReachRelation, catalogue: Catalogue) -> dict[str, dict[str, int]]:
    """Per side the relation measured, the neighbour on the table (the rule's case): its pairs, how
    many the rule judges alike, and the two ways they differ."""
    out: dict[str, dict[str, int]] = {}
    for (n, r_n, _, _, side, level), (touched, trials) in sorted((relation.table or {}).items()):
        if level:
            continue
        physics = relation.blocks_counts(touched, trials)
        rule = side in FRONTS and blocks(catalogue.shape(n), Orientation(r_n))
        row = out.setdefault(side, {"pairs": 0, "agree": 0, "rule_only": 0, "physics_only": 0})
        row["pairs"] += 1
        row["agree"] += rule == physics
        row["rule_only"] += rule and not physics
        row["physics_only"] += physics and not rule
    return {s: out[s] for s in SIDES if s in out}


def _other(seed: int, j: int) -> int:
    """The placements' seed of the ``j``-th other plan or placement of an instance carried out with ``seed``:
    with one seed, equal plans would draw the same placement error at each step, and fail together."""
    return seed + 7919 * (j + 1)


def _carried_plan(inst: Instance, plan: Plan, error: tuple[float, float], seed: int) -> dict:
    """One plan carried out by the hand: what it touched, whether it came out as predicted and,
    when it fell untouched, whether it stands as a lift-and-place with the same seed."""
    r = replay(inst, plan, error, seed, packaged_hand())
    rec = {"collisions": r.collisions, "matches": r.matches, "clean": not r.collisions and r.matches}
    if not r.collisions and not r.matches:
        rec["kinematic_matches"] = replay(inst, plan, error, seed).matches
    return rec


def _carried(inst: Instance, error: tuple[float, float], timeout: float, seed: int, n: int = 1) -> dict:
    """PRE's shortest plan of ``inst`` (true shapes), carried out by the hand; with ``n`` > 1, up to
    ``n - 1`` other plans of the same length too (``others``, each with placements of its own): one
    plan per instance makes the figure depend on which of its equal plans the planner's search
    meets first.  ``plan_s`` is the search for all of them."""
    start = time.perf_counter()
    found = plan_problem(inst.problem, inst.shapes, n_plans=n, timeout=timeout)
    rec: dict = {"status": found.status.value, "plan_s": round(time.perf_counter() - start, 4), "length": None}
    if found.plans:
        first, *rest = [p for p in found.plans if len(p) == len(found.plans[0])]
        rec.update(length=len(first), **_carried_plan(inst, first, error, seed))
        if n > 1:
            rec["others"] = [{"plan": [str(m) for m in p.moves], **_carried_plan(inst, p, error, _other(seed, j))}
                             for j, p in enumerate(rest)]
    return rec


def _blind(inst: Instance, error: tuple[float, float], timeout: float, seed: int, again: int = 0) -> dict | None:
    """NONE's first plan, when the relation rejects it first for a reach check: that check, and
    whether the hand really collided at its move; with ``again``, whether it collides there in each
    of that many more placements (other seeds, the plan carried out to that move): the relation
    blocks a reach that touched in a few of its trials, and one placement seldom meets them."""
    r = plan_instance(inst, "none", Options(timeout=timeout))
    if not r.plans:
        return None
    plan, p, fails = r.plans[0].plan, inst.problem, truth_decide(inst)
    first = next(((t, c) for t, c in plan_checks(p.grid, p.init, plan.moves, model=p.check_model)
                  if fails(c.basis) is True), None)
    if first is None or not isinstance(first[1], ReachCheck):
        return None
    c, shape = first[1], inst.shapes.__getitem__
    assert c.part is not None and c.r_part is not None  # a measured reach names the part in the hand
    touched, trials = p.reach.measured(shape(c.blocker).name, c.r_blocker, shape(c.part).name, c.r_part, c.side)
    hit = replay(inst, plan, error, seed, packaged_hand())
    prefix = Plan(plan.moves[: first[0] + 1])
    more = [any(x["t"] == first[0] for x in replay(inst, prefix, error, _other(seed, j), packaged_hand()).collisions)
            for j in range(again)]
    return {"step": first[0], "check": str(c), "measured": [touched, trials],
            "collided": any(x["t"] == first[0] for x in hit.collisions), "collisions": hit.collisions,
            **({"again": more} if again else {})}


def measure(family: str, inst: Instance, reach: ReachRelation, error: tuple[float, float], timeout: float,
            seed: int, plans: int = 1, again: int = 0) -> dict:
    """One instance (in a worker; never raises)."""
    rec: dict = {"instance": inst.name, "family": family}
    try:
        rec["physics"] = _carried(inst.under(reach), error, timeout, seed, plans)
        rec["rule"] = _carried(inst.under(RULE), error, timeout, seed)
        rec["blind"] = _blind(inst.under(reach), error, timeout, seed, again)
    except Exception as e:  # recorded, never lost
        rec["message"] = f"{type(e).__name__}: {e}"
    return rec


def run_reach_study(s: ReachSettings, reach: ReachRelation, catalogue: Catalogue, stability: StabilityRelation,
                    out: Path, workers: int | None = None,
                    progress: Callable[[int, int], None] | None = None) -> dict:
    """Every instance measured, then the files written; the summary returned."""
    insts = reach_instances(s, catalogue, stability)
    jobs = [(fam, inst, reach, s.error, s.timeout, REPLAY_SEED + k, s.plans, s.again)
            for k, (fam, inst) in enumerate(insts)]
    records = []
    for i, rec in enumerate(run_all(measure, jobs, workers)):
        records.append(rec)
        if progress:
            progress(i + 1, len(jobs))
    order = {inst.name: k for k, (_, inst) in enumerate(insts)}
    records.sort(key=lambda r: order[r["instance"]])
    agree = agreement(reach, catalogue)
    f = reach_summary(records)
    write_text_atomic(out / "reach_study.json", json.dumps(
        {"settings": asdict(s), "reach": reach.to_json(), "agreement": agree, "summary": f, "records": records},
        indent=1))
    horizons = (float(stability.parameters.get("duration_s", PARAMETERS.duration_s)), SETTLE_S)
    write_text_atomic(out / "reach_study.md", reach_report(f, agree, horizons))
    reach_figure(f, out / "fig_reach.png")
    return f


def _count(recs: list[dict], key: Callable[[dict], bool | None]) -> list[int]:
    seen = [v for r in recs if (v := key(r)) is not None]
    return [sum(seen), len(seen)]


def _mostly(r: dict) -> bool | None:
    """Whether the reach that rejected the blind plan touched in most of its measured trials (None: no
    rejection)."""
    b = r.get("blind")
    return None if not b else 2 * b["measured"][0] > b["measured"][1]


def _again(r: dict) -> bool:
    return bool(r.get("blind") and r["blind"].get("again"))


def _placements(recs: list[dict], mostly: bool) -> list[int]:
    """[placements whose hand collided at the rejected move, of all], over the blind rejections carried out
    again whose reach touched in most of its trials (``mostly``) or in half or fewer."""
    hits = [[r["blind"]["collided"], *r["blind"]["again"]] for r in recs if _again(r) and _mostly(r) is mostly]
    return [sum(sum(h) for h in hits), sum(len(h) for h in hits)]


def _cleans(r: dict) -> list[bool]:
    """Whether each shortest plan carried out under physics touched nothing and came out as predicted."""
    p = r.get("physics", {})
    return [] if p.get("clean") is None else [p["clean"], *(o["clean"] for o in p.get("others", []))]


def reach_summary(records: list[dict]) -> dict:
    """Per family and over all: [yes, of] for each figure."""
    fams = list(dict.fromkeys(r["family"] for r in records))
    out = {}
    for fam, recs in [*((f, [r for r in records if r["family"] == f]) for f in fams), ("all", records)]:
        out[fam] = {
            "instances": len(recs),
            "physics_clean": _count(recs, lambda r: r.get("physics", {}).get("clean")),
            # every shortest plan carried out under physics: the planner's first and the others
            "physics_clean_every": [sum(sum(_cleans(r)) for r in recs), sum(len(_cleans(r)) for r in recs)],
            "physics_clean_all_of_instance": _count(recs, lambda r: all(_cleans(r)) if _cleans(r) else None),
            "rule_clean": _count(recs, lambda r: r.get("rule", {}).get("clean")),
            "blind_collide": _count(recs, lambda r: r["blind"]["collided"] if r.get("blind") else None),
            "blind_collide_mostly": _count(recs, lambda r: r["blind"]["collided"] if _mostly(r) is True else None),
            "blind_collide_seldom": _count(recs, lambda r: r["blind"]["collided"] if _mostly(r) is False else None),
            # carried out again to the rejected move in other placements: [rejections that collided in any, of those
            # carried out again]; [placements that collided, of all], of the mostly and the seldom rejections
            "blind_collide_any": _count(recs, lambda r: r["blind"]["collided"] or any(r["blind"]["again"])
                                        if _again(r) else None),
            "blind_placements_mostly": _placements(recs, True),
            "blind_placements_seldom": _placements(recs, False),
            # physics plans that fell with the hand touching nothing: [those that stand as a kinematic
            # lift-and-place with the same seed (the hand's moves take the world longer), of all such]
            "fell_untouched_kinematic": _count(recs, lambda r: r.get("physics", {}).get("kinematic_matches")),
            "errors": sum("message" in r for r in recs),
        }
    return out


def _share(c: list[int]) -> str:
    return f"{c[0]} of {c[1]} ({c[0] / c[1]:.1%})" if c[1] else "–"


def reach_report(f: dict, agree: dict[str, dict[str, int]],
                 horizons: tuple[float, float] = (PARAMETERS.duration_s, SETTLE_S)) -> str:
    lines = ["# The reach relation against the paper's rule", "", "## In the relation", "",
             "| side | pairs | the rule agrees | rule blocks, the hand reaches | the hand touches, rule allows |",
             "|---|---|---|---|---|"]
    for side, a in agree.items():
        lines.append(f"| {side} | {a['pairs']} | {a['agree']} ({a['agree'] / a['pairs']:.1%}) | "
                     f"{a['rule_only']} | {a['physics_only']} |")
    pairs, same = sum(a["pairs"] for a in agree.values()), sum(a["agree"] for a in agree.values())
    lines += ["", f"Over all pairs: {same} of {pairs} ({same / max(1, pairs):.1%}).", "",
              "## In the world: plans carried out by the hand", "",
              "| family | instances | shortest under physics touching nothing, as predicted "
              "| shortest under the rule, the same | blind rejections that really collide |",
              "|---|---|---|---|---|"]
    for fam, x in f.items():
        lines.append(f"| {fam} | {x['instances']} | {_share(x['physics_clean'])} | {_share(x['rule_clean'])} | "
                     f"{_share(x['blind_collide'])} |")
    a = f["all"]
    clean = a["physics_clean"][0] / a["physics_clean"][1] if a["physics_clean"][1] else float("nan")
    real = a["blind_collide"][0] / a["blind_collide"][1] if a["blind_collide"][1] else float("nan")
    lines += ["", f"- Target: ≥ {CLEAN:.0%} of the shortest plans under physics touch nothing and replay as "
              f"predicted: {clean:.1%} ({'met' if clean >= CLEAN else 'missed'}).",
              f"- Target: ≥ {REAL:.0%} of the blind plans the relation rejects for reach really collide: "
              f"{real:.1%} ({'met' if real >= REAL else 'missed'})."]
    every = a.get("physics_clean_every", [0, 0])
    if every[1] > a["physics_clean"][1]:
        lines.append(f"- Every shortest plan carried out under physics, the planner's first and others of the same "
                     f"length: {_share(every)} touch nothing and replay as predicted; the instances all of whose "
                     f"plans do: {_share(a['physics_clean_all_of_instance'])}.")
    lines += [f"- The blind rejections by the reach that rejected them: of those that touched in most of "
              f"their measured trials, {_share(a['blind_collide_mostly'])} collide; of those that touched in "
              f"half or fewer (blocked all the same: a reach is clear only when nearly all its trials touch "
              f"nothing, min_share), {_share(a['blind_collide_seldom'])}."]
    if a.get("blind_collide_any", [0, 0])[1]:
        lines.append(f"- The blind rejections carried out again, to the rejected move, in other placements: "
                     f"{_share(a['blind_collide_any'])} collide in at least one of their placements (the first "
                     f"and those again); the placements that collide, "
                     f"of the rejections by a reach that touched in most of its trials, "
                     f"{_share(a['blind_placements_mostly'])}, in half or fewer, {_share(a['blind_placements_seldom'])}.")
    k = a.get("fell_untouched_kinematic", [0, 0])
    if k[1]:
        lines.append(f"- Shortest plans under physics that fell with the hand touching nothing: {k[1]}; of those, "
                     f"{k[0]} replay as predicted as a lift-and-place with the same seed (each move with the hand "
                     f"gives the world a few seconds more, and the stability relation judges a pair over "
                     f"{horizons[0]:g} s, a load over {horizons[1]:g} s a placement).")
    if a["errors"]:
        lines.append(f"- {a['errors']} instances raised (their message is in reach_study.json).")
    return "\n".join(lines) + "\n"


def reach_figure(f: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fams = [k for k in f if k != "all"] + ["all"]
    bars = [("physics_clean", "shortest under physics: touch nothing"),
            ("physics_clean_every", "every shortest carried out under physics: touch nothing"),
            ("rule_clean", "shortest under the rule: touch nothing"),
            ("blind_collide", "blind, rejected for reach: really collide")]
    fig, ax = plt.subplots(figsize=(8, 4), dpi=110)
    width = 0.8 / len(bars)
    for k, (key, name) in enumerate(bars):
        xs = [i + (k - (len(bars) - 1) / 2) * width for i in range(len(fams))]
        counts = [f[fam].get(key, [0, 0]) for fam in fams]
        ys = [100 * c[0] / c[1] if c[1] else 0 for c in counts]
        drawn = ax.bar(xs, ys, width, label=name)
        for b, c in zip(drawn, counts, strict=True):
            ax.text(b.get_x() + b.get_width() / 2, b.get_height() + 1, "{}/{}".format(*c),
                    ha="center", va="bottom", fontsize=6, rotation=90)
    ax.axhline(100 * CLEAN, color="black", lw=0.8, ls="--", label=f"target {100 * CLEAN:g} %")
    ax.set_xticks(range(len(fams)), fams)
    ax.set_ylim(0, 150)  # room for the legend above the bars and their counts
    ax.set_yticks(range(0, 101, 20))
    ax.set_ylabel("plans (%)")
    ax.set_title("Plans carried out by the hand in MuJoCo, per task family", fontsize=9)
    ax.legend(fontsize=7, loc="upper left", ncol=2)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
