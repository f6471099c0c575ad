"""Orientations, shapes, and the catalogue of RoboCup@Work objects (read
from the packaged catalogue file, :mod:`seeplan.world.catalogue`).

Dimensions are in millimetres: ``length`` along the long (or symmetry)
axis, then ``width`` and ``depth``.
"""

from __future__ import annotations

from dataclasses import dataclass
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
class Shape:
    """One catalogue entry."""

    name: str
    length: float
    width: float
    depth: float
    round: bool
    top: Top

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

    def offers_top(self, r: Orientation) -> bool:
        """Whether something can be stacked on it in orientation ``r``."""
        if self.top is Top.ALWAYS:
            return True
        if self.top is Top.ONLY_VERT:
            return r is Orientation.VERT
        return False


def _packaged() -> dict[str, Shape]:
    """The RoboCup@Work catalogue, from its packaged file (world/catalogues/robocup.yaml)."""
    from seeplan.world.catalogue import packaged_catalogue

    return packaged_catalogue().shapes


CATALOGUE: dict[str, Shape] = _packaged()


def shape_named(name: str) -> Shape:
    """The catalogue shape with this name; KeyError names the known ones."""
    try:
        return CATALOGUE[name]
    except KeyError:
        known = ", ".join(sorted(CATALOGUE))
        raise KeyError(f"unknown shape {name!r} (known: {known})") from None
