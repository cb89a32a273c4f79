"""``cdpr schema``: the JSON Schema of scenario files, for editors.

Save it and put ``# yaml-language-server: $schema=scenario.schema.json`` (a path or
URL) on the first line of a scenario to get completion and checks while editing. The
repository ships it as ``docs/scenario.schema.json``; a test keeps it equal to this
output.
"""

from __future__ import annotations

import json

from cdpr_cli.cli.common import DEBUG_OPTION, reported_errors


def command(debug: bool = DEBUG_OPTION) -> None:
    """Print the JSON Schema of a scenario file (with units and descriptions).

    Examples:

        cdpr schema > results/scenario.schema.json

        cdpr schema | python -m json.tool | head
    """
    with reported_errors(debug):
        from cdpr_cli.scenario.schema import scenario_schema

        print(schema_text(scenario_schema()))


def schema_text(schema: dict[str, object]) -> str:
    """The schema as committed: indented JSON, keys in the models' order."""
    return json.dumps(schema, indent=2, ensure_ascii=False)
