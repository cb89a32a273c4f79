"""``--help`` of every command: examples, POSIX usage lines; shell completion works."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

COMMANDS = [["run"], ["validate"], ["compare"], ["export"], ["workspace"], ["animate"],
            ["schema"], ["env"], ["scenarios"], ["kinematics"], ["sweep"], ["sweep", "run"],
            ["sweep", "report"], ["import"], ["import", "caspr"]]


def _help(*args: str) -> str:
    r = subprocess.run([sys.executable, "-m", "cdpr_cli", *args, "--help"], capture_output=True,
                       text=True, timeout=120, env={**os.environ, "COLUMNS": "100"})
    assert r.returncode == 0, r.stderr
    return r.stdout


@pytest.mark.parametrize("command", COMMANDS, ids=" ".join)
def test_help_has_examples_and_a_plain_usage_line(command: list[str]) -> None:
    text = _help(*command)
    assert "Examples:" in text
    usage = next(line for line in text.splitlines() if "Usage:" in line)
    assert "{" not in usage and "}" not in usage, usage
    assert "cdpr " + " ".join(command) in text.replace("python -m cdpr_cli", "cdpr")


def test_bash_completion_of_commands_and_options(tmp_path: Path) -> None:
    exe = shutil.which("cdpr", path=str(Path(sys.executable).parent))
    if exe is None:
        pytest.skip("the cdpr console script is not installed next to this Python")
    def complete(words: str) -> list[str]:
        env = {**os.environ, "_CDPR_COMPLETE": "complete_bash", "COMP_WORDS": words,
               "COMP_CWORD": str(len(words.split()) - 1)}
        r = subprocess.run([exe], env=env, capture_output=True, text=True, timeout=120,
                           cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        return r.stdout.split()
    assert complete("cdpr kin") == ["kinematics"]
    assert set(complete("cdpr run --al")) == {"--allocator", "--allow-large"}


def test_readme_and_help_examples_write_into_ignored_folders() -> None:
    """Every `-o PATH` of the README's and the --help examples lands where git ignores it."""
    import re

    root = Path(__file__).resolve().parents[1]
    texts = [(root / "README.md").read_text(encoding="utf-8")]
    texts += [_help(*c) for c in COMMANDS]
    outputs = {m for text in texts for m in re.findall(r"cdpr [^\n]*? -o (\S+)", text)}
    outputs.discard("OUT")
    assert len(outputs) >= 8, outputs
    for out in sorted(outputs):
        r = subprocess.run(["git", "check-ignore", "-q", "--no-index", out], cwd=root)
        assert r.returncode == 0, f"{out} is not ignored by git"
