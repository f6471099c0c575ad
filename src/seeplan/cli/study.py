"""The one runner of a study command (``experiment``, ``scale``, ``run --episodes``):
``--out`` checked before anything starts, then the executor (a bad scheduler
leaves no empty ``--out`` behind), a progress bar, the executor closed
whatever happens, and the files it wrote listed."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import typer
from rich.console import Console

from seeplan.cli.common import _executor, _fail, _output_dir
from seeplan.cli.guard import emit_json

Tick = Callable[[str, int, int], None]  # (what was just done, done, total)


def supervised(title: str, out: Path, scheduler: str | None, workers: int | None,
              work: Callable[[Any, Tick], list | None], errors: tuple[type[Exception], ...] = ()) -> list | None:
    """``work(executor, tick)`` under a progress bar; its records.  Exit 2 with one line for a bad
    ``--out`` (before the executor starts), a scheduler that cannot be reached, or one of ``errors``."""
    from rich.progress import (  # lazy: a command loads its machinery only when it runs
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    made = not out.exists()
    _output_dir(out, "--out")  # before any work, and before a cluster starts that a bad --out would strand
    try:
        executor = _executor(scheduler, workers)
    except BaseException:
        if made and out.is_dir() and not any(out.iterdir()):
            out.rmdir()  # a bad scheduler leaves no empty --out behind
        raise
    bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                   console=Console(stderr=True))
    job = bar.add_task("starting", total=None)

    def tick(what: str, done: int, total: int) -> None:
        if not bar.live.is_started:  # the first result: the folder is claimed, so say where the study runs
            typer.echo(f"{title} into {out} on {executor.name}", err=True)
            bar.start()
        bar.update(job, completed=done, total=total, description=what)

    try:
        return work(executor, tick)
    except errors as e:
        if bar.live.is_started:
            bar.stop()
        _fail(str(e))
    finally:
        if bar.live.is_started:
            bar.stop()
        close = getattr(executor, "close", None)
        if close is not None:
            close()


def list_files(out: Path, names: tuple[str, ...], records: list | None, as_json: bool) -> None:
    """The study's files, one per line, or one JSON object (``out``, ``runs``, ``files``)."""
    files = [str(out / f) for f in names]
    if as_json:
        emit_json(json.dumps({"out": str(out), "runs": len(records) if records is not None else None,
                               "files": files}))
        return
    for f in files:
        typer.echo(f)
