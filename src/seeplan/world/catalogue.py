"""Catalogue files: the shapes a lab works with, as YAML validated with
pydantic (one line per error, naming the file and the field).

Each entry gives the dimensions the rules use (``length`` along the
symmetry or long axis, then ``width`` and ``depth``, mm), whether it rolls
when lying (``round``), when it offers a top (``never``, ``only_vert``,
``always``), its ``body`` (a primitive: ``box``, ``cylinder``, ``tube`` and
``hex_prism`` with an ``inner_diameter``, ``bolt`` with ``head_height`` and
``shank_diameter``; or ``mesh: FILE``, relative to the catalogue file, in
millimetres with the long axis along z) and its sRGB ``color``.  Optional:
``density`` (kg/m³, for physics; default 1000) and ``dropout`` (the fraction
of depth pixels a Kinect loses on its surface; default 0.03).  The packaged
RoboCup@Work catalogue is such a file (``catalogues/robocup.yaml``).

One catalogue is *active* in a process (:func:`active_catalogue`); the
command line's ``--catalogue FILE`` and the Python API activate theirs with
:func:`use_catalogue`, which also exports ``SEEPLAN_CATALOGUE`` so that
worker processes start with the same one.
"""

from __future__ import annotations

import hashlib
import os
from contextlib import contextmanager
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from seeplan.world.shapes import Body, Shape, Top

Mm = Annotated[float, Field(gt=0, le=5000, allow_inf_nan=False)]
Channel = Annotated[float, Field(ge=0, le=255, allow_inf_nan=False)]  # sRGB, 0..255 (fractions allowed)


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
    color: tuple[Channel, Channel, Channel]
    density: Annotated[float, Field(gt=0, le=30000, allow_inf_nan=False)] = 1000.0
    dropout: Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False)] = 0.03

    @model_validator(mode="after")
    def _bores_fit(self) -> ShapeSpec:
        b = self.body
        if b.inner_diameter is not None and b.inner_diameter >= min(self.width, self.depth):
            raise ValueError("inner_diameter must be less than width and depth")
        if b.head_height is not None and b.head_height >= self.length:
            raise ValueError("head_height must be less than length")
        if b.shank_diameter is not None and b.shank_diameter > min(self.width, self.depth):
            raise ValueError("shank_diameter must not exceed width and depth")
        return self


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
    path: str | None = None  # the file it was read from (None: the packaged one)

    @property
    def shapes(self) -> dict[str, Shape]:
        return {n: _shape(n, s, self.path) for n, s in self.specs.items()}

    def mesh_path(self, spec: ShapeSpec) -> str | None:
        return _mesh_path(spec.body.mesh, self.path)


def _mesh_path(mesh: str | None, path: str | None) -> str | None:
    if mesh is None:
        return None
    base = Path(path).parent if path else Path(".")
    return str((base / mesh).resolve())


def _shape(name: str, s: ShapeSpec, path: str | None) -> Shape:
    b = s.body
    body = Body(b.primitive or "mesh", b.inner_diameter, b.head_height, b.shank_diameter, _mesh_path(b.mesh, path))
    return Shape(name, s.length, s.width, s.depth, s.round, s.top, body, tuple(s.color), s.density, s.dropout)


def parse_catalogue(text: str, source: str, path: str | None = None) -> Catalogue:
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
    h = hashlib.sha256(spec.model_dump_json().encode())
    for s in spec.shapes.values():  # a mesh's content is part of the catalogue's
        mesh = _mesh_path(s.body.mesh, path)
        if mesh is not None:
            try:
                h.update(Path(mesh).read_bytes())
            except OSError:
                raise CatalogueError(f"{mesh}: cannot read the mesh (named in {source})") from None
    return Catalogue(spec.name, dict(spec.shapes), h.hexdigest()[:16], source, path)


def load_catalogue(path: str | Path) -> Catalogue:
    """A catalogue file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise CatalogueError(f"{p}: cannot read ({type(e).__name__})") from None
    return parse_catalogue(text, str(p), str(p.resolve()))


def packaged_catalogue() -> Catalogue:
    """The RoboCup@Work catalogue shipped with the package."""
    res = resources.files("seeplan.world").joinpath("catalogues", "robocup.yaml")
    return parse_catalogue(res.read_text(encoding="utf-8"), "robocup.yaml")


ENV = "SEEPLAN_CATALOGUE"
_active: list[Catalogue] = []


def initial_catalogue() -> Catalogue:
    """``$SEEPLAN_CATALOGUE``'s file when set, else the packaged catalogue."""
    env = os.environ.get(ENV)
    cat = load_catalogue(env) if env else packaged_catalogue()
    _active[:] = [cat]
    return cat


def active_catalogue() -> Catalogue:
    """The catalogue the rules, priors, renderer, recogniser and physics use now."""
    from seeplan.world import shapes  # noqa: F401  (importing it sets the initial one)

    return _active[0]


def use_catalogue(cat: Catalogue) -> Catalogue:
    """Make ``cat`` the active catalogue of this process (and of the worker
    processes it starts); returns the one it replaces."""
    from seeplan.world.shapes import CATALOGUE

    before = active_catalogue()
    _active[:] = [cat]
    CATALOGUE.clear()
    CATALOGUE.update(cat.shapes)
    if cat.path is None:
        os.environ.pop(ENV, None)
    else:
        os.environ[ENV] = cat.path
    return before


@contextmanager
def catalogue_in_use(cat: Catalogue):
    """``with catalogue_in_use(cat): ...``: active inside the block only."""
    before = use_catalogue(cat)
    try:
        yield cat
    finally:
        use_catalogue(before)
