"""``cdpr scenarios [NAME]``: list the bundled example scenarios, or print one.

``cdpr scenarios case1 > my.yaml`` starts a scenario of your own from the paper's case 1;
``cdpr run case1`` runs the bundled file directly (when ``./case1`` does not exist).
"""

from __future__ import annotations

from typing import Any

import typer

from cdpr_cli.cli.common import DEBUG_OPTION, reported_errors

NAME_ARGUMENT: Any = typer.Argument(None, help="A bundled scenario to print (e.g. case1).")


def command(name: str | None = NAME_ARGUMENT, debug: bool = DEBUG_OPTION) -> None:
    """List the bundled scenarios and robot presets (name and path), or print NAME's YAML.

    A bundled name also works in place of a file: `cdpr run case1`, `cdpr run ipanema1`.

    Examples:

        cdpr scenarios

        cdpr scenarios robots/cogiro > results/my-cogiro.yaml
    """
    with reported_errors(debug):
        from cdpr_cli.bundled import bundled_scenarios, find_bundled
        from cdpr_cli.errors import UnknownNameError

        if name is None:
            for stem, where in bundled_scenarios().items():
                print(f"{stem}\t{where}")
            return
        found = find_bundled(name)
        if found is None:
            raise UnknownNameError("bundled scenario", name, list(bundled_scenarios()))
        print(found.read_text(encoding="utf-8"), end="")
