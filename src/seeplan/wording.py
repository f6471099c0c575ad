"""How counts read in the one-line summaries the command line and the pictures print."""

from __future__ import annotations


def counted(n: int, one: str, many: str | None = None) -> str:
    """``1 solver call``, ``3 solver calls``, ``1 query``, ``2 queries`` (``many`` when not ``one + 's'``)."""
    return f"{n} {one if n == 1 else many or one + 's'}"
