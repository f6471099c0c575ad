"""Hostile input (issue 25, the part that has landed): bounded reads, plug-ins
that cannot break the output, a bad scheduler, one run per results folder."""

import json
import sys
import time

import pytest
from typer.testing import CliRunner

from seeplan.cli import app

runner = CliRunner()


def _one_line_exit_2(r):
    assert r.exit_code == 2 and r.stderr.count("\n") == 1 and r.stderr.startswith("seeplan: "), r.output


def test_a_device_is_never_read_to_the_end():
    for args in (["simulate", "/dev/zero"], ["render", "instance1", "-o", "/tmp/x", "--after", "/dev/zero"]):
        _one_line_exit_2(runner.invoke(app, args))


def test_a_catalogue_at_a_device_is_one_line(tmp_path):
    (tmp_path / "cat.yaml").write_text("name: z\nshapes:\n  b: {length: 50, width: 50, depth: 50, round: false, "
                                       "top: always, body: {mesh: /dev/zero}, color: [1, 2, 3]}\n")
    _one_line_exit_2(runner.invoke(app, ["plan", "instance1", "--catalogue", str(tmp_path / "cat.yaml")]))


def test_a_pcd_whose_header_claims_a_billion_points_is_one_line(tmp_path):
    f = tmp_path / "big.pcd"
    f.write_bytes(b"VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000000000\nHEIGHT 1\n"
                  b"VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1000000000\nDATA binary\n" + bytes(1200))
    r = runner.invoke(app, ["perceive", str(f)])
    _one_line_exit_2(r)
    assert "claims 1000000000 points" in r.stderr


