"""The hand in MuJoCo: :class:`seeplan.world.hand.Hand` as four mocap
bodies (palm, forearm, two fingers) that the path drives, pushing whatever
they touch.  A reach runs along the hand's path (:mod:`seeplan.world.hand`):
down the approach line to above the grasp pose, straight down, the jaws
close, the part goes with the hand, and the hand leaves the way it came.

Every step records what the hand, or the part it carries, touches: a
contact with any body other than the part before it is grasped.  The part
travels kinematically once grasped (the jaws' friction is not simulated).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.spatial.transform import Rotation

from seeplan.world.hand import Grasp, Hand

HAND_BODIES = ("hand_palm", "hand_forearm", "hand_finger_a", "hand_finger_b")
CLOSE_S = 0.1


def _fmt(v) -> str:
    return " ".join(f"{x:.6g}" for x in np.ravel(v))


PARK = "-3 -3 3"  # where the hand waits between moves, far from the table


def box_half_sizes(hand: Hand) -> dict[str, np.ndarray]:
    """The half sizes (metres, in each body's frame) of the palm's and each finger's box."""
    along, across, tall = (x / 2000 for x in hand.palm_mm)
    length, width, thick = (x / 2000 for x in hand.finger_mm)
    finger = np.array([width, thick, length])
    return {"hand_palm": np.array([across, along, tall]), "hand_finger_a": finger, "hand_finger_b": finger}


def hand_xml(hand: Hand) -> str:
    """The hand's mocap bodies (MJCF), each geom centred on its body (poses: :func:`hand_poses`),
    parked far from the table."""
    half = box_half_sizes(hand)
    finger = f'<geom type="box" size="{_fmt(half["hand_finger_a"])}" rgba="0.3 0.3 0.35 1"/>'
    return (f'<body name="hand_palm" mocap="true" pos="{PARK}"><geom type="box" size="{_fmt(half["hand_palm"])}" '
            f'rgba="0.25 0.25 0.3 1"/></body>'
            f'<body name="hand_forearm" mocap="true" pos="{PARK}"><geom type="cylinder" size="{hand.forearm_radius_mm / 1000:.6g} '
            f'{hand.forearm_length_mm / 2000:.6g}" rgba="0.9 0.5 0.1 1"/></body>'
            f'<body name="hand_finger_a" mocap="true" pos="{PARK}">{finger}</body>'
            f'<body name="hand_finger_b" mocap="true" pos="{PARK}">{finger}</body>')


def hand_poses(hand: Hand, grasp: Grasp, jaw: np.ndarray, heading_deg: float, gap_mm: float
               ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each hand body's (position, quaternion w x y z) with the jaw centre at ``jaw`` (metres),
    the approach heading ``heading_deg`` (the direction u, from the x axis) and the jaws ``gap_mm`` apart."""
    rot = Rotation.from_euler("z", grasp.yaw_deg, degrees=True)  # the jaws in the grid's frame: the wrist turns
    length, _, thick = (x / 1000 for x in hand.finger_mm)
    tall = hand.palm_mm[2] / 1000
    side = rot.apply([0.0, gap_mm / 2000 + thick / 2, 0.0])
    palm = jaw + np.array([0.0, 0.0, length / 2 + tall / 2])
    back = _back(hand, heading_deg)
    top = jaw + np.array([0.0, 0.0, length / 2 + tall])
    arm = top + back * hand.forearm_length_mm / 2000
    arm_rot = _z_to(back)
    q = _wxyz(rot)
    return {"hand_palm": (palm, q), "hand_forearm": (arm, _wxyz(arm_rot)),
            "hand_finger_a": (jaw + side, q), "hand_finger_b": (jaw - side, q)}


@lru_cache(maxsize=4096)
def _relative_poses(hand: Hand, grasp: Grasp, heading_deg: float, gap_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """The bodies' (:data:`HAND_BODIES`) offsets from the jaw centre and their quaternions, rows in
    that order: the same for every trial of a reach (the jaws close through the same gaps), so
    worked out once."""
    poses = hand_poses(hand, grasp, np.zeros(3), heading_deg, gap_mm)
    offsets = np.array([poses[b][0] for b in HAND_BODIES])
    quats = np.array([poses[b][1] for b in HAND_BODIES])
    offsets.setflags(write=False)
    quats.setflags(write=False)
    return offsets, quats


def _back(hand: Hand, heading_deg: float) -> np.ndarray:
    """The unit vector from the grasp pose back up the approach line, toward the robot."""
    h, up = hand.path()
    t = math.radians(heading_deg)
    return np.array([h * math.cos(t), h * math.sin(t), up])


def _z_to(w: np.ndarray) -> Rotation:
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, w)
    s = float(np.linalg.norm(axis))
    if s < 1e-12:
        return Rotation.identity()
    return Rotation.from_rotvec(axis / s * math.atan2(s, float(z @ w)))


def _wxyz(rot: Rotation) -> np.ndarray:
    x, y, z, w = rot.as_quat()
    return np.array([w, x, y, z])


def path(hand: Hand, jaw: np.ndarray, heading_deg: float, dt: float) -> list[np.ndarray]:
    """The jaw centre at every step from the path's start to the grasp pose ``jaw``, at the hand's speed."""
    pre = jaw + np.array([0.0, 0.0, hand.descent_mm / 1000])
    start = pre + _back(hand, heading_deg) * hand.standoff_mm / 1000
    return line([start, pre, jaw], hand.speed_mm_s, dt)


def line(points: list[np.ndarray], speed_mm_s: float, dt: float) -> list[np.ndarray]:
    """The points at every step along the polyline through ``points``, at ``speed_mm_s``."""
    step = speed_mm_s / 1000 * dt
    out: list[np.ndarray] = []
    for a, b in zip(points, points[1:], strict=False):
        n = max(1, math.ceil(float(np.linalg.norm(b - a)) / step))
        out += [a + (b - a) * (k / n) for k in range(n)]
    return out + [points[-1]]


@dataclass
class Touches:
    """What a reach touched: body name -> the steps it was in contact."""

    steps: dict[str, list[int]] = field(default_factory=dict)

    def add(self, name: str, step: int) -> None:
        self.steps.setdefault(name, []).append(step)

    @property
    def names(self) -> list[str]:
        return sorted(self.steps)


class HandDriver:
    """Drives the hand's mocap bodies in a built model, and watches its contacts."""

    def __init__(self, model, data, hand: Hand, grasp: Grasp, heading_deg: float) -> None:
        import mujoco  # lazy: MuJoCo is the optional physics extra

        self._mj, self.model, self.data = mujoco, model, data
        self.hand, self.grasp, self.heading = hand, grasp, heading_deg
        self.mocap = {b: int(model.body_mocapid[model.body(b).id]) for b in HAND_BODIES}
        self._mocap_ids = np.array([self.mocap[b] for b in HAND_BODIES])
        self.hand_ids = {model.body(b).id for b in HAND_BODIES}
        self.names = {i: model.body(i).name for i in range(model.nbody)}
        self.carried: int | None = None
        self._rel: tuple[np.ndarray, np.ndarray] | None = None
        self.touches = Touches()
        self.step_count = 0
        self._gap: float | None = None
        self._offsets = np.zeros((len(HAND_BODIES), 3))
        self.ceiling: float | None = None  # the highest point of any part the hand may meet (None: always step)
        self.hang_m = 0.0  # how far the carried part reaches below the jaw centre
        self._body_of = np.asarray(model.geom_bodyid)
        self._moving = np.zeros(model.nbody, dtype=bool)  # the hand's bodies, and the part once carried
        self._moving[sorted(self.hand_ids)] = True

    def aim(self, grasp: Grasp, heading_deg: float) -> None:
        """The next reach's grasp and approach heading."""
        self.grasp, self.heading, self._gap = grasp, heading_deg, None

    def hold(self, body: int, offset: np.ndarray, quat: np.ndarray) -> None:
        """Carry ``body`` from now on at ``offset`` from the jaw centre, turned ``quat`` (w x y z)."""
        self.carried, self._rel = body, (offset, quat)
        self._moving[body] = True

    def release(self) -> None:
        if self.carried is not None:
            self._moving[self.carried] = False
        self.carried, self._rel = None, None

    def pose_at(self, jaw: np.ndarray, gap_mm: float) -> None:
        if gap_mm != self._gap:  # the bodies' offsets from the jaw centre, worked out once per gap
            offsets, quats = _relative_poses(self.hand, self.grasp, self.heading, gap_mm)
            self._offsets = offsets
            self.data.mocap_quat[self._mocap_ids] = quats
            self._gap = gap_mm
        self.data.mocap_pos[self._mocap_ids] = jaw + self._offsets
        self._jaw = jaw

    def run(self, jaws: Iterator[np.ndarray] | list[np.ndarray], gap_mm: float,
            target: int | set[int] | None) -> None:
        """Step the world with the jaw centre at each point, recording contacts
        (``target``: the body, or bodies, the hand may touch without it counting)."""
        for jaw in jaws:
            self.pose_at(jaw, gap_mm)
            self._carry()
            if self.ceiling is not None and jaw[2] - self._hang() > self.ceiling:
                continue  # the hand and its part pass above every part: no step can touch anything
            self._mj.mj_step(self.model, self.data)
            self._watch(target)
            self.step_count += 1

    def _hang(self) -> float:
        """How far below the jaw centre the hand, or the part it carries, reaches."""
        fingers = self.hand.finger_mm[0] / 2000
        return max(fingers, self.hang_m) if self.carried is not None else fingers

    def close(self, target: int, across_mm: float) -> None:
        """Close the jaws on ``target`` and take it along from now on."""
        n = max(1, int(CLOSE_S / self.model.opt.timestep))
        for k in range(n):
            gap = self.grasp.opening_mm + (across_mm - self.grasp.opening_mm) * (k + 1) / n
            self.run([self._jaw], gap, target)
        adr = int(self.model.jnt_qposadr[self.model.body_jntadr[target]])
        q = self.data.qpos[adr:adr + 7].copy()
        self.hold(target, q[:3] - self._jaw, q[3:])  # the part keeps its orientation: the hand only translates

    def place_carried(self) -> None:
        """Put the carried part where the hand holds it now (no step of the world)."""
        self._carry()

    def _carry(self) -> None:
        if self.carried is None or self._rel is None:
            return
        body = self.carried
        adr = int(self.model.jnt_qposadr[self.model.body_jntadr[body]])
        vadr = int(self.model.jnt_dofadr[self.model.body_jntadr[body]])
        offset, quat = self._rel
        self.data.qpos[adr:adr + 3] = self._jaw + offset
        self.data.qpos[adr + 3:adr + 7] = quat
        self.data.qvel[vadr:vadr + 6] = 0.0

    def touching(self, body: int) -> set[int]:
        """The bodies in contact with ``body`` now (the table is body 0)."""
        n = self.data.ncon
        g = self.data.contact.geom[:n]
        b1, b2 = self._body_of[g[:, 0]], self._body_of[g[:, 1]]
        return set(b2[b1 == body].tolist()) | set(b1[b2 == body].tolist())

    def _watch(self, target: int | set[int] | None) -> None:
        n = self.data.ncon
        if n == 0:
            return
        g = self.data.contact.geom[:n]
        b1, b2 = self._body_of[g[:, 0]], self._body_of[g[:, 1]]
        m1, m2 = self._moving[b1], self._moving[b2]
        if not (m1 ^ m2).any():
            return
        ignore = target if isinstance(target, set) else {target}
        for other in np.concatenate([b2[m1 & ~m2], b1[m2 & ~m1]]).tolist():
            if other != 0 and other not in ignore:
                self.touches.add(self.names[other], self.step_count)
