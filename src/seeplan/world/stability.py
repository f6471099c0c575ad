"""The stability relation: which (upper, orientation) on (lower, orientation)
stacks stand.  Either the paper's rule (:func:`seeplan.world.geometry.stack_verdict`),
or a table measured in MuJoCo (``relation.json``, written by
:mod:`seeplan.physics.table`, read here: this module holds no MuJoCo).

A relation is a value: it travels with the problem, inside its
:class:`~seeplan.world.geometry.Thresholds` (the parameters of the checks),
and every stack check is decided through it.

``relation.json``::

    {"format": 1, "catalogue": {"name": ..., "content_hash": ...},
     "parameters": {"trials": 20, "min_share": 0.95, ...},
     "pairs": [{"upper": ..., "upper_orientation": ..., "lower": ..., "lower_orientation": ...,
                "trials": 20, "stood": 19, "stands": true, ...}, ...]}

A pair stands when at least ``min_share`` of its trials stood.  A file is
refused (:class:`RelationError`, one line) when it is not whole JSON, was
made for another catalogue, states trial counts other than its parameters',
a verdict its counts contradict, or leaves a pair of the catalogue out.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from seeplan.files import TooLarge, load_json, read_bounded
from seeplan.world.catalogue import Catalogue
from seeplan.world.shapes import Orientation

FORMAT = 1
MAX_BYTES = 64 * 1024 * 1024  # a relation of 100 shapes is about 10 MB
Pair = tuple[str, str, str, str]  # upper, its orientation, lower, its orientation


class RelationError(ValueError):
    """A relation file that cannot be used; ``str()`` is one line naming the file."""


@dataclass(frozen=True, eq=False)
class StabilityRelation:
    """``rule`` (the paper's formula) or a measured table (``standing`` pairs)."""

    name: str  # rule | physics | the file's name
    table: Mapping[Pair, tuple[int, int]] | None = field(default=None, repr=False)  # pair -> (stood, trials)
    min_share: float = 0.95
    catalogue_hash: str | None = None
    parameters: Mapping[str, Any] = field(default_factory=dict, repr=False)
    content_hash: str = "rule"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, StabilityRelation) and other.content_hash == self.content_hash

    def __hash__(self) -> int:
        return hash(self.content_hash)

    @property
    def is_rule(self) -> bool:
        return self.table is None

    def measured(self, upper: str, r_u: Orientation, lower: str, r_l: Orientation) -> tuple[int, int]:
        """(stood, trials) of the pair; KeyError names a pair the table lacks."""
        assert self.table is not None, "the rule measures nothing"
        key = (upper, r_u.value, lower, r_l.value)
        if key not in self.table:
            raise KeyError(f"the stability relation {self.name} has no pair {key}")
        return self.table[key]

    def stands(self, upper: str, r_u: Orientation, lower: str, r_l: Orientation) -> bool:
        stood, trials = self.measured(upper, r_u, lower, r_l)
        return stood >= needed(trials, self.min_share)

    def to_json(self) -> dict[str, Any]:
        """What a result or a run record says of the relation."""
        out: dict[str, Any] = {"name": self.name}
        return out if self.is_rule else {**out, "hash": self.content_hash}

    def label(self) -> str:
        return self.name if self.is_rule else f"{self.name} {self.content_hash}"


RULE = StabilityRelation("rule")


def needed(trials: int, min_share: float) -> int:
    """The trials that must stand for a pair to stand."""
    return math.ceil(min_share * trials - 1e-9)


def _fail(source: str, what: str) -> RelationError:
    return RelationError(f"{source}: {what}")


