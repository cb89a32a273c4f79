"""The package's layers point one way: read every import with ``ast`` and fail on an arrow
pointing up, or on two top-level parts importing each other.

Imports under ``if TYPE_CHECKING:`` are annotations, not dependencies, and are skipped;
imports inside functions count (they run).
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "cdpr_cli"

BASE = {"errors", "registry", "plugins", "compose", "cache", "_clock", "jit", "versions", "bundled",
        "trajectory", "__init__"}
"""Top-level modules everything may use (they import only each other)."""

LAYERS: list[set[str]] = [
    BASE,
    {"model", "allocation", "io"},
    {"plant", "controllers", "sensing"},
    {"scenario", "budget"},
    {"sim"},
    {"study", "report", "workspace", "importers"},
    {"cli", "docs", "__main__", "api", "results", "kinematics"},
]
"""Bottom to top. A part may import its own layer's parts (one way only) and any below."""

APART = {("workspace", "sim")}
"""Pairs that may not import each other although the layers allow it: the workspace's
analyses use the model, never the simulator."""


def _part(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "cdpr_cli" and len(parts) > 1 else None


def _imports(text: str, package: list[str]) -> list[tuple[str, int]]:
    """``(module, line)`` of every import in ``text``, a module of package ``package``."""
    tree = ast.parse(text)
    typing_only: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            typing_only.update(id(n) for n in ast.walk(node))
    found = []
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            found += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                found.append((".".join(base + ([node.module] if node.module else [])),
                              node.lineno))
            else:
                found.append((node.module or "", node.lineno))
    return found


def _edges() -> dict[tuple[str, str], list[str]]:
    edges: dict[tuple[str, str], list[str]] = defaultdict(list)
    for path in sorted(PACKAGE.rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        rel = path.relative_to(PACKAGE.parent).with_suffix("").parts
        src = _part(".".join(rel))
        package = list(rel if rel[-1] == "__init__" else rel[:-1])
        for module, line in _imports(path.read_text(), package):
            dst = _part(module)
            if src and dst and dst != src:
                edges[(src, dst)].append(f"{path.relative_to(PACKAGE.parent)}:{line}")
    return edges


def _layer(part: str) -> int:
    for i, layer in enumerate(LAYERS):
        if part in layer:
            return i
    raise AssertionError(f"cdpr_cli/{part} is in no layer of tests/test_layers.py")


def test_every_arrow_points_down() -> None:
    up = [f"{src} -> {dst} ({', '.join(where)})" for (src, dst), where in _edges().items()
          if _layer(dst) > _layer(src)]
    assert not up, "imports pointing up a layer:\n" + "\n".join(up)


def test_parts_kept_apart_stay_apart() -> None:
    found = [f"{src} -> {dst} ({', '.join(where)})" for (src, dst), where in _edges().items()
             if (src, dst) in APART or (dst, src) in APART]
    assert not found, "\n".join(found)


def test_no_two_parts_import_each_other() -> None:
    edges = _edges()
    both = sorted({tuple(sorted(pair)) for pair in edges if pair[::-1] in edges})
    assert not both, "parts importing each other: " + ", ".join(f"{a} <-> {b}" for a, b in both)


def test_the_reader_counts_function_imports_and_skips_annotations() -> None:
    text = ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
            "    from cdpr_cli.sim import loop\n"
            "def f():\n    from cdpr_cli.sim.runner import simulate\n"
            "from ..plant import base\n")
    assert [m for m, _ in _imports(text, ["cdpr_cli", "model"])] == [
        "typing", "cdpr_cli.plant", "cdpr_cli.sim.runner"]
