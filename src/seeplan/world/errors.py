"""One-line messages from pydantic's validation errors (instance, task,
camera and catalogue files)."""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError


def field_path(loc: tuple[Any, ...]) -> str:
    """A pydantic location as a dotted field path."""
    return ".".join(str(p) for p in loc) or "(top level)"


def first_error(e: ValidationError) -> tuple[str, str]:
    """(field, message) of a pydantic error's first problem, for one-line errors."""
    err = e.errors()[0]
    return field_path(err["loc"]), err["msg"].removeprefix("Value error, ")
