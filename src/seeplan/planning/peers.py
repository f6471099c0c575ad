"""The planning peers behind the planner interface: Fast Downward (A* with
LM-cut, optimal) and SymK (top-k), through unified-planning.

Each call exports the problem (:mod:`seeplan.planning.pddl`: the optimal
export for ``fd``, the exact top-k export for ``symk``), reads it with
unified-planning's PDDL reader and runs the engine in a child process of
its own process group, so a timeout kills the planner and its helpers and
leaves nothing behind.  ``time_s`` is measured inside the child around
reading and solving (the peer's own work, not the process start-up).

A peer knows no step bound: a plan longer than the problem's ``max_steps``
counts as no plan, as clingo would say.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
import subprocess
import sys
import tempfile
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

from seeplan.planning.pddl import export, plan_from_actions
from seeplan.planning.peerwatch import ENV, kill_marked
from seeplan.world.task import Plan, Problem

PLANNERS = ("clingo", "fd", "symk")
ENGINES = {"fd": "fast-downward-opt", "symk": "symk"}
START_SLACK_S = 20.0  # the child's imports before its clock starts


class PeerUnavailable(RuntimeError):
    """unified-planning or the engine is not installed; ``str()`` says what to install."""


@dataclass
class PeerRun:
    planner: str
    status: str  # solved | no_plan | timeout | error
    plans: list[Plan] = field(default_factory=list)
    time_s: float = 0.0
    message: str = ""


def require(planner: str):
    """The engine's module; PeerUnavailable (one line: what to install) when missing."""
    try:
        import unified_planning  # noqa: F401

        if planner == "fd":
            import up_fast_downward as mod
        else:
            import up_symk as mod
    except ImportError:
        raise PeerUnavailable(f"--planner {planner} needs unified-planning and up-{'fast-downward' if planner == 'fd' else 'symk'}:"
                              " pip install 'seeplan[peers]'") from None
    return mod


def _child(planner: str, domain: str, problem: str, n_plans: int, bound: int | None, out) -> None:
    """In the child: read the PDDL, solve, send ("plan", actions), then ("done", status, time, message)."""
    try:
        require(planner)
        from unified_planning.io import PDDLReader
        from unified_planning.shortcuts import get_environment

        get_environment().credits_stream = None
        out.put(("start",))
        start = time.perf_counter()
        with tempfile.TemporaryDirectory(prefix="seeplan-pddl-") as d:
            os.chdir(d)  # the planners write their files (SymK: found_plans/) here, never into the caller's folder
            Path(d, "domain.pddl").write_text(domain)
            Path(d, "problem.pddl").write_text(problem)
            task = PDDLReader().parse_problem(str(Path(d, "domain.pddl")), str(Path(d, "problem.pddl")))
            status = _solve(planner, task, n_plans, bound, out)
        out.put(("done", status, time.perf_counter() - start, ""))
    except Exception as e:  # reported as the run's error, one line
        out.put(("done", "error", 0.0, f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"))


def _solve(planner: str, task, n_plans: int, bound: int | None, out) -> str:
    """Run the engine on the unified-planning task; each plan goes to ``out`` as found."""
    from unified_planning.engines import PlanGenerationResultStatus as S
    from unified_planning.shortcuts import AnytimePlanner, OneshotPlanner

    status = "no_plan"
    if planner == "fd":
        with OneshotPlanner(name=ENGINES["fd"]) as engine:
            r = engine.solve(task)
        if r.plan is not None:
            out.put(("plan", _actions(r.plan)))
            return "solved"
        return status if r.status in (S.UNSOLVABLE_PROVEN, S.UNSOLVABLE_INCOMPLETELY) else "error"
    params = {"number_of_plans": n_plans}
    if bound is not None:
        params["plan_cost_bound"] = 3 * bound + 1  # three unit-cost actions a move; SymK's bound is exclusive
    with AnytimePlanner(name=ENGINES["symk"], params=params) as engine:
        for r in engine.get_solutions(task):
            if r.plan is not None:
                out.put(("plan", _actions(r.plan)))
                status = "solved"
    return status


def _actions(plan) -> list[tuple[str, list[str]]]:
    return [(a.action.name, [str(p) for p in a.actual_parameters]) for a in plan.actions]


def run_peer(problem: Problem, planner: str, n_plans: int = 1, fails=None,
             timeout: float | None = None) -> PeerRun:
    """Shortest plans of ``problem`` from a peer (``fd``: one; ``symk``: the
    ``n_plans`` cheapest, distinct), with the checks ``fails`` compiled in."""
    if planner not in ENGINES:
        raise ValueError(f"unknown peer {planner!r} (known: {', '.join(ENGINES)})")
    require(planner)
    ex = export(problem, fails, first_reach=(planner == "symk"))
    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    child = ctx.Process(target=_child, args=(planner, ex.domain, ex.problem, n_plans, problem.max_steps, out),
                        daemon=True)
    wall = time.perf_counter()
    marker = f"{os.getpid()}-{uuid.uuid4().hex}"
    watchdog = subprocess.Popen([sys.executable, "-m", "seeplan.planning.peerwatch", str(os.getpid()), marker],
                                start_new_session=True, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
    before = os.environ.get(ENV)
    os.environ[ENV] = marker  # the child inherits it, and the planners it starts
    try:
        child.start()
    finally:
        if before is None:
            os.environ.pop(ENV, None)
        else:
            os.environ[ENV] = before
    limit = None if timeout is None else wall + timeout + START_SLACK_S
    run = PeerRun(planner, "timeout")
    seen: set[Plan] = set()
    try:
        while True:
            wait = None if limit is None else max(0.0, limit - time.perf_counter())
            try:
                msg = out.get(timeout=wait)
            except queue.Empty:
                break
            if msg[0] == "start":  # the child's clock starts: so does the timeout
                limit = None if timeout is None else time.perf_counter() + timeout
            elif msg[0] == "plan":
                plan = plan_from_actions(msg[1])
                if plan not in seen and (problem.max_steps is None or len(plan) <= problem.max_steps):
                    seen.add(plan)
                    run.plans.append(plan)
            else:
                _, run.status, run.time_s, run.message = msg
                break
    finally:
        _stop(child, marker, watchdog)
    if run.status == "timeout":
        run.time_s = float(timeout or 0.0)
    elif run.status == "solved" and not run.plans:
        run.status = "no_plan"  # only plans beyond the step bound
    if timeout is not None and run.status == "solved" and run.time_s > timeout:
        run.status = "timeout"
    return run


def _stop(child, marker: str, watchdog) -> None:
    """Kill the child and every planner process of this run; stop the watchdog."""
    kill_marked(marker)  # the planners' own sessions included
    child.join(5)
    watchdog.kill()
    watchdog.wait()
