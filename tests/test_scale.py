"""The scale study: --quick writes its four outputs; a killed study resumes."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from typer.testing import CliRunner

from conftest import needs
from seeplan.cli import app
from seeplan.experiments.scale_report import COLUMNS
from seeplan.planning.validate import validate_plan
from seeplan.world.grid import Grid
from seeplan.world.random_instances import scale_instance

runner = CliRunner()


def test_scale_instances_are_seeded_and_their_walk_bounds_the_shortest_length():
    from seeplan.planning.planner import plan_problem

    for n, grid in ((3, Grid(5, 3)), (6, Grid(6, 4)), (12, Grid(8, 6))):
        a, b = scale_instance(5, n, grid), scale_instance(5, n, grid)
        assert a.problem == b.problem and len(a.problem.objects) == n
        assert 1 <= len(a.problem.goal.below) <= 4 and not a.problem.goal.holds(a.problem.init)
    small = scale_instance(2, 4, Grid(5, 3))
    found = plan_problem(small.problem, small.shapes)
    assert found.plans and len(found.plans[0]) <= 8 and validate_plan(small.problem, found.plans[0], small.shapes)


def test_scale_quick_writes_all_four_outputs(tmp_path):
    needs("up_symk")
    # in this process, under the reach make scale states (the peers under a measured one: tests/test_peers.py)
    r = runner.invoke(app, ["scale", "--quick", "--reach", "rule", "--workers", "1", "--out", str(tmp_path / "s")])
    assert r.exit_code == 0, r.output
    d = tmp_path / "s"
    rows = list(csv.DictReader((d / "scale.csv").open()))
    assert tuple(rows[0]) == COLUMNS
    planners = {(x["planner"], x["strategy"], x["target"]) for x in rows}
    assert {("clingo", "none", "first"), ("fd", "pre", "first"), ("symk", "none", "100"),
            ("clingo", "int", "first"), ("bound", "bound", "first")} <= planners
    assert all(x["status"] in ("solved", "no_plan", "timeout", "error") for x in rows)
    errors = [(x["instance"], x["planner"], x["strategy"]) for x in rows if x["status"] == "error"]
    assert not errors, errors
    # every shortest length agrees between clingo and fd, where fd finished
    by = {(x["instance"], x["planner"], x["strategy"], x["target"]): x for x in rows}
    for (inst, p, st, _target), x in by.items():
        if p == "fd" and x["status"] == "solved":
            assert x["length"] == by[(inst, "clingo", st, "first")]["length"]
    md = (d / "scale.md").read_text()
    assert "## Against the peers" in md and "## The wall" in md and "## Perception queries" in md
    assert "## Per size: the paper's hypothesis" in md and "| 5x3 | 3 |" in md
    assert "## At depth: every task family" in md and "| towers-h3-5x3-n6 |" in md and "| rearrange-k2-5x3-n6 |" in md
    assert {x["family"] for x in rows} == {"shallow", "towers", "rearrange"}
    assert {("anytime", "pre", "first"), ("anytime", "int", "first")} <= planners
    for png in ("fig_scale.png", "fig_queries.png", "fig_hypothesis.png", "fig_depth.png"):
        assert (d / png).stat().st_size > 5000


def _records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_a_killed_scale_study_resumes(tmp_path):
    """clingo's rows only: a peer's timeout as a record is tested by the quick study, and no peer
    outliving a killed caller by tests/test_peers.py."""
    out = tmp_path / "k"
    cmd = [str(Path(sys.executable).parent / "seeplan"), "scale", "--objects", "3,4,5,6", "--grids", "5x3",
           "--planners", "clingo", "--timeout", "3", "--runs", "1", "--tasks", "shallow", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    runs = out / "runs.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not runs.exists() or len(runs.read_text().splitlines()) < 3):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = _records(runs)
    assert 3 <= len(before) < 4 * 6, len(before)  # killed in the middle: the second run has work to resume
    r = runner.invoke(app, ["scale", "--objects", "3,4,5,6", "--grids", "5x3", "--planners", "clingo", "--runs", "1",
                            "--timeout", "3", "--tasks", "shallow", "--out", str(out)])
    assert r.exit_code == 0, r.output
    after = _records(runs)
    keys = [(x["instance"], x["planner"], x["strategy"], x["target"]) for x in after]
    assert len(keys) == len(set(keys))  # nothing run twice
    assert after[: len(before)] == before  # nothing lost or redone
    assert len(after) == 4 * 6  # 4 instances × (clingo none/pre × first/100, repl, int)
    assert {x["reach"]["name"] for x in after} == {"physics"}  # the default: the measured reach
    assert json.loads((out / "settings.json").read_text())["reach"].startswith("physics ")
    assert (out / "scale.csv").exists()


def test_scale_bad_input_is_one_line(tmp_path):
    for args in (["--objects", "three"], ["--grids", "5by3"], ["--planners", "gurobi"]):
        r = runner.invoke(app, ["scale", *args, "--out", str(tmp_path / "x")])
        assert r.exit_code == 2 and r.stderr.startswith("seeplan: ") and r.stderr.count("\n") == 1, r.stderr
    r = runner.invoke(app, ["scale", "--quick"])
    assert r.exit_code == 2 and "--out" in r.stderr
