"""``cdpr env``: the versions of cdpr and its numeric stack, for bug reports.

The same versions are stored in every results file (root attribute ``versions``, JSON).
"""

from __future__ import annotations

import json

import typer

from cdpr_cli.cli.common import DEBUG_OPTION, reported_errors

JSON_OPTION = typer.Option(False, "--json", help="Print one JSON object instead of lines.")


def command(as_json: bool = JSON_OPTION, debug: bool = DEBUG_OPTION) -> None:
    """Print the versions of Python, cdpr, numpy, scipy, numba, h5py/HDF5, ...

    Examples:

        cdpr env

        cdpr env --json > results/env.json
    """
    with reported_errors(debug):
        from cdpr_cli.versions import stack_versions

        versions = stack_versions()
        if as_json:
            print(json.dumps(versions, indent=2))
        else:
            width = max(len(k) for k in versions)
            print("\n".join(f"{k:<{width}}  {v}" for k, v in versions.items()))
