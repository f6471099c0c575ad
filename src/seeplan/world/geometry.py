"""Geometric feasibility: stack stability and reach blocking.

Pure functions of shapes and orientations; later layers obtain the shapes
from perception.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from seeplan.world.grid import Cell, Grid
from seeplan.world.shapes import Orientation, Shape


@dataclass(frozen=True)
class Thresholds:
    """Parameters of the feasibility checks."""

    min_overlap: float = 0.5  # fraction of the upper footprint supported
    min_tip_deg: float = 8.0  # tipping angle in degrees
    reach_clearance_mm: float = 60.0  # taller objects block a reach


DEFAULT_THRESHOLDS = Thresholds()


def stable(
    upper: Shape,
    r_u: Orientation,
    lower: Shape,
    r_l: Orientation,
    th: Thresholds = DEFAULT_THRESHOLDS,
) -> bool:
    """Whether ``upper`` in ``r_u`` rests stably on ``lower`` in ``r_l``.

    The lower must offer a top, the upper a contact face; the centred
    footprints must overlap by at least ``min_overlap`` of the upper's
    footprint, and the tipping angle atan((min overlap side / 2) /
    (upper height / 2)) must be at least ``min_tip_deg``.
    """
    if not lower.offers_top(r_l) or not upper.has_contact_face(r_u):
        return False
    ux, uy = upper.footprint(r_u)
    lx, ly = lower.footprint(r_l)
    ox, oy = min(ux, lx), min(uy, ly)
    if ox * oy < th.min_overlap * ux * uy:
        return False
    tip = math.degrees(math.atan2(min(ox, oy) / 2, upper.height(r_u) / 2))
    return tip >= th.min_tip_deg


def unstackable(
    upper: Shape,
    r_u: Orientation,
    lower: Shape,
    r_l: Orientation,
    th: Thresholds = DEFAULT_THRESHOLDS,
) -> bool:
    """The negation of :func:`stable`."""
    return not stable(upper, r_u, lower, r_l, th)


def blocks(shape: Shape, r: Orientation, th: Thresholds = DEFAULT_THRESHOLDS) -> bool:
    """Whether an object of this shape in ``r`` is tall enough to block a reach."""
    return shape.height(r) > th.reach_clearance_mm


def reach_blocked(
    grid: Grid,
    b_shape: Shape,
    c_b: Cell,
    r_b: Orientation,
    c_o: Cell,
    th: Thresholds = DEFAULT_THRESHOLDS,
) -> bool:
    """reach_blocked(b, c_b, r_b, o, c_o, r_o): b stands in front of o and blocks.

    The reached object's own shape and orientation do not matter.
    """
    return grid.in_front(c_b, c_o) and blocks(b_shape, r_b, th)
