"""Leave no planner behind: every process of one peer run carries a marker
in its environment (the planners inherit it, whatever session
unified-planning starts them in), so they can all be found and killed --
on a timeout by the caller, and by this watchdog when the caller itself
dies (even by SIGKILL).

    python -m seeplan.planning.peerwatch PARENT_PID MARKER [SCRATCH]

SCRATCH, the run's scratch folder, is removed when the caller dies.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from pathlib import Path

ENV = "SEEPLAN_PEER_RUN"


def marked(marker: str) -> list[int]:
    """The processes whose environment holds ``SEEPLAN_PEER_RUN=marker`` (Linux /proc)."""
    needle = f"{ENV}={marker}".encode()
    out = []
    for env in Path("/proc").glob("[0-9]*/environ"):
        try:
            if needle in env.read_bytes().split(b"\0"):
                out.append(int(env.parent.name))
        except (OSError, ValueError):
            continue
    return out


def kill_marked(marker: str, spare: tuple[int, ...] = ()) -> None:
    """SIGKILL every process of the marker but this one and ``spare``."""
    me = os.getpid()
    for pid in marked(marker):
        if pid != me and pid not in spare:
            try:
                os.kill(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass


def main(parent: int, marker: str, scratch: str | None = None) -> None:
    while True:
        try:
            os.kill(parent, 0)
        except ProcessLookupError:
            break
        if os.getppid() != parent:
            break
        time.sleep(0.5)
    kill_marked(marker)
    if scratch:
        import shutil

        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":  # pragma: no cover
    main(int(sys.argv[1]), sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
