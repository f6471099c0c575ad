"""Where seeplan caches what it builds once (the recognition model database,
the physics table): ``$SEEPLAN_CACHE_DIR``, else ``$XDG_CACHE_HOME/seeplan``,
else ``~/.cache/seeplan``."""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir() -> Path:
    if os.environ.get("SEEPLAN_CACHE_DIR"):
        return Path(os.environ["SEEPLAN_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "seeplan"
