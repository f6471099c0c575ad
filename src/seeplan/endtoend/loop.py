"""The robot's loop: sense, plan, act in MuJoCo, look again, replan.

The robot (:class:`~seeplan.endtoend.robot.Robot`) senses, plans and acts; this module runs its
episode.  Closed loop: after each move, look; if the state seen is not the state
predicted, replan from it.  Open loop (the baseline): plan once from the
first look, execute every move blind, judge by the truth at the end.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from seeplan.endtoend.asking import FIRST_CAP_S, REPLAN_CAP_S, EpisodeOver
from seeplan.endtoend.record import Episode, LoopSettings, Step, state_json
from seeplan.endtoend.robot import Robot
from seeplan.endtoend.verify import MAX_REPAIRS, verify
from seeplan.perception.models import ModelDatabase
from seeplan.perception.perceive import Perception
from seeplan.perception.track import Seen, columns_of
from seeplan.wording import counted
from seeplan.world.checks import move_checks
from seeplan.world.state import State
from seeplan.world.task import Instance, Move, Problem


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
    plan = robot.plan(problem, perception, FIRST_CAP_S, ask_all=True)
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
        repair_at = robot.repairing.pop(m, None)
        if repair_at is None:
            robot.planned[m.obj] = m.orientation
        slip = robot.act(m, repair_at)
        if robot.dropped and s.closed:  # the hand came back empty: the part is at its source, as far as it knows
            predicted, pending = before, [m, *pending]  # as seen there, the move is made again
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
    q0 = ep.queries
    seen = robot.look(predicted)
    robot.asked = []
    seen, check = _goal_check(robot, problem, predicted, seen)
    truth, _ = robot.truth()
    matched = seen.state == predicted and not seen.resized  # a shape in doubt: replan, asking it again

    def step(plan: list[str] | None, end: str | None = None, replanned: bool = False) -> None:
        _record(robot, Step(_look_json(seen, None), ep.queries - q0, plan, str(m), state_json(predicted),
                            state_json(seen.state), state_json(truth), matched if seen.state is not None else False,
                            event, robot.asked, end=end, replanned=replanned,
                            plan_s=robot.last_plan_s if replanned else None, repair=check,
                            again=robot.dropped and matched and end is None and not replanned), on_step)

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
        repair = Move(o, belief.is_at[o], robot.planned.get(o, belief.ori_is[o]))  # as planned, not as it leans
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
    if event is None and not robot.dropped:
        robot.learn_fall(before, m, belief)
    checks = move_checks(problem.grid, before, m, model=problem.check_model)
    relied = set().union(*(c.needs for c in checks))
    if not robot.dropped and any(belief.is_at[o] != predicted.is_at[o] or belief.ori_is[o] != predicted.ori_is[o]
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
        again = robot.plan(replace(problem, init=belief, max_steps=horizon).under(robot.relation), seen.perception,
                           REPLAN_CAP_S)
    except EpisodeOver as over:
        step(None, over.reason, replanned=True)
        raise
    if again is None:
        reason = "no plan from what is seen"
        step(None, reason, replanned=True)
        raise EpisodeOver(False, reason)
    step([str(x) for x in again.moves], replanned=True)
    return belief, list(again.moves), False


def _goal_check(robot: Robot, problem: Problem, predicted: State, seen: Seen) -> tuple[Seen, str | None]:
    """When the look shows the goal: is it shown (:func:`seeplan.endtoend.verify.verify`)?  The look
    (a strict one may see otherwise), and None (shown, or not the goal) or ``"obj: why"`` (place it
    again).  Heights guessed (a column kept as believed) have their shapes asked first
    (:meth:`Robot.settle`): a goal is never shown by guesses."""
    if seen.state is None or not problem.goal.holds(seen.state):
        return seen, None
    if seen.guessed:
        seen = robot.settle(predicted, seen)
        if seen.state is None or not problem.goal.holds(seen.state):
            return seen, None
        if seen.guessed:
            column = {o: k for col in columns_of(seen.state).values() for k, o in enumerate(col)}
            o = max(seen.guessed, key=lambda x: (column.get(x, 0), x))
            return seen, f"{o}: no shape asked gives its column's height"
    assert seen.state is not None
    check = verify(robot.recheck, robot.signatures, problem, seen)
    if isinstance(check, Seen):  # the strict look sees otherwise: that is what is seen
        return check, None
    if check is not None and robot.shown_aside(problem, seen.state):
        seen.notes.append(f"{check}; shown from the grid's other side")
        return seen, None
    return seen, check


def _judge(robot: Robot, seen: State | None) -> None:
    """The goal holds as seen (closed loop): success when it holds in the simulator's truth too."""
    goal = robot.ep.problem.goal  # type: ignore[union-attr]
    truth, _ = robot.truth()
    if goal.holds(truth):
        raise EpisodeOver(True, "the goal holds, seen and true" if seen is not None else "the goal holds (truth)")
    if seen is None:
        raise EpisodeOver(False, "open loop: the goal does not hold at the end")
    raise EpisodeOver(False, "the goal is seen but does not hold in the simulator")
