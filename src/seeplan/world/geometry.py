"""Geometric feasibility: stack stability and reach blocking.

Pure functions of shapes and orientations; later layers obtain the shapes
from perception.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from seeplan.world.grid import Cell, Grid
from seeplan.world.reach import RULE as REACH_RULE
from seeplan.world.reach import ReachRelation
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.stability import RULE, StabilityRelation


@dataclass(frozen=True)
class CheckModel:
    """Which checks a move needs, as the relations shape them (:mod:`seeplan.world.checks`):
    ``towers``, carry checks (the stability relation judges whole towers); ``reach``, None for the
    rule's reach (the blocker alone decides, from the cell in front), else the sides a measured
    reach relation keeps, where the blocker and the part reached decide together."""

    towers: bool = False
    reach: tuple[str, ...] | None = None
    blocking: frozenset[tuple[str, str, str]] | None = None  # (Rb, Rpart, side) under which some part blocks some
    levels: bool = False  # the reach relation measured raised neighbours: a side checks those at its level alone
    always: frozenset[tuple[str, str, str]] = frozenset()  # (Rb, Rpart, side with a level): blocks, whatever the shapes

    def may_block(self, r_b: str, r_part: str, side: str) -> bool:
        """Whether a reach basis of this pattern can fail at all (None: every pattern can)."""
        return self.blocking is None or (r_b, r_part, side) in self.blocking


@dataclass(frozen=True)
class Thresholds:
    """Parameters of the feasibility checks: the rule's thresholds, the
    stability relation that decides stack checks and the reach relation that
    decides reach checks (each the rule, or a table measured in MuJoCo:
    :mod:`seeplan.world.stability`, :mod:`seeplan.world.reach`)."""

    min_overlap: float = 0.5  # fraction of the upper footprint supported (the rule)
    min_tip_deg: float = 8.0  # tipping angle in degrees (the rule)
    reach_clearance_mm: float = 60.0  # taller objects block a reach (the rule)
    stability: StabilityRelation = RULE
    reach: ReachRelation = REACH_RULE

    @property
    def model(self) -> CheckModel:
        if self.reach.is_rule:
            return CheckModel(self.stability.has_loads)
        return CheckModel(self.stability.has_loads, self.reach.sides, self.reach.patterns, self.reach.levels > 1,
                          self.reach.always)


DEFAULT_THRESHOLDS = Thresholds()


@dataclass(frozen=True)
class StackVerdict:
    """The stacking rule's answer with the figures that decided it.
    ``cause``: ``stable``, ``no_top`` (the lower offers none), ``no_contact``
    (the upper is round and lying), ``overlap`` (below ``min_overlap``) or
    ``tip`` (tipping angle below ``min_tip_deg``); ``overlap`` and ``tip_deg``
    are None when the rule stopped before computing them."""

    cause: str
    upper_footprint: tuple[float, float]
    lower_footprint: tuple[float, float]
    overlap: float | None = None  # supported fraction of the upper footprint
    tip_deg: float | None = None
    side_mm: float | None = None  # the overlap's shorter side
    height_mm: float | None = None  # the upper's height

    @property
    def stable(self) -> bool:
        return self.cause == "stable"


def stack_verdict(
    upper: Shape,
    r_u: Orientation,
    lower: Shape,
    r_l: Orientation,
    th: Thresholds = DEFAULT_THRESHOLDS,
) -> StackVerdict:
    """The stacking rule, clause by clause: the lower must offer a top, the
    upper a contact face; the centred footprints must overlap by at least
    ``min_overlap`` of the upper's footprint, and the tipping angle
    atan((min overlap side / 2) / (upper height / 2)) must be at least
    ``min_tip_deg``."""
    fu, fl = upper.footprint(r_u), lower.footprint(r_l)
    if not lower.offers_top(r_l):
        return StackVerdict("no_top", fu, fl)
    if not upper.has_contact_face(r_u):
        return StackVerdict("no_contact", fu, fl)
    (ux, uy), (lx, ly) = fu, fl
    ox, oy = min(ux, lx), min(uy, ly)
    overlap = ox * oy / (ux * uy)
    if ox * oy < th.min_overlap * ux * uy:
        return StackVerdict("overlap", fu, fl, overlap)
    side, height = min(ox, oy), upper.height(r_u)
    tip = math.degrees(math.atan2(side / 2, height / 2))
    return StackVerdict("stable" if tip >= th.min_tip_deg else "tip", fu, fl, overlap, tip, side, height)


def stable(upper: Shape, r_u: Orientation, lower: Shape, r_l: Orientation,
           th: Thresholds = DEFAULT_THRESHOLDS) -> bool:
    """Whether ``upper`` in ``r_u`` rests stably on ``lower`` in ``r_l``: by
    the rule (:func:`stack_verdict`), or as the relation measured it."""
    if th.stability.is_rule:
        return stack_verdict(upper, r_u, lower, r_l, th).stable
    return th.stability.stands(upper.name, r_u, lower.name, r_l)


def unstackable(upper: Shape, r_u: Orientation, lower: Shape, r_l: Orientation,
                th: Thresholds = DEFAULT_THRESHOLDS) -> bool:
    """The negation of :func:`stable`."""
    return not stable(upper, r_u, lower, r_l, th)


def blocks(shape: Shape, r: Orientation, th: Thresholds = DEFAULT_THRESHOLDS) -> bool:
    """Whether an object of this shape in ``r`` is tall enough to block a reach (the rule)."""
    return shape.height(r) > th.reach_clearance_mm


def blocks_part(shape: Shape, r: Orientation, part: Shape, r_part: Orientation, side: str,
                th: Thresholds = DEFAULT_THRESHOLDS) -> bool:
    """Whether a neighbour of this shape lying ``r`` on the ``side`` cell blocks the hand's reach to
    ``part`` lying ``r_part`` (a measured reach relation)."""
    return th.reach.blocks(shape.name, r, part.name, r_part, side)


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
