"""The planning peers behind the planner interface: Fast Downward (A* with
LM-cut, optimal) and SymK (top-k), through unified-planning.

Each call exports the problem (:mod:`seeplan.planning.pddl`: the optimal
export for ``fd``, the exact top-k export for ``symk``), and hands it to a
warm child interpreter of that peer (one per peer in a :class:`PeerPool`,
which a ``with`` block owns: it imports unified-planning and the engine once,
then reads and solves one task after another; a call without a pool has a
cold child of its own).  The child keeps to each task's time limit itself, reading the
task included, and answers in time, so it stays warm; a Ctrl-C, an error or a child that
does not answer in time is killed with every planner process it started (they carry its
marker: :mod:`seeplan.planning.peerwatch`), and the next call starts a new one.
``time_s`` is measured inside the child around reading and solving (the peer's own work,
not the process start-up).

A peer knows no step bound: a plan longer than the problem's ``max_steps``
counts as no plan, as clingo would say.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
import shutil
import subprocess
import sys
import tempfile
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from seeplan.planning.pddl import Unsayable, export, plan_from_actions
from seeplan.planning.peerwatch import ENV, kill_marked
from seeplan.planning.status import Status
from seeplan.world.task import Plan, Problem

PLANNERS = ("clingo", "fd", "symk")
ENGINES = {"fd": "fast-downward-opt", "symk": "symk"}
START_SLACK_S = 20.0  # the child's imports before its clock starts
DRAIN_S = 3.0  # after a timeout, how long the warm child may take to give up its task
READ_DRAIN_S = 20.0  # ... when it is still reading the task (it answers once read: cheaper than a new child)
PARENT_POLL_S = 1.0  # how often an idle child checks that its caller lives


class PeerUnavailable(RuntimeError):
    """unified-planning or the engine is not installed; ``str()`` says what to install."""


@dataclass
class PeerRun:
    planner: str
    status: Status
    plans: list[Plan] = field(default_factory=list)
    time_s: float = 0.0
    message: str = ""


def require(planner: str) -> None:
    """PeerUnavailable (one line: what to install) when unified-planning or the engine is not
    installed.  Found, not imported: importing them costs 5 s (unified-planning's engines load
    ConfigSpace, which loads scipy.stats), and only the warm child (:func:`_serve`) needs them."""
    from importlib.util import find_spec

    engine = "up_fast_downward" if planner == "fd" else "up_symk"
    if find_spec("unified_planning") is None or find_spec(engine) is None:
        raise PeerUnavailable(f"--planner {planner} needs unified-planning and up-{'fast-downward' if planner == 'fd' else 'symk'}:"
                              " pip install 'seeplan[peers]'")


def _engine(planner: str) -> None:
    """Import the engine in the warm child (unified-planning finds it by name)."""
    require(planner)
    if planner == "fd":
        import up_fast_downward  # noqa: F401  (lazy: the optional peers extra)
    else:
        import up_symk  # noqa: F401


def _serve(planner: str, inbox: Any, out: Any, scratch: str | None = None, marker: str | None = None,
           parent: int | None = None) -> None:
    """The warm child: import the peer once, then for each task read the PDDL,
    solve, send ("start",), ("read",) once read, ("plan", actions) per plan, ("done", status, time, message).
    It marks its own environment (the planners it starts inherit the marker) and ends
    when its parent does."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a Ctrl-C to the group is its caller's, which ends it
    if marker is not None:
        os.environ[ENV] = marker  # this child's own environment, inherited by its planners
    try:
        _engine(planner)
        import pyparsing  # unified-planning's parser
        from unified_planning.io import PDDLReader  # lazy: the optional peers extra
        from unified_planning.shortcuts import get_environment

        get_environment().credits_stream = None
        # importing unified_planning.io switches on pyparsing's packrat cache for the whole process
        # (its ANML grammar does); the PDDL grammar reads a task in half the time without it, to the
        # same problem (a raised neighbour's 85 kB domain: 5.8 s -> 3.3 s)
        pyparsing.ParserElement.disable_memoization()
    except Exception as e:  # every task is answered with the reason
        failure = f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"
    else:
        failure = ""
    while True:
        try:
            job = inbox.get(timeout=PARENT_POLL_S)
        except queue.Empty:
            if parent is not None and os.getppid() != parent:
                return  # the caller died: nobody will ask again
            continue
        if job is None:
            return
        out.put(("start",))
        if failure:
            out.put(("done", Status.ERROR, 0.0, failure))
            continue
        domain, problem, n_plans, bound, timeout = job
        try:
            status, took = _task(planner, PDDLReader, domain, problem, n_plans, bound, out, scratch, timeout)
            out.put(("done", status, took, ""))
        except Exception as e:  # reported as the run's error, one line
            out.put(("done", Status.ERROR, 0.0, f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"))


def _task(planner: str, reader: Any, domain: str, problem: str, n_plans: int, bound: int | None,
          out: Any, scratch: str | None = None, timeout: float | None = None) -> tuple[Status, float]:
    """One task, within ``timeout`` seconds from its start (reading it included): the planner gets
    what reading left, and none when reading took it all, so the child answers in time and stays
    warm for the next task instead of being killed mid-read."""
    start = time.perf_counter()
    here = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="seeplan-pddl-", dir=scratch) as d:
        os.chdir(d)  # the planners write their files (SymK: found_plans/) here, never into the caller's folder
        try:
            Path(d, "domain.pddl").write_text(domain)
            Path(d, "problem.pddl").write_text(problem)
            task = reader().parse_problem(str(Path(d, "domain.pddl")), str(Path(d, "problem.pddl")))
            out.put(("read",))
            left = None if timeout is None else timeout - (time.perf_counter() - start)
            status = Status.TIMEOUT if left is not None and left <= 0 else _solve(planner, task, n_plans, bound, out, left)
        finally:
            os.chdir(here)
    return status, time.perf_counter() - start


class _Server:
    """One warm peer child, its marker and its watchdog."""

    def __init__(self, planner: str) -> None:
        ctx = mp.get_context("spawn")
        self.inbox, self.out = ctx.Queue(), ctx.Queue()
        self.marker = f"{os.getpid()}-{uuid.uuid4().hex}"
        # the child's task folders live in one scratch folder that whoever outlives the child removes:
        # stop(), or the watchdog when the caller dies (a killed child leaves nothing in /tmp)
        self.scratch = tempfile.mkdtemp(prefix="seeplan-pddl-")
        self.watchdog = subprocess.Popen(
            [sys.executable, "-m", "seeplan.planning.peerwatch", str(os.getpid()), self.marker, self.scratch],
            start_new_session=True, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.child = ctx.Process(target=_serve, daemon=True,
                                 args=(planner, self.inbox, self.out, self.scratch, self.marker, os.getpid()))
        self.child.start()

    def stop(self) -> None:
        """Kill the child and every planner process it started; stop the watchdog; remove the scratch folder."""
        _stop(self.child, self.marker, self.watchdog)
        shutil.rmtree(self.scratch, ignore_errors=True)


class PeerPool:
    """The warm peer children of one caller, one per planner, owned by a ``with`` block:
    leaving it stops them all with their planners.  ``run_peer`` without a pool
    runs in a pool of its own (a cold child for that call)."""

    def __init__(self) -> None:
        self._servers: dict[str, _Server] = {}

    def __enter__(self) -> PeerPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def server(self, planner: str) -> _Server:
        server = self._servers.get(planner)
        if server is None or not server.child.is_alive():
            if server is not None:
                server.stop()
            server = self._servers[planner] = _Server(planner)
        return server

    def retire(self, planner: str) -> None:
        server = self._servers.pop(planner, None)
        if server is not None:
            server.stop()

    def close(self) -> None:
        for planner in list(self._servers):
            self.retire(planner)


def _solve(planner: str, task: Any, n_plans: int, bound: int | None, out: Any, left: float | None = None) -> Status:
    """Run the engine on the unified-planning task for at most ``left`` seconds; each plan goes
    to ``out`` as found."""
    from unified_planning.engines import PlanGenerationResultStatus as S  # lazy: the optional peers extra
    from unified_planning.shortcuts import AnytimePlanner, OneshotPlanner

    status = Status.NO_PLAN
    if planner == "fd":
        with OneshotPlanner(name=ENGINES["fd"]) as engine:
            r = engine.solve(task, timeout=left)
        if r.plan is not None:
            out.put(("plan", _actions(r.plan)))
            return Status.SOLVED
        if r.status is S.TIMEOUT:
            return Status.TIMEOUT
        return status if r.status in (S.UNSOLVABLE_PROVEN, S.UNSOLVABLE_INCOMPLETELY) else Status.ERROR
    params = {"number_of_plans": n_plans}
    if bound is not None:
        params["plan_cost_bound"] = 3 * bound + 1  # three unit-cost actions a move; SymK's bound is exclusive
    with AnytimePlanner(name=ENGINES["symk"], params=params) as engine:
        for r in engine.get_solutions(task, timeout=left):
            if r.plan is not None:
                out.put(("plan", _actions(r.plan)))
                status = Status.SOLVED
    return status


def _actions(plan: Any) -> list[tuple[str, list[str]]]:
    return [(a.action.name, [str(p) for p in a.actual_parameters]) for a in plan.actions]


def run_peer(problem: Problem, planner: str, n_plans: int = 1, fails: Callable[[Any], bool] | None = None,
             timeout: float | None = None, pool: PeerPool | None = None) -> PeerRun:
    """Shortest plans of ``problem`` from a peer (``fd``: one; ``symk``: the
    ``n_plans`` cheapest, distinct), with the checks ``fails`` compiled in,
    by a warm child of ``pool`` (None: a pool of this call's own)."""
    if planner not in ENGINES:
        raise ValueError(f"unknown peer {planner!r} (known: {', '.join(ENGINES)})")
    require(planner)
    if pool is None:
        with PeerPool() as own:
            return run_peer(problem, planner, n_plans, fails, timeout, own)
    try:
        ex = export(problem, fails, first_reach=(planner == "symk"))
    except Unsayable as e:  # PDDL cannot say this problem: the run is an error, said in one line
        return PeerRun(planner, Status.ERROR, message=str(e))
    server = pool.server(planner)
    wall = time.perf_counter()
    server.inbox.put((ex.domain, ex.problem, n_plans, problem.max_steps, timeout))
    limit = None if timeout is None else wall + timeout + START_SLACK_S
    run = PeerRun(planner, Status.TIMEOUT)
    seen: set[Plan] = set()
    finished = reading = False
    try:
        while True:
            wait = None if limit is None else max(0.0, limit - time.perf_counter())
            try:
                msg = server.out.get(timeout=wait)
            except queue.Empty:  # the time is up: stop the planners; the warm child stays if it answers
                finished = _cut_short(server, reading)
                break
            if msg[0] == "start":  # the child's clock starts: so does the timeout
                reading = True
                limit = None if timeout is None else time.perf_counter() + timeout
            elif msg[0] == "read":
                reading = False
            elif msg[0] == "plan":
                plan = plan_from_actions(msg[1], ex.parts)
                if plan not in seen and (problem.max_steps is None or len(plan) <= problem.max_steps):
                    seen.add(plan)
                    run.plans.append(plan)
            else:
                _, status, run.time_s, run.message = msg
                run.status = Status(status)
                finished = True
                break
    finally:
        if not finished:  # Ctrl-C, an error, or a child that did not answer: it goes with its planners
            pool.retire(planner)
    if run.status is Status.TIMEOUT:
        run.time_s = float(timeout or 0.0)
    elif run.status is Status.SOLVED and not run.plans:
        run.status = Status.NO_PLAN  # only plans beyond the step bound
    if timeout is not None and run.status is Status.SOLVED and run.time_s > timeout:
        run.status = Status.TIMEOUT
    return run


def _cut_short(server: _Server, reading: bool = False) -> bool:
    """Kill the planner processes of a task that ran out of time, sparing the
    warm child, and wait briefly for the child's answer to that task (then it
    is ready for the next one; a child still ``reading`` the task answers once it
    has read it, so it is waited for longer).  False when it does not answer: retire it."""
    kill_marked(server.marker, spare=(server.child.pid or -1,))
    deadline = time.perf_counter() + (READ_DRAIN_S if reading else DRAIN_S)
    while time.perf_counter() < deadline:
        try:
            msg = server.out.get(timeout=max(0.0, deadline - time.perf_counter()))
        except queue.Empty:
            return False
        if msg[0] == "done":
            return True
        if msg[0] == "read":  # read now: it stops at once (its planner gets no time), or is killed
            kill_marked(server.marker, spare=(server.child.pid or -1,))
            deadline = min(deadline, time.perf_counter() + DRAIN_S)
    return False


def _stop(child: Any, marker: str, watchdog: subprocess.Popen) -> None:
    """Kill the child and every planner process of this run; stop the watchdog."""
    kill_marked(marker)  # the planners' own sessions included
    if child.is_alive():
        child.kill()
    child.join(5)
    watchdog.kill()
    watchdog.wait()
