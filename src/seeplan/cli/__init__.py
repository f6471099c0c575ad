"""The command line: the only place that parses arguments and prints.

One module per group of commands; they all register on the one Typer app.
"""

from __future__ import annotations

import sys

import typer

from seeplan.cli import bound, catalogue, experiment, export, physics, plan, run, scale, scenes, solve  # noqa: F401  (register the commands)
from seeplan.cli.common import app


@app.command("instances")
def instances() -> None:
    """List the packaged instances."""
    from seeplan.world.loader import packaged_instances  # lazy: a command loads its machinery only when it runs

    for name in packaged_instances():
        typer.echo(name)


def main() -> None:  # pragma: no cover
    sys.exit(app())
