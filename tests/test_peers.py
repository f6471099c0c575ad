"""The PDDL export and the planning peers (Fast Downward, SymK) behind seeplan plan."""

import json
from collections import Counter

import pytest
from typer.testing import CliRunner

from conftest import needs
from seeplan.cli import app
from seeplan.feasibility.judge import truth_decide
from seeplan.planning.pddl import export, plan_from_actions
from seeplan.planning.planner import Deadline, Planner, enumerate_plans, plan_problem
from seeplan.planning.validate import validate_plan
from seeplan.world.loader import load_instance
from seeplan.world.random_instances import random_task_instance

runner = CliRunner()
INSTANCES = ("instance1", "instance2", "instance3")


def _shortest(inst, checks: bool) -> int:
    plans = plan_problem(inst.problem, inst.shapes if checks else None, n_plans=1).plans
    return len(plans[0]) if plans else -1


@pytest.mark.parametrize("name", INSTANCES)
def test_export_header_names_the_requirements(name):
    ex = export(load_instance(name).problem, None)
    first = ex.domain.splitlines()[0]
    assert first.startswith(";;") and "negative preconditions" in first and "equality" in first
    assert "(:requirements :strips :typing :negative-preconditions :equality)" in ex.domain
    opt = export(load_instance(name).problem, None, first_reach=False).domain
    assert "(:requirements :strips :typing :negative-preconditions :equality :action-costs)" in opt
    assert "when" not in ex.domain and "forall" not in ex.domain and ":derived" not in ex.domain


def test_plans_map_back_from_pick_place_release():
    acts = [("pick", ["sco1", "loc_0x0"]), ("place-cell", ["sco1", "loc_1x0", "horiz_x"]), ("release", ["loc_0x0"]),
            ("pick", ["obj1", "loc_0x1"]), ("place-cell", ["obj1", "loc_2x1", "vert"]), ("release", ["loc_0x1"])]
    plan = plan_from_actions(acts)
    assert [str(m) for m in plan.moves] == ["move(sco1,loc_1x0,horiz_x)", "move(obj1,loc_2x1,vert)"]





def _peer_instances(random: bool = True):
    return [load_instance(n) for n in INSTANCES] + ([random_task_instance(s) for s in (4, 7)] if random else [])


def test_fd_finds_the_reference_shortest_length_and_its_plans_validate():
    """Without checks (the paper's instances), with every check (and 2 random ones), and with
    every check under a measured reach (pddl_reach's variants of pick and place, STRIPS still:
    instance1 under a toy relation, and a raised neighbour under one that measured levels), in one
    warm child."""
    needs("up_fast_downward")
    from conftest import raised_instance, toy_reach
    from seeplan.planning.peers import PeerPool, run_peer

    measured = [load_instance("instance1").under(toy_reach())]
    measured.append(raised_instance(True))  # a raised neighbour: lies names its level (the one on the table, test_reach)
    ex = export(measured[0].problem, truth_decide(measured[0]), first_reach=False)
    assert "(lies" in ex.problem and "forall" not in ex.domain and ex.parts
    with PeerPool() as pool:  # one warm child for every instance
        runs = [(inst, checks, run_peer(inst.problem, "fd", 1, truth_decide(inst) if checks else None, 120, pool))
                for checks, insts in ((False, _peer_instances(False)), (True, _peer_instances(True) + measured))
                for inst in insts]
    for inst, checks, r in runs:
        name = (inst.problem.name, checks)
        want = _shortest(inst, checks)
        if want < 0:
            assert r.status == "no_plan", name
            continue
        assert r.status == "solved" and len(r.plans) == 1, (name, r)
        assert len(r.plans[0]) == want, name
        assert validate_plan(inst.problem, r.plans[0], inst.shapes if checks else None), name


