"""A pluggable recognizer: any callable that names the shape of one
perceived cluster.  Wrapped in :class:`~seeplan.feasibility.oracle.Oracle`
like the built-in recognition, its queries are counted and cached the same.

    def my_net(cluster: Cluster, candidates: Sequence[str]) -> tuple[str, float]:
        ...  # cluster.points (N×3, table frame, m), .colors, .extents, ...
        return "nut_m20", 0.93

``seeplan solve --recognizer package.module:callable`` loads one.  An
exception, or an answer outside the candidates or a confidence outside
[0, 1], is a :class:`PluginError` naming the callable and the object.
"""

from __future__ import annotations

import importlib
import numbers
import os
import sys
import threading
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:  # pragma: no cover  (loading a plug-in must not load Open3D)
    from seeplan.perception.perceive import Perception
from seeplan.interrupts import Interrupted
from seeplan.world.catalogue import Catalogue
from seeplan.world.shapes import Orientation, Shape


@dataclass(frozen=True)
class Cluster:
    """What bottom-up perception saw of one object."""

    name: str
    points: np.ndarray  # N×3, table frame (support frame when uncalibrated), metres
    colors: np.ndarray  # N×3, 0–1
    extents: tuple[float, float, float]  # height and the two footprint spans, metres
    orientation: Orientation  # bottom-up's
    cell: str | None
    mask: np.ndarray | None  # pixel indices when the frame is organized, else None


class Recognizer(Protocol):
    def __call__(self, cluster: Cluster, candidates: Sequence[str]) -> tuple[str, float]: ...


class PluginError(RuntimeError):
    """A recognizer that failed or answered out of bounds (one line); ``timed_out``: it was still
    answering when the run's time ran out (a timeout of the run, not a fault of the plug-in)."""

    def __init__(self, message: str, timed_out: bool = False) -> None:
        super().__init__(message)
        self.timed_out = timed_out


class RunOut(TimeoutError):
    """The run's time ran out while the recognizer answered."""


@contextmanager
def _contained() -> Iterator[None]:
    """A plug-in's prints go to stderr, so they never corrupt ``--json`` on stdout: Python's
    ``sys.stdout`` and the process's file descriptor 1 both point at stderr while it runs (its C
    code and ``os.write(1, ...)`` included), and fd 1 is put back afterwards even if the plug-in
    closed it.  On the way out, ``sys.stdout`` is put back only if it is still the redirect: a
    plug-in abandoned by a timeout, returning long after, never puts back a stream its caller has
    since moved on from (the caller restores it itself)."""
    saved, target = sys.stdout, sys.stderr
    for stream in (saved, target):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    try:
        fd = os.dup(1)
        os.dup2(2, 1)
    except OSError:  # no fd 1 or 2 to juggle (an embedding host): Python's streams only
        fd = None
    sys.stdout = target
    try:
        yield
    finally:
        if sys.stdout is target:
            sys.stdout = saved
        if fd is not None:
            try:
                sys.stderr.flush()
            except (OSError, ValueError):
                pass
            os.dup2(fd, 1)
            os.close(fd)


def _contain(e: BaseException) -> bool:
    """Whether a plug-in's exception is its own failure (reported in one line), not the user's
    Ctrl-C (which must end the run): the seeplan process's handler raises Interrupted; where
    Python's own handler is in place, a KeyboardInterrupt may be the user's."""
    import signal

    if isinstance(e, Interrupted):
        return False
    if isinstance(e, KeyboardInterrupt):
        return signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    return True


def _line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return text[0] if text else ""


def load_recognizer(spec: str) -> Recognizer:
    """``package.module:callable`` (the callable may be an attribute path)."""
    module, sep, attr = spec.partition(":")
    if not sep or not module or not attr:
        raise PluginError(f"--recognizer {spec!r}: expected package.module:callable")
    try:
        with _contained():
            obj = importlib.import_module(module)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except BaseException as e:  # a module that fails at import (a syntax error, an exit) included
        if not _contain(e):
            raise
        raise PluginError(f"--recognizer {spec}: cannot load it ({type(e).__name__}: {_line(e)})") from None
    if not callable(obj):
        raise PluginError(f"--recognizer {spec}: not callable")
    return obj


