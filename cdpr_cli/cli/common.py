"""What every subcommand shares: error reporting, exit codes, stderr console."""

from __future__ import annotations

import os
import re
import sys
import time
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, NoReturn

import typer
from typer.exceptions import TyperException

from cdpr_cli.errors import CdprError

EXIT_OK = 0
EXIT_FAILED_RUN = 1  # the command ran but its result is not good (diverged, infeasible path)
EXIT_BAD_INPUT = 2
EXIT_INTERNAL = 70  # a bug of cdpr (sysexits EX_SOFTWARE): an exception nobody expected
EXIT_OS_ERROR = 74  # the system refused: a file could not be written, disk full, out of
#                     memory (sysexits EX_IOERR)
EXIT_INTERRUPTED = 130  # Ctrl-C or SIGTERM (128 + SIGINT, as shells report it)

DEBUG_OPTION: Any = typer.Option(False, "--debug", help="Show tracebacks of errors.")
SET_OPTION: Any = typer.Option(
    None, "--set", metavar="KEY=VALUE",
    help="Override a scenario field before validation, e.g. simulation.dt=0.002 or "
         "robot.cables.0.base=[0,2,0] (VALUE is YAML); repeatable.",
)


def err(message: str) -> None:
    """Print one message to stderr (progress and diagnostics never go to stdout)."""
    print(message, file=sys.stderr, flush=True)


def fail(message: str, code: int = EXIT_BAD_INPUT) -> NoReturn:
    """Print ``message`` to stderr and exit with ``code``."""
    err(message)
    raise typer.Exit(code)


_TMP_NAME = re.compile(r"^\.(?P<name>.+)\.tmp-\d+$")  # the writers' temporary files
_H5_NAME = re.compile(r"\b(?:file)?name = '(?P<name>[^']*)'")
_H5_ERRNO = re.compile(r"\berrno = (?P<errno>\d+)")
_H5_MESSAGE = re.compile(r"\berror message = '(?P<msg>[^']*)'")


def one_line(text: str, limit: int = 300) -> str:
    """``text`` on one line (newlines and control characters escaped), at most ``limit`` chars."""
    flat = "".join(c if c.isprintable() else repr(c)[1:-1] for c in " ".join(text.split("\n")))
    return flat if len(flat) <= limit else flat[: limit - 3] + "..."


STDOUT_NAME = "<standard output>"
"""``filename`` given to errors writing standard output (see :class:`NamedStream`)."""


class NamedStream:
    """A text stream whose OS errors carry a name, so that they can say what failed.

    ``main`` wraps ``sys.stdout`` in one: a full device or a closed pipe then reports
    ``<standard output>: No space left on device`` instead of a nameless error.
    """

    def __init__(self, stream: Any, name: str) -> None:
        self._stream = stream
        self._name = name

    def _named(self, exc: OSError) -> OSError:
        if exc.filename is None:
            exc.filename = self._name
        return exc

    def write(self, text: str) -> int:
        try:
            return int(self._stream.write(text))
        except OSError as exc:
            raise self._named(exc) from None

    def flush(self) -> None:
        try:
            self._stream.flush()
        except OSError as exc:
            raise self._named(exc) from None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


@contextmanager
def output_errors(path: str | os.PathLike[str]) -> Iterator[None]:
    """Name ``path`` in OS errors raised inside (file objects' write errors have no name)."""
    try:
        yield
    except OSError as exc:
        if exc.filename is None and not _H5_NAME.search(str(exc)):
            exc.filename = os.fspath(path)
        raise


def _short_path(path: str, limit: int = 100) -> str:
    """A path of at most ``limit`` characters (middle elided), so the cause stays visible."""
    return path if len(path) <= limit else f"{path[: limit // 2 - 2]}...{path[-(limit // 2 - 1):]}"


