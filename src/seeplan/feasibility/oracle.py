"""The perception oracle: ``shape(obj) -> Shape``, counted, cached and timed.

A :class:`ShapeSource` computes one object's shape (ground truth, or top-down
recognition from a point cloud in a later layer).  :class:`Oracle` wraps any
source: each object's shape is computed at most once, and the number of
distinct objects computed is the number of perception queries.  A lock
keeps the counts exact should a query ever come from a second thread.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Mapping
from typing import Protocol, runtime_checkable

from seeplan.world.shapes import Shape


@runtime_checkable
class ShapeSource(Protocol):
    """Anything that can compute one object's shape."""

    def recognise(self, obj: str) -> Shape: ...


class GroundTruth:
    """The instance's true shapes; ``latency`` seconds of sleep per query stand
    in for the cost of recognition."""

    def __init__(self, shapes: Mapping[str, Shape], latency: float = 0.0) -> None:
        if latency < 0:
            raise ValueError("query latency must be >= 0")
        self.shapes = dict(shapes)
        self.latency = latency

    def recognise(self, obj: str) -> Shape:
        if self.latency:
            time.sleep(self.latency)
        return self.shapes[obj]


class Oracle:
    """Counts, caches and times the perception queries made of a source."""

    def __init__(self, source: ShapeSource, given: Mapping[str, Shape] | None = None) -> None:
        """``given``: shapes known before this run (asked at an earlier look), not counted."""
        self.source = source
        self._cache: dict[str, Shape] = dict(given or {})
        self._given = len(self._cache)
        self.query_times: dict[str, float] = {}
        self.order: list[str] = []
        self._lock = threading.Lock()

    def shape(self, obj: str) -> Shape:
        """The shape of ``obj``; the first request runs a perception query."""
        if obj in self._cache:
            return self._cache[obj]
        with self._lock:
            if obj not in self._cache:
                start = time.perf_counter()
                self._cache[obj] = self.source.recognise(obj)
                self.query_times[obj] = time.perf_counter() - start
                self.order.append(obj)
        return self._cache[obj]

    def knows(self, obj: str) -> bool:
        return obj in self._cache

    @property
    def known(self) -> tuple[str, ...]:
        return tuple(self.order)

    @property
    def queries(self) -> int:
        return len(self._cache) - self._given

    @property
    def shapes(self) -> dict[str, Shape]:
        """Every shape known now, given or asked."""
        return dict(self._cache)

    @property
    def perception_time(self) -> float:
        return sum(self.query_times.values())
