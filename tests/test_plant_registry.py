"""Plant-model registry: names, codes, validation errors, results-file datasets."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from cdpr_cli.errors import ScenarioError, UnknownNameError
from cdpr_cli.io.writer import CABLE_MODEL_SERIES
from cdpr_cli.plant.registry import (
    CABLE_MODELS,
    PAPER,
    RIGID_BODY,
    get_plant,
    plant_names,
)
from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.sim.runner import build_setup_of, run_scenario

ROOT = Path(__file__).resolve().parents[1]


def test_registry_names_and_codes() -> None:
    assert plant_names() == ["paper", "rigid_body"]
    assert get_plant("paper").code == PAPER and get_plant("rigid_body").code == RIGID_BODY
    with pytest.raises(UnknownNameError, match="available: paper, rigid_body"):
        get_plant("newton")



def test_cable_models_record_only_series_the_writer_knows() -> None:
    # the writer writes a cable model's series from this one list: a name outside it would
    # be dropped from every results file without a word
    for spec in CABLE_MODELS:
        assert set(spec.series) <= set(CABLE_MODEL_SERIES), spec.name
    assert {s for spec in CABLE_MODELS for s in spec.series} == set(CABLE_MODEL_SERIES)

def test_setup_carries_plant_and_controller_models(case1_path: Path) -> None:
    setup = build_setup_of(load_scenario(case1_path).model)
    assert setup.plant.model == PAPER and setup.controller_plant.model == PAPER
    setup = build_setup_of(load_scenario(case1_path, ["simulation.model=rigid_body"]).model)
    assert setup.plant.model == RIGID_BODY and setup.controller_plant.model == RIGID_BODY
    setup = build_setup_of(load_scenario(
        case1_path, ["simulation.model=rigid_body", "controller.model=paper"]).model)
    assert setup.plant.model == RIGID_BODY and setup.controller_plant.model == PAPER


@pytest.mark.parametrize("field", ["simulation.model", "controller.model"])
def test_unknown_model_is_a_located_error(case1_path: Path, field: str) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(case1_path, [f"{field}=newton"])
    (issue,) = info.value.issues
    assert issue.path == field
    assert "unknown model 'newton'; available: paper, rigid_body" in issue.message


def test_validate_reports_bad_model_with_line_and_exit_2(tmp_path: Path) -> None:
    text = (ROOT / "scenarios" / "case1.yaml").read_text().replace(
        "model: paper ", "model: euler ")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "model: euler" in s)
    out = subprocess.run([sys.executable, "-m", "cdpr_cli", "validate", str(path)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert f"bad.yaml:{line}:" in out.stderr and "simulation.model" in out.stderr
    assert "Traceback" not in out.stderr


def test_results_file_has_angular_velocity(case1_path: Path, tmp_path: Path) -> None:
    """``state/angular_velocity`` = E(phi) phi_dot of the recorded state (world frame)."""
    from cdpr_cli.plant.mujoco_oracle import euler_rate_matrix

    loaded = load_scenario(case1_path, ["simulation.model=rigid_body",
                                        "trajectory=[{type: line, duration: 0.3, "
                                        "to: [1.0, 1.0, 0.6, 0.3, -0.2, 0.1]}]"])
    summary = run_scenario(loaded, tmp_path / "r.h5")
    with h5py.File(summary.path) as f:
        omega = f["state/angular_velocity"][:]
        pose, vel = f["state/pose"][:], f["state/velocity"][:]
        assert f["state/angular_velocity"].attrs["units"].startswith("rad/s")
    assert omega.shape == (301, 3)
    expect = np.einsum("kij,kj->ki", np.array([euler_rate_matrix(p[3:]) for p in pose]),
                       vel[:, 3:])
    np.testing.assert_allclose(omega, expect, atol=1e-12)
    assert np.abs(omega).max() > 0.01
