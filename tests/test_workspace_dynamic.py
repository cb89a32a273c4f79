"""Dynamic-feasible workspace (``cdpr_cli.workspace.dynamic``) against an independent LP.

The oracle enumerates every corner of both boxes (translational velocity included),
writes the inverse-dynamics wrench from Newton-Euler in the paper's convention
(``U_F = m (a + alpha x r + omega x (omega x r) - g)``, ``U_M = T alpha + omega x
(T omega) + r x U_F``, ``r = R c``) with NumPy and SciPy's rotation, builds W with
NumPy, and asks SciPy's HiGHS whether ``W tau = U``, ``tau_min <= tau <= tau_max`` is
feasible for each corner.
"""

from __future__ import annotations

import subprocess
import sys
from itertools import product
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.workspace.dynamic import DynamicBoxes
from cdpr_cli.workspace.robot import WorkspaceRobot

ROOT = Path(__file__).resolve().parents[1]
VEL = np.array([0.2, 0.0, 0.0, 0.6, 0.6, 0.6])   # 16 corners
ACC = np.array([1.5, 0.0, 1.5, 2.0, 0.0, 2.0])   # 16 corners


def corners(half: np.ndarray) -> np.ndarray:
    axes = [(-h, h) if h > 0 else (0.0,) for h in half]
    return np.array(list(product(*axes)))


def oracle_feasible(sc, pose: np.ndarray, vel: np.ndarray, acc: np.ndarray) -> bool:
    robot = sc.robot
    m = robot.platform.mass
    T = np.array(robot.platform.inertia_matrix())
    c = np.array(robot.platform.com or (0.0, 0.0, 0.0))
    g = np.array(sc.gravity)
    R = Rotation.from_euler("ZYX", pose[5:2:-1]).as_matrix()
    base = np.array([cb.base for cb in robot.cables])
    arm = np.array([cb.platform for cb in robot.cables]) @ R.T
    d = base - (arm + pose[:3])
    u = d / np.linalg.norm(d, axis=1, keepdims=True)
    W = np.vstack([u.T, np.cross(arm, u).T])
    lo, hi = robot.tension.bounds(len(base))
    r = R @ c
    for v in corners(vel):
        w = v[3:]
        for a in corners(acc):
            al = a[3:]
            F = m * (a[:3] + np.cross(al, r) + np.cross(w, np.cross(w, r)) - g)
            M = T @ al + np.cross(w, T @ w) + np.cross(r, F)
            res = linprog(np.zeros(len(base)), A_eq=W, b_eq=np.r_[F, M],
                          bounds=list(zip(lo, hi, strict=True)), method="highs")
            if res.status != 0:
                return False
    return True


@pytest.mark.parametrize("scenario, overrides", [
    ("scenarios/case1.yaml", []),                     # box inertia, centre of mass at origin
    ("scenarios/robots/cogiro.yaml", []),             # full inertia, offset centre of mass
    ("scenarios/robots/cogiro.yaml", ["robot.platform.com=[0, 0, 0]"]),  # full inertia only
])
def test_dynamic_margin_agrees_with_lp_at_random_poses(scenario: str, overrides: list[str]
                                                       ) -> None:
    sc = load_scenario(ROOT / scenario, overrides=overrides).model
    robot = WorkspaceRobot.from_scenario(sc)
    box = sc.workspace.bounds if sc.workspace and sc.workspace.bounds else sc.robot.frame
    rng = np.random.default_rng(5)
    n = 14
    poses = np.column_stack([rng.uniform(box.min, box.max, (n, 3)),
                             rng.uniform(-0.15, 0.15, (n, 3))])
    res = DynamicBoxes(VEL, ACC).margin(poses, robot)
    checked = 0
    verdicts = []
    for pose, mg in zip(poses, res.margin, strict=True):
        if abs(mg) < 1e-6:  # within rounding of the boundary: either verdict is right
            continue
        lp = oracle_feasible(sc, pose, VEL, ACC)
        assert lp == (mg >= 0), (pose, mg)
        verdicts.append(lp)
        checked += 1
    assert checked >= n - 1
    assert any(verdicts) and not all(verdicts), verdicts  # both verdicts occur


def test_dynamic_is_inside_static_and_zero_boxes_are_static() -> None:
    from cdpr_cli.workspace.grid import build_grid, compute_map

    sc = load_scenario(ROOT / "scenarios" / "case1.yaml").model
    robot = WorkspaceRobot.from_scenario(sc)
    grid = build_grid((0, 0, 0), (2, 2, 4), 0.25)
    static = compute_map(robot, grid, [(0, 0, 0)], criterion="wrench_feasible")
    zero = compute_map(robot, grid, [(0, 0, 0)], criterion="dynamic_feasible")
    np.testing.assert_array_equal(zero.margin, static.margin)
    dyn = compute_map(robot, grid, [(0, 0, 0)], criterion="dynamic_feasible",
                      velocity_box=VEL, acceleration_box=ACC)
    assert np.all(dyn.margin <= static.margin + 1e-9)
    assert 0 < np.count_nonzero(dyn.feasible) < np.count_nonzero(static.feasible)
    assert DynamicBoxes(VEL, ACC).n_corners(robot) == 8 * 1  # omega corners; acc folded
    with pytest.raises(ValueError, match="velocity box"):
        DynamicBoxes(np.array([1.0, -1, 0, 0, 0, 0]))


def test_cli_dynamic_feasible(tmp_path: Path) -> None:
    out = tmp_path / "dyn.h5"
    cmd = [sys.executable, "-m", "cdpr_cli", "workspace", str(ROOT / "scenarios" / "case1.yaml"),
           "--criterion", "dynamic_feasible+interference_free", "--resolution", "0.25",
           "--velocity-box", "0,0,0,0.6,0.6,0.6", "--acceleration-box", "1.5,0,1.5,2,0,2",
           "-o", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "dynamic boxes (from --velocity-box" in done.stdout
    with h5py.File(out) as f:
        np.testing.assert_array_equal(f.attrs["acceleration_box"], ACC)
        assert f.attrs["criterion"] == "dynamic_feasible+interference_free"
        assert "fails" in f
    path_boxes = subprocess.run([*cmd[:7], "-o", str(tmp_path / "p.h5")], capture_output=True,
                                text=True, cwd=tmp_path)
    assert path_boxes.returncode == 0, path_boxes.stderr
    assert "from the reference path's largest" in path_boxes.stdout
    bad = subprocess.run([*cmd[:7], "--velocity-box", "1,2,3", "-o", str(tmp_path / "b.h5")],
                         capture_output=True, text=True, cwd=tmp_path)
    assert bad.returncode == 2 and "--velocity-box:0:0: workspace.velocity_box" in bad.stderr
