"""The record of one episode of the robot's loop: its settings, one step per look (the first
look, then one per move), the episode, and the one line a move reads as.  Every place that
tells an episode (the printed lines, ``episode.json``, the storyboard, the study's records)
reads this record, so they agree."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from seeplan.endtoend.faults import Faults
from seeplan.world.shapes import Shape
from seeplan.world.state import State
from seeplan.world.task import Problem


@dataclass(frozen=True)
class LoopSettings:
    strategy: str = "int"
    prior: str = "catalogue"
    faults: Faults = Faults()
    seed: int = 0
    max_replans: int = 10
    closed: bool = True
    timeout: float = 300.0  # the whole episode, seconds
    recognizer: Callable | None = None
    recognizer_timeout: float = 10.0
    anytime: bool = False  # each plan by the anytime search: the shortest found within plan_timeout is carried out
    plan_timeout: float | None = None  # seconds per planning call (None: the episode's time left)


@dataclass
class Step:
    look: dict
    queries: int
    plan: list[str] | None
    move: str | None
    predicted: dict | None
    seen: dict | None
    truth: dict | None
    matched: bool | None
    event: str | None = None  # a knock or a dropped grasp before the look
    asked: list[str] = field(default_factory=list)  # the objects recognised at this step (wrong answers marked)
    end: str | None = None  # why the episode ended at this step (the episode's reason), if it did
    replanned: bool = False  # a replan was made here (``plan`` its plan; None when it found none)
    plan_s: float | None = None  # seconds the planning of this step took (recognition apart)
    repair: str | None = None  # the goal was seen but not verified: the object placed again, and why
    again: bool = False  # the grasp slipped (the hand came back empty) and the part is seen where it was: made again

    def to_json(self) -> dict:
        return {"look": self.look, "queries": self.queries, "plan": self.plan, "move": self.move,
                "predicted": self.predicted, "seen": self.seen, "truth": self.truth, "matched": self.matched,
                "asked": self.asked, "replanned": self.replanned,
                **({"plan_s": round(self.plan_s, 4)} if self.plan_s is not None else {}), **({"event": self.event} if self.event else {}),
                **({"end": self.end} if self.end else {}), **({"repair": self.repair} if self.repair else {}),
                **({"again": True} if self.again else {})}


@dataclass
class Episode:
    instance: str
    settings: LoopSettings
    stability: dict  # the relation's name, and its hash for a measured one
    reach: dict = field(default_factory=lambda: {"name": "rule"})  # the reach relation, likewise
    success: bool = False
    reason: str = ""
    moves: int = 0
    replans: int = 0
    queries: int = 0
    looks: int = 0
    collisions: int = 0  # the hand's (or its part's) contacts with other parts, over every move
    wrong_recognitions: list[str] = field(default_factory=list)
    doubted: list[str] = field(default_factory=list)  # shapes asked again until two answers agreed (Planning.confirm)
    learned: list[str] = field(default_factory=list)  # pairs seen to fall where placed (Robot.learn_fall)
    times: dict[str, float] = field(default_factory=lambda: dict.fromkeys(
        ("render", "perception", "recognition", "planning", "simulation"), 0.0))
    steps: list[Step] = field(default_factory=list)
    problem: Problem | None = None  # the first look's, for pictures
    first_plan: int | None = None
    frames: list[np.ndarray] = field(default_factory=list, repr=False)  # each look's colour image, quarter size
    known: dict[str, Shape] = field(default_factory=dict, repr=False)  # the shapes known at the end

    def to_json(self) -> dict:
        s = self.settings
        return {"instance": self.instance, "strategy": s.strategy, "prior": s.prior, "stability": self.stability,
                "reach": self.reach, "faults": s.faults.label(), "seed": s.seed, "loop": "closed" if s.closed else "open",
                "success": self.success, "reason": self.reason, "moves": self.moves, "replans": self.replans,
                "queries": self.queries, "looks": self.looks, "collisions": self.collisions,
                "first_plan": self.first_plan,
                "wrong_recognitions": self.wrong_recognitions, "doubted": self.doubted, "learned": self.learned,
                "time_s": {k: round(v, 4) for k, v in self.times.items()},
                "steps": [st.to_json() for st in self.steps]}


def step_account(st: Step) -> str:
    """A move's one line: what was seen against the prediction (and, when the look matched it but
    the simulator does not, that too), the fault that struck, the replan (its plan, or that it
    found none) and, on the last step, why the episode ended there."""
    if st.matched is None and not st.look:
        mark = "blind" if st.end is None else "not looked at"
    elif st.again:
        mark = "the hand came back empty, the part seen where it was" + (
            "" if st.truth is None or st.truth == st.predicted else ", but not so in the simulator")
    elif st.matched and st.truth is not None and st.predicted is not None and st.truth != st.predicted:
        mark = "seen as predicted, but not so in the simulator"  # the look missed what a fault (or a fall) did
    else:
        mark = "as predicted" if st.matched else "not as predicted"
        doubt = st.look.get("resized_mm", {})  # seen where predicted, at a height not its shape's
        if doubt and not st.matched:
            mark += ": " + ", ".join(f"{o} {mm} mm high, not as its shape says" for o, mm in doubt.items())
    text = mark + (f" ({st.event})" if st.event else "")
    if st.replanned:
        text += "; replanned: " + ("none" if st.plan is None else ", ".join(st.plan) or "no move needed")
    if st.again:
        text += "; the move is made again"
    if st.repair and not st.end:
        text += f"; the goal is seen but not verified ({st.repair}): placing it again"
    if st.end:
        text += f"; {st.end}"
    return text


def state_json(s: State | None) -> dict | None:
    if s is None:
        return None
    return {o: {"at": s.is_at[o], "orientation": s.ori_is[o].value} for o in s.objects}


def changed(before: State, after: State, o: str) -> str:
    """What a fault did to the state, in the planner's terms: the event's words never hide that it
    changed nothing (the part came to rest as it was) or what it changed."""
    moved = sorted((x for x in after.objects
                    if (after.is_at[x], after.ori_is[x]) != (before.is_at[x], before.ori_is[x])),
                   key=lambda x: (x != o, x))
    if not moved:
        return ", and came to rest as it was"

    def change(x: str) -> str:
        now = after.ori_is[x].value + ("" if before.is_at[x] == after.is_at[x] else f" at {after.is_at[x]}")
        return f"now {now}" if x == o else f"{x} now {now}"

    return ", " + ", ".join(change(x) for x in moved)
