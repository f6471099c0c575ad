"""Replay a plan in MuJoCo: the initial state built from the true shapes,
each move a lift-and-place at the destination pose (on the table cell, or
on top of the stack there, as the renderer places it), then 1 s to settle.

After each step every object's observed state, its table cell, its
orientation and how high it rests, is compared with the state the plan
predicts; an object whose state differs has fallen (or slid off).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from seeplan.physics.carry import Carrier, Collision
from seeplan.physics.gripper import hand_xml
from seeplan.physics.models import build
from seeplan.physics.tolerance import GAP_M, rests_at
from seeplan.scenes.placement import orientation_of, place, placed_on
from seeplan.world.hand import Hand
from seeplan.world.shapes import Shape
from seeplan.world.state import State
from seeplan.world.task import Instance, Move, Plan

SETTLE_S = 1.0
TIMESTEP_S = 0.001
REST_SPEED = 0.01  # m/s: slower than this at the end is settled


@dataclass
class ReplayedMove:
    t: int
    move: str
    settled: bool
    fell: list[str]
    max_displacement_mm: float
    poses: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    collisions: list[Collision] = field(default_factory=list)  # what the hand touched (with the gripper)

    def to_json(self) -> dict:
        return {"t": self.t, "move": self.move, "settled": self.settled, "fell": self.fell,
                "max_displacement_mm": round(self.max_displacement_mm, 2),
                "collisions": [c.to_json() for c in self.collisions]}


@dataclass
class Replay:
    steps: list[ReplayedMove]
    initial: dict[str, np.ndarray]

    @property
    def matches(self) -> bool:
        return all(not s.fell for s in self.steps)

    @property
    def collisions(self) -> list[dict]:
        """Every step where the hand touched anything but its part: the step, what, how far it moved."""
        return [{"t": s.t, "move": s.move, **c.to_json()} for s in self.steps for c in s.collisions]

    def to_json(self) -> dict:
        return {"steps": [s.to_json() for s in self.steps], "matches": self.matches, "collisions": self.collisions}


def _placements(inst: Instance, state: State) -> dict[str, np.ndarray]:
    """The renderer's poses of a state, without its jitter: cell centres, no yaw."""
    return {p.obj: p.pose for p in place(inst.problem.grid, dict(inst.shapes), state, seed=0, jitter=False)}


def _footprint_xy(shape: Shape, pose: np.ndarray) -> np.ndarray:
    return (pose @ np.array([0, 0, shape.length / 2000, 1.0]))[:2]


def _state_errors(inst: Instance, state: State, poses: dict[str, np.ndarray]) -> list[str]:
    """The objects whose observed cell, orientation or height differ from ``state``'s."""
    grid = inst.problem.grid
    expected = _placements(inst, state)
    bad = []
    for o in state.objects:
        shape, pose = inst.shapes[o], poses[o]
        xy = _footprint_xy(shape, pose)
        cell = grid.cell_at(float(xy[0]), float(xy[1]))
        level = _footprint_z(shape, pose) - _footprint_z(shape, expected[o])
        if cell.name != state.table_cell(o) or orientation_of(pose) is not state.ori_is[o] or not rests_at(level):
            bad.append(o)
    return bad


def _footprint_z(shape: Shape, pose: np.ndarray) -> float:
    return float((pose @ np.array([0, 0, shape.length / 2000, 1.0]))[2])


def pose_of(data, body: int) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = data.xmat[body].reshape(3, 3)
    T[:3, 3] = data.xpos[body]
    return T


def set_pose(model, data, body: int, pose: np.ndarray) -> None:
    from scipy.spatial.transform import Rotation

    adr = model.jnt_qposadr[model.body_jntadr[body]]
    x, y, z, w = Rotation.from_matrix(pose[:3, :3]).as_quat()
    data.qpos[adr:adr + 7] = [*pose[:3, 3], w, x, y, z]
    dof = model.jnt_dofadr[model.body_jntadr[body]]
    data.qvel[dof:dof + 6] = 0.0


