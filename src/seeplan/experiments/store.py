"""runs.jsonl: one JSON line per finished run, appended atomically.

A line is written in one ``write`` of the whole line with its newline, then
flushed and fsynced, so a run killed halfway loses only itself.  On opening,
a truncated last line (no newline) is cut off, and unreadable lines are
ignored, so those runs are simply run again.
"""

from __future__ import annotations

import fcntl
import json
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from seeplan.files import OutputError, check_output_dir, write_text_atomic


def record_key(rec: dict) -> tuple[str, str, int, int] | None:
    try:
        return (str(rec["instance"]), str(rec["strategy"]), int(rec["target"]), int(rec["seed"]))
    except (KeyError, TypeError, ValueError):
        return None


class RunStore:
    """The records of one runs.jsonl, by key (``key(record)``; None: not a record)."""

    def __init__(self, path: Path, key=record_key) -> None:
        self.path = path
        self.key = key
        self.records: dict[tuple, dict] = {}
        self._load()

    def _load(self) -> None:
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            keep = data.rfind(b"\n") + 1  # cut the truncated last line
            with open(self.path, "r+b") as f:
                f.truncate(keep)
            data = data[:keep]
        for line in data.decode("utf-8", "replace").splitlines():
            try:
                rec = json.loads(line)
            except ValueError:
                continue
            key = self.key(rec) if isinstance(rec, dict) else None
            if key is not None:
                self.records[key] = rec

    def __contains__(self, key: tuple) -> bool:
        return key in self.records

    def append(self, rec: dict) -> None:
        line = (json.dumps(rec, sort_keys=True) + "\n").encode("utf-8")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, line)
            os.fsync(fd)
        finally:
            os.close(fd)
        key = self.key(rec)
        if key is not None:
            self.records[key] = rec


    def run_missing(self, executor, fn, jobs: list[tuple], keys: list[tuple], extra: tuple = (),
                    on_result=None) -> list[dict]:
        """Run ``fn(*job, *extra)`` on ``executor`` for every job whose key is not
        stored yet, appending each record as it finishes (``on_result(rec, done,
        total)``); the stored records of ``keys``, in the order stored."""
        todo = [(*job, *extra) for job, key in zip(jobs, keys, strict=True) if key not in self]
        done = len(jobs) - len(todo)
        for rec in executor.run(fn, todo):
            self.append(rec)
            done += 1
            if on_result:
                on_result(rec, done, len(jobs))
        wanted = set(keys)
        return [rec for key, rec in self.records.items() if key in wanted]


def claim_folder(out: Path, settings: dict, compared: tuple[str, ...], error: type[Exception],
                 legacy: dict | None = None) -> None:
    """Make ``out`` a results folder for ``settings`` (written to settings.json);
    raise ``error`` (one line) when it is not a folder, or holds results made
    with other values of the ``compared`` settings (``legacy``: the value a setting had in
    folders written before it was one)."""
    try:
        check_output_dir(out)
    except OutputError as e:
        raise error(str(e)) from None
    path = out / "settings.json"
    if path.exists():
        try:
            theirs = json.loads(path.read_text())
        except ValueError:
            theirs = None
        if not isinstance(theirs, dict):
            raise error(f"{out}: {path} is not a settings file; use another --out")
        theirs = {**(legacy or {}), **theirs}
        differ = [k for k in compared if theirs.get(k) != settings[k]]
        if differ:
            k = differ[0]
            raise error(f"{out}: holds results made with {k} {json.dumps(theirs.get(k))}, not "
                        f"{json.dumps(settings[k])}" + (f" (and {len(differ) - 1} more)" if len(differ) > 1 else "")
                        + "; use another --out")
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, json.dumps(settings, indent=2))


@contextmanager
def folder_lock(out: Path, error: type[Exception]) -> Iterator[None]:
    """Hold ``out/.lock`` for the whole run: a second run into the same folder
    stops at once with ``error`` (one line) instead of running everything twice."""
    out.mkdir(parents=True, exist_ok=True)
    fd = os.open(out / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise error(f"{out}: another run is writing into this folder now; wait for it or use another --out") from None
        yield
    finally:
        os.close(fd)  # closing releases the lock
