"""Orientations and shapes (a catalogue file's entries: :mod:`seeplan.world.catalogue`).

Dimensions are in millimetres: ``length`` along the long (or symmetry)
axis (the object frame's z), then ``width`` (x) and ``depth`` (y).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum


class Orientation(str, Enum):
    """Where the object's long (or symmetry) axis points."""

    VERT = "vert"
    HORIZ_X = "horiz_x"
    HORIZ_Y = "horiz_y"

    def __str__(self) -> str:
        return self.value

    @property
    def lying(self) -> bool:
        return self is not Orientation.VERT


class Top(str, Enum):
    """When a shape offers a flat top to stack on."""

    NEVER = "never"
    ONLY_VERT = "only_vert"
    ALWAYS = "always"


@dataclass(frozen=True)
class Body:
    """What a shape looks like, for rendering, recognition and physics: a
    primitive (``box``, ``cylinder``, ``tube``, ``hex_prism``, ``bolt``) or a
    ``mesh`` (an absolute path; millimetres, long axis along z)."""

    kind: str = "box"
    inner_diameter: float | None = None  # mm: a tube's or a nut's bore
    head_height: float | None = None  # mm: a bolt's head
    shank_diameter: float | None = None  # mm: a bolt's shank
    mesh: str | None = None
    mesh_data: bytes | None = field(default=None, compare=False, repr=False)  # the file's bytes, read with the catalogue


@dataclass(frozen=True)
class Shape:
    """One catalogue entry: what the rules use (compared), and how it looks
    and weighs (not compared: the rules never see them)."""

    name: str
    length: float
    width: float
    depth: float
    round: bool
    top: Top
    body: Body = field(default=Body(), compare=False)
    color: tuple[float, float, float] = field(default=(128, 128, 128), compare=False)  # sRGB 0..255
    density: float = field(default=1000.0, compare=False)  # kg/m³
    dropout: float = field(default=0.03, compare=False)  # depth pixels a Kinect loses on it

    def footprint(self, r: Orientation) -> tuple[float, float]:
        """(x-extent, y-extent) in mm when lying in orientation ``r``."""
        if r is Orientation.VERT:
            return (self.width, self.depth)
        if r is Orientation.HORIZ_X:
            return (self.length, self.width)
        return (self.width, self.length)

    def height(self, r: Orientation) -> float:
        """Height above its support in mm, in orientation ``r``."""
        return self.length if r is Orientation.VERT else self.depth

    def has_contact_face(self, r: Orientation) -> bool:
        """Whether it can rest flat on a support: not when round and lying."""
        return not (self.round and r.lying)

    def looks_alike(self, r: Orientation, other: Orientation) -> bool:
        """Whether the two orientations are the same to the rules and the
        sensor (same footprint, height, contact face and top): a cube's
        three, never a rod's.  Perception cannot, and need not, tell them apart."""
        return (self.footprint(r) == self.footprint(other) and self.height(r) == self.height(other)
                and self.has_contact_face(r) == self.has_contact_face(other)
                and self.offers_top(r) == self.offers_top(other))

    def offers_top(self, r: Orientation) -> bool:
        """Whether something can be stacked on it in orientation ``r``."""
        if self.top is Top.ALWAYS:
            return True
        if self.top is Top.ONLY_VERT:
            return r is Orientation.VERT
        return False
