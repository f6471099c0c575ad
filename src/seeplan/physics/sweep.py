"""How far beside the hand's path a neighbour lies: the reaches that need no
simulation.

A reach's path lies in one vertical plane (:func:`seeplan.physics.gripper.path`:
along the approach ``u`` and up), so everything it moves — the palm, the
fingers, the forearm up the approach line and, leaving, the part in the
hand — stays within a band of the lateral axis ``v = z × u``.  A neighbour
whose mesh, under every placement error of the trials (offset and yaw), stays
farther than a margin (``skip_gap_mm``) outside that band cannot be touched
in any trial: the measurement records it as clear without stepping the world
(:func:`seeplan.physics.reach.measure`).

The margin, 20 mm, covers what the bands leave out: a part that moves by
itself (a lying tube rolls about 6 mm in a trial; no other part moves at all
in the full measurement of the packaged catalogue) and a part shifted in the
jaws as they close.  Checked against that full measurement, every trial
simulated, when this module landed: none of the 3 036 configurations it lets
pass touched in any of its 10 trials, and the nearest that touched overlaps
the band by 8.7 mm.  ``tests/test_reach.py`` simulates the configuration
nearest the margin.

Per trial, with the parts where the trial placed them, the same margin
separates the neighbour from boxes laid along the path that together hold
the hand (palm and fingers at both gaps of the jaws, the forearm as balls
along its axis, each ball holding its slice of the cylinder) and the part it
carries (:func:`hand_boxes`, :func:`near_route`): a neighbour that no box
comes near cannot be touched in that trial, and the hand far from every part
needs no step of the world.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from scipy.spatial.transform import Rotation

from seeplan.physics.gripper import box_half_sizes, hand_poses
from seeplan.scenes.meshes import shape_vertices
from seeplan.scenes.placement import footprint_centre, object_pose
from seeplan.world.hand import Hand, grasp
from seeplan.world.shapes import Orientation, Shape

YAW_SAMPLES = 21  # the yaw error's range, sampled (its extremes included) for a mesh's lateral extent


def lateral_axis(heading_deg: float) -> np.ndarray:
    """``v``, the horizontal unit vector to the left of an approach heading ``heading_deg``."""
    t = math.radians(heading_deg)
    return np.array([-math.sin(t), math.cos(t)])


@cache
def part_band(shape: Shape, r: Orientation, heading_deg: float, yaw_deg: float) -> tuple[float, float]:
    """(lowest, highest) lateral coordinate, metres, of the part's mesh about its footprint's
    centre, over every yaw within ``yaw_deg`` of its cell's."""
    v, verts = lateral_axis(heading_deg), shape_vertices(shape)
    lo, hi = math.inf, -math.inf
    for yaw in np.linspace(-yaw_deg, yaw_deg, YAW_SAMPLES):
        pose = object_pose(shape, r, np.zeros(2), 0.0, float(yaw))
        lateral = ((verts @ pose[:3, :3].T)[:, :2] + pose[:2, 3] - footprint_centre(shape, pose)) @ v
        lo, hi = min(lo, float(lateral.min())), max(hi, float(lateral.max()))
    return lo, hi


def hand_band(hand: Hand, target: Shape, r: Orientation, heading_deg: float) -> tuple[float, float]:
    """(lowest, highest) lateral coordinate, metres, of the hand about the jaw centre as it
    reaches ``target`` lying ``r``: palm and fingers at the grasp's widest gap, the forearm."""
    g = grasp(hand, target, r)
    v = lateral_axis(heading_deg)
    radius = hand.forearm_radius_mm / 1000  # the forearm's axis runs up the approach line: no lateral part
    lo, hi = -radius, radius
    poses = hand_poses(hand, g, np.zeros(3), heading_deg, max(g.opening_mm, g.across_mm))
    for body, half in box_half_sizes(hand).items():
        pos, (w, x, y, z) = poses[body]
        rot = Rotation.from_quat([x, y, z, w]).as_matrix()
        reach = float(np.abs(v @ rot[:2, :]) @ half)  # the box's half extent along v
        lo, hi = min(lo, float(pos[:2] @ v) - reach), max(hi, float(pos[:2] @ v) + reach)
    return lo, hi


