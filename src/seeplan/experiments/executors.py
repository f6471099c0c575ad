"""Where runs execute: a local process pool, or a Dask distributed cluster.

Both yield results as runs finish; the caller writes them to the one
runs.jsonl.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed


PR_SET_PDEATHSIG = 1


def die_with_parent() -> None:
    """Worker initializer: on Linux, the kernel kills this worker when its
    parent dies (even by kill -9), so no worker outlives the experiment."""
    import ctypes
    import signal
    import sys

    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        except OSError:  # pragma: no cover
            pass
    if os.getppid() == 1:  # the parent died before the call took effect
        os._exit(1)


class LocalPool:
    """A process pool of ``workers`` processes (spawned: clingo and Open3D
    are not fork-safe)."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or os.cpu_count() or 1
        self.name = f"local process pool ({self.workers} workers)"

    def run(self, fn: Callable, jobs: Sequence[tuple]) -> Iterator[dict]:
        if self.workers == 1:
            for job in jobs:
                yield fn(*job)
            return
        with ProcessPoolExecutor(self.workers, mp_context=mp.get_context("spawn"),
                                 initializer=die_with_parent) as pool:
            futures = [pool.submit(fn, *job) for job in jobs]
            try:
                for f in as_completed(futures):
                    yield f.result()
            finally:
                for f in futures:
                    f.cancel()


class DaskCluster:
    """An existing scheduler (``tcp://host:port``) or a LocalCluster (``local``)."""

    def __init__(self, address: str, workers: int | None = None) -> None:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover
            raise RuntimeError("--scheduler needs dask.distributed: pip install 'seeplan[cluster]'") from None
        self._cluster = None
        if address == "local":
            self._cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                                         processes=True, dashboard_address=None)
            self.client = Client(self._cluster)
        else:
            self.client = Client(address, timeout="10s")
        self.name = f"dask ({address})"

    def run(self, fn: Callable, jobs: Sequence[tuple]) -> Iterator[dict]:
        from dask.distributed import as_completed as dask_completed

        futures = [self.client.submit(fn, *job, pure=False) for job in jobs]
        try:
            for f in dask_completed(futures):
                yield f.result()
        finally:
            self.client.cancel(futures)

    def close(self) -> None:
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()
