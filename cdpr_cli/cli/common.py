"""What every subcommand shares: error reporting, exit codes, stderr console."""

from __future__ import annotations

import sys
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, NoReturn

import typer

from cdpr_cli.errors import CdprError

EXIT_OK = 0
EXIT_FAILED_RUN = 1  # the command ran but its result is not good (diverged, infeasible path)
EXIT_BAD_INPUT = 2

DEBUG_OPTION: Any = typer.Option(False, "--debug", help="Show tracebacks of errors.")


def err(message: str) -> None:
    """Print one message to stderr (progress and diagnostics never go to stdout)."""
    print(message, file=sys.stderr, flush=True)


def fail(message: str, code: int = EXIT_BAD_INPUT) -> NoReturn:
    """Print ``message`` to stderr and exit with ``code``."""
    err(message)
    raise typer.Exit(code)


@contextmanager
def reported_errors(debug: bool = False) -> Iterator[None]:
    """Turn CdprError (and a missing file) into a clean message and exit code 2."""
    try:
        yield
    except CdprError as exc:
        if debug:
            traceback.print_exc()
        fail(f"error: {exc}")
    except (FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        if debug:
            traceback.print_exc()
        fail(f"error: {exc.filename}: {exc.strerror}")


def parse_list(text: str, cast: Callable[[str], Any] = float, sep: str = ",") -> list[Any]:
    """Split ``"a,b,c"`` into a list, casting each item; raises ValueError on bad items."""
    return [cast(item.strip()) for item in text.split(sep) if item.strip()]


def progress_bar(total: float, description: str, enabled: bool = True) -> Any:
    """A rich progress bar on stderr, or ``None`` when disabled or stderr is not a terminal-like.

    The caller calls ``bar.update(task, completed=...)``; use as a context manager.
    """
    if not enabled:
        return None
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.percentage:>5.1f}%"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=True,
    )