@pytest.fixture
def plugins(tmp_path, monkeypatch):
    (tmp_path / "broken_syntax.py").write_text("def f(:\n")
    (tmp_path / "chatty.py").write_text("print('hello from import')\n"
                                        "def rec(cluster, candidates):\n    print('hello from call')\n"
                                        "    return candidates[0], 0.5\n")
    (tmp_path / "quitter.py").write_text("import sys\ndef rec(cluster, candidates):\n    sys.exit(7)\n")
    (tmp_path / "sleeper.py").write_text("import time\ndef rec(cluster, candidates):\n    time.sleep(3600)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    yield
    for m in ("broken_syntax", "chatty", "quitter", "sleeper"):
        sys.modules.pop(m, None)


def test_plugins_cannot_break_the_output(plugins, tmp_path):
    from seeplan.adapters.plugin import PluginError, load_recognizer

    with pytest.raises(PluginError, match="SyntaxError"):
        load_recognizer("broken_syntax:f")
    scene = tmp_path / "s"
    assert runner.invoke(app, ["render", "instance1", "-o", str(scene)]).exit_code == 0
    r = runner.invoke(app, ["solve", str(scene), "--recognizer", "chatty:rec", "--json"])
    data = json.loads(r.stdout)  # stdout is the JSON alone
    assert r.exit_code == (0 if data["status"] == "solved" else 1), r.output
    assert data["queries"] and "hello from call" in r.stderr
    r = runner.invoke(app, ["solve", str(scene), "--recognizer", "quitter:rec"])
    _one_line_exit_2(r)
    assert "SystemExit" in r.stderr
    r = runner.invoke(app, ["solve", str(scene), "--recognizer", "sleeper:rec", "--timeout", "1", "--json"])
    assert r.exit_code == 1 and r.stderr.count("\n") == 1  # the timeout binds the plug-in too: a timeout, exit 1
    assert json.loads(r.stdout)["status"] == "timeout" and "no answer within the run's --timeout" in r.stderr


@pytest.mark.parametrize("study", [["experiment", "--quick"], ["scale", "--quick"], ["run", "--quick"]])
def test_a_bad_scheduler_is_one_line_and_leaves_no_folder(tmp_path, study):
    for bogus in ("bogus", "foo://bar"):
        out = tmp_path / bogus.replace("/", "_").replace(":", "_")
        _one_line_exit_2(runner.invoke(app, [*study, "--scheduler", bogus, "--out", str(out)]))
        assert not out.exists()


@pytest.mark.parametrize("study", [["experiment", "--quick"], ["scale", "--quick"], ["run", "--quick"]])
def test_a_bad_out_is_refused_before_any_executor_starts(tmp_path, monkeypatch, study):
    import seeplan.cli.study as cli_study

    started = []
    monkeypatch.setattr(cli_study, "_executor", lambda *a: started.append(a))
    (tmp_path / "file").write_text("x")
    _one_line_exit_2(runner.invoke(app, [*study, "--scheduler", "local", "--out", str(tmp_path / "file")]))
    assert started == []  # no LocalCluster left open behind a bad --out


def test_one_run_per_results_folder(tmp_path):
    from seeplan.experiments.config import SettingsError
    from seeplan.experiments.store import folder_lock

    with folder_lock(tmp_path, SettingsError):
        with pytest.raises(SettingsError, match="another run is writing into this folder"):
            with folder_lock(tmp_path, SettingsError):
                pass
    with folder_lock(tmp_path, SettingsError):  # released when the first run ends
        pass


def test_a_key_given_twice_is_one_line(tmp_path):
    inst = tmp_path / "dup.yaml"
    inst.write_text("name: d\nobjects:\n  obj1: {shape: nut_m20, at: loc_0x0, orientation: vert}\n"
                    "  obj1: {shape: nut_m30, at: loc_1x0, orientation: vert}\ngoal: [{at: [obj1, loc_2x0]}]\n"
                    "max_steps: 2\n")
    r = runner.invoke(app, ["plan", str(inst)])
    _one_line_exit_2(r)
    assert "'obj1' is given twice (line 4)" in r.stderr
    cat = tmp_path / "cat.yaml"
    cat.write_text("name: z\nshapes:\n  b: {length: 5, width: 5, depth: 5, round: false, top: always, "
                   "body: {primitive: box}, color: [1, 2, 3]}\n  b: {length: 6, width: 6, depth: 6, round: false, "
                   "top: always, body: {primitive: box}, color: [1, 2, 3]}\n")
    r = runner.invoke(app, ["catalogue", "show", str(cat)])
    _one_line_exit_2(r)
    assert "'b' is given twice" in r.stderr


def test_bound_has_a_timeout():
    r = runner.invoke(app, ["bound", "instance3", "--timeout", "0"])
    assert r.exit_code == 1 and "no bound within 0 s" in r.stderr and r.stderr.count("\n") == 1
    assert runner.invoke(app, ["bound", "instance3", "--timeout", "60"]).exit_code == 0


def test_instances_pddl_cannot_carry_or_with_nothing_to_move(tmp_path):
    odd = tmp_path / "odd.yaml"
    odd.write_text('name: "Ünï cøde\\nname"\nobjects:\n  obj1: {shape: nut_m20, at: loc_0x0, orientation: vert}\n'
                   "goal: [{at: [obj1, loc_2x0]}]\nmax_steps: 2\n")
    r = runner.invoke(app, ["export", str(odd), "--out", str(tmp_path / "p")])
    assert r.exit_code == 0, r.output
    problem = (tmp_path / "p" / "problem.pddl").read_text()
    assert "(define (problem i--n--c-de-name)" in problem and problem.isascii() is False  # the comment keeps the name
    assert all(line.startswith(";;") or line.isascii() for line in problem.splitlines())
    empty = tmp_path / "empty.yaml"
    empty.write_text("name: e\nobjects: {}\ngoal: []\nmax_steps: 2\n")
    r = runner.invoke(app, ["export", str(empty), "--out", str(tmp_path / "q")])
    _one_line_exit_2(r)
    assert "objects" in r.stderr


def test_simulate_checks_the_plan_file_it_is_given(tmp_path):
    pytest.importorskip("mujoco")
    r = runner.invoke(app, ["plan", "instance1", "--json"])
    good = json.loads(r.stdout)
    cases = [
        ({**good, "plans": [{**good["plans"][0], "length": 7}]}, [], "length: 7, but the plan has 2 steps"),
        ({**good, "plans": [{**good["plans"][0], "steps": [{**good["plans"][0]["steps"][0], "t": 5},
                                                           good["plans"][0]["steps"][1]]}]}, [], "steps.0.t: 5"),
        ({**good, "instance": str(tmp_path / "elsewhere.yaml")}, [], "never followed"),
        (good, ["--instance", "instance2"], "the plan is for instance1, not instance2"),
    ]
    for k, (content, args, needle) in enumerate(cases):
        f = tmp_path / f"p{k}.json"
        f.write_text(json.dumps(content))
        r = runner.invoke(app, ["simulate", str(f), *args])
        _one_line_exit_2(r)
        assert needle in r.stderr, (k, r.stderr)


def test_a_failed_solve_leaves_no_empty_out(tmp_path):
    (tmp_path / "scene").mkdir()
    out = tmp_path / "out"
    _one_line_exit_2(runner.invoke(app, ["solve", str(tmp_path / "scene"), "--out", str(out)]))
    assert not out.exists()


def test_version():
    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0 and r.stdout.startswith("seeplan ") and r.stdout.count("\n") == 1


@pytest.mark.parametrize("args", [
    ["instances", "--json"], ["models", "info", "--json"], ["catalogue", "show", "--json"],
    ["export", "instance1", "--out", "PDDL", "--json"],
])
def test_reporting_commands_print_one_json_object(args, tmp_path):
    r = runner.invoke(app, [str(tmp_path / "pddl") if a == "PDDL" else a for a in args])
    assert r.exit_code == 0, r.output
    assert isinstance(json.loads(r.stdout), dict)


def test_rejected_is_refused_where_nothing_is_rejected():
    for strategy in ("pre", "int"):
        r = runner.invoke(app, ["plan", "instance1", "--strategy", strategy, "--rejected", "3"])
        _one_line_exit_2(r)
        assert "--rejected applies to filt, repl and none" in r.stderr


def test_a_device_as_a_frame_is_not_called_missing():
    r = runner.invoke(app, ["perceive", "/dev/zero"])
    _one_line_exit_2(r)
    assert "not a regular file" in r.stderr


def test_a_settings_conflict_names_the_setting_that_differs(tmp_path):
    from seeplan.experiments.store import claim_folder

    claim_folder(tmp_path, {"timeout": 2, "runs": 1}, ("timeout", "runs"), ValueError)
    with pytest.raises(ValueError, match=r"timeout 2, not 5; use another --out") as e:
        claim_folder(tmp_path, {"timeout": 5, "runs": 1}, ("timeout", "runs"), ValueError)
    assert "runs" not in str(e.value)


def test_an_abandoned_plugin_never_puts_back_a_stale_stdout(tmp_path, monkeypatch):
    """A recognizer cut off by its timeout returns later, while another command runs: it must not
    put back the stdout of the command that abandoned it (a closed stream by then)."""
    (tmp_path / "lateplug.py").write_text(
        "import threading, time\nrelease = threading.Event()\n"
        "def late(cluster, candidates):\n    release.wait(30)\n    return (candidates[0], 1.0)\n"
        "def trigger(cluster, candidates):\n    release.set()\n    return ('bolt_m20_100', 1.0)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    from seeplan.scenes.scene import render_to_folder
    from seeplan.world.loader import load_instance

    render_to_folder(load_instance("instance1"), tmp_path / "scene", seed=0)
    r = runner.invoke(app, ["solve", str(tmp_path / "scene"), "--recognizer", "lateplug:late", "--timeout", "0.5"])
    assert r.exit_code == 1 and r.stderr.startswith("timeout: ")  # the run's timeout: exit 1
    r = runner.invoke(app, ["solve", str(tmp_path / "scene"), "--recognizer", "lateplug:trigger", "--json"])
    time.sleep(0.5)  # the late plug-in returns, while this process goes on
    r = runner.invoke(app, ["instances", "--json"])
    assert r.exit_code == 0 and json.loads(r.stdout)["instances"], r.output  # stdout is still a live stream


HUGE = """name: huge
grid: {rows: 50, cols: 50}
objects:
""" + "".join(f"  obj{i}: {{shape: nut_m30, at: loc_{i}x1, orientation: vert}}\n" for i in range(1, 41)) + """\
  sco1: {shape: bolt_m20_100, at: loc_0x0, orientation: vert}
goal:
  - below: [loc_49x49, obj1]
""" + "".join(f"  - below: [obj{i}, obj{i + 1}]\n" for i in range(1, 12)) + "max_steps: 20\n"


def _seeplan(*args):
    import subprocess
    from pathlib import Path

    return subprocess.Popen([str(Path(sys.executable).parent / "seeplan"), *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def test_ctrl_c_and_timeout_bind_while_clingo_grounds(tmp_path):
    """A 50x50 grid, 41 objects, a tower of 12: clingo grounds each step for seconds in one C call.  Ctrl-C ends it (the target is
    2 s: the guard's grace is 1.5 s) with exit 130 and one line; --timeout T (target T + 5 s:
    the grace is 3 s), exit 1, one JSON object.  The bounds asserted leave room for a loaded
    machine; without the guard both run for minutes."""
    import signal

    (tmp_path / "huge.yaml").write_text(HUGE)
    proc = _seeplan("plan", str(tmp_path / "huge.yaml"))
    time.sleep(2.5)  # past the start-up (about 0.7 s), inside grounding
    assert proc.poll() is None
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert time.monotonic() - sent < 6 and proc.returncode == 130
    assert err == "seeplan: interrupted\n"

    start = time.monotonic()
    proc = _seeplan("plan", str(tmp_path / "huge.yaml"), "--timeout", "1", "--json")
    out, err = proc.communicate(timeout=60)
    assert time.monotonic() - start < 1 + 12 and proc.returncode == 1
    assert json.loads(out)["status"] == "timeout" and err.count("\n") == 1


def test_ctrl_c_at_any_moment_of_start_up_is_one_line_and_exit_130(tmp_path):
    """The script installs its handler before typer, clingo or Open3D load (about 10 ms after
    the interpreter starts), so even 0.1 s after start, on a loaded machine, Ctrl-C is one line."""
    import signal

    (tmp_path / "huge.yaml").write_text(HUGE)
    for delay in (0.1, 0.25, 0.5):
        proc = _seeplan("plan", str(tmp_path / "huge.yaml"))
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
        assert (proc.returncode, err) == (130, "seeplan: interrupted\n"), delay


def test_ctrl_c_that_python_swallows_in_a_weakref_callback_is_sent_again():
    """Start-up's imports run importlib's module-lock callbacks (weakref callbacks), where Python
    swallows an exception: a Ctrl-C handled there once left the process running (a CI hang).  The
    guard sends it again, so the process still ends with one line and exit 130."""
    import subprocess
    import sys

    code = ("import os, signal, time, weakref\nfrom seeplan.cli.guard import install_interrupt\ninstall_interrupt()\n"
            "class A: pass\n"
            "def cb(ref):\n    os.kill(os.getpid(), signal.SIGINT)\n    x = 1\n    x += 1\n"  # handled in here
            "a = A()\nr = weakref.ref(a, cb)\ndel a\nprint('went on', flush=True)\ntime.sleep(60)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out, err = proc.communicate(timeout=30)
    assert (proc.returncode, err) == (130, "seeplan: interrupted\n")


def test_ctrl_c_in_python_lets_every_finally_block_run_to_its_end(tmp_path):
    """Outside one long C call the guard never hard-exits: a cleanup that takes twice the
    grace (a peer's join, a scratch folder) runs to its end, and the exit is 130."""
    import signal
    import subprocess
    import sys

    from seeplan.cli.guard import INTERRUPT_GRACE_S

    done = tmp_path / "cleaned"
    code = ("import sys, time\nfrom seeplan.cli.guard import install_interrupt\ninstall_interrupt()\n"
            "try:\n    print('ready', flush=True)\n    time.sleep(60)\n"  # ready inside the try: no race
            f"finally:\n    time.sleep({2 * INTERRUPT_GRACE_S})\n"
            f"    open({str(done)!r}, 'w').write('yes')\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stdout.readline() == "ready\n"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and err == "seeplan: interrupted\n"
    assert done.read_text() == "yes"


def test_ctrl_c_inside_a_clingo_callback_is_still_one_line_and_exit_130():
    """clingo re-raises a callback's exception as ``type(e)(e)`` (seen in CI: Ctrl-C while the
    encodings were parsed ended with '130' and exit 1), and an object the interrupt cut short
    may fail in its ``__del__`` (clingo's AST did): neither shows."""
    import subprocess

    code = ("import os, signal\nfrom clingo.ast import parse_string\nfrom seeplan.cli.guard import install_interrupt\n"
            "install_interrupt()\nclass Half:\n    def __del__(self):\n        self.never_set\n"
            "def cb(stm):\n    global half\n    half = Half()\n    os.kill(os.getpid(), signal.SIGINT)\n"
            "    sum(range(10))\n"
            "parse_string('a. b.', cb)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert (r.returncode, r.stderr) == (130, "seeplan: interrupted\n")


@pytest.mark.parametrize("args", [["--help"], ["plan", "instance1"], ["plan", "instance1", "--json"]])
def test_help_and_plan_never_load_open3d_mujoco_or_the_peers(args):
    import subprocess

    code = ("import sys\nfrom seeplan.cli import app\nsys.argv = ['seeplan', *sys.argv[1:]]\n"
            "try:\n    app()\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('open3d', 'mujoco', 'unified_planning', 'matplotlib', 'dask') if m in sys.modules),"
            " file=sys.stderr)")
    r = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=60)
    assert r.stderr.strip().splitlines()[-1] == "[]", r.stderr


def test_sizes_below_a_millimetre_are_refused(tmp_path):
    (tmp_path / "tiny.yaml").write_text("name: tiny\nshapes:\n  b: {length: 1e-9, width: 50, depth: 50, round: false, "
                                        "top: always, body: {primitive: box}, color: [1, 2, 3]}\n")
    for args in (["catalogue", "show", str(tmp_path / "tiny.yaml")],
                 ["plan", "instance1", "--catalogue", str(tmp_path / "tiny.yaml")]):
        r = runner.invoke(app, args)
        _one_line_exit_2(r)
        assert "greater than or equal to 1" in r.stderr


def test_the_watertight_check_is_linear_and_meshes_are_bounded(tmp_path, monkeypatch):
    import numpy as np
    import open3d as o3d

    from seeplan.scenes import meshes

    sphere = o3d.geometry.TriangleMesh.create_sphere(radius=10, resolution=12)
    tri = np.asarray(sphere.triangles)
    assert meshes.closed(tri) and not meshes.closed(tri[:-1])  # one hole
    path = tmp_path / "sphere.stl"
    sphere.compute_vertex_normals()
    o3d.io.write_triangle_mesh(str(path), sphere)
    monkeypatch.setattr(meshes, "MAX_TRIANGLES", len(tri) - 1)  # the limit's path, without a 500 000-triangle file
    with pytest.raises(meshes.MeshError, match=f"{len(tri)} triangles, more than the {len(tri) - 1}"):
        meshes.read_mesh(str(path), (20, 20, 20))


def _write(tmp_path, name, text):
    (tmp_path / name).write_text(text)
    return str(tmp_path / name)


_BOX = "round: false, top: always, body: {primitive: box}, color: [1, 2, 3]"
# One row per class of the issue (1-9), each a cheap in-process input: (class, argv builder, words in the line).
# The slow members of each class have their own tests above (the 50x50 grounding, plug-ins, Ctrl-C).
CLASSES = [
    ("1 a timeout that binds", lambda t: ["bound", "instance3", "--timeout", "0"], "no bound within"),
    ("2 an unbounded read", lambda t: ["simulate", "/dev/zero"], "not a file this tool reads"),
    ("2 a device as a frame", lambda t: ["perceive", "/dev/zero"], "not a regular file"),
    ("3 a bad scheduler", lambda t: ["scale", "--quick", "--scheduler", "foo://bar", "--out", str(t / "s")], "scheduler"),
    ("3 sizes MuJoCo cannot simulate", lambda t: ["catalogue", "show", _write(
        t, "c.yaml", f"name: z\nshapes:\n  b: {{length: 1e-9, width: 5, depth: 5, {_BOX}}}\n")], "greater than or equal to 1"),
    ("4 a plug-in that cannot be imported", lambda t: ["solve", "/nonexistent-scene", "--recognizer", "no_such.mod:f"],
     ""),
    ("5 a name given twice", lambda t: ["catalogue", "show", _write(
        t, "d.yaml", f"name: z\nshapes:\n  b: {{length: 5, width: 5, depth: 5, {_BOX}}}\n"
                     f"  b: {{length: 6, width: 6, depth: 6, {_BOX}}}\n")], "given twice"),
    ("5 an instance with nothing to move", lambda t: ["export", _write(
        t, "e.yaml", "name: e\nobjects: {}\ngoal: []\nmax_steps: 2\n"), "--out", str(t / "p")], "objects"),
    ("7 an option that does nothing", lambda t: ["plan", "instance1", "--rejected", "3"], "--rejected applies"),
    ("5 a plan file that is not there", lambda t: ["render", "instance1", "-o", str(t / "r"), "--after",
                                                    "/nonexistent.json"], "nonexistent.json"),
]


@pytest.mark.parametrize("label,argv,says", CLASSES, ids=[c[0] for c in CLASSES])
def test_every_class_is_one_line(label, argv, says, tmp_path):
    r = runner.invoke(app, argv(tmp_path))
    assert r.exit_code in (1, 2) and r.stderr.count("\n") == 1 and r.stderr.startswith("seeplan: "), r.output
    assert says in r.stderr, r.stderr
    assert "Traceback" not in r.output


@pytest.mark.parametrize("folder", ["/etc/passwd/x", "/proc/seeplan-cache"])
def test_models_build_on_an_unwritable_cache_folder_is_one_line_exit_2(folder):
    r = runner.invoke(app, ["models", "build"], env={"SEEPLAN_CACHE_DIR": folder})
    _one_line_exit_2(r)
    assert f"the cache folder {folder} is not writable" in r.stderr
