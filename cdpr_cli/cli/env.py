"""``cdpr env``: the versions of cdpr and its numeric stack, for bug reports.

The same versions are stored in every results file (root attribute ``versions``, JSON).
"""

from __future__ import annotations

import json

import typer

from cdpr_cli.cli.common import DEBUG_OPTION, reported_errors

JSON_OPTION = typer.Option(False, "--json", help="Print one JSON object instead of lines.")


def command(as_json: bool = JSON_OPTION, debug: bool = DEBUG_OPTION) -> None:
    """Print the versions of Python, cdpr, numpy, scipy, numba, h5py/HDF5, ... and the
    plugins found (entry points ``cdpr.allocators`` and ``cdpr.controllers``).

    Examples:

        cdpr env

        cdpr env --json > results/env.json
    """
    with reported_errors(debug):
        from cdpr_cli.allocation.registry import ALLOCATORS
        from cdpr_cli.controllers.registry import CONTROLLERS
        from cdpr_cli.versions import stack_versions

        versions = stack_versions()
        plugins = {f"plugin {family} {e.name}": e.plugin for family, registry in
                   (("allocator", ALLOCATORS), ("controller", CONTROLLERS))
                   for e in registry if e.plugin}
        if as_json:
            print(json.dumps({**versions, "plugins": plugins}, indent=2))
        else:
            rows = {**versions, **(plugins or {"plugins": "none installed"})}
            width = max(len(k) for k in rows)
            print("\n".join(f"{k:<{width}}  {v}" for k, v in rows.items()))