def test_symk_40_plans_of_instance1_match_clingo_below_the_longest_length():
    needs("up_symk")
    r = runner.invoke(app, ["plan", "instance1", "--planner", "symk", "--checks", "none", "--plans", "40",
                            "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["stats"]["planner"] == "symk" and out["status"] == "solved"
    plans = [tuple((s["object"], s["to"], s["orientation"]) for s in p["steps"]) for p in out["plans"]]
    assert len(plans) == 40 and len(set(plans)) == 40
    inst = load_instance("instance1")
    from seeplan.world.shapes import Orientation
    from seeplan.world.task import Move, Plan

    for p in plans:
        assert validate_plan(inst.problem, Plan(tuple(Move(o, t, Orientation(r)) for o, t, r in p)))
    ours = Counter(len(p) for p in enumerate_plans(Planner(inst.problem), 40, inst.problem.max_steps, Deadline(None)))
    theirs = Counter(len(p) for p in plans)
    longest = max(theirs)
    assert {k: v for k, v in theirs.items() if k < longest} == {k: v for k, v in ours.items() if k < longest}


def test_a_lazy_strategy_with_a_pddl_planner_is_one_line_exit_2():
    for strategy in ("filt", "repl", "int"):
        r = runner.invoke(app, ["plan", "instance1", "--planner", "fd", "--strategy", strategy])
        assert r.exit_code == 2 and r.stderr.count("\n") == 1
        assert "one-shot PDDL planner" in r.stderr and f"--strategy {strategy}" in r.stderr
    r = runner.invoke(app, ["plan", "instance1", "--planner", "fd", "--plans", "5"])
    assert r.exit_code == 2 and "symk" in r.stderr


def test_export_cli_writes_both_files(tmp_path):
    r = runner.invoke(app, ["export", "instance3", "--out", str(tmp_path / "p"), "--checks", "all"])
    assert r.exit_code == 0, r.output
    dom, prob = (tmp_path / "p" / "domain.pddl").read_text(), (tmp_path / "p" / "problem.pddl").read_text()
    assert "(unstackable" in prob and "(lies" in prob and "(:goal (and (handempty)" in prob  # --reach physics
    assert "(:action release" in dom and "(:action place-cell-obj1-vert" in dom
    r = runner.invoke(app, ["export", "instance3", "--out", str(tmp_path / "r"), "--reach", "rule"])
    assert r.exit_code == 0 and "(blocks" in (tmp_path / "r" / "problem.pddl").read_text()
    r = runner.invoke(app, ["export", "instance1", "--out", str(tmp_path / "q"), "--optimal"])
    assert r.exit_code == 0 and "(:action release" not in (tmp_path / "q" / "domain.pddl").read_text()
    (tmp_path / "file").write_text("x")
    r = runner.invoke(app, ["export", "instance1", "--out", str(tmp_path / "file")])
    assert r.exit_code == 2 and r.stderr.startswith("seeplan: ")


def test_filt_over_topk_asks_for_more_until_enough_are_feasible(monkeypatch):
    """FILT on SymK's top-k, with the peer replaced by clingo's blind plans in cost order."""
    from seeplan.feasibility.oracle import GroundTruth, Oracle
    from seeplan.planning.peers import PeerRun
    from seeplan.planning.status import Status
    from seeplan.strategies import Options, filt, run_strategy

    inst = load_instance("instance1")
    blind = list(enumerate_plans(Planner(inst.problem), 1000, inst.problem.max_steps, Deadline(None)))
    asked = []

    def fake(problem, planner, k, fails, timeout, pool=None):
        asked.append(k)
        return PeerRun(planner, Status.SOLVED, blind[:k], 0.1)

    monkeypatch.setattr(filt, "run_peer", fake)
    r = run_strategy("filt", inst.problem, Oracle(GroundTruth(inst.shapes)), Options(n_plans=5, planner="symk"))
    assert r.status.value == "solved" and r.feasible_plans == 5 and asked[:2] == [5, 20]
    assert all(validate_plan(inst.problem, jp.plan, inst.shapes) for jp in r.plans)
    assert r.rejected_plans >= 3  # the three blind one-step plans are infeasible
    ours = run_strategy("filt", inst.problem, Oracle(GroundTruth(inst.shapes)), Options(n_plans=5))
    assert r.perception_queries == ours.perception_queries


def _peer_processes(caller: int) -> list[int]:
    from pathlib import Path

    needle = f"SEEPLAN_PEER_RUN={caller}-".encode()
    out = []
    for env in Path("/proc").glob("[0-9]*/environ"):
        try:
            if any(v.startswith(needle) for v in env.read_bytes().split(b"\0")):
                out.append(int(env.parent.name))
        except (OSError, ValueError):
            continue
    return out


def _children(parent: int) -> list[int]:
    """The live processes whose parent is ``parent`` (Linux /proc)."""
    from pathlib import Path

    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == parent and fields[0] != "Z":
            out.append(int(stat.parent.name))
    return out


def _alive(pid: int) -> bool:
    from pathlib import Path

    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return False


def _watchdogs(parent: int) -> list[int]:
    from pathlib import Path

    out = []
    for cmd in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            if b"seeplan.planning.peerwatch" in cmd.read_bytes():
                out.append(int(cmd.parent.name))
        except OSError:
            continue
    return out


def _watchdog_scratch(parent: int) -> str | None:
    """The scratch folder the peer watchdog of ``parent`` will remove."""
    from pathlib import Path

    for cmd in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            argv = cmd.read_bytes().split(b"\0")
        except OSError:
            continue
        if b"seeplan.planning.peerwatch" in argv and str(parent).encode() in argv and len(argv) > 5:
            return argv[5].decode()
    return None


def test_no_planner_outlives_its_killed_caller():
    import os
    import signal
    import subprocess
    import sys
    import time

    needs("up_symk")
    # a large task: its translation runs for minutes, writing nothing a broken pipe would stop
    script = ("from seeplan.world.grid import Grid\nfrom seeplan.world.random_instances import scale_instance\n"
              "from seeplan.planning.peers import run_peer\n"
              "run_peer(scale_instance(1, 12, Grid(8, 6)).problem, 'symk', 100, None, 300)\n")
    proc = subprocess.Popen([sys.executable, "-c", script])
    try:
        deadline = time.monotonic() + 180  # a condition, not a timing: the planner starts in seconds when idle
        seen = 0  # polls in a row that found the planner (marked by the child): a helper the planner's
        while time.monotonic() < deadline and seen < 5:  # driver runs first can be marked for an instant
            seen = seen + 1 if _peer_processes(proc.pid) else 0
            time.sleep(0.2)
        assert _peer_processes(proc.pid)
        children = [c for c in _children(proc.pid) if c not in _watchdogs(proc.pid)]  # the warm child
        assert children
        scratch = _watchdog_scratch(proc.pid)
        assert scratch is not None and os.path.isdir(scratch)
        os.kill(proc.pid, signal.SIGKILL)  # the caller alone: its child and the planner (own session) are left
        proc.wait()
        deadline = time.monotonic() + 8
        while time.monotonic() < deadline and (_peer_processes(proc.pid) or os.path.exists(scratch)
                                               or any(_alive(c) for c in children)):
            time.sleep(0.2)
        assert _peer_processes(proc.pid) == []
        assert not any(_alive(c) for c in children)  # the warm child ends with its caller
        assert not os.path.exists(scratch)  # no /tmp/seeplan-pddl-* left behind
    finally:  # a failed assertion leaves no planner running through the rest of the suite
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for pid in _peer_processes(proc.pid):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def test_a_task_that_outlasts_its_timeout_while_read_leaves_the_warm_child_warm():
    """The warm child keeps to the task's time limit itself, reading included: a task whose
    reading alone outlasts it is answered as a timeout at once, and the same child answers the
    next task (before, it went on to run the planner, did not answer in time, and was killed and
    started again: seconds of imports per timeout)."""
    needs("up_fast_downward")
    from seeplan.planning.peers import PeerPool, run_peer
    from seeplan.world.catalogue import packaged_catalogue
    from seeplan.world.families import Variant, family_instance

    tower = family_instance(Variant("towers", 5, 3, 6, (3,)), 0, packaged_catalogue(), max_steps=10)
    with PeerPool() as pool:
        child = pool.server("fd").child.pid
        slow = run_peer(tower.problem, "fd", 1, truth_decide(tower), 0.5, pool)
        after = run_peer(load_instance("instance3").problem, "fd", 1, None, 120, pool)
        assert slow.status == "timeout" and after.status == "solved", (slow, after)
        assert pool.server("fd").child.pid == child  # the same warm child
