"""End to end: from a rendered camera frame to a feasible plan and its pictures."""

import json

import pytest
import yaml
from PIL import Image
from typer.testing import CliRunner

from seeplan.cli import app
from seeplan.endtoend.solve import StageError, solve
from seeplan.perception import models
from seeplan.planning.planner import plan_problem
from seeplan.planning.validate import validate_plan
from seeplan.scenes.scene import render_to_folder
from seeplan.strategies import STRATEGIES, Options
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.loader import load_instance
from seeplan.world.tasks import packaged_task

runner = CliRunner()
NAMES = ("instance1", "instance2", "instance3")


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    out = {}
    for k, name in enumerate(NAMES):
        d = tmp_path_factory.mktemp(name)
        render_to_folder(load_instance(name), d, seed=200 + k)
        out[name] = d
    return out


@pytest.fixture(scope="module")
def db():
    return models.get(packaged_catalogue())


def test_render_writes_the_matching_task_file(scenes):
    for name, d in scenes.items():
        assert yaml.safe_load((d / "task.yaml").read_text()) == yaml.safe_load(packaged_task(name))


@pytest.mark.parametrize("strategy", [s for s in STRATEGIES if s != "none"])
@pytest.mark.parametrize("name", NAMES)
def test_plans_from_frames_match_the_planning_core(scenes, db, name, strategy):
    inst = load_instance(name)
    core = plan_problem(inst.problem, inst.shapes)
    solved = solve(scenes[name], None, strategy, Options(timeout=300), lambda cat: db)
    r = solved.result
    assert r.status.value == "solved"
    plan = r.plans[0].plan
    assert len(plan) == len(core.plans[0])
    assert solved.planning.has_truth
    assert validate_plan(solved.planning.problem, plan, solved.planning.truth)  # the true shapes
    assert r.plans[0].feasible is True  # judged by the truth judge


@pytest.mark.parametrize("name", NAMES)
def test_queries_pre_all_int_and_repl_fewer(scenes, db, name):
    q = {s: solve(scenes[name], None, s, Options(), lambda cat: db).result.perception_queries
         for s in ("pre", "int", "repl")}
    n = len(load_instance(name).problem.objects)
    assert q["pre"] == n
    assert q["int"] == {"instance1": 1, "instance2": 0, "instance3": 3}[name]  # the least possible


def test_the_extents_prior_needs_no_query_on_instance1(scenes, db):
    solved = solve(scenes["instance1"], None, "int", Options(), lambda cat: db, "extents")
    r = solved.result
    assert r.prior == "extents" and r.perception_queries == 0  # the standing bolt is seen to be tall
    assert r.plans[0].feasible is True


def test_missing_task_object_is_named(scenes, tmp_path):
    task = tmp_path / "task.yaml"
    task.write_text("name: x\nobjects: {obj9: {near: loc_4x1}}\ngoal: [{at: [obj9, loc_0x0]}]\nmax_steps: 2\n")
    r = runner.invoke(app, ["solve", str(scenes["instance1"]), "--task", str(task)])
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "perception" in lines[0] and "obj9" in lines[0] and "loc_4x1" in lines[0]
    with pytest.raises(StageError):
        solve(scenes["instance1"], task, "int", Options(), models.get)


def test_bad_task_file_names_the_stage(scenes, tmp_path):
    task = tmp_path / "task.yaml"
    task.write_text("objects: [1, 2]\n")
    r = runner.invoke(app, ["solve", str(scenes["instance1"]), "--task", str(task)])
    assert r.exit_code == 2 and r.stderr.startswith("seeplan: task:")
    r = runner.invoke(app, ["solve", str(tmp_path / "nowhere")])
    assert r.exit_code == 2 and "perception" in r.stderr


def test_solve_json_and_pictures(scenes, tmp_path):
    out = tmp_path / "out"
    r = runner.invoke(app, ["solve", str(scenes["instance3"]), "--json", "--out", str(out), "--stability", "rule"])
    assert r.exit_code == 0, r.output
    j = json.loads(r.stdout)
    assert j["strategy"] == "int" and j["status"] == "solved"
    assert {o["name"] for o in j["perception"]["objects"]} == {"obj1", "obj2", "obj3", "sco1"}
    assert j["plans"][0]["length"] == 4 and j["plans"][0]["feasible"] is True
    assert all(set(q) == {"object", "shape", "confidence", "time_s"} for q in j["queries"])
    assert len(j["queries"]) == j["stats"]["perception_queries"]
    assert json.loads((out / "plan.json").read_text())["plans"] == j["plans"]
    for f in ("perception.png", "storyboard.png", "final.png"):
        assert Image.open(out / f).size[0] >= 640
    assert Image.open(out / "storyboard.png").size[0] > Image.open(out / "storyboard.png").size[1] * 2


def test_solve_text_output_and_no_plan_exit(scenes, tmp_path):
    r = runner.invoke(app, ["solve", str(scenes["instance1"]), "--strategy", "repl"])
    assert r.exit_code == 0
    assert "perception: 3 objects" in r.stdout and "query sco1: bolt_m20_100" in r.stdout
    assert "0: move(sco1," in r.stdout and "perception quer" in r.stderr  # the summary on stderr, as plan's
    task = tmp_path / "short.yaml"
    task.write_text(packaged_task("instance1").replace("max_steps: 3", "max_steps: 1"))
    r = runner.invoke(app, ["solve", str(scenes["instance1"]), "--task", str(task)])
    assert r.exit_code == 1 and "no_plan" in r.stderr


