"""``cdpr validate`` through the real command line (a subprocess, as a user runs it)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
BASE = CASE1.read_text(encoding="utf-8")
ISSUE_LINE = re.compile(
    r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (?P<path>[\w.]+): (?P<msg>.+)$"
)


def cdpr(*args: str) -> subprocess.CompletedProcess[str]:
    """Run ``python -m cdpr_cli ARGS`` from the repository root."""
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=300)


def write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_shipped_scenarios_are_valid() -> None:
    out = cdpr("validate", "scenarios/case1.yaml", "scenarios/case2.yaml")
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == [
        "scenarios/case1.yaml: ok (case1-nominal, 8 cables, 20 s)",
        "scenarios/case2.yaml: ok (case2-disturbed, 8 cables, 20 s)",
    ]
    assert out.stderr == ""


def test_bad_file_exit_2_with_positions(tmp_path: Path) -> None:
    text = BASE.replace("mass: 10.0", "mass: 0").replace("switching: sat", "switching: tanh")
    bad = write(tmp_path, "bad.yaml", text)
    out = cdpr("validate", bad)
    assert out.returncode == 2
    assert out.stdout == ""
    lines = out.stderr.splitlines()
    parsed = [ISSUE_LINE.match(line) for line in lines]
    assert all(parsed), out.stderr
    got = [(m["file"], int(m["line"]), m["path"]) for m in parsed if m]
    rows = text.splitlines()
    mass_line = next(i for i, row in enumerate(rows, 1) if "mass: 0" in row)
    law_line = next(i for i, row in enumerate(rows, 1) if "switching: tanh" in row)
    assert got == [(bad, mass_line, "robot.platform.mass"),
                   (bad, law_line, "controller.switching")]
    assert "Traceback" not in out.stderr + out.stdout


def test_good_and_bad_files_together(tmp_path: Path) -> None:
    bad = write(tmp_path, "bad.yaml", BASE.replace("method: bvls", "method: simplex"))
    out = cdpr("validate", "scenarios/case1.yaml", bad)
    assert out.returncode == 2
    assert out.stdout.splitlines() == ["scenarios/case1.yaml: ok (case1-nominal, 8 cables, 20 s)"]
    [line] = out.stderr.splitlines()
    m = ISSUE_LINE.match(line)
    assert m and m["path"] == "allocator.method"
    assert "available: bvls, improved_closed_form, min_max, nullspace" in m["msg"]


@pytest.mark.parametrize(
    ("text", "path"),
    [
        (BASE.replace("seed: 0", "seed: 0\nseed: 1"), "seed"),
        (BASE.replace("  substeps: 1", "  substeps: 1\n  dtt: 1"), "simulation.dtt"),
        (BASE.replace("schema_version: 1", "schema_version: 9"), "schema_version"),
        (BASE.replace("radius: 0.5,", "radius: 0.4,"), "trajectory.2"),
        (BASE.replace("dt: 0.001", "dt: .nan"), "simulation.dt"),
        (BASE.replace("tension: {min: 0.0, max: 200.0}", "tension: {min: 9, max: 1}"),
         "robot.tension"),
    ],
)
def test_each_bad_input_through_the_cli(tmp_path: Path, text: str, path: str) -> None:
    bad = write(tmp_path, "bad.yaml", text)
    out = cdpr("validate", bad)
    assert out.returncode == 2
    [line] = out.stderr.splitlines()
    m = ISSUE_LINE.match(line)
    assert m and m["file"] == bad and m["path"] == path and int(m["line"]) > 0
    assert "Traceback" not in out.stderr


def test_yaml_syntax_error_through_the_cli(tmp_path: Path) -> None:
    bad = write(tmp_path, "bad.yaml", "schema_version: 1\nname: [x\n")
    out = cdpr("validate", bad)
    assert out.returncode == 2
    assert re.match(rf"^{re.escape(bad)}:3:1: YAML syntax error", out.stderr), out.stderr
    assert "Traceback" not in out.stderr


def test_missing_file(tmp_path: Path) -> None:
    missing = str(tmp_path / "nope.yaml")
    out = cdpr("validate", missing)
    assert out.returncode == 2
    assert out.stderr.strip() == f"{missing}:0:0: no such file"


def test_set_overrides(tmp_path: Path) -> None:
    out = cdpr("validate", "scenarios/case1.yaml", "--set", "simulation.duration=3",
               "--set", "allocator.method=pinv")
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "scenarios/case1.yaml: ok (case1-nominal, 8 cables, 3 s)"
    bad = write(tmp_path, "bad.yaml", BASE.replace("mass: 10.0", "mass: 0"))
    assert cdpr("validate", bad, "--set", "robot.platform.mass=2").returncode == 0
    out = cdpr("validate", "scenarios/case1.yaml", "--set", "simulation.dt=0")
    assert out.returncode == 2
    assert out.stderr.startswith("--set:0:0: simulation.dt: must be > 0")


def test_debug_shows_the_traceback(tmp_path: Path) -> None:
    bad = write(tmp_path, "bad.yaml", BASE.replace("mass: 10.0", "mass: 0"))
    out = cdpr("validate", bad, "--debug")
    assert out.returncode == 2
    assert "Traceback" in out.stderr and "robot.platform.mass" in out.stderr


def test_validate_does_not_import_numpy() -> None:
    code = (
        "import runpy, sys\n"
        "sys.argv = ['cdpr', 'validate', '--no-preflight', 'scenarios/case1.yaml',\n"
        "            'scenarios/case2.yaml']\n"
        "try:\n"
        "    runpy.run_module('cdpr_cli', run_name='__main__')\n"
        "except SystemExit as exc:\n"
        "    assert exc.code == 0, exc.code\n"
        "heavy = sorted(m for m in sys.modules\n"
        "               if m.split('.')[0] in ('numpy', 'scipy', 'numba', 'h5py', 'matplotlib'))\n"
        "print('HEAVY', heavy)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    assert "HEAVY []" in out.stdout


def _elastic_one_substep(tmp_path: Path) -> tuple[str, int]:
    """case1 with elastic cables and one RK4 substep (too few: run refuses it); the
    file and the 1-based line of ``substeps``."""
    text = BASE.replace("seed: 0", "seed: 0\n").rstrip() + "\n"
    text = text.replace("robot:\n", "robot:\n  cable_model: {type: elastic}\n  winches: {}\n", 1)
    path = write(tmp_path, "elastic.yaml", text)
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if "substeps: 1" in ln)
    return path, line


def test_validate_refuses_what_run_refuses_before_its_loop(tmp_path: Path) -> None:
    path, line = _elastic_one_substep(tmp_path)
    val = cdpr("validate", path)
    assert val.returncode == 2, val.stdout + val.stderr
    assert ": ok" not in val.stdout
    (issue,) = [ISSUE_LINE.match(ln) for ln in val.stderr.splitlines() if "substeps" in ln]
    assert issue is not None
    assert (issue["file"], int(issue["line"]), issue["path"]) == (path, line,
                                                                  "simulation.substeps")
    run = cdpr("run", path, "-o", str(tmp_path / "r.h5"))
    assert run.returncode == 2
    assert f"{path}:{line}:" in run.stderr  # the file's position, not the scenario's name
    assert not (tmp_path / "r.h5").exists()
    fixed = cdpr("validate", path, "--set", "simulation.substeps=8")
    assert fixed.returncode == 0, fixed.stderr


def test_validate_refuses_a_run_beyond_the_resource_limits(tmp_path: Path) -> None:
    for extra in ((), ("--no-preflight",)):
        val = cdpr("validate", *extra, str(CASE1), "--set", "simulation.dt=1e-9")
        assert val.returncode == 2
        lines = val.stderr.splitlines()
        assert lines and all(ln.startswith(f"{CASE1}:") for ln in lines), lines
        assert any("15.9 TB" in ln and "--allow-large" in ln for ln in lines), lines


@pytest.mark.parametrize("key, shown", [("~", "null"), ("3", "3"), ("on", "true")])
def test_a_key_that_is_not_a_string_is_reported_at_its_line(tmp_path: Path, key: str,
                                                            shown: str) -> None:
    text = BASE.rstrip("\n") + f"\n{key}: 1\n"
    path = write(tmp_path, "k.yaml", text)
    out = cdpr("validate", "--no-preflight", path)
    assert out.returncode == 2
    line = len(text.splitlines())
    assert f"{path}:{line}:1: a key must be a string, got {shown}" in out.stderr, out.stderr


def test_gravity_pointing_up_warns(tmp_path: Path) -> None:
    path = write(tmp_path, "g.yaml", BASE.replace("gravity: [0.0, 0.0, -9.8]",
                                                  "gravity: [0, 0, +9.8]"))
    assert "+9.8" in Path(path).read_text()
    out = cdpr("validate", "--strict", path)
    assert out.returncode == 1, out.stderr
    assert "gravity 9.8 m/s^2 points up (+z)" in out.stderr
    ok = cdpr("validate", "--strict", str(CASE1))
    assert ok.returncode == 0 and "points up" not in ok.stderr
