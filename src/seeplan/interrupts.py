"""The one exception a Ctrl-C becomes in the seeplan process.

The command line's handler (``seeplan.cli.guard``) raises :class:`Interrupted`
rather than a bare ``SystemExit`` or ``KeyboardInterrupt``, so code that
contains other people's failures (a recognizer plug-in) can tell the user's
Ctrl-C, which must end the run, from a plug-in's own exit or exception,
which is reported as the plug-in's failure.
"""

from __future__ import annotations


class Interrupted(SystemExit):
    """The user pressed Ctrl-C: unwind (``finally`` blocks run) and exit 130.

    clingo re-raises an exception from inside one of its callbacks as
    ``type(e)(e)``; the code of such a copy is the original's code, not the
    original itself (which Python would print, exiting 1)."""

    def __init__(self, code: object = 130) -> None:
        while isinstance(code, SystemExit):
            code = code.code
        super().__init__(code)
