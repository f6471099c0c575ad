"""Process pools that leave nothing behind: spawned workers (clingo, Open3D
and MuJoCo are not fork-safe) that the kernel kills when their parent dies,
and pending work cancelled when the caller stops early (an error, Ctrl-C).
The experiment executors, the physics table and anything else that fans
work out use these."""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

PR_SET_PDEATHSIG = 1


def die_with_parent() -> None:
    """Worker initializer: on Linux, the kernel kills this worker when its
    parent dies (even by kill -9), so no worker outlives the caller.  A Ctrl-C
    to the process group is the parent's: the worker ignores it, and the parent
    ends its workers (:func:`run_all`) and says the one line."""
    import ctypes
    import signal
    import sys

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        except OSError:  # pragma: no cover
            pass
    if os.getppid() == 1:  # the parent died before the call took effect
        os._exit(1)


def workers_or_cores(workers: int | None) -> int:
    return workers or os.cpu_count() or 1


def _pool(workers: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=die_with_parent)


def run_all(fn: Callable[..., Any], jobs: Sequence[tuple], workers: int | None = None,
            ordered: bool = False) -> Iterator[Any]:
    """``fn(*job)`` for every job, yielded as each finishes (``ordered``: in
    the jobs' order); in this process when there is one worker."""
    n = workers_or_cores(workers)
    if n == 1:
        yield from (fn(*job) for job in jobs)
        return
    pool = _pool(n)
    futures = [pool.submit(fn, *job) for job in jobs]
    try:
        for f in futures if ordered else as_completed(futures):
            yield f.result()
    except GeneratorExit:  # the caller stopped early: the jobs not started are dropped, the running ones end
        for f in futures:
            f.cancel()
        pool.shutdown(wait=True)
        raise
    except BaseException:  # Ctrl-C or a failure: the workers end now, not after their running jobs
        # the executor has no public way to end running workers: its process table, read defensively
        for proc in list((getattr(pool, "_processes", None) or {}).values()):
            proc.kill()
        pool.shutdown(wait=False, cancel_futures=False)
        raise
    pool.shutdown(wait=True)
