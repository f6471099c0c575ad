"""The stability relation: the rule or a table measured in MuJoCo, as a value
that every check goes through; relation files refused with one line."""

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

import seeplan
from seeplan.cli import app
from seeplan.physics.table import PairResult, relation_json
from seeplan.world.catalogue import load_catalogue, packaged_catalogue
from seeplan.world.checks import StackCheck
from seeplan.world.geometry import Thresholds, stable
from seeplan.world.loader import load_instance
from seeplan.world.reasons import reason
from seeplan.world.shapes import Orientation
from seeplan.world.stability import RULE, RelationError, packaged_relation, parse_relation

ROOT = Path(__file__).resolve().parents[1]
LAB = load_catalogue(ROOT / "examples" / "catalogues" / "my-lab.yaml")
V, X, Y = Orientation.VERT, Orientation.HORIZ_X, Orientation.HORIZ_Y
runner = CliRunner()


def _lab_relation(stood=lambda u, ru, lo, rl: 20 if lo == "box_50" else 0) -> dict:
    """A made-up relation of the lab catalogue: everything stands on the box, nothing on the can."""
    rows = []
    for u in LAB.names:
        for ru in Orientation:
            for lo in LAB.names:
                for rl in Orientation:
                    n = stood(u, ru.value, lo, rl.value)
                    rows.append(PairResult(u, ru.value, lo, rl.value, True, n >= 19, n, 0.0, 20))
    return relation_json(rows, LAB)


def test_a_table_relation_decides_stack_checks_and_says_why():
    rel = parse_relation(json.dumps(_lab_relation()), "lab.json", LAB)
    box, can = LAB.shapes["box_50"], LAB.shapes["can_330"]
    th = Thresholds(stability=rel)
    assert stable(can, X, box, V, th) and not stable(box, V, can, V, th)
    assert stable(box, V, can, V, Thresholds(stability=RULE))  # the rule lets a box stand on a standing can
    shapes = {"a": box, "b": can}.get
    text = reason(StackCheck("a", V, "b", V), lambda o: (shapes(o),), th)
    assert "0 of 20 placements stood in MuJoCo, fewer than 19" in text, text


