"""The MPC controller (``controller: {type: mpc}``, :mod:`cdpr_cli.controllers.mpc`).

Oracles: ``scipy.optimize.lsq_linear`` (BVLS) on the horizon-1 problem written out here
from the textbook double integrator and the paper's dynamics; the tension bounds and rate
limit, read from the results file of ``cdpr run``.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest
from scipy.optimize import lsq_linear

from cdpr_cli.errors import ScenarioError
from cdpr_cli.scenario.loader import load_scenario

ROOT = Path(__file__).resolve().parents[1]
CASE3 = ROOT / "scenarios" / "case3.yaml"


def _mpc(overrides: list[str], path: Path = CASE3) -> tuple[Any, Any]:
    from cdpr_cli.controllers.mpc import make
    from cdpr_cli.sim.plan import build_plan
    from cdpr_cli.sim.runner import build_setup

    plan = build_plan(load_scenario(path, overrides).model)
    setup = build_setup(plan)
    return make(plan, setup, plan.n_samples), plan


def test_horizon_one_without_tension_weight_is_bounded_least_squares() -> None:
    """N = 1, lam = 0: the next period's weighted error is affine in the tensions, so the
    MPC's tensions solve a bounded least-squares problem: the allocation, within the
    bounds, of the wrench that would zero the predicted error, weighted by the cost. The
    problem is written here (e_1 = e_0 + dt e_dot_0 + dt^2/2 u, e_dot_1 = e_dot_0 + dt u,
    u = A^-1 (W tau - Q(v) v + P) - Xdd_d) and solved by SciPy's BVLS; the weighted
    residuals agree to 1e-6 on 200 states, most with bounds active. (``acceleration_weight:
    0``: no acceleration or terminal weight, the cost is the tracking error alone.)"""
    qp, qv = 1.0e6, 1.0
    mpc, plan = _mpc([f"controller={{type: mpc, horizon: 1, position_weight: {qp}, "
                      f"velocity_weight: {qv}, acceleration_weight: 0, tension_weight: 0}}"])
    sc = plan.scenario
    dt = sc.simulation.dt
    mass = sc.robot.platform.mass
    from cdpr_cli.model.robot import robot_arrays

    r = robot_arrays(sc)
    I3 = r["inertia"]
    A = np.zeros((6, 6))
    A[:3, :3], A[3:, 3:] = mass * np.eye(3), I3
    Ainv = np.linalg.inv(A)
    P = np.concatenate([mass * r["gravity"], np.zeros(3)])
    lo, hi = r["tension_min"] * np.ones(8), r["tension_max"] * np.ones(8)
    rng = np.random.default_rng(3)
    active = 0
    for _ in range(200):
        k = int(rng.integers(0, 20000))
        pose = mpc.ref_pose[k] + rng.normal(0, [2e-3] * 3 + [2e-3] * 3)
        vel = mpc.ref_vel[k] + rng.normal(0, [2e-2] * 3 + [2e-2] * 3)
        from cdpr_cli.model.geometry import wrench_matrix

        W = wrench_matrix(pose, r["base_points"], r["platform_points"])
        tau = np.zeros(8)
        assert mpc.solve(k, pose, vel, W, tau) == 0
        w = vel[3:]
        b = np.concatenate([np.zeros(3), np.cross(w, I3 @ w)]) - P
        c = -Ainv @ b - mpc.ref_acc[k]
        e0, ed0 = pose - mpc.ref_pose[k], vel - mpc.ref_vel[k]
        S = np.vstack([np.sqrt(qp) * 0.5 * dt * dt * Ainv @ W, np.sqrt(qv) * dt * Ainv @ W])
        y = -np.concatenate([np.sqrt(qp) * (e0 + dt * ed0 + 0.5 * dt * dt * c),
                             np.sqrt(qv) * (ed0 + dt * c)])
        ref = lsq_linear(S, y, bounds=(lo, hi), method="bvls", tol=1e-14)
        assert np.all(tau >= lo) and np.all(tau <= hi)
        scale = float(np.linalg.norm(S @ ref.x) + np.linalg.norm(y))
        np.testing.assert_allclose(S @ tau - y, S @ ref.x - y, rtol=0, atol=1e-6 * scale)
        active += bool(np.any((ref.x <= lo + 1e-9) | (ref.x >= hi - 1e-9)))
    assert active > 100  # the bounds mattered


def test_unconstrained_mpc_is_the_discrete_lqr() -> None:
    """With an acceleration weight the last period carries the LQR cost-to-go, so away from
    the bounds the MPC of any horizon is the infinite-horizon LQR of each axis's double
    integrator: its first predicted error acceleration is ``-K [e, e_dot]`` with ``K`` from
    SciPy's discrete Riccati solver (the textbook ``K = (R + B^T P B)^-1 B^T P A``). Case 1
    (bounds far from its tensions), the default weights, horizon 10, 100 states; to 1e-5
    of ``|K x|`` (the 1e-10 regularisation of the scaled Hessian and the solver's tolerance
    leave a few 1e-6)."""
    from scipy.linalg import solve_discrete_are

    from cdpr_cli.model.geometry import wrench_matrix
    from cdpr_cli.model.robot import robot_arrays

    mpc, plan = _mpc(["controller={type: mpc, horizon: 10}"], ROOT / "scenarios" / "case1.yaml")
    sc = plan.scenario
    c = sc.controller
    dt = sc.simulation.dt
    r = robot_arrays(sc)
    mass, I3 = sc.robot.platform.mass, r["inertia"]
    A = np.zeros((6, 6))
    A[:3, :3], A[3:, 3:] = mass * np.eye(3), I3
    P = np.concatenate([mass * r["gravity"], np.zeros(3)])
    Ad = np.array([[1.0, dt], [0.0, 1.0]])
    Bd = np.array([[0.5 * dt * dt], [dt]])
    Rd = np.array([[float(c.acceleration_weight)]])
    Pd = solve_discrete_are(Ad, Bd, np.diag([float(c.position_weight),
                                             float(c.velocity_weight)]), Rd)
    K = np.linalg.solve(Rd + Bd.T @ Pd @ Bd, Bd.T @ Pd @ Ad)[0]  # (2,)
    rng = np.random.default_rng(5)
    for _ in range(100):
        k = int(rng.integers(0, 10000))
        e0, ed0 = rng.normal(0, 1e-4, 6), rng.normal(0, 1e-3, 6)
        pose, vel = mpc.ref_pose[k] + e0, mpc.ref_vel[k] + ed0
        W = wrench_matrix(pose, r["base_points"], r["platform_points"])
        tau = np.zeros(W.shape[1])
        assert mpc.solve(k, pose, vel, W, tau) == 0
        w = vel[3:]
        b = np.concatenate([np.zeros(3), np.cross(w, I3 @ w)]) - P
        u0 = np.linalg.solve(A, W @ tau - b) - mpc.ref_acc[k]
        want = -(K[0] * e0 + K[1] * ed0)
        np.testing.assert_allclose(u0, want, rtol=0, atol=1e-5 * np.linalg.norm(want))


def _cdpr(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], cwd=cwd,
                          capture_output=True, text=True, check=False)


@pytest.mark.slow
@pytest.mark.parametrize("rate", [None, 2000.0])
def test_tensions_respect_bounds_and_rate_every_step(tmp_path: Path, rate: float | None) -> None:
    """Through the CLI: case 3 (rigid body) with MPC, horizon 10, up to t = 7 s (the 40 N
    push from 6 s drives cables to their bounds): every requested tension is within
    [0, 200] N, and with the allocator's ``max_rate`` (2 kN/s: 2 N per step, which binds)
    every step within rate x dt."""
    sets = ["simulation.model=rigid_body", "simulation.duration=7",
            "controller={type: mpc, horizon: 10}"]
    if rate is not None:
        sets.append(f"allocator={{method: bvls, max_rate: {rate}}}")
    args = [a for s in sets for a in ("--set", s)]
    assert _cdpr("validate", str(CASE3), *args, cwd=tmp_path).returncode == 0
    out = tmp_path / "mpc.h5"
    proc = _cdpr("run", str(CASE3), *args, "-o", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    with h5py.File(out) as f:
        assert f.attrs["status"] == "complete" and f.attrs["controller"] == "mpc"
        tau = f["tension/requested"][:]
        assert np.all(f["allocation/solve_time"][:] > 0)
        assert int(f["metrics/bound_violations"][()]) == 0
        assert int(f["metrics/infeasible_steps"][()]) == 0
    assert tau.min() >= 0.0 and tau.max() <= 200.0
    assert tau.min() == 0.0  # the lower bound binds
    if rate is not None:
        step = np.max(np.abs(np.diff(tau, axis=0)))
        assert step <= rate * 1e-3 + 1e-9
        assert step >= 0.99 * rate * 1e-3  # the limit binds


@pytest.mark.parametrize("override,where", [
    ("controller={type: mpc, horizon: 0}", "controller.horizon"),
    ("controller={type: mpc, solver: gurobi}", "controller.solver"),
    ("controller={type: mpc, position_weight: -1}", "controller.position_weight"),
])
def test_bad_mpc_blocks_are_located(override: str, where: str) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(CASE3, [override])
    assert any(i.path.startswith(where) for i in info.value.issues), info.value.issues


REALISTIC = ["simulation.model=rigid_body", "robot.cable_model={type: elastic}",
             "robot.winches={tension_loop: cascaded}", "simulation.substeps=12",
             "sensing={type: ekf, resolution: 1.0e-6, delay: 1}"]
"""The realistic robot of scenarios/sweeps/realistic-case3.yaml."""


def _run_case3(tmp_path: Path, sets: list[str]) -> tuple[str, Any, dict[str, Any]]:
    """``cdpr run`` case 3 with ``sets``: the file's status, requested tensions, metrics."""
    args = [a for s in sets for a in ("--set", s)]
    out = tmp_path / "mpc.h5"
    proc = _cdpr("run", str(CASE3), *args, "-o", str(out), cwd=tmp_path)
    assert proc.returncode in (0, 1), proc.stderr
    if not out.exists():  # a run that does not complete is saved beside the output
        out = next(tmp_path.glob("mpc*.h5"))
    with h5py.File(out) as f:
        metrics = {k: f[f"metrics/{k}"][()] for k in f["metrics"]}
        return str(f.attrs["status"]), f["tension/requested"][:], metrics


