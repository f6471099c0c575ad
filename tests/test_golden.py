"""Behaviour unchanged across refactors: the three packaged instances x five
strategies x 20 plans give the statuses, query counts and plans recorded in
tests/golden/strategies.json (written by tests/golden/capture.py; re-recorded
when the levers became the default: the same statuses and query counts, other
plans among the equally short ones first; and when lever 4 gained its second
count: the same statuses and PRE/INT queries, other plans first, so FILT's
infeasible plans and REPL's queries on instance1 (3 -> 2) moved with the order;
and when the action was split into moved/dest/rot atoms, with heuristics on
those, and is_below split into tcell/3 and below/3 over objects: the same
statuses and PRE/INT queries, other plans first, so REPL asks 2 on instance2
(was 3), FILT 2 on instance2 (was 3), and FILT's, NONE's and REPL's
infeasible counts moved with the order; and when INT's steps were decided
needing no query first: INT's first 20 plans on instance1 and instance3 are
others, its queries the same; and when a step could idle (the anytime
search; off otherwise): the same statuses and PRE/INT queries, other plans
first, so REPL asks 1 on instance1 (was 2) and FILT's and REPL's infeasible
counts on instance3 moved with the order; and when INT planned on the
canonical renaming of the problem with no random choices, its cost counting
every unknown object of an open check and its ties broken by the likeliest
stack: INT's first 20 plans on the three instances are others, its statuses
and queries the same; and when checks.lp and knowledge.lp gained the carry
checks of whole towers (grounded only under a relation with loads, not under
the rule recorded here): INT's first 20 plans on instance3 are others, its
status and queries the same; and when the lower bound gained rule 5 (a blocker
known to stand in the way moves: sco1 on instance1, so PRE and INT start at
horizon 2): their first 20 plans on instance1 are others among the same 96
shortest, their statuses and queries the same; and when INT's search gained
seeded random signs, on the canonical problem: INT's first 20 plans on the
three instances are others, its statuses and queries the same; and when NONE, PRE and FILT planned
with their checks settled before grounding, the failing bases as facts and no check external
declared: their statuses and queries the same, other plans first among the equally short, so
FILT's infeasible count on instance3 moved with the order, 4605 -> 23078; and when INT's planner
settled what its knowledge decides when it is built (the catalogue prior decides most of instance1's
bases): INT's first 20 plans on instance1 are others, its status and queries the same).  Recorded under the paper's rules
for both checks (``stability="rule", reach="rule"``; the measured reach relation, the default since,
is not what was recorded)."""

import json
from pathlib import Path

import pytest

from golden.capture import record

GOLDEN = json.loads((Path(__file__).parent / "golden" / "strategies.json").read_text())


@pytest.mark.parametrize("key", sorted(GOLDEN))
def test_statuses_queries_and_plans_are_as_recorded(key):
    instance, strategy = key.split("/")
    assert record(instance, strategy) == GOLDEN[key]
