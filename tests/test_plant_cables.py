"""The cascaded winch tension loop (``robot.winches: {tension_loop: cascaded}``) and its gain
design (:mod:`cdpr_cli.plant.cables`).

Oracles: the closed-loop poles of the cable-drum model linearised by central differences
of the drive's own equations, against the design ``s^2 + 2 zeta w_c s + w_c^2``; the
tension step response of a second-order system (textbook formula) against the integrated
winch; SciPy's generalised eigenvalues for the platform's fastest mode; and the case-1
goal through the CLI.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
import scipy.linalg

from cdpr_cli.errors import ScenarioError
from cdpr_cli.model.geometry import cable_lengths, wrench_matrix
from cdpr_cli.model.robot import robot_arrays
from cdpr_cli.plant.base import Plant
from cdpr_cli.plant.elastic import CASCADED, Cables, cable_forces_into, drive_of, make_work
from cdpr_cli.plant.registry import ELASTIC, PAPER
from cdpr_cli.scenario.loader import load_scenario

EA, R_DRUM, J_DRUM = 2.0e5, 0.05, 0.01  # the undamped case of docs/plant-models.md
UNDAMPED = ["robot.cable_model={type: elastic, EA: 2.0e5, damping: 0}",
            "simulation.substeps=8"]
WINCH = ("robot.winches={drum_radius: 0.05, inertia: 0.01, viscous_friction: 0, "
         "coulomb_friction: 0%s}")


def _fixed_platform(case1_path: Path, w_c: float, zeta: float, tension: float
                    ) -> tuple[Plant, Cables, np.ndarray, np.ndarray]:
    """Case 1's geometry with a platform too heavy to move (1e12 kg, no gravity), cables
    of EA = 2e5 N pre-tensioned to ``tension`` at z = 0.5 m (lengths 1.1 to 3.5 m)."""
    r = robot_arrays(load_scenario(case1_path).model)
    base, platform = r["base_points"], r["platform_points"]
    m = base.shape[0]
    inertia = 1e12 * np.eye(3)
    inv = np.linalg.inv(inertia).astype(np.float64)
    plant = Plant(1e12, inertia, inv, np.zeros(3), base, platform, np.zeros((0, 7)),
                  np.zeros(3), PAPER)
    pose = np.array([1.0, 1.0, 0.5, 0.0, 0.0, 0.0])
    L = cable_lengths(pose, base, platform)
    EAs = np.full(m, EA)
    rest0 = EAs * L / (EAs + tension)
    cab = Cables(ELASTIC, EAs, np.zeros(m), rest0, R_DRUM, J_DRUM, 0.0, 0.0, 0.01, 1e6,
                 1e6, 1.0, 0.0, False, np.zeros(m), CASCADED, w_c, zeta)
    return plant, cab, pose, L


def _drum_acc(plant: Plant, cab: Cables, pose: np.ndarray, theta: np.ndarray,
              thetad: np.ndarray, tau_d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    m = theta.shape[0]
    tau, acc = np.zeros(m), np.zeros(m)
    W = wrench_matrix(pose, plant.base, plant.platform)
    L = cable_lengths(pose, plant.base, plant.platform)
    c = cab
    cable_forces_into(W, L, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, np.concatenate([theta, thetad]), 0,
                      m, tau_d, c.EA, c.damping, c.rest0, drive_of(c), tau, acc, 0)
    return tau, acc


@pytest.mark.parametrize("w_c,zeta", [(1464.0, 2 ** -0.5), (500.0, 0.3), (3000.0, 1.5)])
def test_linearised_poles_are_the_design(case1_path: Path, w_c: float, zeta: float) -> None:
    """Every cable (rest lengths 1.1 to 3.5 m, so its own w_n = r sqrt(EA / (L0 J)) from
    115 to 185 rad/s) has the designed poles ``-zeta w_c +- j w_c sqrt(1 - zeta^2)``, to
    1e-6 relative: the state (theta, theta_dot) linearised by central differences."""
    plant, cab, pose, L = _fixed_platform(case1_path, w_c, zeta, 50.0)
    m = L.shape[0]
    zero = np.zeros(m)
    tau0, _ = _drum_acc(plant, cab, pose, zero, zero, np.zeros(m))
    want = np.sort_complex(np.roots([1.0, 2 * zeta * w_c, w_c ** 2]))
    wn = R_DRUM * np.sqrt(EA / cab.rest0 / J_DRUM)
    assert np.ptp(wn) > 50.0  # the cables really differ
    for i in range(m):
        cols = []
        for j, h in ((0, 1e-7), (1, 1e-4)):  # d/d theta_i, d/d theta_dot_i
            plus, minus = np.zeros((2, m)), np.zeros((2, m))
            plus[j, i], minus[j, i] = h, -h
            ap = _drum_acc(plant, cab, pose, plus[0], plus[1], tau0)[1][i]
            am = _drum_acc(plant, cab, pose, minus[0], minus[1], tau0)[1][i]
            cols.append((ap - am) / (2 * h))
        A = np.array([[0.0, 1.0], cols])
        got = np.sort_complex(np.linalg.eigvals(A).astype(complex))
        np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-6 * w_c)


def test_tension_step_decays_as_designed(case1_path: Path) -> None:
    """A 10 N step of the desired tension on a fixed platform, integrated with the
    plant's RK4: the tension error follows the second-order step response
    ``e(t) = -10 e^(-zeta w t) (cos w_d t + zeta / sqrt(1 - zeta^2) sin w_d t)`` within
    0.1 % of the step, on every cable, over 10 time constants."""
    from cdpr_cli.plant.step import plant_step

    w_c, zeta, step = 1464.0, 2 ** -0.5, 10.0
    plant, cab, pose, L = _fixed_platform(case1_path, w_c, zeta, 50.0)
    m = L.shape[0]
    wk = make_work(m)
    tau0, _ = _drum_acc(plant, cab, pose, np.zeros(m), np.zeros(m), np.zeros(m))
    wk.tau_d[:] = tau0 + step
    X, V = pose.copy(), np.zeros(6)
    dt, n = 1e-4, int(10 / (zeta * w_c) / 1e-4)
    errs = []
    for _ in range(n):
        plant_step(plant, cab, X, V, np.zeros(m), np.zeros(6), dt, 4, wk)
        L0 = cab.rest0 + R_DRUM * wk.winch[:m]
        errs.append(EA / L0 * (L - L0) - (tau0 + step))  # Hooke's law of the cables
    t = dt * np.arange(1, n + 1)
    wd = w_c * np.sqrt(1 - zeta ** 2)
    want = -step * np.exp(-zeta * w_c * t) * (np.cos(wd * t)
                                              + zeta / np.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    np.testing.assert_allclose(np.array(errs), want[:, None] * np.ones(m), rtol=0,
                               atol=1e-3 * step)
    assert np.max(np.abs(X - pose)) < 1e-9  # the platform did not move


def test_default_bandwidth_is_four_platform_modes(case1_path: Path) -> None:
    """``bandwidth: null``: w_c = 4 sqrt(max eig(M^-1 K)) at the initial pose, with
    K = W diag(EA / L) W^T (SciPy's generalised symmetric eigenproblem here)."""
    from cdpr_cli.sim.runner import build_setup_of

    sc = load_scenario(case1_path, [*UNDAMPED, WINCH % ", tension_loop: cascaded"]).model
    cab = build_setup_of(sc).cables
    r = robot_arrays(sc)
    pose = np.array(sc.initial.pose)
    W = wrench_matrix(pose, r["base_points"], r["platform_points"])
    k = EA / cable_lengths(pose, r["base_points"], r["platform_points"])
    M = scipy.linalg.block_diag(r["mass"] * np.eye(3), r["inertia"])
    lam = scipy.linalg.eigvals(W @ np.diag(k) @ W.T, M)
    assert cab.loop == CASCADED and cab.zeta == pytest.approx(2 ** -0.5)
    assert cab.bandwidth == pytest.approx(4 * np.sqrt(np.max(lam.real)), rel=1e-9)


def _cdpr(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], cwd=cwd,
                          capture_output=True, text=True, check=False)