def cluster_of(p: Perception, obj: str) -> Cluster:
    b = p.object(obj)
    return Cluster(obj, p.support.points[b.indices].copy(), p.cloud.rgb[b.indices].copy(),
                   (b.height, b.extents[0], b.extents[1]), b.orientation, b.cell,
                   b.indices.copy() if p.cloud.organized else None)


class PluginSource:
    """The shape source of a recognizer callable over one perceived scene."""

    def __init__(self, perception: Perception, recognizer: Recognizer, catalogue: Catalogue,
                 name: str | None = None, on_result=None, timeout: float | None = None,
                 per_answer: float | None = None) -> None:
        self.perception, self.recognizer, self.on_result = perception, recognizer, on_result
        self.end = None if timeout is None else time.monotonic() + timeout  # the run's, which binds the plug-in
        self.per_answer = per_answer  # each answer's own limit (--recognizer-timeout)
        self.catalogue = catalogue
        self.name = name or getattr(recognizer, "__qualname__", None) or repr(recognizer)
        self.candidates = catalogue.names
        self.results: dict = {}  # object -> Recognition (no refined orientation)

    def _call(self, obj: str) -> tuple[str, float]:
        """The recognizer's answer; within the run's time when it has one (a
        plug-in that never returns is left behind in a daemon thread)."""
        cluster, candidates = cluster_of(self.perception, obj), list(self.candidates)
        if self.end is None and self.per_answer is None:
            with _contained():
                return self.recognizer(cluster, candidates)
        left = float("inf") if self.end is None else self.end - time.monotonic()
        own = self.per_answer is not None and self.per_answer <= left
        wait: float = self.per_answer if own and self.per_answer is not None else left
        box: dict = {}

        def work() -> None:
            try:
                with _contained():
                    box["answer"] = self.recognizer(cluster, candidates)
            except BaseException as e:  # handed to the caller
                box["error"] = e

        before = sys.stdout
        thread = threading.Thread(target=work, daemon=True)
        thread.start()
        thread.join(max(0.0, wait))
        if thread.is_alive():
            if sys.stdout is not before:  # the abandoned plug-in's redirect: undo it here, now
                sys.stdout = before
            if own:
                raise TimeoutError(f"no answer within --recognizer-timeout {self.per_answer:g} s")
            raise RunOut("no answer within the run's --timeout")
        if "error" in box:
            raise box["error"]
        return box["answer"]

    def recognise(self, obj: str) -> Shape:
        start = time.perf_counter()
        try:
            answer = self._call(obj)
        except BaseException as e:  # a plug-in's failure (an exit included) is reported, never a traceback
            if not _contain(e):
                raise
            raise PluginError(f"recognizer {self.name} on {obj}: {type(e).__name__}: {_line(e)}",
                              timed_out=isinstance(e, RunOut)) from None
        if not isinstance(answer, tuple | list) or len(answer) != 2 or not isinstance(answer[0], str) \
                or isinstance(answer[1], bool) or not isinstance(answer[1], numbers.Real):
            raise PluginError(f"recognizer {self.name} on {obj}: answered a {type(answer).__name__}, not "
                              "(shape name, confidence)")
        shape, confidence = answer[0], float(answer[1])
        if shape not in self.candidates:
            raise PluginError(f"recognizer {self.name} on {obj}: {shape!r} is not one of the candidates")
        if not 0.0 <= confidence <= 1.0:  # NaN included
            raise PluginError(f"recognizer {self.name} on {obj}: confidence {confidence} is not in [0, 1]")
        from seeplan.perception.recognize import Recognition  # lazy: Open3D

        rec = Recognition(shape, confidence, None, None, None, time_s=time.perf_counter() - start,
                          note=f"by {self.name}")
        self.results[obj] = rec
        if self.on_result is not None:
            self.on_result(obj, rec)
        return self.catalogue.shape(shape)
