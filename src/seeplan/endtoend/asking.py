"""What the robot asks of recognition in the loop (:mod:`seeplan.endtoend.robot`): answers timed
apart from planning, a part the look does not show recalled, and the shapes to doubt when a goal
turns out impossible or a replan runs long.

Input: a shape source, the answers given so far.  Output: shapes, or the episode's end
(:class:`EpisodeOver`) naming a part that cannot be recognised.
"""
from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from seeplan.adapters.plugin import PluginSource
from seeplan.adapters.recognition import RecognitionSource
from seeplan.endtoend.faults import FaultyRecognition
from seeplan.endtoend.record import LoopSettings
from seeplan.perception.models import ModelDatabase
from seeplan.perception.perceive import Perception
from seeplan.world.catalogue import Catalogue
from seeplan.world.checks import StackCheck, decide
from seeplan.world.lower_bound import unreachable_goals
from seeplan.world.shapes import Shape
from seeplan.world.task import Problem


def recognition_of(perception: Perception, s: LoopSettings, db: ModelDatabase, catalogue: Catalogue,
                   rng: np.random.Generator) -> FaultyRecognition:
    """Recognition of a look's parts (built in, or the plug-in), with the episode's faults."""
    source: PluginSource | RecognitionSource
    if s.recognizer is not None:
        source = PluginSource(perception, s.recognizer, catalogue, per_answer=s.recognizer_timeout)
    else:
        source = RecognitionSource(perception, db)
    return FaultyRecognition(source, s.faults.recognition, tuple(catalogue.shapes.values()), rng)


class EpisodeOver(Exception):
    """The episode ends: ``success`` and one line saying why."""

    def __init__(self, success: bool, reason: str) -> None:
        super().__init__(reason)
        self.success, self.reason = success, reason


def doubted_shapes(problem: Problem, known: dict[str, Shape]) -> list[str]:
    """The objects recognised so far (``known``) whose shapes cannot bear the goal above them
    (:func:`seeplan.world.lower_bound.unreachable_goals`; an object not recognised may be any
    shape of the catalogue): a wrong answer among them."""
    th, anything = problem.thresholds, tuple(problem.catalogue.shapes.values())
    cands = lambda o: (known[o],) if o in known else anything  # noqa: E731
    checks = unreachable_goals(problem, lambda c: decide(c, cands, th))
    at_fault = [(c.lower,) if isinstance(c, StackCheck) else c.needs for c in checks]  # nothing can stand on a lower
    return sorted({o for objs in at_fault for o in objs if o in known})


REPLAN_CAP_S = 15.0  # a replan's search before the shapes it relied on are doubted (most take under 1 s)
FIRST_CAP_S = 30.0  # a first plan's search before every shape is asked, as PRE asks them (INT at depth can take
# minutes to find what to ask: a two-towers task among 20 parts, INT over 150 s, with every shape known 29 s;
# INT now settles the shapes it is given, so with every shape known it plans as PRE does)
DOUBTS = 2  # the times a plan is sought again, the shapes in doubt confirmed first (Planning.confirm)


class TimedSource:
    """Times recognition apart from planning.  An answer that does not fit the part's size as
    this look measured it (``fits``: the shapes large enough, :mod:`seeplan.perception.extents`)
    is asked once more of a new look (``again``: a source over it, made on first need), and the
    second answer is taken when it fits.  An object not seen in this look (hidden under a part
    that fell on it) is recalled: the answer of the look that last showed it, for the same points
    would give the same answer; one never recognised ends the episode."""

    def __init__(self, source, times: dict[str, float], answered: dict[str, Shape],
                 fits: Mapping[str, frozenset[str]] | None = None, again: Callable[[], Any] | None = None) -> None:
        self.source, self.times, self.spent, self.answered = source, times, 0.0, answered
        self.fits, self.again = fits or {}, again
        self.recalled: list[str] = []
        self.second: list[str] = []  # asked again of a new look: the first answer did not fit the size
        self.taken: set[str] = set()  # ... and the second answer taken
        self.other: Any = None  # the source over the new look, once made
        self._made = False

    def recognise(self, obj: str) -> Shape:
        t = time.perf_counter()
        try:
            answer = self.source.recognise(obj)
            fit = self.fits.get(obj)
            if fit and answer.name not in fit and self.again is not None:
                second = self._second(obj)
                if second is not None and second.name in fit:
                    answer = second
                    self.taken.add(obj)
            return answer
        except KeyError:
            if obj in self.answered:
                self.recalled.append(obj)
                return self.answered[obj]
            raise EpisodeOver(False, f"cannot tell apart: {obj} is not seen, and a plan needs its shape") from None
        finally:
            dt = time.perf_counter() - t
            self.spent += dt
            self.times["recognition"] += dt

    def _second(self, obj: str) -> Shape | None:
        assert self.again is not None
        if not self._made:
            self.other, self._made = self.again(), True
        if self.other is None:
            return None
        self.second.append(obj)
        try:
            return self.other.recognise(obj)
        except KeyError:  # the new look does not show it
            return None
