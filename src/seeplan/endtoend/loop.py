"""The robot's loop: sense, plan, act in MuJoCo, look again, replan.

The world is :class:`~seeplan.physics.world.SimWorld`, the instance's true
shapes at seeded poses; the robot knows only what it perceives.  Each look
renders a Kinect frame of the simulator's poses, runs bottom-up perception,
and (after the first) tracks the objects it knows (:mod:`seeplan.perception.track`).
Recognition is asked of that frame, only when a plan needs it.  A shape once
recognised stays known while tracking keeps the object; when a move does not
end as predicted, the shapes its checks relied on are forgotten and asked
again if a plan needs them.  Every query is counted.

Closed loop: after each move, look; if the state seen is not the state
predicted, replan from it.  Open loop (the baseline): plan once from the
first look, execute every move blind, judge by the truth at the end.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from seeplan.adapters.plugin import PluginSource
from seeplan.adapters.priors import scene_prior
from seeplan.adapters.recognition import RecognitionSource
from seeplan.endtoend.compose import plan_with
from seeplan.endtoend.faults import FaultyRecognition
from seeplan.endtoend.record import Episode, LoopSettings, Step, changed, state_json
from seeplan.endtoend.verify import MAX_REPAIRS, verify
from seeplan.perception.associate import TaskSpec
from seeplan.perception.cloud import PerceptionError
from seeplan.perception.column_fit import Signature
from seeplan.perception.io import cloud_of_frame
from seeplan.perception.localize import SPANS
from seeplan.perception.models import ModelDatabase
from seeplan.perception.perceive import Perception, perceive, to_problem
from seeplan.perception.scene import ScenePlanning
from seeplan.perception.track import Seen, columns_of, track
from seeplan.physics.world import SimWorld
from seeplan.scenes.camera import Camera
from seeplan.scenes.placement import placement_at
from seeplan.scenes.render import render
from seeplan.scenes.sensor import SensorModel
from seeplan.strategies import Options
from seeplan.wording import counted
from seeplan.world.checks import move_checks
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.state import State
from seeplan.world.task import Instance, Move, Plan, Problem
from seeplan.world.tasks import task_dict


class EpisodeOver(Exception):
    """The episode ends: ``success`` and one line saying why."""

    def __init__(self, success: bool, reason: str) -> None:
        super().__init__(reason)
        self.success, self.reason = success, reason


class Robot:
    """One episode: the simulated world, what the robot knows, and the record."""

    def __init__(self, inst: Instance, settings: LoopSettings, db: ModelDatabase,
                 on_look: Callable[[int, Perception], None] | None = None) -> None:
        self.inst, self.s, self.db, self.on_look = inst, settings, db, on_look
        self.relation = inst.problem.stability  # the relation travels with the problem
        self.rng = np.random.default_rng([settings.seed, 0x100F])
        self.start = time.perf_counter()
        self.ep = Episode(inst.name, settings, self.relation.to_json())
        self.world = self._timed("simulation", lambda: SimWorld(inst, settings.seed))
        self.grid = inst.problem.grid
        self.camera = Camera.default(self.grid)
        self.sensor = SensorModel()
        self.known: dict[str, Shape] = {}
        self.signatures: dict[str, Signature] = {}
        self.measured: dict[tuple[str, Orientation], float] = {}
        self.body: dict[str, str] = {}  # the robot's name -> the simulator's body
        self.asked: list[str] = []  # what the last plan asked
        self.last_plan_s: float | None = None  # the last planning call's seconds
        self.raw: Perception | None = None  # the last look's bottom-up perception
        self.repairs = 0  # goal objects placed again because the goal could not be verified
        self.repairing: dict[Move, str] = {}  # a repair move -> the cell where the object is believed
        self.failed: set[tuple[State, Move]] = set()  # moves that did not end as predicted, from the state seen

    # --- bookkeeping -----------------------------------------------------
    def _timed(self, what: str, fn):
        t = time.perf_counter()
        try:
            return fn()
        finally:
            self.ep.times[what] += time.perf_counter() - t

    def remaining(self) -> float:
        left = self.s.timeout - (time.perf_counter() - self.start)
        if left <= 0:
            raise EpisodeOver(False, f"timeout: {self.s.timeout:g} s spent")
        return left

    def truth(self) -> tuple[State, tuple[str, ...]]:
        t = self.world.truth()
        name = {b: o for o, b in self.body.items()}
        at = {name[o]: name.get(loc, loc) for o, loc in t.state.is_at.items()}
        return State.of(at, {name[o]: r for o, r in t.state.ori_is.items()}), tuple(name[o] for o in t.tilted)

    # --- sensing -----------------------------------------------------------
    def _frame(self):
        self.ep.looks += 1
        placements = [placement_at(self.grid, o, self.world.shapes[o], p) for o, p in sorted(self.world.poses().items())]
        frame = self._timed("render", lambda: render(self.grid, placements, self.camera, self.sensor,
                                                     self.s.seed * 1000 + self.ep.looks))
        self.ep.frames.append(frame.color[::4, ::4].copy())
        return cloud_of_frame(frame.color, frame.depth_mm, self.camera, self.grid, f"look {self.ep.looks}")

    def first_look(self) -> tuple[Problem, Perception]:
        cloud = self._frame()
        task = TaskSpec.model_validate(task_dict(self.inst.problem, self.inst.task))
        try:
            p = self._timed("perception", lambda: perceive(cloud, task, self.inst.catalogue))
            _tolerate_spans(p)
            problem = to_problem(p, task, self.inst.name, self.inst.catalogue).under(self.relation)
        except PerceptionError as e:
            raise EpisodeOver(False, f"perception: {e}") from None
        if self.on_look is not None:
            self.on_look(self.ep.looks, p)
        truth = self.world.truth().state
        true_columns = columns_of(truth)
        seen_columns = columns_of(problem.init)
        for cell, col in sorted(seen_columns.items()):
            there = true_columns.get(cell, [])
            if len(there) != len(col):
                raise EpisodeOver(False, f"perception: {len(col)} object(s) seen at {cell}, where {len(there)} stand")
            for o, body in zip(col, there, strict=True):
                self.body[o] = body
                self._remember(o, p.object(o))
        if len(self.body) != len(truth.objects):
            raise EpisodeOver(False, f"perception: {len(p.objects)} objects seen of {len(truth.objects)}")
        return problem, p

    def _remember(self, o: str, blob, r: Orientation | None = None) -> None:
        self.signatures[o] = Signature.of(blob)
        self.measured[(o, r or blob.orientation)] = blob.height

    def height(self, o: str, r: Orientation) -> float | None:
        if o in self.known:
            return self.known[o].height(r) / 1000
        return self.measured.get((o, r))

    def look(self, belief: State) -> Seen:
        cloud = self._frame()
        try:
            p = self._timed("perception", lambda: perceive(cloud))
        except PerceptionError as e:
            raise EpisodeOver(False, f"perception: {e}") from None
        seen = track(p, belief, self.signatures, self.height)
        self.raw = p
        if self.on_look is not None:
            self.on_look(self.ep.looks, seen.perception)
        for o in seen.lost + list(seen.resized):  # lost, or seen at a height its shape does not give
            self.known.pop(o, None)
        if seen.state is not None:
            for o, h in seen.resized.items():  # its height as seen, until it is recognised again
                self.measured[(o, seen.state.ori_is[o])] = h
        if seen.state is not None:
            for b in seen.perception.objects:
                if seen.state.is_at[b.name] not in seen.state.is_at and seen.state.on(b.name) is None:
                    self._remember(b.name, b, seen.state.ori_is[b.name])
        return seen

    def recheck(self, belief: State) -> Seen:
        """The last look again, strictly (:func:`seeplan.perception.track.track`): what it shows of
        ``belief`` without assuming what it does not show."""
        assert self.raw is not None, "a look comes first"
        return track(self.raw, belief, self.signatures, self.height, strict=True)

    # --- planning -------------------------------------------------------------
    def plan(self, problem: Problem, perception: Perception) -> Plan | None:
        cat = problem.catalogue
        source: PluginSource | RecognitionSource
        if self.s.recognizer is not None:
            source = PluginSource(perception, self.s.recognizer, cat, per_answer=self.s.recognizer_timeout)
        else:
            source = RecognitionSource(perception, self.db)
        faulty = FaultyRecognition(source, self.s.faults.recognition, tuple(cat.shapes.values()), self.rng)
        timed = _TimedSource(faulty, self.ep.times)
        sp = ScenePlanning(problem, perception, TaskSpec(), None)
        limit = self.remaining() if self.s.plan_timeout is None else min(self.remaining(), self.s.plan_timeout)
        options = Options(timeout=limit, prior=scene_prior(self.s.prior, sp.perception, sp.problem.catalogue), anytime=self.s.anytime)
        t = time.perf_counter()
        planned = plan_with(self.s.strategy, problem, timed, options, given=self.known)
        result, oracle = planned.result, planned.oracle
        self.last_plan_s = time.perf_counter() - t - timed.spent
        self.ep.times["planning"] += self.last_plan_s
        self.known.update(oracle.shapes)
        self.ep.queries += oracle.queries
        self.ep.wrong_recognitions += faulty.wrong
        self.asked = [f"{o} (wrong)" if o in faulty.wrong else o for o in oracle.order]
        best = result.best
        if best is not None:
            return best.plan
        if result.status.value == "timeout":
            if self.s.plan_timeout is not None and limit < self.remaining():
                raise EpisodeOver(False, f"timeout: no plan within the planning limit of {self.s.plan_timeout:g} s")
            raise EpisodeOver(False, f"timeout: planning ran out of the episode's {self.s.timeout:g} s")
        return None

    # --- acting -----------------------------------------------------------------
    def act(self, m: Move, repair_at: str | None = None) -> str | None:
        """Carry out ``m`` in the simulator; returns what went wrong that the robot did not intend.
        A repair grasps the object at the cell ``repair_at`` where the robot believes it is:
        nothing is there to grasp when it lies in another cell."""
        obj = self.body[m.obj]
        to = self.body.get(m.to, m.to)
        self.ep.moves += 1
        if repair_at is not None and self.truth()[0].table_cell(m.obj) != repair_at:
            return f"the grasp of {m.obj} found nothing at {repair_at}"
        if self.s.faults.drop and self.rng.random() < self.s.faults.drop:
            self._timed("simulation", lambda: self.world.drop(obj, self.rng))
            return f"the grasp of {m.obj} failed: it fell at its source"
        self._timed("simulation", lambda: self.world.lift_and_place(obj, to, m.orientation, self.rng,
                                                                    self.s.faults.placement))
        return None

    def knock(self) -> str:
        truth = self.world.truth().state
        free_objs = [o for o in truth.objects if truth.on(o) is None]
        body = free_objs[int(self.rng.integers(len(free_objs)))]
        taken = {truth.table_cell(o) for o in truth.objects}
        free = [c.name for c in self.grid.cells if c.name not in taken]
        name = {b: o for o, b in self.body.items()}
        before = self.truth()[0]
        what = self._timed("simulation", lambda: self.world.knock(body, self.rng, free))
        return "knock: " + what.replace(body, name[body], 1) + changed(before, self.truth()[0], name[body])


def _tolerate_spans(p: Perception) -> None:
    """A part over a cell border is taken at its nearest cell (the robot can pick it where it lies);
    two parts in one cell stay an ambiguity."""
    for b in p.objects:
        b.notes = [n for n in b.notes if not n.startswith(SPANS)]
    p.ambiguous = [m for m in p.ambiguous if SPANS not in m]


class _TimedSource:
    """Times recognition apart from planning."""

    def __init__(self, source, times: dict[str, float]) -> None:
        self.source, self.times, self.spent = source, times, 0.0

    def recognise(self, obj: str) -> Shape:
        t = time.perf_counter()
        try:
            return self.source.recognise(obj)
        except KeyError:
            raise EpisodeOver(False, f"cannot tell apart: {obj} is not seen, and a plan needs its shape") from None
        finally:
            dt = time.perf_counter() - t
            self.spent += dt
            self.times["recognition"] += dt


def _look_json(seen: Seen | None, perception: Perception | None) -> dict:
    p = seen.perception if seen is not None else perception
    assert p is not None
    return {"objects": len(p.objects), "tilted": seen.tilted if seen else [],
            "partial": [why for _, why in p.partial] + (seen.notes if seen else []),
            **({"resized_mm": {o: round(h * 1000) for o, h in seen.resized.items()}} if seen and seen.resized else {})}


def run_episode(inst: Instance, settings: LoopSettings, db: ModelDatabase,
                on_step: Callable[[Step], None] | None = None,
                on_look: Callable[[int, Perception], None] | None = None) -> Episode:
    """One episode of ``inst`` (its problem carries the stability relation); never raises for
    what happens in the world (the episode records it).
    ``on_step`` sees each step's record, ``on_look`` each look's perception (for a viewer)."""
    robot = Robot(inst, settings, db, on_look)
    ep = robot.ep
    try:
        _episode(robot, on_step)
    except EpisodeOver as end:
        ep.success, ep.reason = end.success, end.reason
    ep.known = dict(robot.known)
    return ep


def _record(robot: Robot, step: Step, on_step) -> None:
    robot.ep.steps.append(step)
    if on_step is not None:
        on_step(step)


def _episode(robot: Robot, on_step) -> None:
    ep, s = robot.ep, robot.s
    problem, perception = robot.first_look()
    ep.problem = problem
    belief = problem.init
    q0 = ep.queries
    plan = robot.plan(problem, perception)
    truth, _ = robot.truth()
    _record(robot, Step(_look_json(None, perception), ep.queries - q0, [str(m) for m in plan.moves] if plan else None,
                        None, None, state_json(belief), state_json(truth), None, asked=robot.asked,
                        plan_s=robot.last_plan_s), on_step)
    if plan is None:
        raise EpisodeOver(False, "no plan from what is seen")
    ep.first_plan = len(plan)
    budget = 2 * len(plan) + 5
    knocks = sorted(int(k) for k in robot.rng.integers(0, max(1, len(plan)), size=s.faults.knock))
    pending = list(plan.moves)
    if problem.goal.holds(belief) and not pending:
        _judge(robot, belief)
    while True:
        if not pending:
            if problem.goal.holds(belief):
                _judge(robot, belief)
            raise EpisodeOver(False, "the plan ended without the goal seen")
        if ep.moves >= budget:
            raise EpisodeOver(False, f"move budget spent ({budget} moves)")
        robot.remaining()
        m = pending.pop(0)
        before = belief
        predicted = belief.moved(m.obj, m.to, m.orientation)
        slip = robot.act(m, robot.repairing.pop(m, None))
        events = [slip] if slip else []
        events += [robot.knock() for k in knocks if k == ep.moves - 1]  # between this move and the next
        event = "; ".join(events) or None
        if not s.closed:
            belief = predicted
            _record(robot, Step({}, 0, None, str(m), state_json(predicted), None, state_json(robot.truth()[0]), None,
                                event), on_step)
            if not pending:
                _judge(robot, None)
            continue
        try:
            belief, pending, verified = _look_and_replan(robot, problem, before, m, predicted, pending, budget,
                                                         event, on_step)
        except EpisodeOver as over:
            if len(ep.steps) < ep.moves + 1:  # the move's step was not written yet: write it, one line per move
                _record(robot, Step({}, 0, None, str(m), state_json(predicted), None,
                                    state_json(robot.truth()[0]), None, event, end=over.reason), on_step)
            raise
        if verified:
            _judge(robot, belief)


def _look_and_replan(robot: Robot, problem: Problem, before: State, m: Move, predicted: State,
                     pending: list[Move], budget: int, event: str | None,
                     on_step) -> tuple[State, list[Move], bool]:
    """Look after ``m``; replan when the world is not as predicted.  Records the step (with the
    replan's plan, or its end) and returns the belief, the moves still to make, and whether the
    goal holds as seen and verified (:func:`_verify`)."""
    ep, s = robot.ep, robot.s
    seen = robot.look(predicted)
    truth, _ = robot.truth()
    q0 = ep.queries
    robot.asked = []
    check = verify(robot.recheck, robot.signatures, problem, seen) if seen.state is not None and problem.goal.holds(seen.state) else None
    if isinstance(check, Seen):  # the strict look sees otherwise: that is what is seen
        seen, check = check, None
    matched = seen.state == predicted and not seen.resized  # a shape in doubt: replan, asking it again

    def step(plan: list[str] | None, end: str | None = None, replanned: bool = False) -> None:
        _record(robot, Step(_look_json(seen, None), ep.queries - q0, plan, str(m), state_json(predicted),
                            state_json(seen.state), state_json(truth), matched if seen.state is not None else False,
                            event, robot.asked, end=end, replanned=replanned,
                            plan_s=robot.last_plan_s if replanned else None, repair=check), on_step)

    if seen.state is None:
        reason = f"cannot tell apart: {', '.join(seen.lost)}"
        step(None, reason)
        raise EpisodeOver(False, reason)
    belief = seen.state
    if check is not None:  # the goal is seen, but not shown: place the unsure object again, or give up
        o = check.split(":")[0]
        if robot.repairs >= MAX_REPAIRS or belief.on(o) is not None:  # spent, or another part rests on it
            reason = (f"the goal is seen but not verified after {counted(robot.repairs, 'repair')}: {check}"
                      + ("" if belief.on(o) is None else f" (under {belief.on(o)}: it cannot be placed again)"))
            step(None, reason)
            raise EpisodeOver(False, reason)
        robot.repairs += 1
        repair = Move(o, belief.is_at[o], belief.ori_is[o])
        robot.repairing[repair] = belief.table_cell(o)
        step(None)
        return belief, [repair, *pending], False
    if matched:
        step(None)
        return belief, pending, problem.goal.holds(belief)
    if event is None:  # with no fault to blame, the same failure twice: the world is not as it is seen
        if (before, m) in robot.failed:
            reason = f"{m} did not end as predicted twice from the same state seen: the world is not as seen"
            step(None, reason)
            raise EpisodeOver(False, reason)
        robot.failed.add((before, m))
    checks = move_checks(problem.grid, before, m, towers=problem.stability.has_loads)
    relied = set().union(*(c.needs for c in checks))
    if any(belief.is_at[o] != predicted.is_at[o] or belief.ori_is[o] != predicted.ori_is[o]
           for o in relied | {m.obj}):  # the move did not end as its checks said: their shapes are asked again
        for o in relied:
            robot.known.pop(o, None)
    if ep.replans >= s.max_replans:
        reason = f"replans spent ({s.max_replans})"
        step(None, reason)
        raise EpisodeOver(False, reason)
    ep.replans += 1
    robot.last_plan_s = None
    horizon = max(problem.max_steps, budget - ep.moves)  # what is left may need more than the first bound
    try:
        again = robot.plan(replace(problem, init=belief, max_steps=horizon), seen.perception)
    except EpisodeOver as over:
        step(None, over.reason, replanned=True)
        raise
    if again is None:
        reason = "no plan from what is seen"
        step(None, reason, replanned=True)
        raise EpisodeOver(False, reason)
    step([str(x) for x in again.moves], replanned=True)
    return belief, list(again.moves), False


def _judge(robot: Robot, seen: State | None) -> None:
    """The goal holds as seen (closed loop): success when it holds in the simulator's truth too."""
    goal = robot.ep.problem.goal  # type: ignore[union-attr]
    truth, _ = robot.truth()
    if goal.holds(truth):
        raise EpisodeOver(True, "the goal holds, seen and true" if seen is not None else "the goal holds (truth)")
    if seen is None:
        raise EpisodeOver(False, "open loop: the goal does not hold at the end")
    raise EpisodeOver(False, "the goal is seen but does not hold in the simulator")
