"""A move carried out by the hand (:mod:`seeplan.physics.gripper`), as the
robot would: reach the part along its cell's approach, close, leave with it,
rise to the carrying height, cross the table, come down the destination's
approach and release the part where the move puts it (within the placement
error), then leave.  Every contact of the hand, or of the part it carries,
with any other body is a :class:`Collision`: what was touched, in which
phase, and how far the move pushed it.

The approach to a cell comes over the cell in front of it, toward the
robot's shoulder (:meth:`seeplan.world.grid.Grid.approach`: along a grid axis
or a diagonal), as the reach relation was measured (:mod:`seeplan.physics.reach`):
the neighbours it meets are those :func:`seeplan.world.reach.near_cell` names.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from seeplan.physics.gripper import HandDriver, line, path
from seeplan.scenes.placement import footprint_centre, orientation_of, vertical_span
from seeplan.world.grid import Grid
from seeplan.world.hand import Hand, grasp
from seeplan.world.reach import heading_deg
from seeplan.world.shapes import Orientation, Shape

OPEN_S = 0.1  # the jaws open this long at a release
CLEAR_M = 0.02  # the crossing is not stepped when the carried part passes this far above every other part
HAND_STEP_S = 0.002  # the world's time step while the hand moves (the reach relation's): 0.5 mm a step at 250 mm/s


@dataclass(frozen=True)
class Collision:
    """The hand, or the part it carried, touched ``touched`` while ``phase`` (pick, carry, place)."""

    touched: str
    phase: str
    moved_mm: float  # how far the move pushed it (before the world settles)

    def to_json(self) -> dict:
        return {"touched": self.touched, "phase": self.phase, "moved_mm": round(self.moved_mm, 1)}


def _wxyz(rot: np.ndarray) -> np.ndarray:
    x, y, z, w = Rotation.from_matrix(rot).as_quat()
    return np.array([w, x, y, z])


class Carrier:
    """The hand in one built world: ``bodies`` maps each object to its body id."""

    def __init__(self, model, data, hand: Hand, grid: Grid, shapes: dict[str, Shape], bodies: dict[str, int]) -> None:
        import mujoco  # lazy: MuJoCo is the optional physics extra

        self._mj, self.model, self.data = mujoco, model, data
        self.hand, self.grid, self.shapes, self.bodies = hand, grid, shapes, bodies
        self.driver = HandDriver(model, data, hand, grasp(hand, next(iter(shapes.values())), Orientation.VERT), 0.0)

    def _pose(self, obj: str) -> np.ndarray:
        b = self.bodies[obj]
        T = np.eye(4)
        T[:3, :3] = self.data.xmat[b].reshape(3, 3)
        T[:3, 3] = self.data.xpos[b]
        return T

    def _jaw(self, shape: Shape, pose: np.ndarray, height_mm: float) -> np.ndarray:
        xy = footprint_centre(shape, pose)
        return np.array([xy[0], xy[1], vertical_span(shape, pose)[0] + height_mm / 1000])

    def move(self, obj: str, target: np.ndarray) -> list[Collision]:
        """Carry ``obj`` to the pose ``target`` (its own frame, as the renderer places it) and
        release it there; the caller lets the world settle."""
        step = float(self.model.opt.timestep)
        self.model.opt.timestep = HAND_STEP_S
        try:
            return self._move(obj, target)
        finally:
            self.model.opt.timestep = step

    def _move(self, obj: str, target: np.ndarray) -> list[Collision]:
        d, shape, dt = self.driver, self.shapes[obj], float(self.model.opt.timestep)
        body = self.bodies[obj]
        before = {o: self._pose(o)[:3, 3].copy() for o in self.bodies}
        d.touches.steps.clear()
        phases: list[tuple[int, str]] = []
        # pick: along the approach to where the part lies, close, leave with it
        g1 = grasp(self.hand, shape, orientation_of(self._pose(obj)))
        jaw1 = self._jaw(shape, self._pose(obj), g1.height_mm)
        d.aim(g1, self._heading(jaw1))
        route1 = path(self.hand, jaw1, d.heading, dt)
        phases.append((d.step_count, "pick"))
        d.ceiling = self._top(None) + CLEAR_M  # above every part, the hand moves without stepping the world
        d.hang_m = g1.height_mm / 1000
        d.run(route1, g1.opening_mm, body)
        d.close(body, g1.across_mm)
        resting = d.touching(body)  # what the part lies on or against: it leaves them as it is lifted
        lift = [q for q in route1 if abs(q[0] - jaw1[0]) < 1e-9 and abs(q[1] - jaw1[1]) < 1e-9]
        d.run(lift[::-1], g1.across_mm, resting | {body})
        d.run(route1[: len(route1) - len(lift)][::-1], g1.across_mm, None)
        # carry: up, across, down to the destination's approach, the part turned as the move lays it
        r = orientation_of(target)
        g2 = grasp(self.hand, shape, r)
        jaw2 = self._jaw(shape, target, g2.height_mm)
        route2 = path(self.hand, jaw2, self._heading(jaw2), dt)
        high = self.hand.carry_height_mm / 1000
        phases.append((d.step_count, "carry"))
        up = np.array([route1[0][0], route1[0][1], max(high, route1[0][2])])
        over = np.array([route2[0][0], route2[0][1], max(high, route2[0][2])])
        clear = min(route1[0][2] - g1.height_mm / 1000, route2[0][2] - g2.height_mm / 1000) > self._top(obj) + CLEAR_M
        if clear:  # nothing stands as high as the part passes: no step of the crossing can touch anything
            d.aim(g2, self._heading(jaw2))
            d.hold(body, target[:3, 3] - jaw2, _wxyz(target[:3, :3]))
            d.pose_at(route2[0], g2.across_mm)
            d.place_carried()
            self._mj.mj_forward(self.model, self.data)
        else:
            d.run(line([route1[0], up], self.hand.carry_speed_mm_s, dt), g1.across_mm, None)
            d.aim(g2, self._heading(jaw2))
            d.hold(body, target[:3, 3] - jaw2, _wxyz(target[:3, :3]))
            d.run(line([up, over, route2[0]], self.hand.carry_speed_mm_s, dt), g2.across_mm, None)
        # place: down the approach, release, open, leave
        phases.append((d.step_count, "place"))
        d.hang_m = g2.height_mm / 1000
        d.run(route2, g2.across_mm, None)
        d.release()
        n = max(1, int(OPEN_S / dt))
        d.run([jaw2] * n, g2.opening_mm, body)
        d.run(route2[::-1], g2.opening_mm, body)
        d.pose_at(np.array([-3.0, -3.0, 3.0]), g2.opening_mm)  # parked
        d.ceiling = None
        self._mj.mj_forward(self.model, self.data)
        return self._collisions(obj, before, phases)

    def _heading(self, xy: np.ndarray) -> float:
        """The approach's heading to the cell nearest ``xy`` (:func:`seeplan.world.reach.heading_deg`)."""
        return heading_deg(self.grid, self.grid.nearest(float(xy[0]), float(xy[1])).name)

    def _top(self, obj: str | None) -> float:
        """The highest point of every part but ``obj``."""
        return max((vertical_span(self.shapes[o], self._pose(o))[1] for o in self.bodies if o != obj), default=0.0)

    def _collisions(self, obj: str, before: dict[str, np.ndarray], phases: list[tuple[int, str]]) -> list[Collision]:
        out = []
        for name, steps in sorted(self.driver.touches.steps.items()):
            if name == obj or name not in self.bodies:
                continue
            phase = [p for start, p in phases if start <= steps[0]][-1]
            moved = float(np.linalg.norm(self._pose(name)[:3, 3] - before[name])) * 1000
            out.append(Collision(name, phase, moved))
        return out
