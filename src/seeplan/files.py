"""Writing results so that nothing is half-written: a file goes to a
temporary name in the same folder and is renamed at the end; an output
folder is checked before the work that fills it."""

from __future__ import annotations

import errno
import json
import os
import shutil
import stat
import tempfile
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO


class OutputError(ValueError):
    """An output path that cannot be written (one line)."""


def check_output_dir(path: Path, what: str = "--out") -> None:
    """Fail now, before any work, unless ``path`` is (or can be made) a writable folder.  Nothing
    is created: the folder is made when the first result is written, so a run that fails before
    it leaves no empty folder behind."""
    if path.exists() and not path.is_dir():
        raise OutputError(f"{what} {path}: is a file, not a folder")
    base = path
    while not base.exists():  # the nearest folder that exists: the new ones would be made in it
        if base.parent == base:
            break
        base = base.parent
    if not base.is_dir():
        raise OutputError(f"{what} {path}: {base} is a file, not a folder")
    try:
        probe = tempfile.NamedTemporaryFile(dir=base, prefix=".seeplan-probe-", delete=True)
        probe.close()
    except OSError as e:
        raise OutputError(f"{what} {path}: cannot write here ({e.strerror or e})") from None


def check_output_file(path: Path, what: str, suffixes: tuple[str, ...] = ()) -> None:
    """Fail now unless ``path`` can be written as a file (of one of ``suffixes``)."""
    if path.is_dir():
        raise OutputError(f"{what} {path}: is a folder, not a file")
    if suffixes and path.suffix.lower() not in suffixes:
        raise OutputError(f"{what} {path}: expected a file ending in {' or '.join(suffixes)}")
    check_output_dir(path.parent if str(path.parent) else Path("."), what)


def write_atomic(path: Path, write: Callable[[BinaryIO], object]) -> None:
    """Call ``write(file)`` on a temporary file beside ``path``, then rename it
    to ``path``: a reader never sees half a file, and a failure leaves none."""
    path.parent.mkdir(parents=True, exist_ok=True)
    # created with mode 0666 as a plain open() makes a file: the process's umask applies, unread and unchanged
    tmp = _fresh(path.parent, f".{path.name}.", ".tmp",
                 lambda p: os.close(os.open(p, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)))
    try:
        with open(tmp, "wb") as f:
            write(f)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _fresh(parent: Path, prefix: str, suffix: str, make: Callable[[Path], object]) -> Path:
    """A new name in ``parent``, made by ``make`` (which fails if it exists)."""
    while True:
        candidate = parent / f"{prefix}{uuid.uuid4().hex[:12]}{suffix}"
        try:
            make(candidate)
        except FileExistsError:
            continue
        return candidate


def save_figure(fig: Any, path: Path) -> None:
    """A matplotlib figure as a PNG at ``path``, written in one rename (its folder made)."""
    write_atomic(Path(path), lambda f: fig.savefig(f, format="png", metadata={"Software": None}))


def save_image(image: Any, path: Path, **options: Any) -> None:
    """A PIL image as a PNG at ``path``, written in one rename (its folder made)."""
    write_atomic(Path(path), lambda f: image.save(f, format="PNG", **options))


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` in one rename."""
    write_atomic(path, lambda f: f.write(text.encode("utf-8")))


def staged_dir(out: Path) -> Path:
    """A fresh temporary folder beside ``out`` to write into first."""
    out.parent.mkdir(parents=True, exist_ok=True)
    return _fresh(out.parent, f".{out.name}.tmp-", "", lambda p: os.mkdir(p, 0o777))  # as mkdir makes it


def commit_dir(staged: Path, out: Path) -> None:
    """Move the staged folder's files into ``out``, each by one rename; a new
    ``out`` is the staged folder renamed."""
    if not out.exists():
        os.replace(staged, out)
        return
    for f in staged.iterdir():
        os.replace(f, out / f.name)
    shutil.rmtree(staged, ignore_errors=True)


class TooLarge(ValueError):
    """An input file larger than any the tool expects (``str()`` is one line)."""


def read_bounded(path: Path, limit: int) -> bytes:
    """The file's bytes, reading no more than ``limit`` (a device like /dev/zero included);
    TooLarge beyond it, OSError when it cannot be read (a FIFO or socket included: opening one
    would wait for a writer)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        mode = 0  # open() below says why
    if stat.S_ISFIFO(mode) or stat.S_ISSOCK(mode):
        raise OSError(errno.EINVAL, "a pipe or socket, not a file", str(path))
    with open(path, "rb") as f:
        data = f.read(limit + 1)
    if len(data) > limit:
        raise TooLarge(f"{path}: larger than {limit // 2**20} MB: not a file this tool reads")
    return data


def read_text_file(path: Path, limit: int, what: str) -> str:
    """A text file of at most ``limit`` bytes (UTF-8, a byte-order mark allowed), or ValueError with
    the one line that says why not (``what``: the kind of file, as the line names it)."""
    try:
        if path.is_file() and path.stat().st_size > limit:
            raise TooLarge
        return read_bounded(path, limit).decode("utf-8-sig")
    except TooLarge:
        raise ValueError(f"larger than {limit // 2**20} MB: not {what}") from None
    except OSError as e:
        raise ValueError(f"cannot read ({e.strerror or type(e).__name__})") from None
    except UnicodeDecodeError:
        raise ValueError(f"not UTF-8 text: not {what}") from None


class NestedTooDeep(ValueError):
    """A JSON or YAML document nested deeper than any file format of the tool."""


def load_json(data: str | bytes) -> Any:
    """``json.loads``, with a document nested too deeply for the parser (``[[[…]]]``) a ValueError
    like any other malformed one, never a RecursionError."""
    try:
        return json.loads(data)
    except RecursionError:
        raise NestedTooDeep("nested too deeply: not a file this tool writes") from None
