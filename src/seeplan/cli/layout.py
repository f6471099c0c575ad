"""How the command line reads: the order of the commands and the names in the helps.

One convention, applied to every command in one place rather than option by
option: usage and option lines name their values in capitals (``INSTANCE``,
``N``, ``DIR``, ``[pre|int]``), never typer's ``<int range>`` or
``{instance}``, and the commands are listed in the order a user meets them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from typer import core

ORDER = ("demo", "plan", "solve", "run", "bound", "instances", "render", "perceive", "recognize", "models",
         "simulate", "export", "experiment", "scale", "physics", "catalogue")
"""The commands in the order a user meets them: try it, plan, solve a frame, run the robot,
the least queries, then the parts one at a time, then the studies and the data."""

WIDTH = 100  # helps are wrapped at 100 columns (or the terminal's width, if narrower)


def _metavar(param: Any) -> str:
    """The capitalised name of what an option or argument takes."""
    if isinstance(param, core.TyperArgument):
        return (param.name or "value").upper()
    desc = param.type_descriptor
    if desc.is_choice:
        return "[" + "|".join(str(getattr(c, "value", c)) for c in desc.choices or ()) + "]"
    name = (param.name or "").lower()
    if name == "out":
        return "DIR"
    annotation = desc.annotation
    if desc.is_path or annotation is Path:
        return "PATH"
    if annotation is int or "int" in str(desc.ranged_type_name or ""):
        return "N"
    if annotation is float or "float" in str(desc.ranged_type_name or ""):
        return "X"
    return "TEXT"


class _Argument(core.TyperArgument):
    """An argument shown as click shows one: ``INSTANCE`` (``[INSTANCE]`` when optional),
    with no ``<str>`` beside its name."""

    def _usage_display_name(self) -> str:
        name = self.display_name_raw + ("..." if self.nargs != 1 else "")
        return name if self.required else f"[{name}]"

    def display_type_rich(self, ctx: Any) -> str | None:
        return None


def tidy(command: Any) -> Any:
    """``command`` with every parameter's value named in capitals (once; returns it)."""
    if getattr(command, "_seeplan_tidy", False):
        return command
    for param in command.params:
        if param.metavar is None and not getattr(param, "is_flag", False):
            param.metavar = _metavar(param)
        if type(param) is core.TyperArgument:
            param.__class__ = _Argument  # same fields; only how it is shown differs
    command._seeplan_tidy = True
    return command


class Group(core.TyperGroup):
    """A command group whose commands are listed in :data:`ORDER` and tidied on lookup."""

    def list_commands(self, ctx: Any) -> list[str]:
        names = list(self.commands)
        rank = {name: k for k, name in enumerate(ORDER)}
        return sorted(names, key=lambda n: (rank.get(n, len(ORDER)), names.index(n)))

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        command = super().get_command(ctx, cmd_name)
        return None if command is None else tidy(command)

    def format_help(self, ctx: Any, formatter: Any) -> None:
        for name in self.list_commands(ctx):  # the group's own list shows the tidy names too
            self.get_command(ctx, name)
        super().format_help(ctx, formatter)


CONTEXT = {"max_content_width": WIDTH, "help_option_names": ["-h", "--help"]}
"""Every command's context: helps at 100 columns, ``-h`` as ``--help``."""