def parse_relation(text: str, source: str, catalogue: Catalogue, name: str | None = None) -> StabilityRelation:
    """A relation file's text, checked against ``catalogue``."""
    try:
        data = load_json(text)
    except ValueError:
        raise _fail(source, "not a whole JSON relation file (truncated?)") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise _fail(source, f"not a seeplan relation file (format {FORMAT})")
    try:
        cat, params, pairs = data["catalogue"], data["parameters"], data["pairs"]
        trials, share = int(params["trials"]), float(params["min_share"])
        their_hash = str(cat["content_hash"])
    except (KeyError, TypeError, ValueError):
        raise _fail(source, "missing catalogue, parameters.trials, parameters.min_share or pairs") from None
    if their_hash != catalogue.content_hash:
        raise _fail(source, f"made for catalogue {cat.get('name')!r} ({their_hash}), not {catalogue.name!r} "
                            f"({catalogue.content_hash})")
    if trials < 1 or not 0 < share <= 1:
        raise _fail(source, "parameters: trials must be >= 1 and min_share in (0, 1]")
    table = _table(pairs, trials, share, source)
    wanted = {(u, ru.value, lo, rl.value) for u in catalogue.names for ru in Orientation
              for lo in catalogue.names for rl in Orientation}
    missing = sorted(wanted - set(table))
    if missing:
        raise _fail(source, f"{len(missing)} pairs missing, the first {' '.join(missing[0])}")
    h = hashlib.sha256(json.dumps([sorted(table.items()), trials, share], sort_keys=True).encode()).hexdigest()[:16]
    return StabilityRelation(name or Path(source).name, table, share, their_hash, dict(params), h)


def _table(pairs: Any, trials: int, share: float, source: str) -> dict[Pair, tuple[int, int]]:
    if not isinstance(pairs, list):
        raise _fail(source, "pairs: expected a list")
    table: dict[Pair, tuple[int, int]] = {}
    for i, p in enumerate(pairs):
        try:
            key = (str(p["upper"]), Orientation(p["upper_orientation"]).value, str(p["lower"]),
                   Orientation(p["lower_orientation"]).value)
            n, stood, stands = int(p["trials"]), int(p["stood"]), p["stands"]
        except (KeyError, TypeError, ValueError):
            raise _fail(source, f"pairs.{i}: needs upper, lower, their orientations, trials, stood, stands") from None
        if n != trials:
            raise _fail(source, f"pairs.{i}: {n} trials, but the parameters say {trials}")
        if not 0 <= stood <= n:
            raise _fail(source, f"pairs.{i}: stood {stood} of {n} trials")
        if stands is not (stood >= needed(n, share)):
            raise _fail(source, f"pairs.{i}: stands is {stands}, but {stood} of {n} trials stood "
                                f"(min_share {share:g})")
        if key in table:
            raise _fail(source, f"pairs.{i}: {' '.join(key)} twice")
        moved = p.get("max_displacement_mm", 0.0)
        if isinstance(moved, bool) or not isinstance(moved, int | float) or not 0 <= moved < float("inf"):
            raise _fail(source, f"pairs.{i}: max_displacement_mm {moved!r}: a distance, finite and not negative")
        table[key] = (stood, n)
    return table


def load_relation(path: str | Path, catalogue: Catalogue) -> StabilityRelation:
    """A ``relation.json`` for ``catalogue`` (RelationError, one line, when it cannot be used)."""
    p = Path(path)
    try:
        if p.is_file() and p.stat().st_size > MAX_BYTES:
            raise _fail(str(p), f"larger than {MAX_BYTES // 2**20} MB: not a relation file")
        text = read_bounded(p, MAX_BYTES).decode("utf-8-sig")  # a byte-order mark is allowed
    except TooLarge:
        raise _fail(str(p), f"larger than {MAX_BYTES // 2**20} MB: not a relation file") from None
    except OSError as e:
        raise _fail(str(p), f"cannot read ({e.strerror or type(e).__name__})") from None
    except UnicodeDecodeError:
        raise _fail(str(p), "not UTF-8 text: not a relation file") from None
    return parse_relation(text, str(p), catalogue)


PACKAGED = "robocup-physics.json"  # the packaged catalogue's relation at the default parameters


@cache
def packaged_relation_text() -> str:
    return resources.files("seeplan.world").joinpath("relations", PACKAGED).read_text(encoding="utf-8")


@cache
def packaged_relation(catalogue: Catalogue) -> StabilityRelation | None:
    """The shipped ``physics`` relation, when ``catalogue`` is the one it was measured for."""
    try:
        text = packaged_relation_text()
    except FileNotFoundError:  # a source tree before the relation was measured
        return None
    if load_json(text).get("catalogue", {}).get("content_hash") != catalogue.content_hash:
        return None
    return parse_relation(text, PACKAGED, catalogue, name="physics")
