"""The robot's hand and how it reaches: a parallel-jaw gripper about the size
of the youBot's, its approach path, and the grasp pose for each shape and
orientation.  Data, not code: the packaged hand is ``hands/youbot.yaml``;
:func:`grasp` derives a grasp from a shape's dimensions and the hand's.

Frames (all in the *approach frame* of one reach):

* ``u``, horizontal, the direction the hand travels: over the cell in front
  of the reached one, away from the robot's shoulder, along a grid axis or a
  diagonal (:meth:`seeplan.world.grid.Grid.approach`; the paper's reach rule:
  the hand comes from the robot's side of the table);
  ``v = z × u`` is lateral, ``z`` up.
* The hand grasps from above: palm above the fingers, the jaws closing
  horizontally across the part's narrower horizontal extent, in the grid's
  frame (``yaw`` 0: the jaws close along the grid's y axis; 90: along x),
  whatever the heading: the wrist turns.  The jaw centre is
  ``grasp_depth_mm`` below the part's top, never so low that a fingertip
  comes within ``tip_clearance_mm`` of the support.
* The arm reaches down toward the part from the robot's side: the hand moves
  along the line that descends at ``approach_deg`` below the horizontal
  along ``u``, from ``standoff_mm`` back on it to ``descent_mm`` above the
  grasp pose, then straight down to it, closes,
  and leaves the way it came with the part (placing is the same path, run
  backwards).  Between the two it rises to ``carry_height_mm`` and crosses
  the table there, turning the part as the move lays it.  Behind the palm's top the forearm, a cylinder up that line
  toward the robot: with the fingertips, what passes over the cell in front.
* The approach angle is 30 degrees: the line from a youBot's shoulder, about
  0.2 m above the table at its edge, to the middle of the grid, about 0.35 m
  away.  It is chosen from the robot's geometry, not from the 60 mm rule.

A horizontal orientation is named in the grid's frame (``horiz_x`` along the
rows, toward the robot).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from functools import cache
from importlib import resources
from typing import Any

from seeplan.world.shapes import Orientation, Shape
from seeplan.world.yamlfile import load_yaml


class HandError(ValueError):
    """A hand file that cannot be used (one line)."""


@dataclass(frozen=True)
class Hand:
    """A parallel-jaw hand and its approach, millimetres and degrees."""

    name: str
    palm_mm: tuple[float, float, float]  # along the jaw axis, across it, height
    finger_mm: tuple[float, float, float]  # length (down), width (across the jaw axis), thickness (along it)
    max_opening_mm: float  # the widest gap between the jaws
    opening_margin_mm: float  # the jaws open this much wider than the part on each side
    forearm_radius_mm: float
    forearm_length_mm: float
    approach_deg: float  # the path (and the forearm) below the horizontal
    standoff_mm: float  # the path starts this far back along it
    descent_mm: float  # ... and ends straight down from this high above the grasp pose
    speed_mm_s: float
    carry_height_mm: float  # between a pick and a place the hand carries the part this high above the table
    carry_speed_mm_s: float  # ... at this speed
    grasp_depth_mm: float  # the jaw centre below the part's top
    tip_clearance_mm: float  # the lowest fingertip at least this far above the support

    def path(self) -> tuple[float, float]:
        """(along u, up) of the unit vector from the grasp pose back up the path."""
        t = math.radians(self.approach_deg)
        return -math.cos(t), math.sin(t)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class Grasp:
    """Where the hand closes on a part lying one way: the jaw centre's height
    above the part's support, the yaw of the jaw axis, and how wide the jaws open."""

    shape: str
    orientation: str
    height_mm: float
    yaw_deg: int  # 0: the jaws close along the grid's y axis; 90: along x
    opening_mm: float
    across_mm: float  # the part's extent between the jaws

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def grasp(hand: Hand, shape: Shape, r: Orientation) -> Grasp:
    """The grasp of ``shape`` lying ``r`` (see the module's frames)."""
    fx, fy = shape.footprint(r)
    yaw = 0 if fy <= fx else 90
    across = min(fx, fy)
    opening = min(hand.max_opening_mm, across + 2 * hand.opening_margin_mm)
    low = hand.finger_mm[0] / 2 + hand.tip_clearance_mm
    height = max(shape.height(r) - hand.grasp_depth_mm, low)
    return Grasp(shape.name, r.value, round(height, 2), yaw, round(opening, 2), across)


def parse_hand(text: str, source: str) -> Hand:
    try:
        data = load_yaml(text)
        h = data["hand"]
        hand = Hand(name=str(h["name"]), palm_mm=_triple(h["palm_mm"]), finger_mm=_triple(h["finger_mm"]),
                    **{k: float(h[k]) for k in _SCALARS})
    except (KeyError, TypeError, ValueError, AttributeError) as e:
        raise HandError(f"{source}: not a hand file ({type(e).__name__}: {e})") from None
    values = [*hand.palm_mm, *hand.finger_mm, *(getattr(hand, k) for k in _SCALARS)]
    if not all(math.isfinite(v) and v > 0 for v in values) or not hand.approach_deg < 90:
        raise HandError(f"{source}: every size must be positive and finite, the approach below 90 degrees")
    return hand


_SCALARS = ("max_opening_mm", "opening_margin_mm", "forearm_radius_mm", "forearm_length_mm", "approach_deg",
            "standoff_mm", "descent_mm", "speed_mm_s", "carry_height_mm", "carry_speed_mm_s", "grasp_depth_mm", "tip_clearance_mm")


def _triple(x: Any) -> tuple[float, float, float]:
    a, b, c = (float(v) for v in x)
    return a, b, c


@cache
def packaged_hand() -> Hand:
    """The youBot-sized hand that ships (``hands/youbot.yaml``)."""
    text = resources.files("seeplan.world").joinpath("hands", "youbot.yaml").read_text(encoding="utf-8")
    return parse_hand(text, "youbot.yaml")
