"""Explanations: why a plan is infeasible (reasons with figures, `why`) and why no plan exists (minimal)."""

import json
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, assume, given, settings
from typer.testing import CliRunner

from bfs import bfs_shortest_length
from seeplan.cli import app
from seeplan.feasibility import GroundTruth, Oracle, TruthJudge
from seeplan.planning.explain import EXTRA_STEPS, explain
from seeplan.planning.facts import basis_atom
from seeplan.planning.planner import Planner
from seeplan.planning.validate import validate_plan
from seeplan.strategies import Options, run_strategy
from seeplan.world import Orientation, Thresholds
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.checks import ReachCheck, StackCheck, decide, known
from seeplan.world.loader import load_instance, parse_instance
from seeplan.world.reasons import reason
from seeplan.world.task import Goal
from test_properties import instances

CATALOGUE = packaged_catalogue().shapes  # the packaged shapes, by name

V, X, Y = Orientation.VERT, Orientation.HORIZ_X, Orientation.HORIZ_Y
TH = Thresholds()
runner = CliRunner()
SHAPES = {"b": CATALOGUE["bolt_m20_100"], "f": CATALOGUE["aluprofil_f20_100_gray"], "n": CATALOGUE["nut_m20"],
          "t": CATALOGUE["tube_r20"]}
KNOWN = known(SHAPES.__getitem__)

TWO_BOLTS = """name: twobolts
objects:
  b1: {shape: bolt_m20_100, at: loc_1x1, orientation: vert}
  b2: {shape: bolt_m20_100, at: loc_3x2, orientation: vert}
  n1: {shape: nut_m20, at: loc_2x0, orientation: vert}
goal:
  - below: [loc_4x1, b1]
  - below: [loc_4x1, b2]
  - at: [n1, loc_0x2]
max_steps: 3
"""
TWO_MOVES = """name: twomoves
objects:
  a: {shape: nut_m30, at: loc_1x1, orientation: vert}
  b: {shape: nut_m20, at: loc_3x2, orientation: vert}
goal:
  - at: [a, loc_4x0]
  - at: [b, loc_0x2]
max_steps: 1
"""


@pytest.mark.parametrize("check, words", [
    (StackCheck("n", V, "b", V), ["b (bolt_m20_100, standing) offers no top"]),
    (StackCheck("n", V, "n", X), ["offers no top"]),
    (StackCheck("b", X, "f", X), ["has no contact face"]),
    (StackCheck("f", X, "n", V), ["overlaps", "0.30", "100×20", "30×30", "below 0.5"]),
    (StackCheck("f", V, "t", V), ["f (aluprofil_f20_100_gray, standing) rests stably on t"]),
    (ReachCheck("b", "loc_0x0", V, "obj1", "loc_0x1"), ["112.5 mm", "60 mm clearance", "obj1", "blocks"]),
])
def test_reasons_name_the_figures(check, words):
    text = reason(check, KNOWN, TH)
    assert words, check
    for w in words:
        assert w in text, text


def test_a_tipping_reason_gives_the_angle():
    th = Thresholds(min_tip_deg=12.0)  # an F20 standing tips at 11.3°
    text = reason(StackCheck("f", V, "n", V), KNOWN, th)
    assert "tipping angle 11.3°" in text and "below 12°" in text


def test_a_reason_decided_by_the_prior_says_so():
    lower_known = lambda o: (SHAPES["b"],) if o == "b" else tuple(CATALOGUE.values())  # noqa: E731
    assert "whatever x is" in reason(StackCheck("x", V, "b", V), lower_known, TH)


@pytest.mark.parametrize("name", ["instance1", "instance2", "instance3"])
@pytest.mark.parametrize("strategy", ["filt", "repl", "none"])
def test_every_infeasible_plan_says_why_at_the_validators_step(name, strategy):
    inst = load_instance(name)
    r = run_strategy(strategy, inst.problem, Oracle(GroundTruth(inst.shapes)), Options(n_plans=1 if name == "instance3" else 5, rejected=10**6),
                     TruthJudge(inst.problem, inst.shapes))
    bad = r.rejected + [jp for jp in r.plans if jp.feasible is False]
    assert len(r.rejected) == r.rejected_plans
    for jp in bad:
        verdict = validate_plan(inst.problem, jp.plan, inst.shapes)
        assert not verdict and jp.why, jp.plan
        assert jp.why[0]["step"] == verdict.step
        assert jp.why[0]["check"] in ("unstackable", "reach_blocked") and jp.why[0]["reason"]


def _explained(inst, **kw):
    p = replace(inst.problem, **kw) if kw else inst.problem
    return p, explain(p, lambda b: decide(b, known(inst.shapes.__getitem__), p.thresholds),
                      known(inst.shapes.__getitem__))


