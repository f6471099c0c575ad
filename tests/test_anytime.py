"""Anytime planning: plans that only get shorter, each feasible, the last the shortest when proven."""

import json

import pytest
from typer.testing import CliRunner

from seeplan.cli import app
from seeplan.endtoend.instance import plan_instance
from seeplan.planning.anytime import Outcome, Trace, anytime
from seeplan.planning.validate import validate_plan
from seeplan.strategies import Options
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.families import DEEP, deep_instance
from seeplan.world.loader import load_instance
from seeplan.world.shapes import Orientation
from seeplan.world.stability import packaged_relation
from seeplan.world.task import Move, Plan

runner = CliRunner()


def _plan(n: int) -> Plan:
    return Plan(tuple(Move("a", f"loc_0x{k}", Orientation.VERT) for k in range(n)))


class Scripted:
    """A horizon search from a table: h -> (conflicts needed, the plan's length, None: refuted),
    the answer to "a plan of at most h steps?"."""

    def __init__(self, table: dict[int, tuple[int, int | None]]) -> None:
        self.table, self.calls = table, []

    def __call__(self, h: int, conflicts: int):
        self.calls.append((h, conflicts))
        need, length = self.table[h]
        if conflicts < need:
            return Outcome.UNKNOWN
        return Outcome.REFUTED if length is None else _plan(length)


@pytest.mark.parametrize("table, lengths, lower, optimal", [
    # the bound 3 is loose and hard to refute: from above, 4 is refuted first, then 5 has the plan
    ({3: (800, None), 4: (400, None), 5: (100, 5), 6: (100, 6), 7: (100, 7)}, [5], 5, True),
    # everything below 6 is hard: a long plan from above first, then shorter ones, then the proof
    ({3: (800, None), 4: (800, None), 5: (1600, 5), 6: (100, 6), 7: (100, 7)}, [7, 6, 5], 5, True),
    # every horizon refuted: no plan, and the bound passes the last one
    ({3: (100, None), 4: (100, None)}, [], 5, False),
    # the lower bound is exact: one question
    ({3: (100, 3), 4: (100, 4)}, [3], 3, True),
])
def test_the_anytime_driver_only_shortens_and_proves_from_below(table, lengths, lower, optimal):
    search, trace = Scripted(table), Trace()
    found = list(anytime(search, min(table), max(table), lambda: False, trace))
    assert [len(p) for p in found] == lengths == [len(f.plan) for f in trace.found]
    assert (trace.lower_bound, trace.optimal) == (lower, optimal)
    lo, up = min(table), max(table) + 1  # replayed: every question lies between what is known
    for h, conflicts in search.calls:
        assert lo <= h < up, search.calls
        need, length = table[h]
        if conflicts >= need:
            lo, up = (h + 1, up) if length is None else (lo, length)
    if table == {3: (100, 3), 4: (100, 4)}:
        assert search.calls == [(3, 100)]


def test_the_anytime_driver_stops_when_time_is_up():
    calls = []
    trace = Trace()
    out = list(anytime(lambda h, c: calls.append(h) or Outcome.UNKNOWN, 2, 9, lambda: len(calls) >= 5, trace))
    assert out == [] and not trace.optimal and trace.lower_bound == 2
    assert calls == [2, 3, 2, 4, 2]  # from below; from above, further each time, while below is stuck


def _deep():
    cat = packaged_catalogue()
    rel = packaged_relation(cat)
    # a tower of 6 on whose seed 2 PRE's first plan is longer (seeds 0 and 1: one plan each, the
    # same property on a single plan, left to the crowded task and instance3)
    return [deep_instance(DEEP["towers"][3], 2, cat, rel), load_instance("instance3").under(rel),
            deep_instance(DEEP["crowded"][0], 0, cat, rel)]


@pytest.mark.parametrize("strategy", ["pre", "int"])
def test_anytime_plans_are_feasible_never_grow_and_end_at_the_shortest(strategy):
    shorter_first = 0
    for inst in _deep():
        exact = plan_instance(inst, strategy, Options())
        r = plan_instance(inst, strategy, Options(anytime=True))
        lengths = [len(jp.plan) for jp in r.plans]
        assert lengths == sorted(lengths, reverse=True) and len(set(lengths)) == len(lengths), inst.name
        assert all(jp.feasible for jp in r.plans) and all(validate_plan(inst.problem, jp.plan, inst.shapes)
                                                          for jp in r.plans)
        assert r.anytime.optimal and lengths[-1] == len(exact.plans[0].plan) == r.anytime.lower_bound
        assert r.best.plan == r.plans[-1].plan
        shorter_first += len(lengths) > 1
    assert strategy == "int" or shorter_first >= 1  # PRE found a longer plan first somewhere


def test_anytime_on_the_command_line_reports_its_plans_and_refuses_what_it_cannot_do():
    r = runner.invoke(app, ["plan", "instance3", "--anytime", "--strategy", "int", "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    a = out["anytime"]
    assert a["optimal"] and a["gap"] == 0 and a["lower_bound"] == out["plans"][-1]["length"]
    assert [p["length"] for p in a["plans"]] == [p["length"] for p in out["plans"]]
    r = runner.invoke(app, ["plan", "instance3", "--anytime"])
    assert r.exit_code == 0 and "lower bound 3 (shortest proven)" in r.stderr
    for args in (["--plans", "2"], ["--strategy", "repl"], ["--planner", "fd"]):
        r = runner.invoke(app, ["plan", "instance3", "--anytime", *args])
        assert r.exit_code == 2 and r.stderr.count("\n") == 1 and "--anytime" in r.stderr, (args, r.output)
