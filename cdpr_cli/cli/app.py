"""Entry point of the ``cdpr`` command.

Only typer and the standard library are imported here, so ``cdpr --version`` and
``cdpr validate`` stay fast; each subcommand imports what it needs when it runs.
"""

from __future__ import annotations

import signal
import sys


def _stop_while_loading(signum: int, frame: object) -> None:
    """SIGTERM before a command installs its own handling: stop at once, exit 130 (the
    command had computed and written nothing yet)."""
    sys.exit(130)


# first thing: a signal that arrives while the command is still loading ends it cleanly
signal.signal(signal.SIGTERM, _stop_while_loading)

import typer  # noqa: E402
import typer.core  # noqa: E402

from cdpr_cli import __version__  # noqa: E402
from cdpr_cli.cli import (  # noqa: E402
    animate,
    compare,
    env,
    export,
    import_caspr,
    kinematics,
    run,
    scenarios,
    schema,
    sweep,
    validate,
    workspace,
)

_display_type_rich = typer.core.TyperOption.display_type_rich


def _flag_type(self: typer.core.TyperOption, ctx: typer.Context) -> str | None:
    """A flag takes no value, so its help row shows no type (typer prints ``<bool>``)."""
    if self.is_flag:
        return None
    return _display_type_rich(self, ctx)


typer.core.TyperOption.display_type_rich = _flag_type  # type: ignore[method-assign,assignment]


def _usage_name(self: typer.core.TyperArgument) -> str:
    """An argument in the usage line: ``SCENARIO``, ``[NAME]``, ``FILE...``, the way
    POSIX usage writes it (typer 0.29 puts required ones in braces: ``{scenario}``)."""
    name = self.metavar or (self.name or "").upper()
    if not self.required:
        name = f"[{name}]"
    if self.nargs != 1 and not name.endswith("..."):
        name += "..."
    return name


if hasattr(typer.core.TyperArgument, "_usage_display_name"):
    typer.core.TyperArgument._usage_display_name = _usage_name  # type: ignore[method-assign]

app = typer.Typer(
    name="cdpr",
    help="Simulate and control cable-driven parallel robots.\n\n"
         "Shell completion: `cdpr --install-completion` (bash, zsh, fish, PowerShell), or "
         "`cdpr --show-completion` to see the script.",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        print(f"cdpr {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """Simulate and control cable-driven parallel robots."""


app.command("run")(run.command)
app.command("validate")(validate.command)
app.command("compare")(compare.command)
app.command("export")(export.command)
app.command("workspace")(workspace.command)
app.add_typer(sweep.app, name="sweep")
app.add_typer(import_caspr.app, name="import")
app.command("animate")(animate.command)
app.command("schema")(schema.command)
app.command("env")(env.command)
app.command("scenarios")(scenarios.command)
app.command("kinematics")(kinematics.command)


def main() -> None:
    """Console-script entry point.

    Every exit goes through here: an exception that escaped the commands' own
    handling (e.g. raised while parsing options) is still one line and exit 70, and
    standard output is flushed while errors can still be reported (a full device is
    exit 74, not a traceback at interpreter shutdown).
    """
    import sys

    from cdpr_cli.cli.common import (
        EXIT_INTERRUPTED,
        STDOUT_NAME,
        NamedStream,
        finish_stdout,
        reported_errors,
    )

    sys.stdout = NamedStream(sys.stdout, STDOUT_NAME)
    debug = "--debug" in sys.argv
    code: int
    try:
        with reported_errors(debug):  # what escapes the commands (eager options, parsing)
            app()
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except typer.Exit as exc:  # raised by reported_errors outside click's handling
        code = exc.exit_code
    except KeyboardInterrupt:  # a signal while an earlier one was being reported
        code = EXIT_INTERRUPTED
    raise SystemExit(finish_stdout(code))