@pytest.mark.parametrize("damage, words", [
    (lambda t: t[: len(t) // 2], "not a whole JSON relation file"),
    (lambda t: t.replace(LAB.content_hash, "0123456789abcdef"), "made for catalogue"),
    (lambda t: t.replace('"trials": 20,', '"trials": 5,', 1), "20 trials, but the parameters say 5"),
    (lambda t: json.dumps({**json.loads(t), "pairs": json.loads(t)["pairs"][:-1]}), "1 pairs missing"),
    (lambda t: t.replace('"stands": true', '"stands": false', 1), "stands is False, but 20 of 20"),
])
def test_a_bad_relation_file_is_one_line(damage, words):
    text = damage(json.dumps(_lab_relation()))
    with pytest.raises(RelationError) as e:
        parse_relation(text, "lab.json", LAB)
    assert words in str(e.value) and "\n" not in str(e.value) and str(e.value).startswith("lab.json: ")


def test_the_cli_refuses_a_bad_relation_with_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "relation.json"
    bad.write_text(json.dumps(_lab_relation())[:100])
    for args in (["plan", "instance1"], ["bound", "instance1"], ["export", "instance1", "--out", str(tmp_path / "p")]):
        r = runner.invoke(app, [*args, "--stability", str(bad)])
        assert r.exit_code == 2 and r.stderr.count("\n") == 1 and "not a whole JSON relation" in r.stderr, r.stderr
    assert not (tmp_path / "p").exists() or not any((tmp_path / "p").iterdir())


@pytest.mark.parametrize("bad", ["-1,5", "5", "nan,5", "inf,1", "500,5", "5,-2", "a,b"])
def test_a_bad_placement_error_is_one_line(bad):
    r = runner.invoke(app, ["physics", "table", "--quick", f"--placement-error={bad}"])
    assert r.exit_code == 2 and r.stderr.count("\n") == 1 and "--placement-error" in r.stderr, r.stderr


PHYSICS = packaged_relation(packaged_catalogue())


@pytest.mark.skipif(PHYSICS is None, reason="no packaged relation in this tree")
def test_under_physics_no_pair_the_rule_allows_and_mujoco_drops_is_allowed():
    shapes = packaged_catalogue().shapes
    th = Thresholds(stability=PHYSICS)
    falling = [(u, ru, lo, rl) for u in shapes.values() for ru in Orientation for lo in shapes.values()
               for rl in Orientation if stable(u, ru, lo, rl) and not PHYSICS.stands(u.name, ru, lo.name, rl)]
    assert falling, "the rule allows some stacks that fall in MuJoCo"
    for u, ru, lo, rl in falling:
        assert not stable(u, ru, lo, rl, th)
    profile_on_nut = (shapes["aluprofil_f20_100_gray"], V, shapes["nut_m30"], V)
    assert profile_on_nut in falling  # the example: a 20 mm profile standing in an M30 nut's bore


@pytest.mark.skipif(PHYSICS is None, reason="no packaged relation in this tree")
@pytest.mark.parametrize("strategy", ["pre", "filt", "repl", "int"])
@pytest.mark.parametrize("name", ["instance1", "instance2", "instance3"])
def test_every_strategy_under_physics_returns_only_plans_feasible_under_physics(name, strategy):
    r = seeplan.plan(name, strategy=strategy, plans=5, stability="physics")
    assert r.status is seeplan.Status.SOLVED and r.to_json()["stability"]["name"] == "physics"
    assert r.stats.infeasible_plans == r.stats.rejected_plans  # the truth judge, under the same relation, agrees
    assert all(jp.feasible for jp in r.result.plans)


@pytest.mark.skipif(PHYSICS is None, reason="no packaged relation in this tree")
def test_bound_under_physics_is_recorded_and_at_most_ints_queries():
    r = runner.invoke(app, ["bound", "instance3", "--json"])
    assert r.exit_code == 0, r.output
    b = json.loads(r.stdout)
    assert b["stability"]["name"] == "physics"
    int_run = seeplan.plan("instance3", strategy="int", stability="physics")
    assert int_run.stats.perception_queries >= b["bound"]


@pytest.mark.skipif(PHYSICS is None, reason="no packaged relation in this tree")
def test_a_plan_made_under_one_relation_is_not_replayed_under_another(tmp_path):
    pytest.importorskip("mujoco")
    r = runner.invoke(app, ["plan", "instance1", "--stability", "rule", "--json"])
    assert r.exit_code == 0
    path = tmp_path / "plan.json"
    path.write_text(r.stdout)
    r = runner.invoke(app, ["simulate", str(path)])  # default: physics
    assert r.exit_code == 2 and r.stderr.count("\n") == 1 and "made under rule" in r.stderr, r.stderr
    r = runner.invoke(app, ["simulate", str(path), "--stability", "rule", "--json"])
    data = json.loads(r.stdout)
    assert data["stability"] == {"name": "rule"}
    assert r.exit_code == (0 if data["matches"] else 1)  # the exit says whether the replay matched


def test_the_instances_default_is_the_rule_the_api_default_is_physics():
    assert load_instance("instance1").problem.stability is RULE
    if PHYSICS is not None:
        assert seeplan.plan("instance1").problem.stability == PHYSICS


@pytest.mark.skipif(PHYSICS is None, reason="no packaged relation in this tree")
@pytest.mark.parametrize("seed", range(8))
def test_random_instances_under_physics_give_no_infeasible_plan_and_int_meets_the_bound(seed):
    from seeplan.feasibility.priors import CataloguePrior
    from seeplan.planning.bound import least_queries
    from seeplan.world.random_instances import random_task_instance

    inst = random_task_instance(seed).under(PHYSICS)
    runs = {s: seeplan.plan(inst, strategy=s, plans=3, stability=PHYSICS) for s in ("pre", "filt", "repl", "int")}
    for s, r in runs.items():
        assert all(jp.feasible for jp in r.result.plans), (seed, s)
    if runs["pre"].plans:
        assert runs["int"].stats.perception_queries >= least_queries(inst, CataloguePrior()).bound
        assert {len(p) for p in runs["int"].plans} == {len(p) for p in runs["pre"].plans}


def test_a_relation_learns_a_pair_that_fell_and_a_stack_that_gave_way():
    """What a robot saw fall (the loop's :meth:`Robot.learn_fall`) changes the relation's verdicts
    through the one check model, and its hash; the rule learns nothing."""
    cat = packaged_catalogue()
    rel = packaged_relation(cat)
    f20, s40, v = "aluprofil_f20_100_black", "aluprofil_s40_100_black", Orientation.VERT
    assert rel.stands(f20, v, s40, v) and rel.bears(f20, v, s40, v) == 2
    fell = rel.fallen(f20, v, s40, v, 0)
    assert not fell.stands(f20, v, s40, v) and fell.bears(f20, v, s40, v) == 0
    assert fell.content_hash != rel.content_hash and fell.fallen(f20, v, s40, v, 0) is fell
    assert fell.stands(s40, v, s40, v) == rel.stands(s40, v, s40, v)  # only that pair
    weaker = rel.fallen(f20, v, s40, v, 2)  # it gave way under two: it bears one from now on
    assert weaker.stands(f20, v, s40, v) and weaker.bears(f20, v, s40, v) == 1
    assert weaker.carries(f20, v, s40, v, 1) and not weaker.carries(f20, v, s40, v, 2)
    th = Thresholds(stability=fell)
    assert not stable(cat.shape(f20), v, cat.shape(s40), v, th) and stable(cat.shape(f20), v, cat.shape(s40), v,
                                                                           Thresholds(stability=rel))
    assert RULE.fallen(f20, v, s40, v, 0) is RULE
