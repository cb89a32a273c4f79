"""Numbers that a scenario, a ``--set`` or a sweep file may hold, however absurd: each is
refused by ``validate`` with its file, line and field (exit 2), and ``run`` refuses it the
same way, never an internal error (exit 70) or a crash in the loop."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
ELASTIC = ("--set", "robot.cable_model={type: elastic}", "--set", "robot.winches={}",
           "--set", "simulation.substeps=8")
SHORT = ("--set", "simulation.duration=0.05")
LOCATED = re.compile(r"^(error: )?\S+:\d+:\d+: \S+: .+$")


def _cdpr(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def _refused(r: subprocess.CompletedProcess[str], field: str) -> None:
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr, r.stderr
    if r.stderr.startswith("error: run of "):  # run's resource limits: the run, not a field
        assert "refused" in r.stderr and "--allow-large" in r.stderr
        return
    lines = [ln for ln in r.stderr.splitlines() if field in ln]
    assert lines and all(LOCATED.match(ln) for ln in lines), r.stderr


@pytest.mark.parametrize("extra, field", [
    (("--set", "sensing={type: state, delay: 1000000000000}"), "simulation"),  # memory budget
    (("--set", "sensing={type: state, delay: 100000000000000000000}"), "sensing.delay"),
    (("--set", f"sensing={{type: state, delay: {2**63 - 1}}}"), "sensing.delay"),
    ((*ELASTIC, "--set", "robot.cable_model.EA=1e308"), "robot.cable_model.EA"),
    ((*ELASTIC, "--set", "robot.cables.0.EA=1e308"), "robot.cables.0.EA"),
    ((*ELASTIC, "--set", "robot.winches.drum_radius=1e-300"), "robot.winches.drum_radius"),
    ((*ELASTIC, "--set", "robot.winches.tension_kp=1e308"), "robot.winches.tension_kp"),
    ((*ELASTIC, "--set", "robot.winches.tension_kd=1e308"), "robot.winches.tension_kd"),
    ((*ELASTIC, "--set", "robot.winches.inertia=1e-300"), "robot.winches.inertia"),
    (("--set", "simulation.model=rigid_body", "--set", "simulation.substeps=8", "--set",
      "robot.platform={mass: 10, inertia: [[1, 0, 0], [0, 1, 0.99999999999], "
      "[0, 0.99999999999, 1]]}"), "robot.platform"),
    (("--set", "simulation.model=rigid_body", "--set", "simulation.substeps=8", "--set",
      "robot.platform={mass: 10, inertia: [1e-12, 1, 1]}"), "robot.platform"),
    (("--set", "seed=" + "9" * 5000), "seed"),
    (("--set", "robot.cables." + "9" * 5000 + ".EA=1"), "robot.cables"),
])
def test_validate_and_run_refuse_absurd_numbers(extra: tuple[str, ...], field: str,
                                                tmp_path: Path) -> None:
    _refused(_cdpr("validate", str(CASE1), *extra, cwd=tmp_path), field)
    _refused(_cdpr("run", str(CASE1), *extra, *SHORT, "-o", "r.h5", cwd=tmp_path), field)
    assert not list(tmp_path.glob("r*.h5"))


def test_the_physical_extremes_still_run(tmp_path: Path) -> None:
    """The ends of the ranges are accepted, and a run with them ends without a crash."""
    r = _cdpr("run", str(CASE1), *ELASTIC, *SHORT, "--set",
              "robot.winches={drum_radius: 10, inertia: 1e6, tension_kp: 0, tension_kd: 0}",
              "--set", "robot.cable_model={type: elastic, EA: 1}", "-o", "r.h5", "-q",
              cwd=tmp_path)
    assert r.returncode in (0, 1), r.stderr
    assert "internal error" not in r.stderr and "Traceback" not in r.stderr


def test_a_5000_digit_integer_in_a_scenario_file_is_located(tmp_path: Path) -> None:
    text = CASE1.read_text(encoding="utf-8")
    lines = text.splitlines()
    row = next(i for i, ln in enumerate(lines) if ln.startswith("seed:"))
    lines[row] = "seed: " + "9" * 5000
    path = tmp_path / "big.yaml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    r = _cdpr("validate", str(path), cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith(f"{path}:{row + 1}:7: ") and "5,000 digits" in r.stderr
    assert len(r.stderr) < 500  # the number is not echoed back


def test_a_5000_digit_integer_in_a_sweep_file_is_located(tmp_path: Path) -> None:
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(f"schema_version: 1\nname: big\nbase: {CASE1}\ngrid:\n"
                     f"  seed: [1, {'9' * 5000}]\n", encoding="utf-8")
    r = _cdpr("sweep", str(sweep), "--dry-run", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert f"{sweep}:5:13: " in r.stderr and "5,000 digits" in r.stderr
    assert "Traceback" not in r.stderr
