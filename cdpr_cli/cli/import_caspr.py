"""``cdpr import caspr BODIES.xml CABLES.xml``: write a scenario from a CASPR model.

Parses the options, calls :func:`cdpr_cli.importers.caspr.import_caspr` and
writes the scenario (to ``-o`` or stdout); notes go to stderr. What cannot be
imported exits 2 with ``FILE:LINE:COL: element: message``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from cdpr_cli.cli.common import DEBUG_OPTION, err, fail, reported_errors

app = typer.Typer(name="import", help="Import a robot model from another tool's format.\n\n"
                  "Examples:\n\n"
                  "    cdpr import caspr scenarios/robots/caspr/CoGiRo/CoGiRo_bodies.xml "
                  "scenarios/robots/caspr/CoGiRo/CoGiRo_cables.xml -o results/cogiro.yaml",
                  no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)

BODIES: Any = typer.Argument(..., metavar="BODIES.xml", help="CASPR bodies file.")
CABLES: Any = typer.Argument(..., metavar="CABLES.xml", help="CASPR cables file.")
TRAJECTORIES: Any = typer.Option(None, "--trajectories", metavar="TRAJ.xml",
                                 help="CASPR trajectories file (with --trajectory).")
TRAJECTORY: Any = typer.Option(None, "--trajectory", metavar="ID",
                               help="Joint trajectory to import (default: hold at q_initial).")
CABLE_SET: Any = typer.Option(None, "--cable-set", metavar="ID",
                              help="Cable set (default: the file's default_cable_set).")
APPROX: Any = typer.Option(
    False, "--approximate-orientation",
    help="Accept segments whose orientation changes (CASPR slerps, we interpolate our Euler "
         "angles); the largest deviation is reported.")
NAME: Any = typer.Option(None, "--name", help="Scenario name (default: the link's name).")
OUTPUT: Any = typer.Option(None, "-o", "--output", metavar="scenario.yaml",
                           help="Where to write the scenario (default: stdout).")
FORCE: Any = typer.Option(False, "--force", help="Overwrite the output file.")


@app.command("caspr")
def caspr(
    bodies: str = BODIES,
    cables: str = CABLES,
    trajectories: str | None = TRAJECTORIES,
    trajectory: str | None = TRAJECTORY,
    cable_set: str | None = CABLE_SET,
    approximate_orientation: bool = APPROX,
    name: str | None = NAME,
    output: Path | None = OUTPUT,
    force: bool = FORCE,
    debug: bool = DEBUG_OPTION,
) -> None:
    """Write a scenario from a CASPR model (bodies, cables and optionally a trajectory).

    The output follows the rules of every command's outputs: a folder, FIFO, device,
    symbolic link or one of the inputs is refused (also with --force), and the file
    appears whole or not at all.

    Examples:

        cdpr import caspr scenarios/robots/caspr/CoGiRo/CoGiRo_bodies.xml
        scenarios/robots/caspr/CoGiRo/CoGiRo_cables.xml -o results/cogiro.yaml

        cdpr import caspr scenarios/robots/caspr/CAROCA/CAROCA_bodies.xml
        scenarios/robots/caspr/CAROCA/CAROCA_cables.xml --trajectories
        scenarios/robots/caspr/CAROCA/CAROCA_trajectories.xml --trajectory traj_1
    """
    from cdpr_cli.importers.caspr import import_caspr

    inputs = [bodies, cables, *([trajectories] if trajectories else [])]
    with reported_errors(debug):
        if output is not None:
            from cdpr_cli.io.output import check_output

            # a FIFO, device, folder, symlink or one of the inputs is refused even with
            # --force, before anything is read
            check_output(output, inputs)
            if output.exists() and not force:
                fail(f"error: {output} exists; pass --force to overwrite it")
        result = import_caspr(bodies, cables, trajectories=trajectories, trajectory=trajectory,
                              cable_set=cable_set,
                              approximate_orientation=approximate_orientation, name=name)
        for note in result.notes:
            err(f"note: {note}")
        if output is None:
            print(result.text, end="", flush=True)
            return
        from cdpr_cli.io.output import atomic_file

        with atomic_file(output, inputs) as fh:  # appears whole or not at all
            fh.write(result.text)
    err(f"wrote {output}")