def describe_os_error(exc: OSError) -> str:
    """One line naming the path and the cause of an OS error.

    Python's errors carry ``filename`` and ``strerror``; h5py's carry them in the
    message (``name = '...', errno = 28, error message = '...'``). A writer's
    temporary file (``.NAME.tmp-PID``) is reported as the output it stands for.
    """
    text = str(exc)
    path = exc.filename if exc.filename is not None else exc.filename2
    if path is None and (m := _H5_NAME.search(text)):
        path = m["name"]
    cause = None
    if (m := _H5_MESSAGE.search(text)):  # h5py: strerror is its whole report
        cause = m["msg"]
    elif exc.strerror is not None and path is not None and exc.filename is None:
        cause = _H5_NAME.sub("", exc.strerror) if "name = " in exc.strerror else exc.strerror
    else:
        cause = exc.strerror
    if cause is None and (m := _H5_ERRNO.search(text)):
        cause = os.strerror(int(m["errno"]))
    if cause is None and exc.errno is not None:
        cause = os.strerror(exc.errno)
    if cause is None:
        cause = text or type(exc).__name__
    if path is None:
        return one_line(f"error: {cause}")
    shown = os.fsdecode(path)
    if isinstance(exc, FileExistsError) and os.path.exists(shown) and not os.path.isdir(shown):
        cause = "exists and is not a folder (an output folder was expected)"
    head, tail = os.path.split(shown)
    if (m := _TMP_NAME.match(tail)):
        shown = (f"{_short_path(os.path.join(head, m['name']))} "
                 f"(its temporary file {_short_path(tail, 40)})")
    else:
        shown = _short_path(shown)
    return one_line(f"error: {shown}: {one_line(cause, 160)}", 400)


def _stdout_broken() -> str | None:
    """Why standard output cannot be written (e.g. a full device), or None if it can."""
    try:
        sys.stdout.flush()
    except (OSError, ValueError) as exc:
        _silence_stdout()
        return exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
    return None


