"""The world the robot acts in, simulated: the instance's true shapes at
seeded poses in MuJoCo, moved by kinematic lift-and-place, released and
settled, and disturbed by faults (a failed grasp, a knock).

The robot never reads this module's poses; it sees them only through
rendered frames.  :meth:`SimWorld.truth` turns the poses into the state the
planner would call true (for judging an episode): each object's nearest
cell, the orientation nearest its axis, and what it rests on.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seeplan.physics.carry import Carrier, Collision
from seeplan.physics.gripper import hand_xml
from seeplan.physics.models import build
from seeplan.physics.replay import SETTLE_S, TIMESTEP_S, placed_with_error, pose_of, set_pose
from seeplan.physics.tolerance import GAP_M, REST_M, leans, rests_at
from seeplan.scenes.placement import (
    mid_point,
    object_pose,
    orientation_of,
    place,
    placed_on,
    tilt_deg,
    vertical_span,
)
from seeplan.world.hand import Hand, packaged_hand
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.state import State
from seeplan.world.task import Instance

DROP_LIFT_M = 0.03
KNOCK_OFFSET_M, KNOCK_YAW_DEG = 0.005, 10.0  # someone puts a part down in a free cell, roughly centred  # a failed grasp lets the object fall from this high above where it stood


@dataclass(frozen=True)
class Truth:
    state: State
    tilted: tuple[str, ...]


class SimWorld:
    """One episode's physical world: bodies named as the instance's objects."""

    def __init__(self, inst: Instance, seed: int, hand: Hand | None = None) -> None:
        """``hand``: the gripper that carries every move out along its path (default the packaged
        one); :meth:`lift_and_place` then reports what it touched."""
        import mujoco  # lazy: MuJoCo is the optional physics extra

        self._mj = mujoco
        self.inst = inst
        self.grid = inst.problem.grid
        self.shapes: dict[str, Shape] = dict(inst.shapes)
        start = {p.obj: p.pose for p in place(self.grid, self.shapes, inst.problem.init, seed)}
        hand = hand or packaged_hand()
        self.model, self.data = build([(o, self.shapes[o], start[o]) for o in inst.problem.objects],
                                      extra=hand_xml(hand))
        self.model.opt.timestep = TIMESTEP_S
        self.ids = {o: self.model.body(o).id for o in inst.problem.objects}
        self.carrier = Carrier(self.model, self.data, hand, self.grid, self.shapes, self.ids)
        mujoco.mj_forward(self.model, self.data)
        self.settle()

    # --- reading --------------------------------------------------------
    def pose(self, obj: str) -> np.ndarray:
        return pose_of(self.data, self.ids[obj])

    def poses(self) -> dict[str, np.ndarray]:
        return {o: self.pose(o) for o in self.ids}

    def truth(self) -> Truth:
        """The state the poses make: nearest cell, nearest orientation, and
        the object under each (its top within ``tolerance.REST_M`` of the base, the
        mid point over its extent), else the cell."""
        poses = self.poses()
        spans = {o: vertical_span(self.shapes[o], p) for o, p in poses.items()}
        mids = {o: mid_point(self.shapes[o], p) for o, p in poses.items()}
        at: dict[str, str] = {}
        for o in sorted(poses, key=lambda o: spans[o][0]):
            below = [b for b in poses if b != o and rests_at(spans[o][0] - spans[b][1])
                     and np.linalg.norm(mids[o][:2] - mids[b][:2]) < self._reach(b, poses[b])]
            if below and spans[o][0] > REST_M / 2:
                at[o] = min(below, key=lambda b: float(np.linalg.norm(mids[o][:2] - mids[b][:2])))
            else:
                at[o] = self._cell(mids[o])
        at = _acyclic(at, self._cell, mids)
        ori = {o: orientation_of(p) for o, p in poses.items()}
        tilted = tuple(sorted(o for o, p in poses.items() if leans(tilt_deg(p))))
        return Truth(State.of(at, ori), tilted)

    def _reach(self, obj: str, pose: np.ndarray) -> float:
        s = self.shapes[obj]
        return max(s.footprint(orientation_of(pose))) / 2000 + 0.005

    def _cell(self, mid: np.ndarray) -> str:
        return self.grid.nearest(float(mid[0]), float(mid[1])).name

    # --- acting -----------------------------------------------------------
    def settle(self, seconds: float = SETTLE_S) -> None:
        self._mj.mj_step(self.model, self.data, nstep=int(seconds / TIMESTEP_S))

    def set_pose(self, obj: str, pose: np.ndarray) -> None:
        set_pose(self.model, self.data, self.ids[obj], pose)
        self._mj.mj_forward(self.model, self.data)

    def lift_and_place(self, obj: str, to: str, r: Orientation, rng: np.random.Generator,
                       error: tuple[float, float]) -> list[Collision]:
        """Put ``obj`` lying ``r`` on cell ``to`` (at its centre) or on object
        ``to`` (centred on it as it now lies), within ``error``, carried by the hand along its
        paths; release and settle.  What the hand touched on the way."""
        if to in self.ids:
            mm, deg = error
            offset = rng.uniform(-1, 1, 2) * mm / 1000
            yaw = float(rng.uniform(-deg, deg)) if deg else 0.0
            lower = self.pose(to)
            target = placed_on(self.shapes[to], orientation_of(lower), lower, self.shapes[obj], r, offset, yaw, GAP_M)
        else:
            c = self.grid.cell(to)
            assert c is not None
            xy = np.array(self.grid.centre(c))
            target = placed_with_error(object_pose(self.shapes[obj], r, xy, 0.0005, 0.0), rng, error)
        touched = self.carrier.move(obj, target)
        self.set_pose(obj, target)  # where the hand let go: the part is released there
        self.settle()
        return touched

    def drop(self, obj: str, rng: np.random.Generator) -> None:
        """A failed grasp: the object slips from a little above where it stood, tipped, and falls there."""
        from scipy.spatial.transform import Rotation

        pose = self.pose(obj)
        tip = Rotation.from_rotvec(np.r_[rng.uniform(-1, 1, 2), 0.0] * np.radians(25)).as_matrix()
        lifted = pose.copy()
        lifted[:3, :3] = tip @ pose[:3, :3]
        lifted[2, 3] += DROP_LIFT_M
        self.set_pose(obj, lifted)
        self.settle()

    def knock(self, obj: str, rng: np.random.Generator, free: list[str]) -> str:
        """Someone moves ``obj`` to a random free cell (lying a random way), or
        tips it over where it stands; returns what happened."""
        from scipy.spatial.transform import Rotation

        if free and rng.random() < 0.5:
            cell = free[int(rng.integers(len(free)))]
            r = list(Orientation)[int(rng.integers(3))]
            c = self.grid.cell(cell)
            assert c is not None
            xy = np.array(self.grid.centre(c)) + rng.uniform(-1, 1, 2) * KNOCK_OFFSET_M
            self.set_pose(obj, object_pose(self.shapes[obj], r, xy, 0.001, float(rng.uniform(-KNOCK_YAW_DEG,
                                                                                              KNOCK_YAW_DEG))))
            self.settle()
            return f"{obj} moved to {cell}"
        pose = self.pose(obj)
        axis = rng.uniform(-1, 1, 2)
        axis = np.r_[axis / max(1e-9, float(np.linalg.norm(axis))), 0.0]
        tipped = pose.copy()
        tipped[:3, :3] = Rotation.from_rotvec(axis * np.radians(80)).as_matrix() @ pose[:3, :3]
        centre = mid_point(self.shapes[obj], pose)
        tipped[:3, 3] = centre - tipped[:3, :3] @ np.array([0, 0, self.shapes[obj].length / 2000])
        low = vertical_span(self.shapes[obj], tipped)[0]
        tipped[2, 3] += max(0.0, -low) + 0.002
        self.set_pose(obj, tipped)
        self.settle()
        return f"{obj} tipped over"


def _acyclic(at: dict[str, str], cell_of, mids: dict[str, np.ndarray]) -> dict[str, str]:
    """Break any cycle of objects resting on one another (a pose MuJoCo can
    leave after a fall) by putting one of them on its cell."""
    out = dict(at)
    for o in sorted(out):
        seen, x = {o}, out[o]
        while x in out:
            if x in seen:
                out[o] = cell_of(mids[o])
                break
            seen.add(x)
            x = out[x]
    return out
