"""``cdpr sweep`` and the report's 3-D viewer on motion patterns.

Oracles: a sweep's summary row equals the errors recomputed with NumPy from the case's
own results file (``max |X - X_d|`` and the RMS per free coordinate); its columns are the
pattern's coordinates only.
"""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from cdpr_cli.model.motion import COORDINATES

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def _cdpr(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=900)


@pytest.mark.slow
def test_sweep_of_a_planar_robot_names_its_columns_by_the_pattern(tmp_path: Path) -> None:
    out = tmp_path / "sw"
    r = _cdpr("sweep", str(SCENARIOS / "planar4.yaml"), "-p", "robot.platform.mass=5,10",
              "--set", "simulation.duration=1.0", "-o", str(out), "-j", "1", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    dofs = ("x", "y", "phi_z")
    assert "| group | cases | failed | median rmse_x | median rmse_y | median rmse_phi_z |" \
        in r.stdout
    with open(out / "summary.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    head = list(rows[0])
    assert [c for c in head if c.startswith(("me_", "rmse_"))] == [
        *(f"me_{d}" for d in dofs), *(f"rmse_{d}" for d in dofs)]
    assert [row["robot.platform.mass"] for row in rows] == ["5", "10"]
    for row in rows:
        assert row["status"] == "complete"
        with h5py.File(out / row["file"]) as f:
            e = f["state/pose"][:] - f["reference/pose"][:]
            assert float(f["robot/mass"][()]) == float(row["robot.platform.mass"])
        for d in dofs:
            i = COORDINATES.index(d)
            assert float(row[f"me_{d}"]) == np.max(np.abs(e[:, i]))
            np.testing.assert_allclose(float(row[f"rmse_{d}"]), np.sqrt(np.mean(e[:, i] ** 2)),
                                       rtol=1e-12, atol=0)
    assert (out / "report" / "report.html").is_file()
