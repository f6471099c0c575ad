"""Top-down recognition: the model database, matching, the recognition oracle."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from seeplan.adapters.recognition import RecognitionSource
from seeplan.cli import app
from seeplan.feasibility import Oracle
from seeplan.perception import models
from seeplan.perception.evaluate import evaluate, save_confusion_png
from seeplan.perception.io import read_scene_folder
from seeplan.perception.perceive import perceive
from seeplan.perception.recognize import recognise
from seeplan.perception.scene import scene_problem
from seeplan.planning.validate import validate_plan
from seeplan.scenes.scene import render_to_folder
from seeplan.strategies import STRATEGIES, Options
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.loader import load_instance
from seeplan.world.random_instances import covering_instances, random_instance
from seeplan.world.shapes import Orientation

runner = CliRunner()
TASK3 = """name: instance3
objects: {obj1: {near: loc_3x1}, obj2: {near: loc_2x2}, obj3: {near: loc_4x0}}
goal: [{below: [loc_0x0, obj1]}, {below: [loc_0x0, obj2]}, {below: [loc_0x0, obj3]}]
max_steps: 4
"""


@pytest.fixture(scope="session")
def db():
    return models.get(packaged_catalogue())


@pytest.fixture(scope="module")
def scene3(tmp_path_factory):
    d = tmp_path_factory.mktemp("scene3")
    render_to_folder(load_instance("instance3"), d, seed=31)
    (d / "task.yaml").write_text(TASK3)
    return d


def test_database_covers_every_shape_and_orientation(db):
    seen = {(v.shape, v.orientation) for v in db.views}
    assert len(db.views) >= 12 * 8
    assert len(seen) == 8 * 3
    assert all(len(v.described.points) == len(v.described.fpfh) for v in db.views)
    assert db.views[0].described.fpfh.shape[1] == 33


def test_accuracy_on_covering_scenes(db, tmp_path):
    instances = covering_instances(18, seed=8000)  # every shape in every orientation three times
    ev = evaluate(db, instances, noise_seed=60_000)  # not the database's noise seeds
    assert len(ev.trials) >= 66
    combos = {(t.truth_shape, t.truth_orientation) for t in ev.trials}
    assert len(combos) == 24
    print(f"\nglobal {ev.accuracy('global'):.1%}, local {ev.accuracy('local'):.1%}, "
          f"combined {ev.accuracy():.1%}")
    assert ev.accuracy() >= 0.97
    grey_black = [t for t in ev.trials if t.truth_shape.startswith("aluprofil")]
    for t in grey_black:  # grey and black are told apart
        assert t.recognition.shape.rsplit("_", 1)[1] == t.truth_shape.rsplit("_", 1)[1]
    bu, refined = ev.orientation_accuracy()
    assert refined >= bu and refined >= 0.95
    save_confusion_png(ev, tmp_path / "c.png")
    assert (tmp_path / "c.png").stat().st_size > 1000


def test_lying_nut_orientation_bottom_up_and_refined(db, tmp_path):
    p = random_instance(5, objects=[("nut_m30", Orientation.HORIZ_X), ("nut_m20", Orientation.HORIZ_Y)])
    render_to_folder(p, tmp_path, seed=12)
    truth = {t["cell"]: t for t in json.loads((tmp_path / "truth.json").read_text())["objects"].values()}
    r = perceive(read_scene_folder(tmp_path))
    vp = r.support.frame_from_camera[:3, 3]
    for b in r.objects:
        rec = recognise(db, r.support.points[b.indices], r.cloud.rgb[b.indices], vp, b.name)
        t = truth[b.cell]
        assert rec.shape == t["shape"]
        assert b.orientation.value == t["orientation"]  # a disc's axis is its short extent
        assert rec.orientation is not None and rec.orientation.value == t["orientation"]


def test_query_is_reproducible(db, scene3):
    r = perceive(read_scene_folder(scene3))
    b = r.objects[0]
    args = (db, r.support.points[b.indices], r.cloud.rgb[b.indices], r.support.frame_from_camera[:3, 3], b.name)
    a, c = recognise(*args), recognise(*args)
    assert a.shape == c.shape and a.scores == c.scores
    assert np.array_equal(a.pose, c.pose)


def test_too_small_object_gets_a_low_confidence_answer(db):
    rng = np.random.default_rng(0)
    pts = rng.normal([0, 0, 0.01], 0.002, (8, 3))
    rec = recognise(db, pts, np.full((8, 3), 0.5), np.array([0, 0, 1.0]))
    assert rec.confidence < 0.1 and "too few points" in rec.note
    rec0 = recognise(db, np.zeros((0, 3)), np.zeros((0, 3)), np.array([0, 0, 1.0]))
    assert rec0.confidence < 0.1


def test_corrupt_stale_or_missing_cache_is_rebuilt(tmp_path, monkeypatch, db):
    monkeypatch.setenv("SEEPLAN_CACHE_DIR", str(tmp_path))
    path = models.cache_path(packaged_catalogue())
    assert models.load(path, packaged_catalogue()) is None  # missing
    path.write_bytes(b"this is not an npz file")
    assert models.load(path, packaged_catalogue()) is None  # corrupt
    models.save(db, path)
    good = path.read_bytes()
    path.write_bytes(good[: len(good) // 2])
    assert models.load(path, packaged_catalogue()) is None  # truncated
    small = models.ModelDatabase(db.views[:3], "some-old-key", db.catalogue)
    models.save(small, path)
    assert models.load(path, packaged_catalogue()) is None  # stale key
    built = []
    monkeypatch.setattr(models, "build", lambda cat, progress=None: built.append(1) or models.ModelDatabase(
        db.views[:5], models.cache_key(cat), cat))
    got = models.get(packaged_catalogue())
    assert built == [1] and len(got.views) == 5
    assert len(models.load(path, packaged_catalogue()).views) == 5  # the rebuilt database was cached
    assert len(models.get(packaged_catalogue()).views) == 5 and built == [1]  # and is used next time


def test_recognition_oracle_plugs_into_every_strategy(db, scene3):
    sp = scene_problem(scene3)
    assert sp.has_truth and sp.problem.objects == ("obj1", "obj2", "obj3", "sco1")
    for name in STRATEGIES:
        source = RecognitionSource(sp.perception, db)
        oracle = Oracle(source)
        r = STRATEGIES[name](sp.problem, oracle, Options(timeout=300))
        assert oracle.queries == len(source.results) <= 4
        if name != "none":
            assert len(r.plans[0].plan) == 4
            assert validate_plan(sp.problem, r.plans[0].plan, sp.truth)
        if name == "pre":
            assert oracle.queries == 4


def test_cli_recognize_json(scene3):
    r = runner.invoke(app, ["recognize", str(scene3), "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    shapes = {o["name"]: o["shape"] for o in out["objects"]}
    assert shapes == {"obj1": "aluprofil_f20_100_gray", "obj2": "aluprofil_f20_100_black",
                      "obj3": "bolt_m20_100", "sco1": "nut_m20"}
    o = out["objects"][0]
    assert set(o) >= {"name", "cell", "shape", "confidence", "orientation", "runner_up", "time_s"}
    assert 0 <= o["runner_up"]["confidence"] <= o["confidence"] <= 1
    one = runner.invoke(app, ["recognize", str(scene3), "--object", "sco1", "--json"])
    assert [x["name"] for x in json.loads(one.stdout)["objects"]] == ["sco1"]
    bad = runner.invoke(app, ["recognize", str(scene3), "--object", "obj9"])
    assert bad.exit_code == 2 and "obj9" in bad.stderr


def test_cli_plan_from_a_scene(scene3):
    r = runner.invoke(app, ["plan", str(scene3), "--strategy", "repl", "--json", "--stability", "rule"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["plans"][0]["length"] == 4 and out["stats"]["perception_queries"] <= 4


def test_cli_models_info():
    r = runner.invoke(app, ["models", "info"])
    assert r.exit_code == 0 and "key:" in r.stdout
