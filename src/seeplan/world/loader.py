"""Instance files (YAML or JSON), validated with pydantic, and the packaged
instances resolvable by name."""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from seeplan.files import TooLarge, read_bounded
from seeplan.world.catalogue import TEXT_LIMIT, Catalogue, packaged_catalogue
from seeplan.world.errors import first_error
from seeplan.world.geometry import Thresholds
from seeplan.world.grid import Grid
from seeplan.world.shapes import Orientation
from seeplan.world.state import State, StateError
from seeplan.world.task import Goal, Instance, Problem
from seeplan.world.yamlfile import DuplicateKey, load_yaml

_NAME_RE = re.compile(r"^[a-z][a-z0-9_]*$")
RESERVED = frozenset({"not", "unknown", "vert", "horiz_x", "horiz_y"})
"""Names an object cannot have: ASP's keyword, and the words the files give other meanings."""
UNKNOWN_SHAPE = "unknown"  # left to perception


class InstanceError(ValueError):
    """Bad instance input; ``str()`` is one line naming the file and the field."""

    def __init__(self, source: str, field: str, message: str) -> None:
        where = f"{source}: {field}" if field else source
        super().__init__(f"{where}: {message}")
        self.source, self.field, self.message = source, field, message


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Finite = Annotated[float, Field(allow_inf_nan=False)]


class GridSpec(_Strict):
    rows: Annotated[int, Field(ge=1, le=50)] = 5
    cols: Annotated[int, Field(ge=1, le=50)] = 3
    pitch: Annotated[float, Field(gt=0, le=10, allow_inf_nan=False)] = 0.12
    shoulder: tuple[Finite, Finite] = (-1.0, -1.0)


class ThresholdSpec(_Strict):
    min_overlap: Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)] = 0.5
    min_tip_deg: Annotated[float, Field(ge=0, le=90, allow_inf_nan=False)] = 8.0
    reach_clearance_mm: Annotated[float, Field(ge=0, le=10_000, allow_inf_nan=False)] = 60.0


class ObjectSpec(_Strict):
    shape: str  # a name in the instance's catalogue, or "unknown" (checked by instance_from_spec)
    at: str
    orientation: Orientation
    task: bool = False  # a task object: its task file names it (the goal's objects are anyway)


class GoalSpec(_Strict):
    below: tuple[str, str] | None = None
    at: tuple[str, str] | None = None
    orientation: tuple[str, Orientation] | None = None

    @model_validator(mode="after")
    def _exactly_one(self) -> GoalSpec:
        if sum(v is not None for v in (self.below, self.at, self.orientation)) != 1:
            raise ValueError("each goal item is exactly one of below, at, orientation")
        return self


class InstanceSpec(_Strict):
    name: str
    grid: GridSpec = GridSpec()
    objects: Annotated[dict[str, ObjectSpec], Field(min_length=1)]  # nothing to move is no instance
    goal: list[GoalSpec]
    max_steps: Annotated[int, Field(ge=0, le=50)]
    thresholds: ThresholdSpec | None = None


def _check_names(spec: InstanceSpec, grid: Grid, source: str) -> None:
    for o in spec.objects:
        if not _NAME_RE.match(o) or o.startswith("loc_") or o in RESERVED:
            raise InstanceError(
                source, f"objects.{o}", "object names are lower-case identifiers not starting with loc_, "
                                        f"and none of {', '.join(sorted(RESERVED))}"
            )
    locations = set(spec.objects) | {c.name for c in grid.cells}
    for i, g in enumerate(spec.goal):
        if g.below is not None:
            loc, obj = g.below
            pairs = [("below.0", loc, locations), ("below.1", obj, spec.objects)]
        elif g.at is not None:
            obj, loc = g.at
            pairs = [("at.0", obj, spec.objects), ("at.1", loc, locations)]
        else:
            assert g.orientation is not None
            pairs = [("orientation.0", g.orientation[0], spec.objects)]
        for sub, name, allowed in pairs:
            if name not in allowed:
                kind = "object" if allowed is spec.objects else "location or object"
                raise InstanceError(source, f"goal.{i}.{sub}", f"unknown {kind} {name!r}")


def _check_shapes(spec: InstanceSpec, catalogue: Catalogue, source: str) -> None:
    for o, s in spec.objects.items():
        if s.shape not in catalogue.specs and s.shape != UNKNOWN_SHAPE:
            raise InstanceError(source, f"objects.{o}.shape",
                                f"unknown shape {s.shape!r} (known: {', '.join(catalogue.names)})")


