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

A pair stands when at least ``min_share`` of its trials stood.

A measured relation may also say what each stack **carries**
(:mod:`seeplan.physics.towers`): ``"loads": {"parameters": {"trials": 10,
"min_share": 0.95, "max_load": 4, ...}, "stacks": [{"lower": X,
"lower_orientation": ..., "support": Y or null (the table),
"support_orientation": ... or null, "trials": 10, "stood": [10, 10, 7],
"carries": 2}, ...]}``: X lying as it lies on Y carries at most ``carries``
objects above it (a capacity of ``max_load`` carries any load).  A relation
without loads (the rule, or an older file) carries any load.  A file is
refused (:class:`RelationError`, one line) when it is not whole JSON, was
made for another catalogue, states trial counts other than its parameters',
a verdict its counts contradict, or leaves a pair of the catalogue out.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from seeplan.files import load_json, read_text_file
from seeplan.world.catalogue import Catalogue
from seeplan.world.shapes import Orientation

FORMAT = 1
MAX_BYTES = 64 * 1024 * 1024  # a relation of 100 shapes is about 10 MB
Pair = tuple[str, str, str, str]  # upper, its orientation, lower, its orientation
Stack = tuple[str, str, str | None, str | None]  # an object, its orientation; its support (None: the table), its
ORIENTS = tuple(r.value for r in Orientation)
MAX_LOAD = 4  # the largest load measured: a capacity of MAX_LOAD carries any


class RelationError(ValueError):
    """A relation file that cannot be used; ``str()`` is one line naming the file."""


class Labelled:
    """A relation as a value: the rule (no ``table``), or a measured table, equal to another of its
    kind with the same content; named in results by its name (and a table by its content hash)."""

    name: str
    content_hash: str
    table: Any

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and getattr(other, "content_hash", None) == self.content_hash

    def __hash__(self) -> int:
        return hash(self.content_hash)

    @property
    def is_rule(self) -> bool:
        return self.table is None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name}
        return out if self.is_rule else {**out, "hash": self.content_hash}

    def label(self) -> str:
        return self.name if self.is_rule else f"{self.name} {self.content_hash}"


@dataclass(frozen=True, eq=False)
class StabilityRelation(Labelled):
    """``rule`` (the paper's formula) or a measured table (``standing`` pairs)."""

    name: str  # rule | physics | the file's name
    table: Mapping[Pair, tuple[int, int]] | None = field(default=None, repr=False)  # pair -> (stood, trials)
    min_share: float = 0.95
    catalogue_hash: str | None = None
    parameters: Mapping[str, Any] = field(default_factory=dict, repr=False)
    content_hash: str = "rule"
    capacity: Mapping[Stack, int] | None = field(default=None, repr=False)  # None: carries any load
    falls: frozenset[Pair] = frozenset()  # pairs a robot placed and saw fall (:meth:`fallen`): they never stand
    gave_way: Mapping[Stack, int] = field(default_factory=dict, repr=False)  # stacks seen to give way: the most they bear

    def measured(self, upper: str, r_u: Orientation, lower: str, r_l: Orientation) -> tuple[int, int]:
        """(stood, trials) of the pair; KeyError names a pair the table lacks."""
        assert self.table is not None, "the rule measures nothing"
        key = (upper, r_u.value, lower, r_l.value)
        if key not in self.table:
            raise KeyError(f"the stability relation {self.name} has no pair {key}")
        return self.table[key]

    def stands(self, upper: str, r_u: Orientation, lower: str, r_l: Orientation) -> bool:
        if (upper, r_u.value, lower, r_l.value) in self.falls:
            return False
        stood, trials = self.measured(upper, r_u, lower, r_l)
        return stood >= needed(trials, self.min_share)

    @property
    def has_loads(self) -> bool:
        """Whether it judges whole towers (what each stack carries), not pairs only."""
        return self.capacity is not None

    def bears(self, obj: str, r: Orientation, support: str | None, r_s: Orientation | None) -> int | None:
        """How many objects ``obj`` lying ``r`` on ``support`` lying ``r_s``
        (None: the table) bears: None for any load (no loads measured, or a
        capacity of MAX_LOAD).  A stack the pair relation does not let stand
        (one a task may start from) bears nothing; KeyError names a shape the
        relation does not know."""
        if self.capacity is None:
            return None
        key = (obj, r.value, support, r_s.value if r_s is not None else None)
        if key in self.falls:
            return 0
        if key in self.gave_way:
            return min(self.gave_way[key], self.capacity.get(key, MAX_LOAD))
        if key not in self.capacity:
            if support is not None and r_s is not None and not self.stands(obj, r, support, r_s):
                return 0
            raise KeyError(f"the stability relation {self.name} has no load for {key}")
        cap = self.capacity[key]
        return None if cap >= MAX_LOAD else cap

    def carries(self, obj: str, r: Orientation, support: str | None, r_s: Orientation | None, load: int) -> bool:
        """Whether ``obj`` lying ``r`` on ``support`` (None: the table) stands with ``load`` objects above it."""
        cap = self.bears(obj, r, support, r_s)
        return cap is None or load <= cap

    def fallen(self, obj: str, r: Orientation, support: str | None, r_s: Orientation | None,
               load: int) -> StabilityRelation:
        """This relation, and ``obj`` lying ``r`` on ``support`` lying ``r_s`` (None: the table) seen
        to give way where a robot placed it, with ``load`` objects above it: a pair (load 0) no
        longer stands; a stack that judges loads bears fewer than ``load`` from now on.  The rule's
        pairs stand by their dimensions and it judges no loads: it learns nothing.  The hash says
        what was learned, so no cache mistakes the relation for the one measured."""
        if self.is_rule:
            return self
        key: Stack = (obj, r.value, support, r_s.value if r_s is not None else None)
        falls, gave_way = self.falls, dict(self.gave_way)
        if load == 0 and support is not None and r_s is not None:
            falls = falls | {(obj, r.value, support, r_s.value)}
        elif load > 0 and self.has_loads:
            gave_way[key] = min(gave_way.get(key, MAX_LOAD), load - 1)
        if falls == self.falls and gave_way == dict(self.gave_way):
            return self
        learned = [self.content_hash, sorted(falls), sorted(([str(a) for a in k], v) for k, v in gave_way.items())]
        h = hashlib.sha256(json.dumps(learned).encode()).hexdigest()[:16]
        return replace(self, falls=falls, gave_way=gave_way, content_hash=h)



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
    capacity = _loads(data["loads"], catalogue, source) if "loads" in data else None
    if capacity is not None:
        need: list[Stack] = [(x, rx, None, None) for x in catalogue.names for rx in ORIENTS]
        need += [(u, ru, lo, rl) for (u, ru, lo, rl), (stood, n) in table.items() if stood >= needed(n, share)]
        lacking = [k for k in need if k not in capacity]
        if lacking:
            raise _fail(source, f"loads: {len(lacking)} stacks missing, the first {lacking[0]}")
    hashed: list[Any] = [sorted(table.items()), trials, share]
    if capacity is not None:
        hashed.append(sorted(([str(a) for a in k], v) for k, v in capacity.items()))
    h = hashlib.sha256(json.dumps(hashed, sort_keys=True, default=str).encode()).hexdigest()[:16]
    return StabilityRelation(name or Path(source).name, table, share, their_hash, dict(params), h, capacity)


