"""Hostile input, round four: one cheap member per cause, a table per class.  Each gives exit 2
and one line (or the documented exit 1, or the right result), and leaves no output behind."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from seeplan.cli import app

runner = CliRunner()
DEEP = "[" * 1000 + "]" * 1000
NOT = "name: n\nobjects:\n  not: {shape: nut_m30, at: loc_0x1, orientation: vert}\ngoal:\n  - below: [loc_2x1, not]\nmax_steps: 3\n"
PICK = ("name: p\nobjects:\n  pick: {shape: nut_m30, at: loc_0x1, orientation: vert}\n"
        "  loc: {shape: bolt_m20_100, at: loc_0x0, orientation: vert}\ngoal:\n  - below: [loc_2x1, pick]\nmax_steps: 3\n")
UNKNOWN = "name: u\nobjects:\n  obj1: {shape: unknown, at: loc_0x1, orientation: vert}\ngoal:\n  - below: [loc_2x1, obj1]\nmax_steps: 3\n"
TETRA = "solid t\n" + "".join(
    f"facet normal 0 0 0\nouter loop\n{''.join(f'vertex {v}' + chr(10) for v in face)}endloop\nendfacet\n"
    for face in (("0 0 0", "50 0 0", "0 50 0"), ("0 0 0", "0 50 0", "0 0 nan"), ("0 0 0", "0 0 50", "50 0 0"),
                 ("50 0 0", "0 0 50", "0 50 0"))) + "endsolid t\n"


def _mesh_catalogue(t: Path, mesh: str) -> str:
    (t / "cat.yaml").write_text(f"name: m\nshapes:\n  b: {{length: 50, width: 50, depth: 50, round: false, "
                                f"top: always, body: {{mesh: {mesh}}}, color: [1, 2, 3]}}\n")
    return str(t / "cat.yaml")


def _files(t: Path) -> dict[str, str]:
    """The hostile files of the table, written into ``t``; their paths by name."""
    (t / "deep.json").write_text(DEEP)
    (t / "not.yaml").write_text(NOT)
    (t / "pick.yaml").write_text(PICK)
    (t / "unknown.yaml").write_text(UNKNOWN)
    (t / "nan.stl").write_text(TETRA)
    (t / "huge.stl").write_bytes(b"\0" * 80 + (9_000_000).to_bytes(4, "little") + b"\0" * 200)
    steps = [("obj3", "sco1"), ("obj1", "obj3"), ("obj2", "obj1")]  # instance 3's shortest plan
    plan = {"instance": "instance3", "plans": [{"length": 3, "steps": [
        {"t": k, "object": o, "to": to, "orientation": "vert"} for k, (o, to) in enumerate(steps)]}]}
    (t / "stab.json").write_text(json.dumps({**plan, "stability": "physics"}))
    listed = json.loads(json.dumps(plan))
    listed["plans"][0]["steps"][0]["object"] = ["obj3"]
    (t / "listed.json").write_text(json.dumps(listed))
    os.mkfifo(t / "fifo.json")
    from seeplan.world.reach import PACKAGED

    shipped = (Path(__file__).resolve().parents[1] / "src/seeplan/world/relations" / PACKAGED).read_text()
    (t / "reach-cut.json").write_text(shipped[: len(shipped) // 2])
    (t / "reach-other.json").write_text(shipped.replace('"content_hash": "', '"content_hash": "0', 1))
    (t / "reach-v1.json").write_text(shipped.replace('"format": 3', '"format": 1', 1))
    return {p.name: str(p) for p in t.iterdir()}


TRACEBACKS_AND_HANGS = [  # (what, args with {file} names, a word the line must hold)
    ("1 deep JSON relation", ["plan", "instance1", "--stability", "{deep.json}"], "deep"),
    ("1 deep JSON instance", ["plan", "{deep.json}"], "deep"),
    ("1 deep plan file", ["simulate", "{deep.json}"], "deep"),
    ("1 deep catalogue", ["catalogue", "show", "{deep.json}"], "YAML"),
    ("2 an object named not", ["plan", "{not.yaml}"], "not"),
    ("3 a NaN vertex", ["catalogue", "show", "CAT:nan.stl"], "finite"),
    ("4 a plan file's stability a string", ["simulate", "{stab.json}"], "stability"),
    ("4 a step's object a list", ["simulate", "{listed.json}"], "not a name"),
    ("6 a 1x1 grid", ["scale", "--grids", "1x1", "--objects", "1", "--out", "{out}"], "2 cells"),
    ("7 render with an unknown shape", ["render", "{unknown.yaml}", "--out", "{out}"], "unknown"),
    ("9 a range to 10^9 objects", ["scale", "--objects", "4..1000000000", "--out", "{out}"], "1..60"),
    ("10 10^20 episodes", ["run", "--episodes", "99999999999999999999", "--out", "{out}"], "episodes"),
    ("11 a 9 M-triangle STL", ["catalogue", "show", "CAT:huge.stl"], "9000000 triangles"),
    ("14 a FIFO as --stability", ["plan", "instance1", "--stability", "{fifo.json}"], "pipe"),
    ("19 a run that fails before its first result", ["run", "instance1", "--recognizer", "nosuch:f", "--out",
                                                       "{out}"], "nosuch"),
    ("21 no fault level", ["run", "--episodes", "1", "--fault-levels", ";;", "--out", "{out}"], "at least one"),
    ("23 an episode option with the study", ["run", "--quick", "--faults", "knock=1", "--out", "{out}"], "--faults"),
    ("24 an empty --objects", ["scale", "--objects", "", "--out", "{out}"], "--objects"),
    ("24 an empty --scheduler", ["scale", "--quick", "--scheduler", "", "--out", "{out}"], "--scheduler"),
    ("24 an empty --relations", ["run", "--quick", "--relations", "", "--out", "{out}"], "--relations"),
    ("25 names PDDL defines, with fd", ["plan", "{pick.yaml}", "--planner", "fd"], "PDDL"),
    ("25 names PDDL defines, exported", ["export", "{pick.yaml}", "--out", "{out}"], "PDDL"),
    ("27 --camera with a scene folder", ["solve", "{scene}", "--camera", "/dev/zero"], "--camera"),
    ("28 a truncated reach.json", ["plan", "instance1", "--reach", "{reach-cut.json}"], "truncated"),
    ("28 a reach.json of another catalogue", ["run", "instance1", "--reach", "{reach-other.json}"], "catalogue"),
    ("28 /dev/zero as --reach", ["bound", "instance1", "--reach", "/dev/zero"], "larger than"),
    ("28 a reach.json of format 1 (before the diagonal approach)", ["plan", "instance1", "--planner", "fd",
                                                                     "--reach", "{reach-v1.json}"], "format 1"),
]


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    t = tmp_path_factory.mktemp("hostile4")
    files = _files(t)
    from seeplan.scenes.scene import render_to_folder
    from seeplan.world.loader import load_instance

    render_to_folder(load_instance("instance1"), t / "scene", seed=0)
    files["scene"] = str(t / "scene")
    return t, files


@pytest.mark.parametrize("what, args, says", TRACEBACKS_AND_HANGS, ids=[c[0] for c in TRACEBACKS_AND_HANGS])
def test_each_cause_is_one_line_exit_2_and_leaves_nothing(hostile, what, args, says):
    t, files = hostile
    out = t / f"out-{abs(hash(what))}" / "a" / "b"
    words = []
    for a in args:
        if a.startswith("CAT:"):
            words.append(_mesh_catalogue(t, files[a[4:]]))
        else:
            for name, path in {**files, "out": str(out)}.items():
                a = a.replace("{" + name + "}", path)
            words.append(a)
    r = runner.invoke(app, words)
    assert r.exit_code == 2, (what, r.output)
    assert r.stderr.startswith("seeplan: ") and r.stderr.count("\n") == 1, (what, r.stderr)
    assert says in r.stderr, (what, r.stderr)
    assert not out.parent.parent.exists(), what  # no folder made for a run that never wrote


def test_the_fd_peer_never_runs_a_problem_pddl_cannot_name(hostile):
    from seeplan.world.loader import load_instance

    _, files = hostile
    from seeplan.planning.pddl import NameClash, export

    with pytest.raises(NameClash, match="loc"):
        export(load_instance(files["pick.yaml"]).problem)


@pytest.mark.parametrize("kw, error", [
    ({"plans": 1.5}, TypeError), ({"plans": 0}, ValueError), ({"plans": -1}, ValueError),
    ({"timeout": math.nan}, ValueError), ({"max_steps": 1000}, ValueError), ({"seed": -1}, ValueError),
    ({"seed": 2**40}, ValueError), ({"catalogue": "x"}, TypeError),
])
def test_the_api_names_the_wrong_argument(kw, error):
    import seeplan

    name = next(iter(kw))
    with pytest.raises(error, match=name):
        seeplan.plan("instance1", **kw)


def test_the_api_run_refuses_unknown_shapes_and_bad_numbers(hostile):
    import seeplan

    _, files = hostile
    with pytest.raises(ValueError, match="unknown"):
        seeplan.run(files["unknown.yaml"])
    with pytest.raises(ValueError, match="seed"):
        seeplan.run("instance1", seed=-1)


def test_lists_run_each_item_once():
    from seeplan.cli.scale import _ints
    from seeplan.experiments.config import parse_list, parse_targets

    assert parse_list("instance1,instance1, instance2", "instances") == ("instance1", "instance2")
    assert parse_targets("1,1,01") == (1,) and _ints("3,3") == (3,)


def test_relation_files_refuse_impossible_displacements_and_accept_a_bom(tmp_path):
    from seeplan.world.catalogue import packaged_catalogue
    from seeplan.world.stability import RelationError, load_relation, packaged_relation_text

    data = json.loads(packaged_relation_text())
    (tmp_path / "bom.json").write_bytes(b"\xef\xbb\xbf" + json.dumps(data).encode())
    assert load_relation(tmp_path / "bom.json", packaged_catalogue()).name == "bom.json"
    for bad in (math.nan, math.inf, -1.0):
        data["pairs"][0]["max_displacement_mm"] = bad
        (tmp_path / "bad.json").write_text(json.dumps(data))
        with pytest.raises(RelationError, match="max_displacement_mm"):
            load_relation(tmp_path / "bad.json", packaged_catalogue())


def test_plugins_that_break_the_rules_are_one_line(hostile, tmp_path, monkeypatch):
    t, files = hostile
    (tmp_path / "rude4.py").write_text(
        "import numpy as np\nclass Boom(BaseException):\n    pass\n"
        "def base(c, k):\n    raise Boom('boom')\n"
        "def array(c, k):\n    return np.array([k[0], 0.5])\n"
        "class Odd:\n    def __eq__(self, other):\n        raise RuntimeError('no')\n    __hash__ = None\n"
        "def odd(c, k):\n    return Odd(), 0.5\n"
        "def hang(c, k):\n    import time\n    time.sleep(60)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    for f, says in (("base", "Boom"), ("array", "ndarray"), ("odd", "not (shape name"), ("hang", "--recognizer-timeout")):
        r = runner.invoke(app, ["solve", files["scene"], "--recognizer", f"rude4:{f}", "--recognizer-timeout", "0.3"])
        assert r.exit_code == 2 and r.stderr.count("\n") == 1 and says in r.stderr, (f, r.output)


def test_bound_under_json_prints_its_timeout():
    r = runner.invoke(app, ["bound", "instance3", "--timeout", "0", "--json"])
    assert r.exit_code == 1 and json.loads(r.stdout)["status"] == "timeout"


def test_under_json_stdout_is_the_json_whatever_a_plugin_writes(hostile, tmp_path):
    """In the seeplan process itself: fd 1 and sys.stdout point at stderr, so writes at import,
    os.write(1, …), sys.__stdout__, a thread printing after the call returned, and a closed fd 1
    never reach the JSON."""
    _, files = hostile
    (tmp_path / "loud4.py").write_text(
        "import os, sys, threading, time\nprint('import-time print')\n"
        "def rec(c, k):\n    os.write(1, b'os.write\\n')\n    print('dunder', file=sys.__stdout__)\n"
        "    threading.Thread(target=lambda: (time.sleep(0.2), print('late thread'))).start()\n"
        "    return k[0], 0.5\n"
        "def closer(c, k):\n    os.close(1)\n    return k[0], 0.5\n")
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    for f in ("rec", "closer"):
        r = subprocess.run([str(Path(sys.executable).parent / "seeplan"), "solve", files["scene"], "--recognizer",
                            f"loud4:{f}", "--json"], capture_output=True, text=True, env=env, timeout=120)
        assert json.loads(r.stdout)["status"] == "solved", (f, r.stdout[-300:], r.stderr[-300:])  # nothing else
        assert r.returncode == 0
        if f == "rec":
            assert "os.write" in r.stderr and "dunder" in r.stderr and "import-time print" in r.stderr


def test_ctrl_c_to_the_process_group_of_a_study_is_one_line_and_no_worker_traceback(tmp_path):
    """The workers leave a group Ctrl-C to the study, which ends them and says one line (item 8)."""
    import signal
    import time

    out = tmp_path / "exp"
    proc = subprocess.Popen([str(Path(sys.executable).parent / "seeplan"), "experiment", "--perception", "oracle",
                             "--instances", "instance3", "--strategies", "filt", "--targets", "1", "--runs", "8",
                             "--workers", "2", "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not ((out / "runs.jsonl").exists() and (out / "runs.jsonl").read_text()):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "seeplan: interrupted" in err, err[-500:]
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err[-500:]