def instance_from_spec(spec: InstanceSpec, source: str = "<instance>",
                       catalogue: Catalogue | None = None) -> Instance:
    """Turn a validated spec into an Instance of ``catalogue`` (default: the
    packaged one), checking cross-field constraints."""
    catalogue = catalogue or packaged_catalogue()
    _check_shapes(spec, catalogue, source)
    g = spec.grid
    grid = Grid(g.rows, g.cols, g.pitch, g.shoulder)
    _check_names(spec, grid, source)
    init = State.of(
        {o: s.at for o, s in spec.objects.items()},
        {o: s.orientation for o, s in spec.objects.items()},
    )
    try:
        init.validate(grid)
    except StateError as e:
        raise InstanceError(source, e.field, e.message) from None
    goal = Goal(
        below=tuple(x.below for x in spec.goal if x.below),
        at=tuple(x.at for x in spec.goal if x.at),
        orientation=tuple(x.orientation for x in spec.goal if x.orientation),
    )
    problem = Problem(
        name=spec.name,
        grid=grid,
        init=init,
        goal=goal,
        max_steps=spec.max_steps,
        thresholds=Thresholds(**spec.thresholds.model_dump()) if spec.thresholds else Thresholds(),
        catalogue=catalogue,
    )
    shapes = {o: catalogue.shape(s.shape) for o, s in spec.objects.items() if s.shape != UNKNOWN_SHAPE}
    return Instance(problem, shapes, frozenset(o for o, s in spec.objects.items() if s.task))


def parse_instance(text: str, source: str = "<instance>", catalogue: Catalogue | None = None) -> Instance:
    """Parse YAML (or JSON) text into an Instance."""
    try:
        data = load_yaml(text)
    except DuplicateKey as e:
        raise InstanceError(source, "", str(e)) from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else ""
        raise InstanceError(source, where, "not valid YAML") from None
    if not isinstance(data, dict):
        raise InstanceError(source, "", "expected a mapping with name, objects, goal, max_steps")
    try:
        spec = InstanceSpec.model_validate(data)
    except ValidationError as e:
        raise InstanceError(source, *first_error(e)) from None
    return instance_from_spec(spec, source, catalogue)


def packaged_instances() -> list[str]:
    files = resources.files("seeplan.world").joinpath("instances")
    return sorted(p.name.removesuffix(".yaml") for p in files.iterdir() if p.name.endswith(".yaml"))


def load_problem(name_or_path: str | Path, catalogue: Catalogue | None = None) -> Problem:
    """The problem of an instance file or packaged instance (the shapes dropped)."""
    return load_instance(name_or_path, catalogue).problem


def load_instance(name_or_path: str | Path, catalogue: Catalogue | None = None) -> Instance:
    """Load an instance file, or a packaged instance by name, its shape names
    read in ``catalogue`` (default: the packaged one)."""
    path = Path(name_or_path)
    if path.is_file():
        try:
            text = read_bounded(path, TEXT_LIMIT).decode("utf-8")
        except TooLarge:
            raise InstanceError(str(path), "", f"larger than {TEXT_LIMIT // 2**20} MB: not an instance file") from None
        except (OSError, UnicodeDecodeError) as e:
            raise InstanceError(str(path), "", f"cannot read: {e}") from None
        return parse_instance(text, str(path), catalogue)
    name = str(name_or_path)
    if name in packaged_instances():
        res = resources.files("seeplan.world").joinpath("instances", f"{name}.yaml")
        return parse_instance(res.read_text(encoding="utf-8"), name, catalogue)
    known = ", ".join(packaged_instances())
    raise InstanceError(name, "", f"no such file or packaged instance (packaged: {known})")


def instance_to_dict(inst: Instance) -> dict[str, Any]:
    """The instance as a plain dict in the file format."""
    p, shapes = inst.problem, inst.shapes
    return {
        "name": p.name,
        "grid": {"rows": p.grid.rows, "cols": p.grid.cols, "pitch": p.grid.pitch},
        "objects": {
            o: {
                "shape": shapes[o].name if o in shapes else UNKNOWN_SHAPE,
                "at": p.init.is_at[o],
                "orientation": p.init.ori_is[o].value,
                **({"task": True} if o in inst.task else {}),
            }
            for o in p.objects
        },
        "goal": p.goal.to_list(),
        "max_steps": p.max_steps,
    }
