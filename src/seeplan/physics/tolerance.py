"""When did it stand, and where does it rest: the tolerances every reader of
the simulation shares (the stability table's trials, the replay of a plan,
the simulated world's truth for the robot's loop).  Declared once, here.

* An object **stood** where it was placed when it ended within
  :data:`SHIFT_MM` of that pose and turned by at most :data:`TURN_DEG`
  (still touching its support, for a stacked one).
* An object **rests at** a level (on a top, or where the plan predicts it)
  when its base is within :data:`REST_M` of it.
* An object **leans** (its top cannot be trusted as the plan's) when its long
  axis is more than :data:`LEAN_DEG` from where its orientation puts it: a
  part lying across a round top sits at 10-15 degrees and still rests on it.
"""

from __future__ import annotations

SHIFT_MM = 5.0
TURN_DEG = 10.0
REST_M = 0.010
LEAN_DEG = 20.0
GAP_M = 0.0005  # a stacked object is released this far above its support


def stood(shift_mm: float, turn_deg: float) -> bool:
    """Ended where it was placed (within the shift and the turn)."""
    return shift_mm <= SHIFT_MM and turn_deg <= TURN_DEG


def rests_at(gap_m: float) -> bool:
    """A base this far (either way) from a level rests at it."""
    return abs(gap_m) < REST_M


def leans(tilt: float) -> bool:
    """Tilted (degrees) past what resting on any support explains."""
    return tilt > LEAN_DEG
