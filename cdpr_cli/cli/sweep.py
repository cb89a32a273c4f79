"""`cdpr sweep` (under construction)."""

from __future__ import annotations

import typer


def command() -> None:
    """Not available yet."""
    raise typer.Exit(2)