def _silence_stdout() -> None:
    """Point fd 1 at /dev/null so that the interpreter's last flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


def internal_error_message(exc: BaseException) -> str:
    """The one line an unexpected exception ends with."""
    what = one_line(f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__, 240)
    return f"internal error: {what}; rerun with --debug and report it"


@contextmanager
def reported_errors(debug: bool = False) -> Iterator[None]:
    """Turn every exception of a command into one line on stderr and its exit code.

    - :class:`CdprError` (bad input): its message, exit 2 (``EXIT_BAD_INPUT``).
    - ``OSError`` (a file that cannot be written or read, a full disk or standard
      output, a name too long, a parent that is a file) and ``MemoryError``: the path
      and the cause, exit 74 (``EXIT_OS_ERROR``). Input files are checked by their
      readers (which raise CdprError), so what arrives here is an output or the system.
    - Ctrl-C outside a run (a run saves its samples itself): exit 130.
    - Anything else is a bug: ``internal error: ...; rerun with --debug and report it``,
      exit 70 (``EXIT_INTERNAL``).

    ``--debug`` prints the traceback before the line. Exits that typer/click raise
    (``typer.Exit``, usage errors) pass through unchanged.
    """
    try:
        yield
    except (typer.Exit, typer.Abort, TyperException):
        raise
    except CdprError as exc:
        if debug:
            traceback.print_exc()
        # keep the message's own lines, escape control characters (paths, names from files)
        fail("error: " + "\n".join(one_line(line, 10_000) for line in str(exc).split("\n")))
    except OSError as exc:
        if debug:
            traceback.print_exc()
        if exc.filename == STDOUT_NAME:
            _silence_stdout()  # the interpreter's last flush would fail again
            fail(f"error: cannot write to standard output: {exc.strerror or exc}",
                 EXIT_OS_ERROR)
        fail(describe_os_error(exc), EXIT_OS_ERROR)
    except MemoryError as exc:
        if debug:
            traceback.print_exc()
        fail(one_line(f"error: out of memory{f' ({exc})' if str(exc) else ''}; "
                      "reduce the problem (run length, cables, grid) or free memory"),
             EXIT_OS_ERROR)
    except KeyboardInterrupt:
        if debug:
            traceback.print_exc()
        fail("interrupted", EXIT_INTERRUPTED)
    except Exception as exc:
        if debug:
            traceback.print_exc()
        fail(internal_error_message(exc), EXIT_INTERNAL)


def finish_stdout(code: int) -> int:
    """Flush standard output at exit; a failure (full device) is an OS error, exit 74.

    Returns the exit code to use: ``code``, or 74 when stdout could not be written and
    the command had otherwise succeeded.
    """
    broken = _stdout_broken()
    if broken is None:
        return code
    err(f"error: cannot write to standard output: {broken}")
    return EXIT_OS_ERROR if code == EXIT_OK else code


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


class CompileNotice:
    """Tell the user, before it starts, that numba is about to compile kernels.

    ``start()`` prints "compiling <what>, first run only, about N s" on stderr (with a
    spinner when stderr is a terminal) if the kernels named by ``stems`` are not in the
    cache; ``done()`` stops the spinner and says how long it took. Both are no-ops when
    the kernels are cached, so a warm start prints nothing.
    """

    def __init__(self, stems: tuple[str, ...], what: str = "simulation kernels",
                 seconds: int = 20) -> None:
        self.stems, self.what, self.seconds = stems, what, seconds
        self.t0: float | None = None
        self.status: Any = None

    def start(self) -> None:
        from cdpr_cli import kernels_cached

        if kernels_cached(*self.stems):
            return
        self.t0 = time.perf_counter()
        text = f"compiling {self.what}, first run only, about {self.seconds} s"
        if sys.stderr.isatty():
            from rich.console import Console

            self.status = Console(stderr=True).status(text)
            self.status.start()
        else:
            err(text + " ...")

    def done(self) -> None:
        if self.t0 is None:
            return
        if self.status is not None:
            self.status.stop()
            self.status = None
        err(f"compiled the {self.what} in {time.perf_counter() - self.t0:.1f} s "
            "(cached for the next runs)")
        self.t0 = None


PREFLIGHT_KERNELS = ("margin.margin_one", "interference._interference_of_poses")
"""Kernels of the preflight path check (the workspace's capacity margin; about 20 s cold,
23 s measured on the shared 2-core development machine) and of its interference check
(7 s cold, measured on the same machine)."""


def warn_preflight(loaded: Any) -> list[Any]:
    """Print the preflight warnings of a loaded scenario on stderr; return them."""
    from cdpr_cli.scenario.preflight import preflight

    notice = CompileNotice(PREFLIGHT_KERNELS, "path-check kernels")
    notice.start()
    try:
        found = preflight(loaded)
    finally:
        notice.done()
    for issue in found:
        err(f"warning: {issue}")
    return found


def report_run_end(summary: Any) -> int:
    """Say on stderr how a run ended when it was not clean; return its exit code.

    A diverged run gets one line saying what and when; an interrupted one says its
    samples are saved; any run in which steps missed the wrench gets a warning with
    how many, the first time and the largest miss.
    """
    m = summary.metrics
    missed = int(m.get("wrench_missed_steps") or 0)
    if missed:
        err(f"warning: {missed} of {summary.n_samples} steps missed the wrench "
            f"(first at t = {m['wrench_miss_first_time']:.4g} s, largest "
            f"||W tau - U|| = {m['wrench_miss_max']:.3g} N; "
            f"{int(m.get('clipped_steps') or 0)} steps clipped by the plant, "
            f"{int(m.get('infeasible_steps') or 0)} reported infeasible by the allocator)")
    if summary.status == "diverged":
        err(f"diverged: {summary.reason}; the {summary.n_samples} samples up to there are saved")
        return EXIT_FAILED_RUN
    if summary.status == "interrupted":
        err(f"interrupted; the {summary.n_samples} samples computed so far are saved"
            if summary.n_samples else "interrupted before the first sample; nothing was written")
        return EXIT_INTERRUPTED
    return EXIT_OK


RUN_KERNELS = ("loop.run_chunk",)
"""Kernels whose absence from the cache means a run starts by compiling."""

RUN_COMPILE_SECONDS = 70
"""Cold compilation of the simulation kernels: 65 s measured on the idle 2-core development
machine (97 s when shared with other jobs); said in the notice so that nobody thinks it
hung."""


class RunProgress:
    """Progress callback of a run: ends the compile notice when the kernels are ready,
    then shows a bar once the run has taken more than a second."""

    def __init__(self, label: str, enabled: bool, notice: CompileNotice | None = None) -> None:
        self.label, self.enabled, self.notice = label, enabled, notice
        self.start = time.perf_counter()
        self.bar: Any = None
        self.task: Any = None

    def __call__(self, done: int, total: int) -> None:
        if self.notice is not None:
            self.notice.done()
            self.notice = None
            self.start = time.perf_counter()
        if not self.enabled:
            return
        if self.bar is None and time.perf_counter() - self.start > 1.0:
            self.bar = progress_bar(total, self.label)
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=total)
        if self.bar is not None:
            self.bar.update(self.task, completed=done)

    def close(self) -> None:
        if self.notice is not None:
            self.notice.done()
        if self.bar is not None:
            self.bar.stop()


def simulation_notice(what: str = "simulation kernels") -> CompileNotice:
    """The compile notice of the closed-loop kernels (not started)."""
    return CompileNotice(RUN_KERNELS, what, RUN_COMPILE_SECONDS)
