"""Experiments: the quick acceptance run, resuming after a kill, Dask, errors."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from procs import alive, children
from seeplan.cli import app
from seeplan.experiments import runner as runner_module
from seeplan.experiments.config import Settings, plan_runs
from seeplan.experiments.executors import LocalPool
from seeplan.experiments.experiment import run_experiment
from seeplan.experiments.report import cells
from seeplan.experiments.store import RunStore

cli = CliRunner()
OUTPUTS = ("runs.jsonl", "table1.md", "table1.csv", "fig_first.png", "fig_100.png", "summary.md")


def _records(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]


def test_quick_run_shows_the_papers_pattern(tmp_path):
    out = tmp_path / "quick"
    r = cli.invoke(app, ["experiment", "--quick", "--workers", "1", "--out", str(out)])  # in this process
    assert r.exit_code == 0, r.output
    for f in OUTPUTS:
        assert (out / f).is_file() and (out / f).stat().st_size > 100, f
    recs = _records(out)
    assert len(recs) == 3 * 5 * 2 * 1 and all(r["error"] is None for r in recs)
    cs = cells(recs)
    for (inst, st, t), c in cs.items():
        if st in ("pre", "int"):
            assert c.mean("infeasible_plans") == 0
        if st == "filt":
            assert c.mean("infeasible_plans") >= cs[(inst, "repl", t)].mean("infeasible_plans")
    for st in ("filt", "repl", "int"):
        assert cs[("instance2", st, 1)].mean("perception_queries") == 0
    table = (out / "table1.md").read_text()
    assert "# perception queries" in table and "FILT FIRST" in table and "INT 10" in table
    summary = (out / "summary.md").read_text()
    assert "fig_first.png" in summary and "Compared with the paper" in summary
    assert "least possible queries (FIRST)" in table and "Against the least possible" in summary
    assert all(r["prior"] == "catalogue" and r["stats"]["prior"] == "catalogue" for r in recs)
    for inst, least in (("instance1", 1), ("instance2", 0), ("instance3", 3)):
        assert f"| {inst} | {least} |" in summary
        assert cs[(inst, "int", 1)].mean("perception_queries") == least  # INT reaches the bound


def _spawn(out: Path, workers: int) -> subprocess.Popen:
    args = [sys.executable, "-m", "seeplan.cli", "experiment", "--out", str(out), "--perception", "oracle",
            "--instances", "instance3,instance1", "--strategies", "filt,pre", "--targets", "1",
            "--runs", "3", "--workers", str(workers)]
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc")
def test_kill_9_leaves_no_worker_behind_and_a_resume_loses_only_the_running_runs(tmp_path):
    """Killed with SIGKILL mid-study, a pool of two leaves no worker behind, and the study run
    again (in this process) finishes with what was recorded kept, nothing run twice, and a
    truncated last line, as a crash mid-write would leave, ignored."""
    out = tmp_path / "killed"
    proc = _spawn(out, 2)
    runs = out / "runs.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not runs.exists() or not runs.read_text().strip()):
        time.sleep(0.2)
    workers = children(proc.pid)
    assert workers, "the pool has workers"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and any(alive(w) for w in workers):
        time.sleep(0.2)
    assert not [w for w in workers if alive(w)], "a worker outlived the killed study"
    before = _records(out)
    assert 1 <= len(before) < 12
    with open(runs, "ab") as f:
        f.write(b'{"instance": "instance1", "strategy": "pre", "tar')
    r = cli.invoke(app, ["experiment", "--out", str(out), "--perception", "oracle",
                         "--instances", "instance3,instance1", "--strategies", "filt,pre", "--targets", "1",
                         "--runs", "3", "--workers", "1"])
    assert r.exit_code == 0, r.output
    after = _records(out)
    keys = [(x["instance"], x["strategy"], x["target"], x["seed"]) for x in after]
    assert len(keys) == len(set(keys)) == 12
    assert after[: len(before)] == before  # what was recorded stays


def test_truncated_line_is_ignored(tmp_path):
    p = tmp_path / "runs.jsonl"
    p.write_text('{"instance": "a", "strategy": "pre", "target": 1, "seed": 0}\n{"instance": "a", "str')
    store = RunStore(p)
    assert list(store.records) == [("a", "pre", 1, 0)]
    store.append({"instance": "a", "strategy": "pre", "target": 1, "seed": 1})
    assert [json.loads(x)["seed"] for x in p.read_text().splitlines()] == [0, 1]


def test_dask_local_cluster(tmp_path):
    pytest.importorskip("dask.distributed")
    out = tmp_path / "dask"
    r = cli.invoke(app, ["experiment", "--out", str(out), "--perception", "oracle", "--scheduler", "local",
                         "--workers", "2", "--instances", "instance2", "--strategies", "repl,int",
                         "--targets", "1,5", "--runs", "2"])
    assert r.exit_code == 0, r.output
    assert len(_records(out)) == 8
    assert "dask (local)" in (out / "summary.md").read_text()


def test_a_failing_run_is_recorded_and_the_others_go_on(tmp_path, monkeypatch):
    from seeplan import strategies

    def broken(problem, oracle, options):
        raise RuntimeError("simulated failure")

    monkeypatch.setitem(strategies.STRATEGIES, "pre", broken)
    s = Settings(instances=("instance2",), strategies=("pre", "int"), targets=(1,), runs=2,
                 timeout=30, perception="oracle")
    recs = run_experiment(s, tmp_path / "err", LocalPool(1))
    bad = [r for r in recs if r["strategy"] == "pre"]
    good = [r for r in recs if r["strategy"] == "int"]
    assert len(bad) == 2 and all("simulated failure" in r["error"] for r in bad)
    assert len(good) == 2 and all(r["status"] == "solved" for r in good)
    assert "err" in (tmp_path / "err" / "table1.md").read_text()
    assert runner_module  # the worker entry point is importable


@pytest.mark.parametrize("args", [
    ["--strategies", "magic"], ["--targets", "a,b"], ["--runs", "0"], ["--instances", "instance9"],
    ["--perception", "psychic"], ["--timeout", "-1"],
])
def test_bad_arguments(tmp_path, args):
    r = cli.invoke(app, ["experiment", "--out", str(tmp_path / "x"), *args])
    usage = "Usage:" in r.stderr  # an option's range, refused by the command line itself (as every command's)
    assert r.exit_code == 2 and (usage or len(r.stderr.strip().splitlines()) == 1), r.output


def test_other_settings_in_the_same_folder_are_refused(tmp_path):
    base = ["experiment", "--out", str(tmp_path), "--perception", "oracle", "--instances", "instance2",
            "--strategies", "int", "--targets", "1", "--runs", "1"]
    assert cli.invoke(app, base + ["--timeout", "30"]).exit_code == 0
    r = cli.invoke(app, base + ["--timeout", "31"])
    assert r.exit_code == 2 and "holds results made with timeout 30.0, not 31.0" in r.stderr  # the one that differs


def test_plan_runs_covers_every_cell():
    s = Settings.quick(runs=2)
    runs = plan_runs(s)
    assert len(runs) == len(set(runs)) == 3 * 5 * 2 * 2


