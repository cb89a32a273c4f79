"""Every bundled scenario and robot preset, and every CASPR reference model imported,
through the command line as a user types it: ``validate``, a shortened ``run`` and
``compare`` with two allocators."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
BUNDLED = sorted(SCENARIOS.glob("*.yaml")) + sorted((SCENARIOS / "robots").glob("*.yaml"))
CASPR = ROOT / "scenarios" / "robots" / "caspr"  # CASPR's model files, shipped (BSD-3)
SHORT = ("--set", "simulation.duration=0.3")


def _cdpr(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def _check_as_a_user(scenario: Path, tmp_path: Path) -> None:
    r = _cdpr("validate", str(scenario), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert f"{scenario}: ok" in r.stdout
    assert "internal error" not in r.stderr and "Traceback" not in r.stderr
    r = _cdpr("run", str(scenario), *SHORT, "-o", "run.h5", "-q", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    with h5py.File(tmp_path / "run.h5") as f:
        assert f.attrs["status"] == "complete"
        assert f["time"].shape[0] >= 2
    r = _cdpr("compare", str(scenario), "--allocators", "bvls,nullspace", *SHORT, "-o", "rep",
              cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "/bvls" in r.stdout and "/nullspace" in r.stdout
    assert (tmp_path / "rep" / "report.md").is_file()


@pytest.mark.slow
@pytest.mark.parametrize("scenario", BUNDLED, ids=lambda p: str(p.relative_to(SCENARIOS)))
def test_bundled_scenario_validates_runs_and_compares(scenario: Path, tmp_path: Path) -> None:
    _check_as_a_user(scenario, tmp_path)


def test_validate_reports_every_file_of_the_presets(tmp_path: Path) -> None:
    r = _cdpr("validate", *map(str, BUNDLED), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    for scenario in BUNDLED:
        assert f"{scenario}: ok" in r.stdout
    assert "internal error" not in r.stderr


def _caspr_models() -> list[Path]:
    return sorted(d for d in CASPR.iterdir()
                  if d.is_dir() and (d / f"{d.name}_bodies.xml").is_file())


def _importable(folder: Path) -> bool:
    """Whether the importer takes the model (single-body, spatial joint)."""
    text = (folder / f"{folder.name}_bodies.xml").read_text()
    return "SPATIAL_EULER_XYZ" in text


@pytest.mark.slow
@pytest.mark.parametrize("folder", [d for d in _caspr_models() if _importable(d)],
                         ids=lambda d: d.name)
def test_imported_caspr_model_validates_runs_and_compares(folder: Path, tmp_path: Path) -> None:
    name = folder.name
    args = ["import", "caspr", str(folder / f"{name}_bodies.xml"),
            str(folder / f"{name}_cables.xml"), "-o", "imported.yaml"]
    r = _cdpr(*args, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    _check_as_a_user(tmp_path / "imported.yaml", tmp_path)


@pytest.mark.parametrize("name", ["ipanema1", "robots/ipanema1", "robots/ipanema1.yaml",
                                  "case1"])
def test_bundled_presets_are_reachable_by_name(name: str, tmp_path: Path) -> None:
    r = _cdpr("validate", name, cwd=tmp_path)  # tmp_path holds no such file
    assert r.returncode == 0, r.stderr
    assert f"{name}: ok" in r.stdout


def test_unknown_name_lists_the_bundled_names(tmp_path: Path) -> None:
    r = _cdpr("run", "ipanema9", cwd=tmp_path)
    assert r.returncode == 2
    assert "no such file" in r.stderr
    for name in ["case1", "cogiro", "robots/ipanema1", "robots/caroca"]:
        assert name in r.stderr
    assert "Traceback" not in r.stderr


def test_the_readme_import_example_runs_from_the_clone_root(tmp_path: Path) -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = readme.split("$ cdpr import caspr ", 1)[1].split("\nwrote ", 1)[0]
    args = block.replace("\\\n", " ").split()
    assert args[-2] == "-o"
    for arg in args[:-2]:
        assert (ROOT / arg).is_file(), arg  # the model files ship with the project
    r = _cdpr("import", "caspr", *[str(ROOT / a) for a in args[:-2]], "-o", "out.yaml",
              cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert _cdpr("validate", "out.yaml", cwd=tmp_path).returncode == 0
    assert subprocess.run(["git", "check-ignore", "-q", args[-1]], cwd=ROOT).returncode == 0