def test_two_bolts_over_one_cell():
    p, e = _explained(parse_instance(TWO_BOLTS))
    assert e.goals == [{"below": ["loc_4x1", "b1"]}, {"below": ["loc_4x1", "b2"]}]  # not the nut's goal
    assert e.checks and all("offers no top" in c["reason"] for c in e.checks)
    assert not e.bound_needed and e.max_steps is None and "offers no top" in e.text


def test_a_goal_beyond_the_step_bound():
    p, e = _explained(parse_instance(TWO_MOVES))
    assert e.bound_needed and e.max_steps == 2 and "max_steps: 2" in e.text
    assert e.checks == []


def _solvable(p, goals, checks, bound: bool) -> bool:
    q = replace(p, goal=Goal(
        below=tuple(tuple(g["below"]) for g in goals if "below" in g),
        at=tuple(tuple(g["at"]) for g in goals if "at" in g),
        orientation=tuple((g["orientation"][0], Orientation(g["orientation"][1])) for g in goals
                          if "orientation" in g)))
    planner = Planner(q)
    planner.assign(checks)
    top = p.max_steps if bound else p.max_steps + EXTRA_STEPS
    return any(next(planner.solve(h), None) is not None for h in range(top + 1))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(instances())
def test_explanations_are_minimal(inst):
    assume(bfs_shortest_length(inst.problem, inst.shapes) is None)
    p, e = _explained(inst)
    truth = known(inst.shapes.__getitem__)
    assert all(decide(b, truth, p.thresholds) is True for b in e.bases) and len(e.bases) == len(e.checks)
    listed = [basis_atom(b) for b in e.bases]
    assert not _solvable(p, e.goals, listed, e.bound_needed)
    for k in range(len(e.goals)):
        assert _solvable(p, e.goals[:k] + e.goals[k + 1:], listed, e.bound_needed)
    for k in range(len(listed)):
        assert _solvable(p, e.goals, listed[:k] + listed[k + 1:], e.bound_needed)
    if e.bound_needed:
        assert _solvable(p, e.goals, listed, False)


def test_explain_cli_contract(tmp_path):
    f = tmp_path / "two.yaml"
    f.write_text(TWO_BOLTS)
    r = runner.invoke(app, ["plan", str(f), "--strategy", "int", "--explain", "--json", "--stability", "rule"])
    assert r.exit_code == 1
    out = json.loads(r.stdout)
    ex = out["explanation"]
    assert set(ex) >= {"goals", "checks", "text"} and "max_steps" not in ex
    assert all(set(c) == {"check", "objects", "reason"} for c in ex["checks"])
    r = runner.invoke(app, ["plan", str(f), "--strategy", "int", "--explain", "--stability", "rule"])
    assert r.exit_code == 1 and r.stdout.startswith("No plan reaches")
    g = tmp_path / "moves.yaml"
    g.write_text(TWO_MOVES)
    out = json.loads(runner.invoke(app, ["plan", str(g), "--explain", "--json"]).stdout)
    assert out["explanation"]["max_steps"] == 2


def test_explain_on_a_solvable_instance_changes_nothing():
    a = runner.invoke(app, ["plan", "instance3", "--strategy", "int", "--json"])
    b = runner.invoke(app, ["plan", "instance3", "--strategy", "int", "--json", "--explain"])
    strip = lambda s: {k: v for k, v in json.loads(s).items() if k != "stats"}  # noqa: E731
    assert a.exit_code == b.exit_code == 0 and strip(a.stdout) == strip(b.stdout)


def test_rejected_plans_in_json_and_text():
    r = runner.invoke(app, ["plan", "instance1", "--strategy", "filt", "--json", "--rejected", "1"])
    out = json.loads(r.stdout)
    assert len(out["rejected"]) == 1 and out["stats"]["infeasible_plans"] >= 1
    assert out["rejected"][0]["feasible"] is False and out["rejected"][0]["why"][0]["check"] == "reach_blocked"
    assert json.loads(runner.invoke(app, ["plan", "instance1", "--strategy", "filt", "--json", "--rejected", "0"]
                                    ).stdout)["rejected"] == []
    r = runner.invoke(app, ["plan", "instance1", "--strategy", "none", "--reach", "rule"])
    assert "plan 1 is infeasible: step 0: sco1 (bolt_m20_100, standing), 112.5 mm high" in r.stderr
    r = runner.invoke(app, ["plan", "instance1", "--strategy", "none"])  # the measured reach names the hand's part
    assert ("plan 1 is infeasible: step 0: sco1 (bolt_m20_100, standing) stands in front of the reached cell, "
            "where the hand holds obj1 (nut_m30, standing): the hand touched it in 10 of 10 reaches") in r.stderr
