"""Where seeplan caches what it builds once (the recognition model database,
the physics table, catalogue meshes): ``$SEEPLAN_CACHE_DIR``, else
``$XDG_CACHE_HOME/seeplan``, else ``~/.cache/seeplan``.

One content-hash cache for all of them: a file's name carries the hash of
everything its content depends on (:func:`cached_path`), so a stale file is
never read; :func:`fetch` loads it, or builds and stores it.  A cache folder
that cannot be written costs a rebuild, never a result:
:func:`writable_cache_dir` says so in one line for the commands whose one job
is to fill it.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")


class CacheUnwritable(OSError):
    """The cache folder cannot be written; ``str()`` is one line with what to do."""


def cache_dir() -> Path:
    if os.environ.get("SEEPLAN_CACHE_DIR"):
        return Path(os.environ["SEEPLAN_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "seeplan"


def content_key(**parts: Any) -> str:
    """A short hash of ``parts`` (JSON, sorted keys): what a cached file's content depends on."""
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()[:16]


def cached_path(kind: str, suffix: str, **parts: Any) -> Path:
    """The cache file of ``kind`` for the content ``parts`` determine."""
    return cache_dir() / f"{kind}-{content_key(**parts)}{suffix}"


def writable_cache_dir() -> Path:
    """The cache folder, made if needed; CacheUnwritable (one line) when it cannot be written."""
    d = cache_dir()
    try:
        d.mkdir(parents=True, exist_ok=True)
        tempfile.NamedTemporaryFile(dir=d, prefix=".seeplan-probe-").close()
    except OSError as e:
        raise CacheUnwritable(f"the cache folder {d} is not writable ({e.strerror or type(e).__name__}): "
                              "set SEEPLAN_CACHE_DIR to a writable folder") from None
    return d


def fetch(path: Path, load: Callable[[Path], T | None], build: Callable[[], T],
          store: Callable[[T, Path], None]) -> tuple[T, bool, bool]:
    """The cached value at ``path`` (``load`` returns None for a missing or stale file), else
    ``build()`` stored there; (value, it came from the cache, it is in the cache now)."""
    found = load(path)
    if found is not None:
        return found, True, True
    value = build()
    try:
        store(value, path)
    except OSError:  # an unwritable cache folder: the value is still good for this run
        return value, False, False
    return value, False, True
