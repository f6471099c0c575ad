"""A lab's own catalogue (a can and a box) end to end: render, perceive,
recognise, plan; meshes; the catalogue in every cache key; --catalogue errors."""

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from seeplan.cli import app
from seeplan.world.catalogue import load_catalogue, packaged_catalogue
from seeplan.world.shapes import Orientation

CATALOGUE = packaged_catalogue().shapes  # the packaged shapes, by name

ROOT = Path(__file__).resolve().parents[1]
LAB = ROOT / "examples" / "catalogues" / "my-lab.yaml"
LAB1 = ROOT / "examples" / "lab1.yaml"
runner = CliRunner()


@pytest.fixture(scope="module")
def lab():
    return load_catalogue(LAB)


def test_a_catalogue_applies_to_its_call_only(lab):
    """The issue's snippet: loading a lab instance with the lab catalogue
    leaves the next call's default, the packaged catalogue, alone."""
    import seeplan

    inst = seeplan.load_instance(LAB1, catalogue=lab)
    assert inst.catalogue == lab and set(lab.names) == {"can_330", "box_50"}
    res = seeplan.plan("instance1")
    assert res.status is seeplan.Status.SOLVED and res.problem.catalogue == packaged_catalogue()
    assert seeplan.plan(inst, strategy="int").status is seeplan.Status.SOLVED


def test_two_threads_plan_with_two_catalogues_at_once(lab):
    from concurrent.futures import ThreadPoolExecutor

    import seeplan

    jobs = [(LAB1, lab), ("instance1", packaged_catalogue())] * 4
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda j: seeplan.plan(j[0], strategy="int", plans=5, catalogue=j[1]), jobs))
    assert all(r.status is seeplan.Status.SOLVED and len(r.plans) == 5 for r in results)
    assert [r.problem.catalogue.name for r in results] == [c.name for _, c in jobs]


def test_a_catalogue_pickles_with_its_content_not_its_path(tmp_path):
    import pickle

    _stl(tmp_path / "block.stl")
    (tmp_path / "cat.yaml").write_text(MESH_CAT)
    cat = load_catalogue(tmp_path / "cat.yaml")
    blob = pickle.dumps(cat)
    (tmp_path / "block.stl").unlink()  # a remote worker has no such file
    (tmp_path / "cat.yaml").unlink()
    back = pickle.loads(blob)
    assert back == cat and back.shapes["block"].body.mesh_data == cat.meshes["block"]
    from seeplan.scenes.meshes import mesh_file

    assert Path(mesh_file(back.shapes["block"].body)).read_bytes() == cat.meshes["block"]


def test_a_bad_environment_catalogue_is_one_line_when_a_command_starts(tmp_path):
    r = runner.invoke(app, ["--help"], env={"SEEPLAN_CATALOGUE": "/nonexistent"})
    assert r.exit_code == 0
    r = runner.invoke(app, ["plan", "instance1"], env={"SEEPLAN_CATALOGUE": "/nonexistent"})
    assert r.exit_code == 2 and r.stderr.count("\n") == 1 and "$SEEPLAN_CATALOGUE" in r.stderr, r.stderr


def test_the_packaged_colours_are_the_renderers_old_albedos():
    """The renderer's materials before the catalogue file (bare steel, grey and
    black anodised, black plastic): the packaged entries reproduce them."""
    before = {"bolt_m20_100": (0.63, 0.64, 0.66, 0.03), "nut_m30": (0.63, 0.64, 0.66, 0.03),
              "aluprofil_f20_100_gray": (0.72, 0.73, 0.75, 0.01),
              "aluprofil_s40_100_black": (0.13, 0.13, 0.14, 0.12), "tube_r20": (0.08, 0.08, 0.08, 0.10)}
    from seeplan.scenes.meshes import material_of

    for name, (*rgb, dropout) in before.items():
        m = material_of(CATALOGUE[name])
        assert m.rgb == pytest.approx(rgb, abs=1e-12) and m.dropout == dropout


def test_every_cache_key_follows_the_catalogue(lab):
    from seeplan.perception import models
    from seeplan.physics.table import cache_key as physics_key

    robocup = packaged_catalogue()
    assert models.cache_key(lab) != models.cache_key(robocup) and physics_key(lab) != physics_key(robocup)


def test_priors_and_random_instances_follow_the_catalogue(lab):
    from seeplan.feasibility.priors import CataloguePrior
    from seeplan.world.random_instances import random_task_instance

    assert {s.name for s in CataloguePrior().candidates("obj1", lab)} == {"can_330", "box_50"}
    inst = random_task_instance(3, catalogue=lab)
    assert {s.name for s in inst.shapes.values()} <= {"can_330", "box_50"} and inst.catalogue == lab


def test_a_cube_looks_alike_in_every_orientation_a_can_does_not(lab):
    box, can = lab.shapes["box_50"], lab.shapes["can_330"]
    assert all(box.looks_alike(Orientation.VERT, r) for r in Orientation)
    assert not can.looks_alike(Orientation.VERT, Orientation.HORIZ_X)
    assert not can.looks_alike(Orientation.HORIZ_X, Orientation.HORIZ_Y)