def _loads(loads: Any, catalogue: Catalogue, source: str) -> dict[Stack, int]:
    """The ``loads`` section: every stack's capacity, consistent with its counts."""
    try:
        params, rows = loads["parameters"], loads["stacks"]
        trials, share, top = int(params["trials"]), float(params["min_share"]), int(params["max_load"])
    except (KeyError, TypeError, ValueError):
        raise _fail(source, "loads: needs parameters.trials, parameters.min_share, parameters.max_load and "
                            "stacks") from None
    if top != MAX_LOAD or trials < 1 or not 0 < share <= 1 or not isinstance(rows, list):
        raise _fail(source, f"loads: max_load must be {MAX_LOAD}, trials >= 1, min_share in (0, 1], stacks a list")
    names, out = set(catalogue.names), {}
    for i, row in enumerate(rows):
        try:
            key = (str(row["lower"]), Orientation(row["lower_orientation"]).value,
                   None if row["support"] is None else str(row["support"]),
                   None if row["support_orientation"] is None else Orientation(row["support_orientation"]).value)
            n, stood, carries = int(row["trials"]), [int(s) for s in row["stood"]], int(row["carries"])
        except (KeyError, TypeError, ValueError):
            raise _fail(source, f"loads.stacks.{i}: needs lower, support, their orientations, trials, stood, "
                                "carries") from None
        if key[0] not in names or (key[2] is not None and key[2] not in names) or (key[2] is None) != (key[3] is None):
            raise _fail(source, f"loads.stacks.{i}: not a stack of this catalogue")
        ok = [s >= needed(n, share) for s in stood]
        if n != trials or any(not 0 <= s <= n for s in stood) or len(stood) > top:
            raise _fail(source, f"loads.stacks.{i}: stood {stood} of {n} trials (the parameters say {trials})")
        if carries != (ok.index(False) if False in ok else len(ok)) or (carries < top and False not in ok):
            raise _fail(source, f"loads.stacks.{i}: carries {carries}, but its trials stood {stood} of {n}")
        if key in out:
            raise _fail(source, f"loads.stacks.{i}: {key} twice")
        out[key] = carries
    return out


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
        text = read_text_file(p, MAX_BYTES, "a relation file")
    except ValueError as e:
        raise _fail(str(p), str(e)) from None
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
