"""Behaviour unchanged across refactors: the three packaged instances x five
strategies x 20 plans give the statuses, query counts and plans recorded in
tests/golden/strategies.json (written by tests/golden/capture.py; re-recorded
when the levers became the default: the same statuses and query counts, other
plans among the equally short ones first)."""

import json
from pathlib import Path

import pytest

from golden.capture import record

GOLDEN = json.loads((Path(__file__).parent / "golden" / "strategies.json").read_text())


@pytest.mark.parametrize("key", sorted(GOLDEN))
def test_statuses_queries_and_plans_are_as_recorded(key):
    instance, strategy = key.split("/")
    assert record(instance, strategy) == GOLDEN[key]