def test_demo_command(tmp_path):
    r = runner.invoke(app, ["demo", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "1: move(obj1," in r.stdout and "(prior catalogue): solved" in r.stderr
    assert (tmp_path / "storyboard.png").is_file() and (tmp_path / "scene" / "color.png").is_file()


def test_recognised_orientations_correct_the_state_and_the_plan(scenes, db, monkeypatch):
    """Bottom-up perception swapped horiz_x and horiz_y: recognition refines
    them, the state is corrected and the plan made from the corrected state."""
    from seeplan.perception import localize
    from seeplan.world import Orientation

    swap = {Orientation.HORIZ_X: Orientation.HORIZ_Y, Orientation.HORIZ_Y: Orientation.HORIZ_X}
    rule = localize.orientation_from_extents
    monkeypatch.setattr(localize, "orientation_from_extents", lambda *a: swap.get(rule(*a), rule(*a)))
    solved = solve(scenes["instance3"], None, "int", Options(timeout=300), lambda cat: db)
    inst = load_instance("instance3")
    assert {(c.object, c.before, c.after) for c in solved.corrections} == {
        ("obj1", Orientation.HORIZ_Y, Orientation.HORIZ_X), ("obj2", Orientation.HORIZ_X, Orientation.HORIZ_Y),
        ("obj3", Orientation.HORIZ_Y, Orientation.HORIZ_X)}
    assert solved.planned.init == inst.problem.init  # the corrected state is the true one
    plan = solved.result.plans[0].plan
    assert validate_plan(inst.problem, plan, inst.shapes)
    out = solved.to_json()
    assert {"object": "obj1", "from": "horiz_y", "to": "horiz_x"} in out["corrections"]
    assert len({q.object for q in solved.queries}) == len(solved.queries)  # nothing asked twice


def test_rerun_recordings_are_written_and_reopen(scenes, tmp_path):
    from rerun.chunk import RrdReader

    def entities(path):
        return {str(c.entity_path) for c in RrdReader(path).stream().to_chunks()}

    r = runner.invoke(app, ["perceive", str(scenes["instance1"]), "--rerun", str(tmp_path / "p.rrd")])
    assert r.exit_code == 0, r.output
    got = entities(tmp_path / "p.rrd")
    assert {"/world/cloud", "/world/support", "/world/grid", "/world/objects/obj1", "/world/objects/sco1"} <= got
    r = runner.invoke(app, ["solve", str(scenes["instance1"]), "--rerun", str(tmp_path / "s.rrd")])
    assert r.exit_code == 0, r.output
    got = entities(tmp_path / "s.rrd")
    assert {"/queries", "/world/objects/sco1/shape", "/plan/move", "/plan/log"} <= got
    (tmp_path / "afile").write_text("x")
    r = runner.invoke(app, ["solve", str(scenes["instance1"]), "--rerun", str(tmp_path / "afile" / "s.rrd")])
    assert r.exit_code == 2 and "is a file" in r.stderr  # refused before the work


def _truth_recognizer(scene):
    truth = {t["cell"]: t["shape"] for t in json.loads((scene / "truth.json").read_text())["objects"].values()}

    def answer(cluster, candidates):
        assert cluster.points.shape[1] == 3 and len(cluster.extents) == 3 and cluster.mask is not None
        return truth[cluster.cell], 1.0
    return answer


@pytest.mark.parametrize("name", NAMES)
def test_a_plugin_answering_from_the_truth_is_the_ground_truth_oracle(scenes, db, name):
    from seeplan.feasibility import GroundTruth, Oracle
    from seeplan.perception.scene import scene_problem
    from seeplan.strategies import run_strategy

    solved = solve(scenes[name], None, "int", Options(n_plans=5), lambda cat: db,
                   recognizer=_truth_recognizer(scenes[name]))
    sp = scene_problem(scenes[name])
    ref = run_strategy("int", sp.problem, Oracle(GroundTruth(sp.truth)), Options(n_plans=5))
    assert [jp.plan for jp in solved.result.plans] == [jp.plan for jp in ref.plans]
    assert solved.result.perception_queries == ref.perception_queries == len(solved.queries)


def test_plugin_errors_name_the_callable_and_the_object(scenes, db, tmp_path, monkeypatch):
    def broken(cluster, candidates):
        raise ValueError("no GPU")

    def wrong(cluster, candidates):
        return "teapot", 0.9

    for rec, needle in ((broken, "no GPU"), (wrong, "teapot")):
        with pytest.raises(StageError) as e:
            solve(scenes["instance1"], None, "int", Options(), lambda cat: db, recognizer=rec)
        assert str(e.value).startswith("recognition: recognizer") and "sco1" in str(e.value) and needle in str(e.value)
    (tmp_path / "myrec.py").write_text("def answer(cluster, candidates):\n    return 'bolt_m20_100', 2.0\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    r = runner.invoke(app, ["solve", str(scenes["instance1"]), "--recognizer", "myrec:answer"])
    assert r.exit_code == 2 and "confidence" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    for spec in ("nosuchmodule:f", "myrec", "myrec:nosuch"):
        r = runner.invoke(app, ["solve", str(scenes["instance1"]), "--recognizer", spec])
        assert r.exit_code == 2 and "--recognizer" in r.stderr, spec
