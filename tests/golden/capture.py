"""Write tests/golden/strategies.json: the three packaged instances x five
strategies x 20 plans (status, query counts, plans).  Run it only on purpose:
test_golden.py holds every later change to it."""

import json
import sys
from pathlib import Path

import seeplan

OUT = Path(__file__).with_name("strategies.json")


def record(instance: str, strategy: str) -> dict:
    r = seeplan.plan(instance, strategy=strategy, plans=20, stability="rule", reach="rule")  # the paper's rules,
    # as recorded
    return {"status": r.status.value, "queries": r.stats.perception_queries,
            "feasible": r.stats.feasible_plans, "infeasible": r.stats.infeasible_plans,
            "plans": sorted(" ".join(str(m) for m in p.moves) for p in r.plans)}


def table() -> dict:
    return {f"{i}/{s}": record(i, s) for i in ("instance1", "instance2", "instance3")
            for s in ("none", "pre", "filt", "repl", "int")}


if __name__ == "__main__":
    OUT.write_text(json.dumps(table(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {OUT}", file=sys.stderr)
