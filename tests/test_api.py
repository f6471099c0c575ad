"""The facade's contract: what it exports, its errors, and the one
stacking verdict every reader of the rule shares."""

from itertools import product

import pytest

import seeplan
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.geometry import Thresholds, stable, stack_verdict
from seeplan.world.shapes import Orientation


def test_the_api_exports_what_a_caller_needs():
    for name in ("Options", "Status", "InstanceError", "PerceptionError", "CatalogueError", "plan", "solve",
                 "perceive", "load_catalogue", "ROBOCUP"):
        assert getattr(seeplan, name) is not None, name
    assert seeplan.Status.SOLVED.value == "solved" and seeplan.ROBOCUP == packaged_catalogue()
    assert seeplan.__version__ and seeplan.__version__ != "0+unknown"


def test_an_unknown_strategy_is_a_clear_value_error():
    with pytest.raises(ValueError, match="unknown strategy 'nope' \\(known: none, pre, filt, repl, int\\)"):
        seeplan.plan("instance1", strategy="nope")


def test_plan_takes_max_steps_and_planner():
    r = seeplan.plan("instance1", strategy="none", max_steps=0, planner="clingo")
    assert r.status is seeplan.Status.NO_PLAN and r.problem.max_steps == 0  # the goal does not hold at the start


def test_plan_takes_options_and_the_keywords_build_the_same():
    from seeplan.feasibility.priors import simple_prior

    by_keywords = seeplan.plan("instance2", "int", 2, prior="none", seed=3, max_steps=4, stability="rule")
    by_options = seeplan.plan("instance2", "int", options=seeplan.Options(n_plans=2, prior=simple_prior("none"),
                                                                       seed=3, max_steps=4), stability="rule")
    assert by_keywords.to_json()["plans"] == by_options.to_json()["plans"] != []
    assert by_keywords.result.perception_queries == by_options.result.perception_queries
    with pytest.raises(ValueError, match=r"give options= or the keywords \(plans, seed\), not both"):
        seeplan.plan("instance2", "int", 2, seed=1, options=seeplan.Options())


def test_a_bad_instance_raises_the_exported_error(tmp_path):
    (tmp_path / "bad.yaml").write_text("name: x\nobjects: {o: {shape: nut_m20, at: loc_0x0, orientation: vert}}\n"
                                       "goal: []\nmax_steps: 99\n")
    with pytest.raises(seeplan.InstanceError, match="max_steps"):
        seeplan.load_instance(tmp_path / "bad.yaml")


def test_the_stacking_verdict_is_the_rule_and_names_its_cause():
    shapes = packaged_catalogue().shapes.values()
    seen = set()
    for th, u, ru, lo, rl in product((Thresholds(), Thresholds(min_tip_deg=12.0)), shapes, Orientation,
                                     shapes, Orientation):
        v = stack_verdict(u, ru, lo, rl, th)
        assert v.stable is stable(u, ru, lo, rl, th)
        seen.add(v.cause)
        if v.cause in ("overlap", "tip", "stable"):
            assert v.overlap is not None and 0 < v.overlap <= 1
        if v.cause in ("tip", "stable"):
            assert v.tip_deg is not None and (v.tip_deg >= th.min_tip_deg) == v.stable
    assert seen == {"no_top", "no_contact", "overlap", "tip", "stable"}
