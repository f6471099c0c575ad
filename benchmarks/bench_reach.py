"""The measured reach relation against the paper's rule, on the shallow and
the deep task families, each reported on its own (issue #37's targets):

* planning time: PRE and INT to the first shortest feasible plan under
  ``--reach physics`` and under ``--reach rule``, alternating in this process
  (best of ``--reps``); physics/rule is the ratio on the same instance, the
  rule the baseline;
* PRE's shortest plan under physics replayed in MuJoCo with the hand
  (:mod:`seeplan.physics.carry`): it touches nothing and its states come out
  as predicted;
* the blind plan (NONE) that the relation rejects for a reach check,
  replayed with the hand: does it really collide at that move?

    python benchmarks/bench_reach.py [--runs 2] [--reps 2] [--timeout 60] [--quick]
"""

from __future__ import annotations

import statistics
import sys
from collections import defaultdict

from rich.console import Console
from rich.progress import track
from rich.table import Table

from bench_depth import SHALLOW, depth_parser, family_instances, measure
from seeplan.endtoend.instance import plan_instance
from seeplan.feasibility.judge import truth_decide
from seeplan.physics.reach import physics_reach
from seeplan.physics.replay import replay
from seeplan.strategies import Options
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.checks import ReachCheck, plan_checks
from seeplan.world.families import DEEP, Variant
from seeplan.world.hand import packaged_hand
from seeplan.world.reach import RULE
from seeplan.world.stability import packaged_relation

QUICK = {"shallow": (Variant("shallow", 5, 3, 12),), "towers": (DEEP["towers"][0],)}
RATIO, CLEAN, REAL = 1.2, 0.99, 0.90  # the targets: time physics/rule, plans touching nothing, rejections that collide


def blind_rejection(inst, timeout: float) -> tuple[bool, bool] | None:
    """NONE's first plan: None when the relation does not reject it for reach; else (rejected at
    step t for reach, the hand really collided at step t when replayed)."""
    r = plan_instance(inst, "none", Options(timeout=timeout))
    if not r.plans:
        return None
    plan = r.plans[0].plan
    fails = truth_decide(inst)
    p = inst.problem
    first = next(((t, c) for t, c in plan_checks(p.grid, p.init, plan.moves, model=p.check_model)
                  if fails(c.basis) is True), None)
    if first is None or not isinstance(first[1], ReachCheck):
        return None
    t = first[0]
    hit = replay(inst, plan, hand=packaged_hand())
    return True, any(c["t"] == t for c in hit.collisions)


def main(argv: list[str] | None = None) -> int:
    ap = depth_parser(__doc__, 2, 2, 60.0, "one shallow and one tower instance, one rep")
    a = ap.parse_args(argv)
    cat = packaged_catalogue()
    stab, reach = packaged_relation(cat), physics_reach(cat)
    variants = QUICK if a.quick else {"shallow": SHALLOW, **DEEP}
    runs, reps = (1, 1) if a.quick else (a.runs, a.reps)
    insts = family_instances(variants, runs, cat, stab, RULE)  # each planned under both reaches below
    rows: dict[str, list[dict]] = defaultdict(list)
    for fam, inst in track(insts, description="instances", console=Console(stderr=True)):
        rule = measure(inst.under(RULE), reps, a.timeout, None)
        phys = measure(inst.under(reach), reps, a.timeout, None)
        row = {"instance": inst.name, **{f"rule_{k}": v for k, v in rule.items()},
               **{f"physics_{k}": v for k, v in phys.items()}}
        best = plan_instance(inst.under(reach), "pre", Options(timeout=a.timeout))
        if best.plans:
            rep = replay(inst.under(reach), best.plans[0].plan, hand=packaged_hand())
            row["clean"] = not rep.collisions and rep.matches
            row["collided"] = bool(rep.collisions)
        row["blind"] = blind_rejection(inst.under(reach), a.timeout)
        rows[fam].append(row)
    report(rows)
    return 0


def _ratio(rs: list[dict], st: str) -> list[float]:
    return [r[f"physics_{st}_s"] / r[f"rule_{st}_s"] for r in rs
            if r[f"rule_{st}_s"] < float("inf") and r[f"physics_{st}_s"] < float("inf")]


def report(rows: dict[str, list[dict]]) -> None:
    table = Table(title="the measured reach against the rule, per family (times: best of the reps)")
    for col in ("family", "instances", "PRE physics/rule", "INT physics/rule", "INT queries rule → physics",
                "shortest rule → physics", "plans touching nothing", "blind rejections that collide"):
        table.add_column(col, justify="right")
    every = [r for rs in rows.values() for r in rs]
    for fam, rs in rows.items():
        pre, intr = _ratio(rs, "pre"), _ratio(rs, "int")
        clean = [r["clean"] for r in rs if "clean" in r]
        blind = [r["blind"][1] for r in rs if r["blind"]]
        table.add_row(fam, str(len(rs)), f"{statistics.median(pre):.2f}" if pre else "–",
                      f"{statistics.median(intr):.2f}" if intr else "–",
                      f"{statistics.mean(r['rule_int_queries'] for r in rs):.1f} → "
                      f"{statistics.mean(r['physics_int_queries'] for r in rs):.1f}",
                      f"{sum(r['rule_pre_length'] or 0 for r in rs)} → {sum(r['physics_pre_length'] or 0 for r in rs)}",
                      f"{sum(clean)} of {len(clean)}", f"{sum(blind)} of {len(blind)}")
    Console(width=160).print(table)
    ratios = _ratio(every, "pre") + _ratio(every, "int")
    ratio = statistics.median(ratios) if ratios else float("nan")
    clean = [r["clean"] for r in every if "clean" in r]
    share = sum(clean) / len(clean) if clean else float("nan")
    blind = [r["blind"][1] for r in every if r["blind"]]
    real = sum(blind) / len(blind) if blind else float("nan")
    print(f"planning time physics/rule (median over PRE and INT) <= {RATIO}: {ratio:.2f} "
          f"({'met' if ratio <= RATIO else 'missed'})")
    print(f"shortest plans under physics that replay touching nothing and as predicted >= {CLEAN:.0%}: "
          f"{sum(clean)} of {len(clean)} ({share:.1%}: {'met' if share >= CLEAN else 'missed'})")
    print(f"blind plans the relation rejects for reach that really collide >= {REAL:.0%}: {sum(blind)} of "
          f"{len(blind)} ({real:.0%}: {'met' if real >= REAL else 'missed'})")


if __name__ == "__main__":
    sys.exit(main())
