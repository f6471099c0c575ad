"""Priors: the shapes an object may have before it is recognised.

A check is decided without a query when every candidate shape of every
unknown object it needs gives the same outcome (:func:`seeplan.world.checks.decide`).

* ``none``: the paper's semantics; an unknown object has no candidates, so a
  check needs every shape it mentions.
* ``catalogue``: an unknown object may be any catalogue shape.
* ``extents``: scene input only; the catalogue shapes whose dimensions match
  the object's bottom-up height and footprint within the sensor's noise
  (:mod:`seeplan.perception.extents`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

from seeplan.world.catalogue import Catalogue
from seeplan.world.shapes import Shape

PRIORS = ("none", "catalogue", "extents")


class Prior(Protocol):
    """The candidate shapes of an object of a problem whose catalogue is ``catalogue``."""

    @property
    def name(self) -> str: ...

    def candidates(self, obj: str, catalogue: Catalogue) -> Sequence[Shape] | None: ...


@dataclass(frozen=True)
class NoPrior:
    name: str = "none"

    def candidates(self, obj: str, catalogue: Catalogue) -> Sequence[Shape] | None:
        return None


@dataclass(frozen=True)
class CataloguePrior:
    """Any shape of the problem's catalogue (or of ``shapes`` when given)."""

    name: str = "catalogue"
    shapes: tuple[Shape, ...] | None = None

    def candidates(self, obj: str, catalogue: Catalogue) -> Sequence[Shape] | None:
        return self.shapes if self.shapes is not None else tuple(catalogue.shapes.values())


@dataclass(frozen=True)
class CandidatePrior:
    """Per-object candidate sets (the ``extents`` prior); an object left out
    may be any catalogue shape."""

    by_object: Mapping[str, tuple[Shape, ...]] = field(default_factory=dict)
    name: str = "extents"

    def candidates(self, obj: str, catalogue: Catalogue) -> Sequence[Shape] | None:
        return self.by_object.get(obj) or tuple(catalogue.shapes.values())


def simple_prior(name: str) -> Prior:
    """The prior of this name that needs no scene (``none`` or ``catalogue``)."""
    if name == "none":
        return NoPrior()
    if name == "catalogue":
        return CataloguePrior()
    raise ValueError(f"prior {name!r} needs a scene (known here: none, catalogue)")
