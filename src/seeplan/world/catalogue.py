"""Catalogue files: the shapes a lab works with, as YAML validated with
pydantic (one line per error, naming the file and the field).

Each entry gives the dimensions the rules use (``length`` along the
symmetry or long axis, then ``width`` and ``depth``, mm), whether it rolls
when lying (``round``), when it offers a top (``never``, ``only_vert``,
``always``), its ``body`` (a primitive: ``box``, ``cylinder``, ``tube`` and
``hex_prism`` with an ``inner_diameter``, ``bolt`` with ``head_height`` and
``shank_diameter``; or ``mesh: FILE``) and its sRGB ``color``.  The packaged
RoboCup@Work catalogue is such a file (``catalogues/robocup.yaml``).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from seeplan.world.shapes import Shape, Top

Mm = Annotated[float, Field(gt=0, le=5000, allow_inf_nan=False)]


class CatalogueError(ValueError):
    """Bad catalogue input; ``str()`` is one line naming the file and the field."""


class BodySpec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    primitive: Literal["box", "cylinder", "tube", "hex_prism", "bolt"] | None = None
    mesh: str | None = None
    inner_diameter: Mm | None = None
    head_height: Mm | None = None
    shank_diameter: Mm | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> BodySpec:
        if (self.primitive is None) == (self.mesh is None):
            raise ValueError("give exactly one of primitive or mesh")
        if self.primitive == "tube" and self.inner_diameter is None:
            raise ValueError("a tube needs inner_diameter")
        if self.primitive == "bolt" and (self.head_height is None or self.shank_diameter is None):
            raise ValueError("a bolt needs head_height and shank_diameter")
        return self


class ShapeSpec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    length: Mm
    width: Mm
    depth: Mm
    round: bool
    top: Top
    body: BodySpec
    color: tuple[Annotated[int, Field(ge=0, le=255)], Annotated[int, Field(ge=0, le=255)],
                 Annotated[int, Field(ge=0, le=255)]]


class CatalogueSpec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str
    shapes: Annotated[dict[Annotated[str, Field(pattern=r"^[a-z][a-z0-9_]*$")], ShapeSpec], Field(min_length=1)]


@dataclass(frozen=True)
class Catalogue:
    name: str
    specs: dict[str, ShapeSpec]
    content_hash: str
    source: str

    @property
    def shapes(self) -> dict[str, Shape]:
        return {n: Shape(n, s.length, s.width, s.depth, s.round, s.top) for n, s in self.specs.items()}


def parse_catalogue(text: str, source: str) -> Catalogue:
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError:
        raise CatalogueError(f"{source}: not valid YAML") from None
    if not isinstance(data, dict):
        raise CatalogueError(f"{source}: expected a mapping with name and shapes")
    try:
        spec = CatalogueSpec.model_validate(data)
    except ValidationError as e:
        from seeplan.world.loader import first_error

        raise CatalogueError("{}: {}: {}".format(source, *first_error(e))) from None
    digest = hashlib.sha256(spec.model_dump_json().encode()).hexdigest()[:16]
    return Catalogue(spec.name, dict(spec.shapes), digest, source)


def load_catalogue(path: str | Path) -> Catalogue:
    """A catalogue file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise CatalogueError(f"{p}: cannot read ({type(e).__name__})") from None
    return parse_catalogue(text, str(p))


def packaged_catalogue() -> Catalogue:
    """The RoboCup@Work catalogue shipped with the package."""
    res = resources.files("seeplan.world").joinpath("catalogues", "robocup.yaml")
    return parse_catalogue(res.read_text(encoding="utf-8"), "robocup.yaml")
