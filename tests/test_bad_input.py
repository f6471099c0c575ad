"""Bad input everywhere: exit 2, no traceback, one line naming the file or option (or the parser's usage error)."""

import json
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from seeplan.cli import app
from seeplan.scenes.scene import render_to_folder
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.loader import load_instance

runner = CliRunner()


def assert_clean_error(r, needle: str | None = None):
    out = r.stdout + r.stderr
    assert r.exit_code == 2, out
    assert "Traceback" not in out
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    lines = r.stderr.strip().splitlines()
    usage = "Usage:" in r.stderr
    assert usage or (len(lines) == 1 and lines[0].startswith("seeplan: ")), r.stderr
    if needle is not None:
        assert needle in r.stderr, r.stderr


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    root = tmp_path_factory.mktemp("bad")
    scene = root / "scene"
    render_to_folder(load_instance("instance1"), scene, seed=4)
    f = {"root": root, "scene": scene, "binary": root / "binary.yaml", "afile": root / "afile.txt",
         "plan2": root / "plan2.json"}
    f["binary"].write_bytes(bytes(range(256)) * 4)
    f["afile"].write_text("x")
    f["plan2"].write_text(runner.invoke(app, ["plan", "instance2", "--json"]).stdout)
    for name, change in {"negfx": {"fx": -525.0}, "zeroscale": {"depth_scale": 0},
                         "pp": {"cx": 5000.0}, "notrigid": {"table_from_camera": [[2, 0, 0, 0], [0, 1, 0, 0],
                                                                                  [0, 0, 1, 0], [0, 0, 0, 1]]}}.items():
        d = root / name
        shutil.copytree(scene, d)
        cam = json.loads((d / "camera.json").read_text())
        cam.update(change)
        (d / "camera.json").write_text(json.dumps(cam))
        f[name] = d
    return f


def _args(template, f):
    return [str(f[a[1:]]) if a.startswith("@") else str(f["scene"] / a[6:]) if a.startswith("scene/") else a
            for a in template]


TABLE = [
    # plan
    (["plan", "nosuch"], "nosuch"),
    (["plan", "@binary"], "binary.yaml"),
    (["plan", "instance1", "--timeout", "inf"], None),
    (["plan", "instance1", "--timeout", "1e10"], None),
    (["plan", "instance1", "--query-latency", "inf"], None),
    (["plan", "instance1", "--plans", "0"], None),
    (["plan", "instance1", "--seed", "-1"], None),
    (["plan", "instance1", "--max-steps", "99"], None),
    (["plan", "instance1", "--prior", "extents"], "scene"),
    (["plan", "@scene", "--task", "scene/color.png"], "color.png"),
    (["plan", "@scene", "--strategy", "int", "--query-latency", "1"], "--query-latency"),
    # bound
    (["bound", "nosuch"], "nosuch"),
    (["bound", "@binary"], "binary.yaml"),
    (["bound", "instance1", "--prior", "extents"], None),
    # render
    (["render", "instance1", "-o", "@afile"], "afile.txt"),
    (["render", "instance1", "-o", "@root", "--after", "@binary"], "binary.yaml"),
    (["render", "instance1", "-o", "@root", "--after", "@plan2"], "instance2"),
    (["render", "instance1", "-o", "@root", "--seed", "-1"], None),
    # perceive
    (["perceive", "@scene", "--task", "scene/color.png"], "color.png"),
    (["perceive", "@scene", "--image", "@root"], "--image"),
    (["perceive", "@scene", "--image", "@afile"], "--image"),
    (["perceive", "@scene", "--rerun", "@afile"], "--rerun"),
    (["perceive", "@binary"], "binary.yaml"),
    (["perceive", "@negfx"], "fx"),
    (["perceive", "@zeroscale"], "depth_scale"),
    (["perceive", "@pp"], "principal point"),
    (["perceive", "@notrigid"], "table_from_camera"),
    (["perceive", "@scene", "--topic", "/x"], "bags"),
    (["perceive", "nosuch.pcd"], "nosuch.pcd"),
    # recognize
    (["recognize", "@scene", "--task", "scene/color.png"], "color.png"),
    (["recognize", "@scene", "--object", "nosuch"], "nosuch"),
    # solve
    (["solve", "@scene", "--task", "scene/color.png"], "color.png"),
    (["solve", "@scene", "--out", "@afile"], "afile.txt"),
    (["solve", "@scene", "--rerun", "@root"], "--rerun"),
    (["solve", "@scene", "--timeout", "inf"], None),
    (["solve", "@negfx"], "fx"),
    # simulate
    (["simulate", "@binary"], "binary.yaml"),
    (["simulate", "@afile"], "afile.txt"),
    # experiment
    (["experiment", "--strategies", "", "--out", "@root"], "--strategies"),
    (["experiment", "--targets", "", "--out", "@root"], "--targets"),
    (["experiment", "--instances", "", "--out", "@root"], "--instances"),
    (["experiment", "--out", "@afile"], "afile.txt"),
    (["experiment", "--timeout", "1e10", "--out", "@root"], "--timeout"),
    (["experiment", "--timeout", "inf", "--out", "@root"], "--timeout"),
    (["experiment", "--query-latency", "inf", "--perception", "oracle", "--out", "@root"], None),
    (["experiment", "--runs", "0", "--out", "@root"], "--runs"),
    (["scale", "--tasks", "tower", "--out", "@root"], "--tasks"),
    (["scale", "--tasks", "", "--out", "@root"], "--tasks"),
    # anytime
    (["plan", "instance1", "--anytime", "--plans", "3"], "--anytime"),
    (["run", "instance1", "--anytime", "--strategy", "filt"], "--anytime"),
    # physics
    (["physics", "table", "--out", "@afile"], "afile.txt"),
    # models, demo
    (["models", "nosuch"], None),
    (["demo", "--out", "@afile"], None),
]


