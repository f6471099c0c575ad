"""The robot of the loop (:mod:`seeplan.endtoend.loop`): what it senses, knows, plans and does.

The world is :class:`~seeplan.physics.world.SimWorld`, the instance's true
shapes at seeded poses; the robot knows only what it perceives.  Each look
renders a Kinect frame of the simulator's poses, runs bottom-up perception,
and (after the first) tracks the objects it knows (:mod:`seeplan.perception.track`).
A goal seen but not shown from the robot's side, and a look that loses an object, are looked at
from the grid's other side.  A column that does not stand as placed, with no fault to blame,
teaches the robot's stability relation what gave way (:meth:`Robot.learn_fall`); its replans
are made under what it learned.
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

from seeplan.endtoend.asking import EpisodeOver
from seeplan.endtoend.record import Episode, LoopSettings, changed
from seeplan.endtoend.robot_planning import Planning
from seeplan.endtoend.verify import verify
from seeplan.perception.associate import TaskSpec
from seeplan.perception.cloud import PerceptionError
from seeplan.perception.column_fit import Signature
from seeplan.perception.io import cloud_of_frame
from seeplan.perception.localize import SPANS
from seeplan.perception.models import ModelDatabase
from seeplan.perception.perceive import Perception, perceive, to_problem
from seeplan.perception.track import Seen, columns_of, track
from seeplan.physics.world import SimWorld
from seeplan.scenes.camera import Camera
from seeplan.scenes.placement import placement_at
from seeplan.scenes.render import render
from seeplan.scenes.sensor import SensorModel
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.state import State
from seeplan.world.task import Instance, Move, Problem
from seeplan.world.tasks import task_dict

SETTLE = 3  # the times a goal look's guessed heights are asked again (:meth:`Robot.settle`)


class Robot(Planning):
    """One episode: the simulated world, what the robot knows, and the record."""

    def __init__(self, inst: Instance, settings: LoopSettings, db: ModelDatabase,
                 on_look: Callable[[int, Perception], None] | None = None) -> None:
        self.inst, self.s, self.db, self.on_look = inst, settings, db, on_look
        self.relation = inst.problem.stability  # the relation travels with the problem
        self.rng = np.random.default_rng([settings.seed, 0x100F])
        self.start = time.perf_counter()
        self.ep = Episode(inst.name, settings, self.relation.to_json(), inst.problem.reach.to_json())
        self.world = self._timed("simulation", lambda: SimWorld(inst, settings.seed))
        self.grid = inst.problem.grid
        self.camera = Camera.default(self.grid)
        self.sensor = SensorModel()
        self.known: dict[str, Shape] = {}
        self.answered: dict[str, Shape] = {}  # every object's last answer, even when forgotten since
        self.confirmed: dict[str, Shape] = {}  # the shapes two answers agreed on (Planning.confirm)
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
        self.dropped = False  # the last grasp slipped: the hand came back empty (the gripper tells)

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
            problem = (to_problem(p, task, self.inst.name, self.inst.catalogue).under(self.relation)
                       .under(self.inst.problem.reach))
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
        self.raw, seen = p, track(p, belief, self.signatures, self.height)
        aside = self._aside(belief) if seen.state is None and seen.lost else None
        if aside is not None:
            lost = seen.lost
            self.raw, seen = aside
            seen.notes.insert(0, f"{', '.join(lost)}: not seen from the robot's side, seen from the grid's other side")
        self._keep(seen)
        if self.on_look is not None:
            self.on_look(self.ep.looks, seen.perception)
        return seen

    def _aside(self, belief: State) -> tuple[Perception, Seen] | None:
        """A look from the grid's other side, when the robot's loses an object (hidden behind a
        tower, or by a part fallen in front of it): its perception and what it shows, when it
        shows every object."""
        try:
            p = self._timed("perception", lambda: perceive(self._frame(Camera.opposite(self.grid))))
        except PerceptionError:
            return None
        seen = track(p, belief, self.signatures, self.height)
        return (p, seen) if seen.state is not None else None

    def settle(self, belief: State, seen: Seen) -> Seen:
        """A look whose heights were guessed (a column kept as believed, its shapes in doubt): those
        shapes asked of it now, and the look tracked again with their answers, trusted (up to
        :data:`SETTLE` times: then the part below is in doubt)."""
        asked: list[str] = []
        marks: list[str] = []
        for _ in range(SETTLE):
            if not seen.guessed or seen.state is None:
                break
            self.ask(seen.guessed, seen.state, seen.perception)
            asked, marks = asked + seen.guessed, marks + self.asked
            assert self.raw is not None, "a look comes first"
            seen = self._tracked(self.raw, belief, frozenset(asked))
        self.asked = marks
        return seen

    def _tracked(self, p: Perception, belief: State, trusted: frozenset[str] = frozenset()) -> Seen:
        """``p`` tracked from ``belief``; what it shows kept (:meth:`_keep`)."""
        return self._keep(track(p, belief, self.signatures, self.height, trusted=trusted))

    def _keep(self, seen: Seen) -> Seen:
        """What a look shows, kept: heights seen, signatures of lone parts; shapes of parts lost or
        seen at another height forgotten."""
        for o in seen.lost + list(seen.resized):  # lost, or seen at a height its shape does not give
            self.known.pop(o, None)
        if seen.state is not None:  # its height as seen, until it is recognised (again)
            for o, h in (seen.resized | seen.measured).items():
                if o not in seen.guessed:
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

    # --- learning ---------------------------------------------------------------
    def learn_fall(self, before: State, m: Move, seen: State) -> None:
        """With no fault to blame, the look shows the column ``m`` built not standing as placed: its
        lowest part not where it was put gave way under the parts above it (none: the pair fell).
        The robot's relation learns it (:meth:`~seeplan.world.stability.StabilityRelation.fallen`),
        by the shapes known, and the plans that follow avoid it.  Nothing is learned of a part or
        support whose shape is not known."""
        column = [m.obj, m.to]  # the column as predicted, from m's object down to its cell
        while column[-1] in before.is_at:
            column.append(before.is_at[column[-1]])
        cell = column[-1]
        for depth in range(len(column) - 2, -1, -1):  # from the bottom up
            x, under = column[depth], column[depth + 1]
            r = m.orientation if x == m.obj else before.ori_is[x]
            if seen.is_at[x] == under and seen.ori_is[x] == r:
                continue
            support = None if under == cell else under
            if x not in self.known or (support is not None and support not in self.known):
                return
            r_s = None if support is None else before.ori_is[support]
            self.relation = self.relation.fallen(self.known[x].name, r, None if support is None else
                                                 self.known[support].name, r_s, depth)
            self.ep.learned.append(f"{x} lying {r.value} on {under}" + (f" lying {r_s.value}" if r_s else "")
                                   + f" gave way under {depth} part(s)")
            return

    # --- acting -----------------------------------------------------------------
    def act(self, m: Move, repair_at: str | None = None) -> str | None:
        """Carry out ``m`` in the simulator; returns what went wrong that the robot did not intend.
        A repair grasps the object at the cell ``repair_at`` where the robot believes it is:
        nothing is there to grasp when it lies in another cell.  A grasp that slips sets ``dropped``:
        the gripper closed on nothing, so the robot knows the part did not go (not where it fell)."""
        obj = self.body[m.obj]
        to = self.body.get(m.to, m.to)
        self.ep.moves += 1
        self.dropped = False
        if repair_at is not None and self.truth()[0].table_cell(m.obj) != repair_at:
            return f"the grasp of {m.obj} found nothing at {repair_at}"
        if self.s.faults.drop and self.rng.random() < self.s.faults.drop:
            self._timed("simulation", lambda: self.world.drop(obj, self.rng))
            self.dropped = True
            return f"the grasp of {m.obj} failed: it fell at its source"
        touched = self._timed("simulation", lambda: self.world.lift_and_place(obj, to, m.orientation, self.rng,
                                                                              self.s.faults.placement))
        self.ep.collisions += len(touched)
        if not touched:
            return None
        name = {b: o for o, b in self.body.items()}
        return "collision: " + ", ".join(f"the hand touched {name.get(c.touched, c.touched)} while {c.phase}ing"
                                         f" {m.obj} (it moved {c.moved_mm:.0f} mm)" for c in touched)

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