def placed_with_error(pose: np.ndarray, rng: np.random.Generator, error: tuple[float, float]) -> np.ndarray:
    """``pose`` shifted by up to ±MM per axis and turned by up to ±DEG about
    the vertical, uniformly: a lift-and-place as a real arm lands it."""
    mm, deg = error
    if not mm and not deg:
        return pose
    yaw = np.radians(rng.uniform(-deg, deg))
    c, s = np.cos(yaw), np.sin(yaw)
    out = pose.copy()
    out[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ pose[:3, :3]
    out[:2, 3] += rng.uniform(-1, 1, 2) * mm / 1000
    return out


def _target(inst: Instance, state: State, m: Move, data, ids: dict[str, int], rng: np.random.Generator,
            error: tuple[float, float]) -> np.ndarray:
    """Where a lift-and-place puts ``m.obj``: on a cell, at its centre; on an
    object, centred on that object as it now lies in the simulation (the
    support's centre, as the stability table places it), released
    ``GAP_M`` above its top; within ``error`` of either, seeded."""
    if m.to not in state.is_at:
        return placed_with_error(_placements(inst, state.moved(m.obj, m.to, m.orientation))[m.obj], rng, error)
    mm, deg = error
    offset = rng.uniform(-1, 1, 2) * mm / 1000
    yaw = float(rng.uniform(-deg, deg)) if deg else 0.0
    lower = pose_of(data, ids[m.to])
    return placed_on(inst.shapes[m.to], state.ori_is[m.to], lower, inst.shapes[m.obj], m.orientation, offset, yaw,
                     GAP_M)


def replay(inst: Instance, plan: Plan, error: tuple[float, float] = (0.0, 0.0), seed: int = 0,
           hand: Hand | None = None) -> Replay:
    """Simulate ``plan`` from the instance's initial state; each placement
    lands within ``error`` (MM, DEG) of its target, seeded.  ``hand``: each move carried out by
    the gripper along its paths (:mod:`seeplan.physics.carry`), what it touched recorded; None,
    a kinematic lift-and-place."""
    import mujoco  # lazy: MuJoCo is the optional physics extra

    rng = np.random.default_rng([seed, 0x5EED])
    p = inst.problem
    start = _placements(inst, p.init)
    model, data = build([(o, inst.shapes[o], start[o]) for o in p.objects],
                        extra=hand_xml(hand) if hand is not None else "")
    model.opt.timestep = TIMESTEP_S
    ids = {o: model.body(o).id for o in p.objects}
    carrier = Carrier(model, data, hand, p.grid, dict(inst.shapes), ids) if hand is not None else None
    mujoco.mj_forward(model, data)
    mujoco.mj_step(model, data, nstep=int(SETTLE_S / TIMESTEP_S))  # let the initial state settle
    initial = {o: pose_of(data, b) for o, b in ids.items()}
    steps, state = [], p.init
    for t, m in enumerate(plan.moves):
        target = _target(inst, state, m, data, ids, rng, error)
        state = state.moved(m.obj, m.to, m.orientation)
        touched = carrier.move(m.obj, target) if carrier is not None else []
        set_pose(model, data, ids[m.obj], target)
        mujoco.mj_forward(model, data)
        before = {o: pose_of(data, b) for o, b in ids.items()}
        mujoco.mj_step(model, data, nstep=int(SETTLE_S / TIMESTEP_S))
        after = {o: pose_of(data, b) for o, b in ids.items()}
        shift = max(float(np.linalg.norm(after[o][:3, 3] - before[o][:3, 3])) for o in ids) * 1000
        speed = float(np.abs(data.qvel).max()) if model.nv else 0.0
        steps.append(ReplayedMove(t, str(m), speed < REST_SPEED, _state_errors(inst, state, after), shift, after,
                                  touched))
    return Replay(steps, initial)



def replay_job(job: tuple[Instance, Plan, int]) -> tuple[str, bool, bool]:
    """For process pools: (instance name, matches, something fell at or after step ``from_step``)."""
    inst, plan, from_step = job
    r = replay(inst, plan)
    return inst.name, r.matches, any(s.fell for s in r.steps[from_step:])