def test_plan_and_bound_with_the_lab_catalogue():
    r = runner.invoke(app, ["plan", str(LAB1), "--catalogue", str(LAB), "--strategy", "int", "--plans", "20",
                            "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["status"] == "solved" and len(out["plans"]) == 20
    assert all(p["feasible"] for p in out["plans"]) and out["stats"]["perception_queries"] == 1
    r = runner.invoke(app, ["bound", str(LAB1), "--catalogue", str(LAB), "--json"])
    assert r.exit_code == 0 and json.loads(r.stdout)["bound"] == 1
    # without the catalogue, the file's shapes are unknown: one line, exit 2
    r = runner.invoke(app, ["plan", str(LAB1), "--catalogue", str(packaged_catalogue_file())])
    assert r.exit_code == 2 and "unknown shape 'box_50'" in r.stderr and r.stderr.count("\n") == 1


def packaged_catalogue_file() -> Path:
    return ROOT / "src" / "seeplan" / "world" / "catalogues" / "robocup.yaml"


def test_int_plans_are_valid_on_random_lab_instances(lab):
    import seeplan
    from seeplan.planning.validate import validate_plan
    from seeplan.world.random_instances import random_task_instance

    for seed in range(6):
        inst = random_task_instance(seed, catalogue=lab)
        res = seeplan.plan(inst, strategy="int", plans=10)
        for p in res.plans:  # valid as planned: under the catalogue's measured relations, not the instance's rules
            assert validate_plan(res.problem, p, inst.shapes), (seed, p)


def test_render_perceive_solve_end_to_end(tmp_path):
    scene = tmp_path / "lab1"
    r = runner.invoke(app, ["render", str(LAB1), "--out", str(scene), "--catalogue", str(LAB), "--seed", "3"])
    assert r.exit_code == 0, r.output
    truth = json.loads((scene / "truth.json").read_text())["objects"]
    r = runner.invoke(app, ["perceive", str(scene), "--catalogue", str(LAB), "--json"])
    assert r.exit_code == 0, r.output
    seen = {o["name"]: o for o in json.loads(r.stdout)["objects"]}
    cat = load_catalogue(LAB).shapes
    assert set(seen) == set(truth)
    for name, t in truth.items():
        o = seen[name]
        assert o["cell"] == t["cell"], name
        assert cat[t["shape"]].looks_alike(Orientation(o["orientation"]), Orientation(t["orientation"])), name
    r = runner.invoke(app, ["solve", str(scene), "--catalogue", str(LAB), "--strategy", "int", "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["status"] == "solved" and all(p["feasible"] for p in out["plans"])
    assert [q["shape"] for q in out["queries"]] == [truth[q["object"]]["shape"] for q in out["queries"]]


def test_recognition_of_the_lab_objects(lab):
    from seeplan.perception import models
    from seeplan.perception.evaluate import evaluate
    from seeplan.world.random_instances import covering_instances

    db = models.get(lab)
    assert db.shapes() == ["box_50", "can_330"]
    ev = evaluate(db, covering_instances(8, per_scene=3, seed=11, catalogue=lab))
    assert len(ev.trials) >= 20
    assert ev.accuracy() >= 0.95
    assert ev.orientation_accuracy()[0] >= 0.95


def _stl(path: Path, drop_one: bool = False) -> None:
    import open3d as o3d

    m = o3d.geometry.TriangleMesh.create_box(40, 30, 80)  # mm: width (x), depth (y), length (z)
    if drop_one:
        m.triangles = o3d.utility.Vector3iVector(np.asarray(m.triangles)[1:])
    m.compute_triangle_normals()
    o3d.io.write_triangle_mesh(str(path), m)


MESH_CAT = """name: meshes
shapes:
  block: {length: 80, width: 40, depth: 30, round: false, top: always, body: {mesh: block.stl},
          color: [90, 160, 90], density: 700}
"""


def test_a_mesh_body_renders_and_simulates(tmp_path):
    pytest.importorskip("mujoco")
    _stl(tmp_path / "block.stl")
    (tmp_path / "cat.yaml").write_text(MESH_CAT)
    import seeplan
    from seeplan.physics.models import build
    from seeplan.scenes.meshes import shape_mesh

    cat = seeplan.load_catalogue(tmp_path / "cat.yaml")
    block = cat.shapes["block"]
    m = shape_mesh(block)
    lo, hi = m.get_min_bound(), m.get_max_bound()
    assert hi - lo == pytest.approx([0.040, 0.030, 0.080]) and lo[2] == pytest.approx(0)
    model, _ = build([("a", block, np.eye(4))])
    assert model.body("a").mass[0] == pytest.approx(0.04 * 0.03 * 0.08 * 700, rel=1e-3)


def test_bad_meshes_name_the_file(tmp_path):
    (tmp_path / "cat.yaml").write_text(MESH_CAT)
    r = runner.invoke(app, ["plan", "instance1", "--catalogue", str(tmp_path / "cat.yaml")])
    assert r.exit_code == 2 and "block.stl: cannot read the mesh" in r.stderr
    _stl(tmp_path / "block.stl", drop_one=True)
    r = runner.invoke(app, ["plan", "instance1", "--catalogue", str(tmp_path / "cat.yaml")])
    assert r.exit_code == 2 and r.stderr.strip().endswith("block.stl: the mesh is not watertight"), r.stderr
    _stl(tmp_path / "block.stl")
    (tmp_path / "cat.yaml").write_text(MESH_CAT.replace("length: 80", "length: 120"))
    r = runner.invoke(app, ["render", "instance1", "--out", str(tmp_path / "s"), "--catalogue",
                            str(tmp_path / "cat.yaml")])
    assert r.exit_code == 2 and "not the entry's length×width×depth 120×40×30" in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1


def test_the_physics_table_of_the_lab_catalogue(tmp_path):
    pytest.importorskip("mujoco")
    r = runner.invoke(app, ["physics", "table", "--quick", "--trials", "5", "--workers", "1", "--json", "--catalogue", str(LAB)])
    assert r.exit_code == 0, r.output
    pairs = json.loads(r.stdout)["pairs"]
    assert len(pairs) == 6 and {p["upper"] for p in pairs} == {"can_330", "box_50"}
    box_on_box = [p for p in pairs if p["upper"] == p["lower"] == "box_50"]
    assert box_on_box and all(p["rule"] and p["physics"] for p in box_on_box)
