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

FILE_ARGUMENT: Any = typer.Argument(..., metavar="FILE.h5",
                                    help="A results file of `cdpr run`, or a scenario "
                                         "(.yaml) to export as a MuJoCo model.")
FORMAT_OPTION: Any = typer.Option("csv", "--format", "-f", metavar="FORMAT",
                                  help="csv or json; mjcf for a scenario.")
OUTPUT_OPTION: Any = typer.Option(None, "--output", "-o", metavar="OUT",
                                  help="Output file (default: stdout).")


def command(
    file: Path = FILE_ARGUMENT,
    fmt: str = FORMAT_OPTION,
    output: Path | None = OUTPUT_OPTION,
    debug: bool = DEBUG_OPTION,
) -> None:
    """Export the time series of a results file to CSV or JSON, or a scenario to MuJoCo.

    Examples:

        cdpr export results/case1-nominal.h5 -o case1.csv

        cdpr export results/case1-nominal.h5 --format json -o case1.json

        cdpr export scenarios/case1.yaml --format mjcf -o case1.xml
    """
    with reported_errors(debug):
        from cdpr_cli.io.mjcf import SCENARIO_SUFFIXES

        if file.suffix.lower() in SCENARIO_SUFFIXES:
            _export_scenario(file, "mjcf" if fmt == "csv" else fmt, output)
            return
        from cdpr_cli.errors import UnknownNameError
        from cdpr_cli.io.export import EXPORT_FORMATS, export
        from cdpr_cli.io.output import atomic_file, check_output
        from cdpr_cli.io.reader import read_results

        if fmt not in EXPORT_FORMATS:
            raise UnknownNameError("export format", fmt, EXPORT_FORMATS)
        if output is not None:
            check_output(output, [file])  # before reading: refuse -o r.h5 for input r.h5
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
