"""Where runs execute: a local process pool, or a Dask distributed cluster.

Both yield results as runs finish; the caller writes them to the one
runs.jsonl.
"""

from __future__ import annotations

import gc
import os
from collections.abc import Callable, Iterator, Sequence

from seeplan.pool import run_all, workers_or_cores

__all__ = ["DaskCluster", "LocalPool"]


class LocalPool:
    """A process pool of ``workers`` processes (:mod:`seeplan.pool`)."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers_or_cores(workers)
        self.name = f"local process pool ({self.workers} workers)"
        self.in_process = self.workers == 1  # jobs run here: they may share what this process owns

    def run(self, fn: Callable, jobs: Sequence[tuple]) -> Iterator[dict]:
        return run_all(fn, jobs, self.workers)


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
            try:
                self.client = Client(address, timeout="10s")
            except Exception:
                # A Client that failed to start is left half-built; collected later, its __del__
                # stops its loop runner from inside whichever Client starts next on this thread,
                # and both wait on one lock (seen in CI: two bad --scheduler values in a row).
                # Collect it now, while no other Client is starting.
                gc.collect()
                raise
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
