"""The Typer app: one module per group of commands; they all register on it."""

from __future__ import annotations

import typer

from seeplan.cli import bound, catalogue, experiment, export, physics, plan, run, scale, scenes, solve  # noqa: F401  (register the commands)
from seeplan.cli.common import JsonOption, app
from seeplan.cli.guard import emit_json


def _version(value: bool) -> None:
    if value:
        from seeplan.version import __version__

        typer.echo(f"seeplan {__version__}")
        raise typer.Exit(0)


@app.callback()
def _main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="print the version and exit")) -> None:
    """seeplan: look only where the plan needs it."""


@app.command("instances")
def instances(as_json: JsonOption = False) -> None:
    """List the packaged instances.

    \b
    Examples:
      seeplan instances"""
    from seeplan.world.loader import (
        packaged_instances,  # lazy: a command loads its machinery only when it runs
    )

    names = list(packaged_instances())
    if as_json:
        import json

        emit_json(json.dumps({"instances": names}))
        return
    for name in names:
        typer.echo(name)

