"""docs/scenario.md is generated from the scenario models and must match them."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import BaseModel

from cdpr_cli import docs
from cdpr_cli.allocation.registry import ALLOCATORS
from cdpr_cli.scenario.models import Scenario

ROOT = Path(__file__).resolve().parent.parent


def test_reference_is_up_to_date() -> None:
    text, _ = docs.render_reference()
    current = (ROOT / "docs" / "scenario.md").read_text(encoding="utf-8")
    assert current == text, (
        "docs/scenario.md is stale: regenerate it with `python -m cdpr_cli.docs`"
    )


def test_every_field_is_documented() -> None:
    _, undocumented = docs.render_reference()
    assert undocumented == [], f"fields without a docstring entry: {undocumented}"


def _all_fields(model: type[BaseModel]) -> set[str]:
    found: set[str] = set()
    for m, _ in docs._walk(model):
        found |= {f"{m.__name__}.{name}" for name in m.model_fields}
    return found


def test_reference_lists_every_field_and_default() -> None:
    """Independent of the renderer: every model field and allocator option has a row."""
    text, _ = docs.render_reference()
    fields = _all_fields(Scenario)
    assert "Robot.cables" in fields and "Noise.pose_std" in fields  # the walk reaches leaves
    for qualified in fields:
        model, name = qualified.split(".")
        section = text.split(f"\n## {model}\n", 1)[1].split("\n## ", 1)[0]
        assert f"| `{name}` |" in section, qualified
    for spec in ALLOCATORS.entries:
        section = text.split(f"### `{spec.name}`", 1)[1].split("\n### ", 1)[0]
        for name in spec.options.model_fields:
            assert f"| `{name}` |" in section, (spec.name, name)
    # a default taken from the model, not typed by hand
    assert "| `dt` | number > 0 | `0.001` |" in text
    assert "| `boundary_layer` | number > 0 | `0.05` |" in text


def test_check_mode_detects_a_stale_file(tmp_path: Path) -> None:
    target = tmp_path / "scenario.md"
    assert docs.main([str(target)]) == 0
    assert docs.main(["--check", str(target)]) == 0
    target.write_text(target.read_text() + "edited by hand\n")
    assert docs.main(["--check", str(target)]) == 1


@pytest.mark.parametrize(("text", "expected"), [
    ("x\n\nAttributes\n----------\na, b : Vec3\n    Two\n    lines.\nc : int\n",
     {"a": "Two lines.", "b": "Two lines.", "c": ""}),
    ("no sections", {}),
])
def test_attribute_docs_parses_numpy_sections(text: str, expected: dict[str, str]) -> None:
    cls = type("C", (), {"__doc__": text})
    assert docs.attribute_docs(cls) == expected
