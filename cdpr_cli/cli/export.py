"""``cdpr export FILE.h5``: a run's time series as CSV or JSON, one row per sample.

Columns carry their unit in the CSV header (``x [m]``); see
:func:`cdpr_cli.io.export.columns`. Without ``-o`` the export goes to stdout. An
output file is written under a temporary name and renamed when complete.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

import typer

from cdpr_cli.cli.common import DEBUG_OPTION, err, output_errors, reported_errors

FILE_ARGUMENT: Any = typer.Argument(..., metavar="FILE",
                                    help="A results file of `cdpr run` (.h5), or a scenario "
                                         "(.yaml) to export as a MuJoCo model.")
FORMAT_OPTION: Any = typer.Option(None, "--format", "-f", metavar="FORMAT",
                                  help="csv or json (default: from the -o suffix, csv on "
                                       "stdout); mjcf (the default) for a scenario.")
OUTPUT_OPTION: Any = typer.Option(None, "--output", "-o", metavar="OUT",
                                  help="Output file (default: stdout).")


def command(
    file: Path = FILE_ARGUMENT,
    fmt: str | None = FORMAT_OPTION,
    output: Path | None = OUTPUT_OPTION,
    debug: bool = DEBUG_OPTION,
) -> None:
    """Export the time series of a results file to CSV or JSON, or a scenario to MuJoCo.

    The format follows the output's suffix (.csv, .json); another suffix is an error
    unless --format names the format.

    Examples:

        cdpr export results/case1-nominal.h5 -o results/case1.csv

        cdpr export results/case1-nominal.h5 --format json -o results/case1.json

        cdpr export scenarios/case1.yaml -o results/case1.xml
    """
    with reported_errors(debug):
        from cdpr_cli.io.mjcf import SCENARIO_SUFFIXES

        if file.suffix.lower() in SCENARIO_SUFFIXES:
            _export_scenario(file, fmt or "mjcf", output)
            return
        from cdpr_cli.errors import UnknownNameError
        from cdpr_cli.io.export import EXPORT_FORMATS, export
        from cdpr_cli.io.output import atomic_file, check_output
        from cdpr_cli.io.reader import read_results

        if fmt is not None and fmt not in EXPORT_FORMATS:
            raise UnknownNameError("export format", fmt, EXPORT_FORMATS)
        if output is not None:
            check_output(output, [file])  # before reading: refuse -o r.h5 for input r.h5
        fmt = _format_of(output, fmt, EXPORT_FORMATS)
        run = read_results(file)
        if output is None:
            try:
                export(run, fmt, sys.stdout)
                sys.stdout.flush()
            except BrokenPipeError:  # `cdpr export ... | head`
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return
        with output_errors(output), atomic_file(output, [file]) as fh:
            export(run, fmt, fh)  # type: ignore[arg-type]
        err(f"{run.label}: {run.n_samples} samples -> {output}")


def _format_of(output: Path | None, fmt: str | None, formats: tuple[str, ...]) -> str:
    """The export format: ``fmt`` if given, else the suffix of ``output`` (csv on stdout).

    Raises
    ------
    CdprError
        An output whose suffix names no format, without ``--format``; or a ``--format``
        that contradicts a known suffix (``-f csv -o c.json``).
    """
    from cdpr_cli.errors import CdprError

    suffix = output.suffix.lower().lstrip(".") if output is not None else ""
    listed = ", ".join(f"{f} (.{f})" for f in formats)
    if fmt is None:
        if output is None:
            return "csv"
        if suffix not in formats:
            raise CdprError(f"{output}: the suffix {('.' + suffix) if suffix else '(none)'} "
                            f"names no export format; formats: {listed} (or give --format)")
        return suffix
    if suffix in formats and suffix != fmt:
        raise CdprError(f"{output}: --format {fmt} but the suffix says {suffix}; drop one")
    return fmt


def _export_scenario(file: Path, fmt: str, output: Path | None) -> None:
    """A scenario as a MuJoCo model (:mod:`cdpr_cli.io.mjcf`), to ``output`` or stdout."""
    from cdpr_cli.errors import UnknownNameError
    from cdpr_cli.io.mjcf import scenario_mjcf
    from cdpr_cli.io.output import atomic_file
    from cdpr_cli.scenario.loader import load_scenario

    if fmt != "mjcf":
        raise UnknownNameError("scenario export format", fmt, ("mjcf",))
    text = scenario_mjcf(load_scenario(file).model)
    if output is None:
        sys.stdout.write(text)
        return
    with output_errors(output), atomic_file(output, [file]) as fh:
        fh.write(text)
    err(f"{file}: MuJoCo model -> {output}")