@pytest.mark.slow
def test_rate_limited_mpc_does_not_diverge(tmp_path: Path) -> None:
    """Through the CLI: case 3 (rigid body) with the allocator's ``max_rate: 2000`` N/s
    (2 N per 1 ms step), MPC with its default weights, 1.5 s: it completes, every step's
    tensions are within the bounds and within 2 N of the previous step's (the limit binds),
    and it tracks to 1e-4 m and rad RMSE (SMC + BVLS on the whole case: 1.3e-3 m). The pure
    tracking cost (``acceleration_weight: 0``, the earlier default weights) diverges here
    within 1 s: the limit cuts the deadbeat-like steps that cost asks for."""
    sets = ["simulation.model=rigid_body", "simulation.duration=1.5",
            "allocator={method: bvls, max_rate: 2000}"]
    status, tau, m = _run_case3(tmp_path, [*sets, "controller={type: mpc, horizon: 10}"])
    assert status == "complete"
    assert tau.min() >= 0.0 and tau.max() <= 200.0
    step = np.max(np.abs(np.diff(tau, axis=0)))
    assert 0.99 * 2.0 <= step <= 2.0 + 1e-9
    assert int(m["infeasible_steps"]) == 0 and int(m["bound_violations"]) == 0
    assert np.max(m["rmse"]) < 1e-4
    old = ("controller={type: mpc, horizon: 10, position_weight: 1.0e6, velocity_weight: 1, "
           "acceleration_weight: 0}")
    (tmp_path / "old").mkdir()
    status, _, _ = _run_case3(tmp_path / "old", [*sets, old])
    assert status == "diverged"


@pytest.mark.slow
def test_mpc_on_the_realistic_robot(tmp_path: Path) -> None:
    """Through the CLI: case 3 on the realistic robot (rigid body, elastic cables with the
    cascaded winch loop, encoders through the EKF, 1 ms sensor delay) with MPC's default
    weights and a 2 kN/s rate limit, 1 s: it completes, within the bounds and the rate limit
    on every step, with position and angle RMSE below 1e-4 m and rad (SMC + BVLS on the
    whole case on this robot: 1.6e-3 m, 6.7e-4 rad, docs/realistic-comparison.md)."""
    sets = [*REALISTIC, "simulation.duration=1", "allocator={method: bvls, max_rate: 2000}",
            "controller={type: mpc, horizon: 10}"]
    status, tau, m = _run_case3(tmp_path, sets)
    assert status == "complete"
    assert tau.min() >= 0.0 and tau.max() <= 200.0
    assert np.max(np.abs(np.diff(tau, axis=0))) <= 2.0 + 1e-9
    assert int(m["infeasible_steps"]) == 0 and int(m["bound_violations"]) == 0
    assert np.max(m["rmse"]) < 1e-4
