"""The command line: the only place that parses arguments and prints.

This module is light on purpose: :func:`main` installs the Ctrl-C handler
before anything heavy is imported, so an interrupt at any moment after
start-up (while typer, clingo or Open3D load included) ends with one line
and exit 130.  The commands are assembled in :mod:`seeplan.cli.commands`.
"""

from __future__ import annotations

import sys

TYPE_CHECKING = False  # typing's, without importing typing (see main)
if TYPE_CHECKING:
    from typing import Any


def main() -> None:  # pragma: no cover  (run as the `seeplan` script)
    try:  # a Ctrl-C before the handler is in place still ends with one line
        from seeplan.cli.guard import install_interrupt

        install_interrupt()  # first: the imports below take most of a second
    except KeyboardInterrupt:
        sys.stderr.write("seeplan: interrupted\n")
        sys.exit(130)
    from seeplan.cli.commands import app

    sys.exit(app())


def __getattr__(name: str) -> Any:
    if name == "app":  # `from seeplan.cli import app`: the Typer app, assembled on first use
        from seeplan.cli.commands import app

        return app
    raise AttributeError(f"module 'seeplan.cli' has no attribute {name!r}")
