"""Limits that bind whatever the process is doing.

Python runs signal handlers and checks deadlines only between bytecodes, and
clingo's grounding is one long C call.  So:

* Ctrl-C: the main thread stops at its next chance with one line and exit
  130; ``finally`` blocks and ``atexit`` hooks run, so workers, peer
  children and scratch folders are cleaned up however long that takes.
  clingo's search is such a chance: a signal wakes the planner's wait on
  its asynchronous solve, and leaving the solve handle interrupts the
  search (:meth:`Control.interrupt`).  Only when the handler has not run
  within :data:`INTERRUPT_GRACE_S` (the main thread is inside one long C
  call: clingo's grounding, which cannot be interrupted) does a watcher
  thread, woken through the signal wakeup fd, end the process at once.
* ``--timeout T``: a timer armed when planning starts (after perception and
  the model database) ends the process :data:`TIMEOUT_GRACE_S` after ``T``
  with one line (and, under ``--json``, one JSON object with status
  ``timeout``) and exit 1, when the planner's own deadline could not act.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

from seeplan.interrupts import Interrupted  # a SystemExit that contained code lets through

TYPE_CHECKING = False  # typing's, without importing typing: the `seeplan` script installs this first
if TYPE_CHECKING:
    from collections.abc import Callable
    from typing import Any, TypeVar

    T = TypeVar("T")
    U = TypeVar("U")

EXIT_INTERRUPTED = 130
INTERRUPT_GRACE_S = 1.5
TIMEOUT_GRACE_S = 3.0
_said = threading.Event()  # the one last line was written
_process = threading.Event()  # set by install_interrupt: this is the seeplan process, not a caller's
_handled = threading.Event()  # the Python-level handler ran: the main thread is unwinding
_again = threading.Event()  # a swallowed interrupt is being sent again


def _last_line(line: str) -> None:
    if not _said.is_set():
        _said.set()
        sys.stderr.write(line + "\n")
        sys.stderr.flush()


def _on_sigint(signum, frame) -> None:
    if _handled.is_set():  # a second Ctrl-C while the first unwinds (its finally blocks, atexit): let them finish
        return
    _handled.set()
    _last_line("seeplan: interrupted")
    sys.unraisablehook = _quiet  # an object the interrupt cut short in its __init__ (a clingo AST) fails in its __del__
    raise Interrupted(EXIT_INTERRUPTED)


def _quiet(unraisable: Any) -> None:
    """After the one line, the unwinding's unraisable errors are not the user's news.

    One of them may be the interrupt itself: when the handler ran inside a weakref callback or a
    ``__del__`` (importlib's module-lock callback, during start-up's imports), Python swallowed
    the exception there and the main thread goes on.  Then the interrupt is sent again, a moment
    later, from another thread: the handler runs at the main thread's next chance, which is outside
    that callback."""
    if isinstance(unraisable.exc_value, Interrupted) and not _again.is_set():
        _again.set()
        _handled.clear()
        threading.Thread(target=_interrupt_again, name="seeplan-interrupt-again", daemon=True).start()


def _interrupt_again() -> None:
    time.sleep(0.01)  # let the callback that swallowed the first one return
    _again.clear()
    os.kill(os.getpid(), signal.SIGINT)


def _watch(fd: int) -> None:
    while True:
        try:
            data = os.read(fd, 64)
        except OSError:  # pragma: no cover
            return
        if signal.SIGINT in data:
            if _handled.wait(INTERRUPT_GRACE_S):
                continue  # Python unwinds: its finally blocks and atexit hooks run to the end
            _last_line("seeplan: interrupted")
            os._exit(EXIT_INTERRUPTED)  # inside one long C call (grounding): nothing else can stop it


def install_interrupt() -> None:
    """Ctrl-C ends any command within the grace, with exit 130 and one line
    (call from the main thread, once, before the command runs)."""
    _process.set()
    r, w = os.pipe()
    os.set_blocking(w, False)
    signal.set_wakeup_fd(w)
    signal.signal(signal.SIGINT, _on_sigint)
    threading.Thread(target=_watch, args=(r,), name="seeplan-interrupt", daemon=True).start()


_json = threading.Event()  # stdout is the JSON's alone (see json_stdout)


def json_stdout() -> None:
    """Under ``--json``, stdout carries the one JSON object and nothing else: from now on the
    process's file descriptor 1 and ``sys.stdout`` point at stderr (so a plug-in's
    ``os.write(1, ...)``, its prints at import or from its threads, and Open3D's C++ warnings go
    there), and :func:`emit_json` writes to a private copy of the real stdout.  Only in the seeplan process itself (after
    :func:`install_interrupt`): a caller's process (a test's CliRunner) keeps its streams."""
    if not _process.is_set() or _json.is_set():
        return
    sys.stdout.flush()
    _out.append(open(os.dup(1), "w", encoding="utf-8", closefd=True))  # noqa: SIM115  (lives with the process)
    os.dup2(2, 1)
    sys.stdout = sys.stderr  # every print, a plug-in thread's after it returned included
    _json.set()


_out: list = []  # the private copy of the real stdout, once json_stdout has run


def emit_json(text: str) -> None:
    """Write the command's JSON object (one line or several) to the real stdout."""
    out = _out[0] if _json.is_set() else sys.stdout
    out.write(text + "\n")
    out.flush()


def hard_timeout(timeout: float | None, what: str, as_json: bool = False, start_s: float = 0.0,
                 why: str = "clingo's grounding cannot be interrupted") -> None:
    """From now (call it where planning starts), end the process if ``what`` still runs
    ``TIMEOUT_GRACE_S`` after ``timeout`` seconds (and ``start_s``, a planner's own start-up
    that the planner's clock leaves out).  Only in the seeplan process itself (after
    :func:`install_interrupt`): a command invoked in a caller's process (a test's CliRunner)
    must not end it."""
    if timeout is None or not _process.is_set():
        return

    def fire() -> None:
        line = (f"timeout: {what} still ran {timeout + TIMEOUT_GRACE_S + start_s:g} s after planning started "
                f"(--timeout {timeout:g}; {why}): stopped")
        if as_json and not _said.is_set():
            import json

            emit_json(json.dumps({"status": "timeout", "error": line}))
        _last_line(line)
        os._exit(1)

    timer = threading.Timer(timeout + TIMEOUT_GRACE_S + start_s, fire)
    timer.daemon = True
    timer.start()


def armed(load: Callable[[T], U], timeout: float | None, what: str, as_json: bool = False) -> Callable[[T], U]:
    """``load`` (the model database's loader, the last step before planning), arming the
    hard timeout once it has loaded: the limit covers planning alone."""

    def then_arm(arg: T) -> U:
        out = load(arg)
        hard_timeout(timeout, what, as_json)
        return out

    return then_arm
