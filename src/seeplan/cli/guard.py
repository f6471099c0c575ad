"""Limits that bind whatever the process is doing.

Python runs signal handlers and checks deadlines only between bytecodes, and
clingo's grounding is one long C call.  So:

* Ctrl-C: the main thread stops at its next chance with one line and exit
  130 (``finally`` blocks run, so workers and scratch folders are cleaned
  up); if it is inside C code, a watcher thread (woken through the signal
  wakeup fd, which the C-level handler writes at once) ends the process
  within :data:`INTERRUPT_GRACE_S`.
* ``--timeout T``: a timer ends the process :data:`TIMEOUT_GRACE_S` after
  ``T`` with one line (and, under ``--json``, one JSON object with status
  ``timeout``) and exit 1, when the command's own deadline could not act.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
import time

EXIT_INTERRUPTED = 130
INTERRUPT_GRACE_S = 1.5
TIMEOUT_GRACE_S = 3.0
_said = threading.Event()  # the one last line was written
_process = threading.Event()  # set by install_interrupt: this is the seeplan process, not a caller's


def _last_line(line: str) -> None:
    if not _said.is_set():
        _said.set()
        sys.stderr.write(line + "\n")
        sys.stderr.flush()


def _on_sigint(signum, frame) -> None:
    _last_line("seeplan: interrupted")
    raise SystemExit(EXIT_INTERRUPTED)


def _watch(fd: int) -> None:
    while True:
        try:
            data = os.read(fd, 64)
        except OSError:  # pragma: no cover
            return
        if signal.SIGINT in data:
            time.sleep(INTERRUPT_GRACE_S)
            _last_line("seeplan: interrupted")
            os._exit(EXIT_INTERRUPTED)


def install_interrupt() -> None:
    """Ctrl-C ends any command within the grace, with exit 130 and one line
    (call from the main thread, once, before the command runs)."""
    _process.set()
    r, w = os.pipe()
    os.set_blocking(w, False)
    signal.set_wakeup_fd(w)
    signal.signal(signal.SIGINT, _on_sigint)
    threading.Thread(target=_watch, args=(r,), name="seeplan-interrupt", daemon=True).start()


def hard_timeout(timeout: float | None, what: str, as_json: bool = False) -> None:
    """End the process if ``what`` still runs ``TIMEOUT_GRACE_S`` after ``timeout`` seconds.
    Only in the seeplan process itself (after :func:`install_interrupt`): a command
    invoked in a caller's process (a test's CliRunner) must not end it."""
    if timeout is None or not _process.is_set():
        return

    def fire() -> None:
        line = (f"timeout: {what} still ran {timeout + TIMEOUT_GRACE_S:g} s after the start "
                f"(--timeout {timeout:g}; clingo's grounding cannot be interrupted): stopped")
        if as_json and not _said.is_set():
            sys.stdout.write(json.dumps({"status": "timeout", "error": line}) + "\n")
            sys.stdout.flush()
        _last_line(line)
        os._exit(1)

    timer = threading.Timer(timeout + TIMEOUT_GRACE_S, fire)
    timer.daemon = True
    timer.start()