def lateral_gap_mm(hand: Hand, target: Shape, r_t: Orientation, neighbour: Shape, r_n: Orientation,
                   offset_m: np.ndarray, heading_deg: float, offset_err_mm: float, yaw_deg: float) -> float:
    """The least lateral distance, mm, between the band the hand and the part it carries sweep and
    the neighbour's mesh, its cell's centre at ``offset_m`` from the target's, each part off its
    cell's centre by up to ``offset_err_mm`` per axis and ``yaw_deg``; negative when they overlap."""
    v = lateral_axis(heading_deg)
    err = offset_err_mm / 1000 * float(np.abs(v).sum())
    h_lo, h_hi = hand_band(hand, target, r_t, heading_deg)
    p_lo, p_hi = part_band(target, r_t, heading_deg, yaw_deg)
    s_lo, s_hi = min(h_lo, p_lo) - err, max(h_hi, p_hi) + err
    n_lo, n_hi = part_band(neighbour, r_n, heading_deg, yaw_deg)
    centre = float(np.asarray(offset_m) @ v)
    n_lo, n_hi = centre + n_lo - err, centre + n_hi + err
    return 1000 * max(n_lo - s_hi, s_lo - n_hi)


FOREARM_STEP_M = 0.01  # the forearm's axis, sampled: a ball about each sample holds its slice of the cylinder


def mesh_box(shape: Shape, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lowest, highest) corner, metres, of the box about the part's mesh at ``pose``."""
    v = shape_vertices(shape) @ pose[:3, :3].T + pose[:3, 3]
    return v.min(axis=0), v.max(axis=0)


def hand_boxes(hand: Hand, target: Shape, r: Orientation, heading_deg: float, part: tuple[np.ndarray, np.ndarray]
               ) -> tuple[np.ndarray, np.ndarray]:
    """Boxes (lowest and highest corners, (K, 3), metres, about the jaw centre at the grasp pose)
    that together hold the hand at both of its gaps (the grasp's opening and the part's width) and
    the part it carries (``part``: the box about the target's mesh, relative to that jaw centre)."""
    g = grasp(hand, target, r)
    lo, hi = [part[0]], [part[1]]
    for gap in (g.opening_mm, g.across_mm):
        poses = hand_poses(hand, g, np.zeros(3), heading_deg, gap)
        for body, half in box_half_sizes(hand).items():
            pos, (w, x, y, z) = poses[body]
            ext = np.abs(Rotation.from_quat([x, y, z, w]).as_matrix()) @ half
            lo.append(pos - ext)
            hi.append(pos + ext)
    pos, (w, x, y, z) = poses["hand_forearm"]
    axis = Rotation.from_quat([x, y, z, w]).as_matrix()[:, 2]
    length, radius = hand.forearm_length_mm / 1000, hand.forearm_radius_mm / 1000
    k = max(1, math.ceil(length / FOREARM_STEP_M))
    ball = math.hypot(radius, length / k / 2)
    for t in np.linspace(-length / 2 + length / k / 2, length / 2 - length / k / 2, k):
        lo.append(pos + axis * t - ball)
        hi.append(pos + axis * t + ball)
    return np.array(lo), np.array(hi)


def near_route(boxes: tuple[np.ndarray, np.ndarray], route: list[np.ndarray],
               part: tuple[np.ndarray, np.ndarray], margin_m: float) -> np.ndarray:
    """For each point of ``route`` (the jaw centre's), whether any of the hand's boxes
    (:func:`hand_boxes`, about the jaw centre) comes within ``margin_m`` of a part's box
    (:func:`mesh_box`)."""
    points = np.asarray(route)
    lo = points[:, None, :] + boxes[0][None]
    hi = points[:, None, :] + boxes[1][None]
    return ((lo < part[1] + margin_m).all(axis=2) & (hi > part[0] - margin_m).all(axis=2)).any(axis=1)
