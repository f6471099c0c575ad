"""The robot's planning (:class:`~seeplan.endtoend.robot.Robot`): a plan from what it knows,
asking recognition only what the plan needs, and asking again what turned out in doubt.

Every answer is timed apart from planning and counted as a query; the wrong ones (by the
episode's faults) are recorded, and ``asked`` marks each (recalled, asked again, wrong).
"""
from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from seeplan.adapters.priors import extents_prior, scene_prior
from seeplan.endtoend.asking import DOUBTS, EpisodeOver, TimedSource, doubted_shapes, recognition_of
from seeplan.endtoend.compose import plan_with
from seeplan.endtoend.faults import FaultyRecognition
from seeplan.endtoend.record import Episode, LoopSettings
from seeplan.perception.associate import TaskSpec
from seeplan.perception.models import ModelDatabase
from seeplan.perception.perceive import Perception
from seeplan.perception.scene import ScenePlanning
from seeplan.strategies import Options
from seeplan.world.goal_towers import unbuildable_towers
from seeplan.world.shapes import Shape
from seeplan.world.state import State
from seeplan.world.task import Instance, Plan, Problem

ANSWERS = 4  # the most answers a doubted shape is asked for, until two agree (at 1 in 5 wrong, 3.4 % stand wrong)


def _agreed(answers: list[Shape]) -> Shape | None:
    """The shape two of ``answers`` agree on, if any."""
    names = [a.name for a in answers]
    return next((a for a in answers if names.count(a.name) >= 2), None)


