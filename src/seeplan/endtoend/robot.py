"""The robot of the loop (:mod:`seeplan.endtoend.loop`): what it senses, knows, plans and does.

The world is :class:`~seeplan.physics.world.SimWorld`, the instance's true
shapes at seeded poses; the robot knows only what it perceives.  Each look
renders a Kinect frame of the simulator's poses, runs bottom-up perception,
and (after the first) tracks the objects it knows (:mod:`seeplan.perception.track`).
A goal seen but not shown from the robot's side is looked at from the grid's other side.
Recognition is asked of that frame, only when a plan needs it.  A shape once
recognised stays known while tracking keeps the object; when a move does not
end as predicted, the shapes its checks relied on are forgotten and asked
again if a plan needs them; one that the look does not show then (a part fell on it) is recalled,
the answer of the look that last showed it.  Every query is counted.
"""
from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from seeplan.adapters.priors import extents_prior, scene_prior
from seeplan.endtoend.asking import DOUBTS, EpisodeOver, TimedSource, doubted_shapes, recognition_of
from seeplan.endtoend.compose import plan_with
from seeplan.endtoend.faults import FaultyRecognition
from seeplan.endtoend.record import Episode, LoopSettings, changed
from seeplan.endtoend.verify import verify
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
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.state import State
from seeplan.world.task import Instance, Move, Plan, Problem
from seeplan.world.tasks import task_dict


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
        self.answered: dict[str, Shape] = {}  # every object's last answer, even when forgotten since
        self.signatures: dict[str, Signature] = {}
        self.measured: dict[tuple[str, Orientation], float] = {}
        self.body: dict[str, str] = {}  # the robot's name -> the simulator's body
        self.asked: list[str] = []  # what the last plan asked
        self.last_plan_s: float | None = None  # the last planning call's seconds
        self.raw: Perception | None = None  # the last look's bottom-up perception
        self.repairs = 0  # goal objects placed again because the goal could not be verified
        self.repairing: dict[Move, str] = {}  # a repair move -> the cell where the object is believed
        self.planned: dict[str, Orientation] = {}  # each object's orientation in the last planned move of it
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
    def _frame(self, camera: Camera | None = None):
        """A look's cloud, from the robot's camera (its image kept for the storyboard) or ``camera``."""
        self.ep.looks += 1
        cam = camera or self.camera
        placements = [placement_at(self.grid, o, self.world.shapes[o], p) for o, p in sorted(self.world.poses().items())]
        frame = self._timed("render", lambda: render(self.grid, placements, cam, self.sensor,
                                                     self.s.seed * 1000 + self.ep.looks))
        if camera is None:
            self.ep.frames.append(frame.color[::4, ::4].copy())
        return cloud_of_frame(frame.color, frame.depth_mm, cam, self.grid, f"look {self.ep.looks}")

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
        if seen.state is not None:  # its height as seen, until it is recognised (again)
            for o, h in (seen.resized | seen.measured).items():
                self.measured[(o, seen.state.ori_is[o])] = h
        if seen.state is not None:
            for b in seen.perception.objects:  # a lone part seen whole: its signature as it is now
                if seen.state.is_at[b.name] not in seen.state.is_at and seen.state.on(b.name) is None \
                        and b.name not in seen.pieces:
                    self._remember(b.name, b, seen.state.ori_is[b.name])
        return seen

    def shown_aside(self, problem: Problem, belief: State) -> bool:
        """The goal, seen but not shown from the robot's side, looked at from the grid's other side
        (a column's top hidden behind a taller column in front): is it shown from there?"""
        try:
            p = self._timed("perception", lambda: perceive(self._frame(Camera.opposite(self.grid))))
        except PerceptionError:
            return False
        seen = track(p, belief, self.signatures, self.height)
        if seen.state is None or not problem.goal.holds(seen.state):
            return False
        return verify(lambda b: track(p, b, self.signatures, self.height, strict=True),
                      self.signatures, problem, seen) is None

    def _relook(self, belief: State, k: int) -> Perception | None:
        """A new look (from the grid's other side first, then the robot's), tracked from ``belief``:
        its perception, when it sees ``belief``."""
        try:
            p = self._timed("perception", lambda: perceive(self._frame(Camera.opposite(self.grid) if k % 2 == 0
                                                                       else self.camera)))
        except PerceptionError:
            return None
        seen = track(p, belief, self.signatures, self.height)
        return seen.perception if seen.state == belief else None

    def recheck(self, belief: State) -> Seen:
        """The last look again, strictly (:func:`seeplan.perception.track.track`): what it shows of
        ``belief`` without assuming what it does not show."""
        assert self.raw is not None, "a look comes first"
        return track(self.raw, belief, self.signatures, self.height, strict=True)

    # --- planning -------------------------------------------------------------
    def plan(self, problem: Problem, perception: Perception, cap: float | None = None) -> Plan | None:
        """A plan from what is known, asking what it needs.  Asked again (up to :data:`DOUBTS`
        times): when there is none because a goal part recognised before cannot bear the goal
        above it (a wrong answer), that part's shape; when the search runs past ``cap`` seconds
        (a replan refuting horizon after horizon, most often under a wrong answer), the shapes
        it asked and those of the goal's parts.  The last try has the episode's time left;
        ``last_plan_s`` counts every try."""
        spent = 0.0
        try:
            for attempt in range(DOUBTS + 1):
                self.last_plan_s = None
                try:
                    plan, capped = self._plan_once(problem, perception, None if attempt == DOUBTS else cap)
                finally:  # a try that ends the episode (time is up) counts too
                    spent += self.last_plan_s or 0.0
                if plan is not None:
                    return plan
                doubted = doubted_shapes(problem, self.known) if capped is None else capped
                if capped is None and not doubted:
                    return None
                if capped is not None and not doubted:  # nothing to doubt: the search goes on, uncapped
                    cap = None
                if capped:  # asked again of a new look: the same points would give the same answers
                    perception = self._relook(problem.init, attempt) or perception
                for o in doubted:
                    self.known.pop(o, None)
                self.ep.doubted += doubted
            return None
        finally:
            self.last_plan_s = spent

    def _plan_once(self, problem: Problem, perception: Perception,
                   cap: float | None) -> tuple[Plan | None, list[str] | None]:
        """One planning call: its plan (None: no plan), and when it ran past ``cap`` first, the
        shapes to doubt (:meth:`plan`)."""
        cat = problem.catalogue
        faulty = recognition_of(perception, self.s, self.db, self.inst.catalogue, self.rng)

        def again() -> FaultyRecognition | None:  # the source over a new look, when an answer is asked again
            p = self._relook(problem.init, 0)
            return None if p is None else recognition_of(p, self.s, self.db, self.inst.catalogue, self.rng)

        fits = {o: frozenset(x.name for x in c) for o, c in extents_prior(perception, cat).by_object.items()}
        timed = TimedSource(faulty, self.ep.times, self.answered, fits, again)
        sp = ScenePlanning(problem, perception, TaskSpec(), None)
        left = self.remaining()
        limit = min(x for x in (left, self.s.plan_timeout, cap) if x is not None)
        options = Options(timeout=limit, prior=scene_prior(self.s.prior, sp.perception, sp.problem.catalogue), anytime=self.s.anytime)
        t = time.perf_counter()
        planned = plan_with(self.s.strategy, problem, timed, options, given=self.known)
        result, oracle = planned.result, planned.oracle
        self.last_plan_s = time.perf_counter() - t - timed.spent
        self.ep.times["planning"] += self.last_plan_s
        self.known.update(oracle.shapes)
        self.answered.update(oracle.shapes)
        self.ep.queries += oracle.queries + len(timed.second)
        wrong = {o for o in faulty.wrong if o not in timed.taken} | {o for o in (timed.other.wrong if timed.other else ()) if o in timed.taken}
        self.ep.wrong_recognitions += sorted(wrong)
        self.asked = [o + (" (recalled: not seen)" if o in timed.recalled else "")
                      + (" (asked again of a new look: not its size)" if o in timed.second else "")
                      + (" (wrong)" if o in wrong else "") for o in oracle.order]
        best = result.best
        if best is not None:
            return best.plan, None
        if result.status.value == "timeout":
            if cap is not None and limit == cap and cap < left:
                goal = problem.goal.names()
                return None, sorted(o for o in self.known if o in goal or o in oracle.order)
            if self.s.plan_timeout is not None and limit < self.remaining():
                raise EpisodeOver(False, f"timeout: no plan within the planning limit of {self.s.plan_timeout:g} s")
            raise EpisodeOver(False, f"timeout: planning ran out of the episode's {self.s.timeout:g} s")
        return None, None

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
