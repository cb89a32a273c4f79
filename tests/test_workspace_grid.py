"""Nodes grids (``--grid nodes``) and CASPR's IROS 2016 Table I case against an LP.

The oracle of wrench closure is SciPy's HiGHS LP ``max s : W tau = 0, s <= tau <= 1``
(closure iff s > 0), on wrench matrices built here with NumPy from the scenario's
points and SciPy's rotation, not with cdpr's geometry kernels.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

from cdpr_cli.importers.caspr import pose_from_caspr
from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.workspace.grid import build_grid, compute_map
from cdpr_cli.workspace.robot import WorkspaceRobot

ROOT = Path(__file__).resolve().parents[1]
IPANEMA2 = ROOT / "scenarios" / "robots" / "ipanema2.yaml"


def test_nodes_include_the_bounds_and_reproduce_caspr_counts() -> None:
    grid = build_grid((-4.0, -3.0, 2.0), (4.0, 3.0, 4.0), (0.1, 0.1, 1.0), "nodes")
    assert grid.shape == (81, 61, 3) and grid.n_points == 14_823
    assert grid.x[0] == -4.0 and grid.x[-1] == 4.0 and grid.y[-1] == 3.0
    np.testing.assert_array_equal(grid.z, [2.0, 3.0, 4.0])
    np.testing.assert_allclose(np.diff(grid.x), 0.1, atol=1e-12)
    np.testing.assert_allclose(grid.spacing, [0.1, 0.1, 1.0])
    cells = build_grid((-4.0, -3.0, 2.0), (4.0, 3.0, 4.0), (0.1, 0.1, 1.0))
    assert cells.shape == (80, 60, 2) and cells.x[0] == pytest.approx(-3.95)
    with pytest.raises(ValueError, match="grid kind"):
        build_grid((0, 0, 0), (1, 1, 1), 0.5, "corners")


def test_caspr_orientation_conversion() -> None:
    """CASPR's SPATIAL_EULER_XYZ (30, -30, 5) deg is R = Rx Ry Rz (SciPy intrinsic "XYZ");
    the converted angles give the same R in cdpr's convention R = Rz Ry Rx."""
    q = np.array([0, 0, 0, *np.radians([30.0, -30.0, 5.0])])
    phi = np.asarray(pose_from_caspr(q))[3:]
    R_caspr = Rotation.from_euler("XYZ", [30.0, -30.0, 5.0], degrees=True).as_matrix()
    R_cdpr = Rotation.from_euler("ZYX", phi[::-1]).as_matrix()
    np.testing.assert_allclose(R_cdpr, R_caspr, atol=1e-14)


def lp_closure(base: np.ndarray, platform: np.ndarray, pose: np.ndarray) -> float:
    R = Rotation.from_euler("ZYX", pose[5:2:-1]).as_matrix()
    r = platform @ R.T
    d = base - (r + pose[:3])
    u = d / np.linalg.norm(d, axis=1, keepdims=True)
    W = np.vstack([u.T, np.cross(r, u).T])
    m = W.shape[1]
    # variables [tau, s]: maximise s, W tau = 0, s - tau_i <= 0, 0 <= tau <= 1
    res = linprog(np.r_[np.zeros(m), -1.0], A_ub=np.hstack([-np.eye(m), np.ones((m, 1))]),
                  b_ub=np.zeros(m), A_eq=np.hstack([W, np.zeros((6, 1))]), b_eq=np.zeros(6),
                  bounds=[(0, 1)] * m + [(None, None)], method="highs")
    assert res.status == 0
    return float(-res.fun)


def test_table1_closure_nodes_agree_with_lp() -> None:
    """CASPR Table I (IPAnema 2, cable set 1, (30, -30, 5) deg, 81 x 61 x 3 nodes): the
    closure verdict of 1,500 random nodes equals the LP's (s > 1e-9); both verdicts
    occur. The whole set is checked by ``benchmarks/bench_analyses.py``."""
    sc = load_scenario(IPANEMA2).model
    robot = WorkspaceRobot.from_scenario(sc)
    grid = build_grid((-4.0, -3.0, 2.0), (4.0, 3.0, 4.0), (0.1, 0.1, 1.0), "nodes")
    phi = np.asarray(pose_from_caspr([0, 0, 0, *np.radians([30.0, -30.0, 5.0])]))[3:]
    wmap = compute_map(robot, grid, [phi], criterion="wrench_closure")
    closure = wmap.feasible.reshape(-1)
    idx = np.random.default_rng(0).choice(grid.n_points, 1500, replace=False)
    base = np.array([c.base for c in sc.robot.cables])
    platform = np.array([c.platform for c in sc.robot.cables])
    pos = grid.positions(idx)
    lp = np.array([lp_closure(base, platform, np.r_[p, phi]) > 1e-9 for p in pos])
    assert np.array_equal(lp, closure[idx])
    assert 300 < np.count_nonzero(lp) < 1200


def test_cli_grid_nodes(tmp_path: Path) -> None:
    out = tmp_path / "t1.h5"
    done = subprocess.run(
        [sys.executable, "-m", "cdpr_cli", "workspace", str(IPANEMA2), "--criterion",
         "wrench_closure", "--grid", "nodes", "--bounds", "-4,-3,2,4,3,4", "--resolution",
         "0.1,0.1,1", "--orientations", "0.5505123725098127,-0.494899064995053,"
         "-0.1985361366788301", "-o", str(out)], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "81 x 61 x 3 = 14,823 nodes" in done.stdout
    with h5py.File(out) as f:
        assert f["axes"].attrs["grid"] == "nodes"
        assert f["axes/x"][0] == -4.0 and f["axes/x"][-1] == 4.0
        n = int(np.count_nonzero(f["feasible_all"][()]))
    assert f"{n:,} points" in done.stdout
    bad = subprocess.run([sys.executable, "-m", "cdpr_cli", "workspace", str(IPANEMA2),
                          "--grid", "corners", "-o", str(tmp_path / "x.h5")],
                         capture_output=True, text=True, cwd=tmp_path)
    assert bad.returncode == 2 and "--grid:0:0: workspace.grid" in bad.stderr
