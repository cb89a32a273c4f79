"""``cdpr import caspr`` through the real command line."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT / "scenarios" / "robots" / "caspr"  # CASPR's model files, shipped (BSD-3)
ISSUE = re.compile(r"^error: (?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (?P<path>\S+): .+$")


def cdpr(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)


def test_import_writes_a_valid_scenario(tmp_path: Path) -> None:
    d = REF / "CAROCA"
    out = tmp_path / "caroca.yaml"
    res = cdpr("import", "caspr", d / "CAROCA_bodies.xml", d / "CAROCA_cables.xml",
               "--trajectories", d / "CAROCA_trajectories.xml", "--trajectory", "traj_1",
               "-o", out)
    assert res.returncode == 0, res.stderr
    assert res.stdout == ""
    assert "Traceback" not in res.stderr
    val = cdpr("validate", out)
    assert val.returncode == 0, val.stderr
    assert "ok (CAROCA, 8 cables, 20 s)" in val.stdout
    again = cdpr("import", "caspr", d / "CAROCA_bodies.xml", d / "CAROCA_cables.xml", "-o", out)
    assert again.returncode == 2 and "--force" in again.stderr
    to_stdout = cdpr("import", "caspr", d / "CAROCA_bodies.xml", d / "CAROCA_cables.xml")
    assert to_stdout.returncode == 0 and to_stdout.stdout.startswith("schema_version: 1\n")


def test_refusal_exit_2_with_file_and_line() -> None:
    d = REF / "CAROCA"
    cables = d / "CAROCA_cables.xml"
    res = cdpr("import", "caspr", d / "CAROCA_bodies.xml", cables, "--cable-set", "nope")
    assert res.returncode == 2
    assert res.stdout == "" and "Traceback" not in res.stderr
    first = res.stderr.splitlines()[0]
    m = ISSUE.match(first)
    assert m, res.stderr
    assert m["file"] == str(cables)
    assert "<cables" in cables.read_text().splitlines()[int(m["line"]) - 1]
    assert "unknown cable set 'nope'; available: original, with_rotating_pulleys" in first