@pytest.mark.slow
def test_goal_undamped_cables_on_case1(case1_path: Path, tmp_path: Path) -> None:
    """Through the CLI: the undamped case (EA 2e5 N, damping 0, frictionless drums,
    r = 0.05 m, J = 0.01 kg m^2, 8 substeps) on case 1 whole. With the ``pd`` loop the
    angle RMSE exceeds 0.01 rad; with ``cascaded`` it is <= 0.01 rad and the position
    RMSE <= 0.22 mm."""
    rmse = {}
    for loop in ("pd", "cascaded"):
        sets = [*UNDAMPED, WINCH % (", tension_loop: cascaded" if loop == "cascaded" else "")]
        args = [a for s in sets for a in ("--set", s)]
        assert _cdpr("validate", str(case1_path), *args, cwd=tmp_path).returncode == 0
        out = tmp_path / f"{loop}.h5"
        proc = _cdpr("run", str(case1_path), *args, "-o", str(out), cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        with h5py.File(out) as f:
            assert f.attrs["status"] == "complete"
            rmse[loop] = f["metrics/rmse"][:]
    assert np.max(rmse["pd"][3:]) > 0.01
    assert np.max(rmse["cascaded"][3:]) <= 0.01
    assert np.max(rmse["cascaded"][:3]) <= 0.22e-3


@pytest.mark.parametrize("winch,where", [
    ("tension_loop: cascaded, tension_kp: 3", "robot.winches"),
    ("tension_loop: cascaded, tension_kd: 0.01", "robot.winches"),
    ("bandwidth: 100", "robot.winches"),
    ("tension_loop: cascaded, bandwidth: -1", "robot.winches.bandwidth"),
    ("tension_loop: cascaded, damping_ratio: 0", "robot.winches.damping_ratio"),
    ("tension_loop: fast", "robot.winches.tension_loop"),
])
def test_bad_winch_loops_are_located(case1_path: Path, winch: str, where: str) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(case1_path, [*UNDAMPED, WINCH % (", " + winch)])
    assert any(i.path == where for i in info.value.issues), info.value.issues


def test_bad_winch_loop_exits_2(case1_path: Path, tmp_path: Path) -> None:
    proc = _cdpr("validate", str(case1_path), "--set", UNDAMPED[0], "--set",
                 WINCH % ", tension_loop: cascaded, tension_kp: 3", cwd=tmp_path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "robot.winches" in proc.stderr