class Planning:
    """The robot's planning and asking (a part of :class:`~seeplan.endtoend.robot.Robot`)."""

    inst: Instance
    s: LoopSettings
    db: ModelDatabase
    rng: np.random.Generator
    ep: Episode
    known: dict[str, Shape]
    answered: dict[str, Shape]
    confirmed: dict[str, Shape]  # the shapes two answers agreed on (or the last of ANSWERS), as known then
    asked: list[str]
    last_plan_s: float | None
    remaining: Callable[[], float]
    _relook: Callable[[State, int], Perception | None]

    def plan(self, problem: Problem, perception: Perception, cap: float | None = None,
             ask_all: bool = False) -> Plan | None:
        """A plan from what is known, asking what it needs.  Doubted (up to :data:`DOUBTS` times),
        and then confirmed (:meth:`confirm`): when there is none because a goal part recognised
        before cannot bear the goal above it (a wrong answer), that part's shape; when the search
        runs past ``cap`` seconds (a replan refuting horizon after horizon, most often under a
        wrong answer), the shapes it asked and those of the goal's parts; with ``ask_all`` (a
        first plan: nothing is in doubt yet, the search is slow), every part's shape instead
        (PRE's way: the search then needs no query), and the search goes on uncapped.  Before each
        try, the parts of a goal tower that cannot stand part on part by the shapes known
        (:func:`seeplan.world.goal_towers.unbuildable_towers`).  A shape confirmed already is not
        doubted again: with nothing left to doubt, the search goes on uncapped, or there is no
        plan.  The last try has the episode's time left; ``last_plan_s`` counts every try."""
        spent = 0.0
        try:
            for attempt in range(DOUBTS + 1):
                towers = sorted({o for t in unbuildable_towers(problem, self.known) for o in t})
                perception = self.confirm(towers, problem.init, perception)
                self.last_plan_s = None
                try:
                    plan, capped = self._plan_once(problem, perception, None if attempt == DOUBTS else cap)
                finally:  # a try that ends the episode (time is up) counts too
                    spent += self.last_plan_s or 0.0
                if plan is not None:
                    return plan
                if capped is not None and ask_all:
                    perception = self.confirm(list(problem.objects), problem.init, perception)
                    cap, ask_all = None, False
                    continue
                doubted = [o for o in (doubted_shapes(problem, self.known) if capped is None else capped)
                           if not self._confirmed(o)]
                if capped is None and not doubted:
                    return None
                if capped is not None and not doubted:  # nothing to doubt: the search goes on, uncapped
                    cap = None
                perception = self.confirm(doubted, problem.init, perception)
            return None
        finally:
            self.last_plan_s = spent

    def confirm(self, objs: list[str], belief: State, perception: Perception) -> Perception:
        """Each of ``objs`` not confirmed yet asked again, of new looks (from the grid's other
        side first: the same points would give the same answer), until two answers agree (at most
        :data:`ANSWERS`; none agreeing, the last).  A wrong answer, one in five at the study's
        heaviest level, then stands only when a second one agrees with it; without a new look
        there is no second opinion worth having, so an object a new look does not show keeps the
        answer it had, and is not confirmed.  ``ep.doubted`` lists them; the look last used is returned."""
        todo = [o for o in objs if not self._confirmed(o)]
        if not todo:
            return perception
        self.ep.doubted += todo
        first = [o for o in todo if o not in self.known]
        if first:
            self.ask(first, belief, perception)
        answers = {o: [self.known[o]] for o in todo}
        for k in range(ANSWERS - 1):
            pending = [o for o in todo if _agreed(answers[o]) is None]
            if not pending:
                break
            look = self._relook(belief, k)
            if look is None:
                break
            perception = look
            self.ask(pending, belief, perception)
            for o in pending:
                answers[o].append(self.known[o])
        for o in todo:
            agreed = _agreed(answers[o])
            self.known[o] = self.answered[o] = agreed or answers[o][-1]
            if agreed is not None or len(answers[o]) == ANSWERS:
                self.confirmed[o] = self.known[o]
        return perception

    def _confirmed(self, o: str) -> bool:
        """Whether ``o``'s shape as known is the one :meth:`confirm` settled on."""
        return o in self.confirmed and o in self.known and self.confirmed[o].name == self.known[o].name

    def _plan_once(self, problem: Problem, perception: Perception,
                   cap: float | None) -> tuple[Plan | None, list[str] | None]:
        """One planning call: its plan (None: no plan), and when it ran past ``cap`` first, the
        shapes to doubt (:meth:`plan`)."""
        faulty, timed = self._source(problem.init, perception)
        sp = ScenePlanning(problem, perception, TaskSpec(), None)
        left = self.remaining()
        limit = min(x for x in (left, self.s.plan_timeout, cap) if x is not None)
        options = Options(timeout=limit, prior=scene_prior(self.s.prior, sp.perception, sp.problem.catalogue), anytime=self.s.anytime)
        t = time.perf_counter()
        planned = plan_with(self.s.strategy, problem, timed, options, given=self.known)
        result, oracle = planned.result, planned.oracle
        self.last_plan_s = time.perf_counter() - t - timed.spent
        self.ep.times["planning"] += self.last_plan_s
        self._account(faulty, timed, oracle.shapes, oracle.order, oracle.queries)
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

    def ask(self, objs: list[str], belief: State, perception: Perception) -> None:
        """Recognise ``objs`` of this look now, whatever a plan needs (their heights are in doubt)."""
        faulty, timed = self._source(belief, perception)
        shapes = {o: timed.recognise(o) for o in objs}
        self._account(faulty, timed, shapes, list(objs), len(objs))

    def _source(self, belief: State, perception: Perception) -> tuple[FaultyRecognition, TimedSource]:
        """Recognition of this look with the episode's faults, and the timed source over it."""
        faulty = recognition_of(perception, self.s, self.db, self.inst.catalogue, self.rng)

        def again() -> FaultyRecognition | None:  # the source over a new look, when an answer is asked again
            p = self._relook(belief, 0)
            return None if p is None else recognition_of(p, self.s, self.db, self.inst.catalogue, self.rng)

        cat = self.inst.catalogue
        fits = {o: frozenset(x.name for x in c) for o, c in extents_prior(perception, cat).by_object.items()}
        return faulty, TimedSource(faulty, self.ep.times, self.answered, fits, again)

    def _account(self, faulty: FaultyRecognition, timed: TimedSource, shapes: dict[str, Shape],
                 order: list[str], queries: int) -> None:
        """What was asked: the shapes known, the queries counted, the wrong answers, ``asked``."""
        self.known.update(shapes)
        self.answered.update(shapes)
        self.ep.queries += queries + len(timed.second)
        wrong = {o for o in faulty.wrong if o not in timed.taken} | {o for o in (timed.other.wrong if timed.other else ()) if o in timed.taken}
        self.ep.wrong_recognitions += sorted(wrong)
        self.asked = [o + (" (recalled: not seen)" if o in timed.recalled else "")
                      + (" (asked again of a new look: not its size)" if o in timed.second else "")
                      + (" (wrong)" if o in wrong else "") for o in order]

