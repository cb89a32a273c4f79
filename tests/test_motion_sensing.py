"""Encoder sensing on motion patterns, through ``cdpr run``: forward kinematics solves for
the pattern's n free coordinates (the locked ones are held at the initial pose).

Oracle: the plant's true pose. Noise-free, unrounded encoders (``resolution: 0``) give
lengths that only the true pose explains (n free coordinates, m >= n cables in general
position), so FK and the EKF must reproduce it to the solver's tolerance.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from cdpr_cli.model.motion import COORDINATES

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.mark.parametrize("sensing", ["encoders", "ekf"])
@pytest.mark.parametrize(("name", "locked"), [
    ("planar4", ("z", "phi_x", "phi_y")),
    ("point_xz", ("y", "phi_x", "phi_y", "phi_z")),
    ("spherical", ("x", "y", "z")),
])
def test_noise_free_encoders_reproduce_the_true_pose(name: str, locked: tuple[str, ...],
                                                     sensing: str, tmp_path: Path) -> None:
    out = tmp_path / "run.h5"
    r = subprocess.run([sys.executable, "-m", "cdpr_cli", "run", str(SCENARIOS / f"{name}.yaml"),
                        "--set", f"sensing.type={sensing}", "--set", "sensing.resolution=0",
                        "--set", "simulation.duration=3.0", "-o", str(out), "-q"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    with h5py.File(out) as f:
        pose, measured = f["state/pose"][:], f["measured/pose"][:]
        status = f["sensing/fk_status"][:]
        lengths, true_lengths = f["sensing/lengths"][:], f["cables/length"][:]
    assert np.all(status == 0)  # every solve converged
    np.testing.assert_allclose(lengths, true_lengths, rtol=0, atol=1e-12)
    assert np.max(np.abs(measured - pose)) < 1e-9
    for c in locked:  # held exactly, never estimated
        i = COORDINATES.index(c)
        assert np.all(measured[:, i] == pose[0, i])
    assert np.min(np.ptp(pose[:, [i for i in range(6) if COORDINATES[i] not in locked]],
                         axis=0)) > 1e-3  # the robot moved in every free coordinate