@pytest.mark.parametrize("template, needle", TABLE, ids=[" ".join(t[:3]) for t, _ in TABLE])
def test_bad_input_table(files, template, needle):
    assert_clean_error(runner.invoke(app, _args(template, files)), needle)


ENTRY_POINTS = {
    "instance": lambda p, f: ["plan", str(p)],
    "task": lambda p, f: ["perceive", str(f["scene"]), "--task", str(p)],
    "plan": lambda p, f: ["simulate", str(p)],
    "after": lambda p, f: ["render", "instance1", "-o", str(f["root"] / "out"), "--after", str(p)],
}
SUFFIX = {"instance": ".yaml", "task": ".yaml", "plan": ".json", "after": ".json"}

json_values = st.recursive(st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(),
                           lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=8), c, max_size=4),
                           max_leaves=12)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(st.sampled_from(sorted(ENTRY_POINTS)), st.one_of(st.binary(max_size=300),
                                                        json_values.map(lambda v: json.dumps(v).encode())))
def test_random_files_to_every_reader(files, kind, content):
    p = files["root"] / f"random{SUFFIX[kind]}"
    p.write_bytes(content)
    assume(not _valid(kind, p))  # e.g. `{}` is a legitimate task file that names no object
    assert_clean_error(runner.invoke(app, ENTRY_POINTS[kind](p, files)))


def _valid(kind: str, p: Path) -> bool:
    from seeplan.perception.associate import load_task
    from seeplan.world.loader import InstanceError, load_instance

    loaders = {"task": load_task, "instance": load_instance}
    if kind not in loaders:
        return False  # plan files are checked by the commands themselves
    try:
        loaders[kind](p)
    except (InstanceError, ValueError):
        return False
    return True


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(st.sampled_from([".pcd", ".ply", ".bag", "camera"]),
       st.one_of(st.binary(max_size=400), json_values.map(lambda v: json.dumps(v).encode())))
def test_random_clouds_cameras_and_bags(files, kind, content):
    if kind == "camera":
        d = files["root"] / "randcam"
        if not d.exists():
            shutil.copytree(files["scene"], d)
        (d / "camera.json").write_bytes(content)
        target = d
    else:
        target = files["root"] / f"random{kind}"
        target.write_bytes(content)
    assert_clean_error(runner.invoke(app, ["perceive", str(target), "--json"]))


def test_stdout_stays_json_on_a_corrupt_cloud(files):
    p = files["root"] / "corrupt.pcd"
    p.write_bytes(b"VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\n"
                  b"POINTS 10\nDATA binary\n\x00\x01")
    r = runner.invoke(app, ["perceive", str(p), "--json"])
    assert r.exit_code == 2 and r.stdout == ""


def test_the_wrong_instance_for_a_plan_is_refused(files):
    r = runner.invoke(app, ["render", "instance1", "-o", str(files["root"] / "w"), "--after", str(files["plan2"])])
    assert_clean_error(r, "the plan is for instance2")
    assert not (files["root"] / "w" / "color.png").exists()


def test_a_corrupt_model_database_is_rebuilt_not_crashed_on(tmp_path, monkeypatch):
    import numpy as np

    from seeplan.perception import models

    db = models.get(packaged_catalogue())
    path = tmp_path / "models.npz"
    models.save(db, path)
    z = dict(np.load(path, allow_pickle=False))
    z["npoints"] = z["npoints"][:-1]  # the right key, arrays that do not fit together
    np.savez(path, **z)
    assert models.load(path, packaged_catalogue()) is None


def test_a_failed_render_leaves_nothing_half_written(tmp_path, monkeypatch):
    from seeplan.scenes import scene as scene_module

    def full_disk(out, *a, **k):
        (out / "color.png").write_bytes(b"partial")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(scene_module, "write_scene", full_disk)
    out = tmp_path / "scene"
    r = runner.invoke(app, ["render", "instance1", "-o", str(out)])
    assert_clean_error(r, "No space left on device")
    assert not out.exists() or not any(out.iterdir())
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".scene.tmp")]
