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

A :class:`Catalogue` is a value: a problem carries its own
(:attr:`seeplan.world.task.Problem.catalogue`), and nothing in the process
holds an "active" one.  It pickles with its meshes' bytes, so a worker
process or a remote Dask worker needs no file.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache, cached_property
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from seeplan.files import TooLarge, read_bounded
from seeplan.world.errors import first_error
from seeplan.world.shapes import Body, Shape, Top
from seeplan.world.yamlfile import DuplicateKey, load_yaml

TEXT_LIMIT = 16 * 2**20  # a catalogue, instance or task file
MESH_LIMIT = 512 * 2**20  # a mesh file
Mm = Annotated[float, Field(ge=1, le=5000, allow_inf_nan=False)]  # 1 mm: below it nothing is seen or simulated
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

    @model_validator(mode="after")
    def _no_reserved_names(self) -> CatalogueSpec:
        if "unknown" in self.shapes:  # an instance's word for a shape left to perception
            raise ValueError("shapes: 'unknown' is not a shape name (instance files use it for a shape not yet known)")
        return self


@dataclass(frozen=True, eq=False)
class Catalogue:
    """The shapes of one catalogue file, by name.  Two catalogues are equal
    when their content (meshes included) is: ``content_hash``."""

    name: str
    specs: Mapping[str, ShapeSpec]
    content_hash: str
    source: str
    path: str | None = None  # the file it was read from (None: the packaged one)
    meshes: Mapping[str, bytes] = field(default_factory=dict, repr=False)  # shape -> its mesh file's bytes

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Catalogue) and other.content_hash == self.content_hash

    def __hash__(self) -> int:
        return hash(self.content_hash)

    @cached_property
    def shapes(self) -> dict[str, Shape]:
        return {n: _shape(n, s, self.path, self.meshes.get(n)) for n, s in self.specs.items()}

    @property
    def names(self) -> list[str]:
        """The shape names, sorted."""
        return sorted(self.specs)

    def shape(self, name: str) -> Shape:
        """The shape with this name; KeyError names the known ones."""
        try:
            return self.shapes[name]
        except KeyError:
            raise KeyError(f"unknown shape {name!r} (known: {', '.join(self.names)})") from None


def _mesh_path(mesh: str | None, path: str | None) -> str | None:
    if mesh is None:
        return None
    base = Path(path).parent if path else Path(".")
    return str((base / mesh).resolve())


def _shape(name: str, s: ShapeSpec, path: str | None, mesh: bytes | None) -> Shape:
    b = s.body
    body = Body(b.primitive or "mesh", b.inner_diameter, b.head_height, b.shank_diameter,
                _mesh_path(b.mesh, path), mesh)
    return Shape(name, s.length, s.width, s.depth, s.round, s.top, body, s.color, s.density, s.dropout)


def parse_catalogue(text: str, source: str, path: str | None = None) -> Catalogue:
    try:
        data = load_yaml(text)
    except DuplicateKey as e:
        raise CatalogueError(f"{source}: {e}") from None
    except yaml.YAMLError:
        raise CatalogueError(f"{source}: not valid YAML") from None
    if not isinstance(data, dict):
        raise CatalogueError(f"{source}: expected a mapping with name and shapes")
    try:
        spec = CatalogueSpec.model_validate(data)
    except ValidationError as e:
        raise CatalogueError("{}: {}: {}".format(source, *first_error(e))) from None
    h = hashlib.sha256(spec.model_dump_json().encode())
    meshes: dict[str, bytes] = {}
    for n, s in spec.shapes.items():  # a mesh's content is part of the catalogue's
        mesh = _mesh_path(s.body.mesh, path)
        if mesh is not None:
            try:
                meshes[n] = read_bounded(Path(mesh), MESH_LIMIT)
            except TooLarge as e:
                raise CatalogueError(f"{e} (a mesh named in {source})") from None
            except OSError:
                raise CatalogueError(f"{mesh}: cannot read the mesh (named in {source})") from None
            h.update(meshes[n])
    return Catalogue(spec.name, dict(spec.shapes), h.hexdigest()[:16], source, path, meshes)


def load_catalogue(path: str | Path) -> Catalogue:
    """A catalogue file."""
    p = Path(path)
    try:
        text = read_bounded(p, TEXT_LIMIT).decode("utf-8")
    except TooLarge as e:
        raise CatalogueError(str(e)) from None
    except (OSError, UnicodeDecodeError) as e:
        raise CatalogueError(f"{p}: cannot read ({type(e).__name__})") from None
    return parse_catalogue(text, str(p), str(p.resolve()))


@cache
def packaged_catalogue() -> Catalogue:
    """The RoboCup@Work catalogue shipped with the package (read on first use)."""
    res = resources.files("seeplan.world").joinpath("catalogues", "robocup.yaml")
    return parse_catalogue(res.read_text(encoding="utf-8"), "robocup.yaml")


ENV = "SEEPLAN_CATALOGUE"  # read by the command line when a command starts, never at import
