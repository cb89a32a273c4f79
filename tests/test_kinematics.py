"""Inverse and forward kinematics against outside oracles: SciPy's rotations, finite
differences of the lengths, the existing wrench matrix, and FK o IK round trips."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cdpr_cli.model.geometry import wrench_matrix
from cdpr_cli.model.kinematics import (
    FK_CONVERGED,
    FK_INCONSISTENT,
    forward_kinematics,
    forward_kinematics_batch,
    inverse_kinematics,
    velocity_from_rates,
)
from cdpr_cli.model.robot import robot_arrays
from cdpr_cli.scenario.loader import load_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def _random_poses(rng: np.random.Generator, k: int, lo: np.ndarray, hi: np.ndarray,
                  angle: float = 0.5) -> np.ndarray:
    """Positions uniform in the box shrunk by 10 % per side, angles uniform in +-angle rad."""
    margin = 0.1 * (hi - lo)
    return np.column_stack([rng.uniform(lo + margin, hi - margin, (k, 3)),
                            rng.uniform(-angle, angle, (k, 3))])


def _scipy_lengths(pose: np.ndarray, base: np.ndarray, platform: np.ndarray) -> np.ndarray:
    """l_i = |C_i - R D_i,s - lambda| with R = Rz Ry Rx from SciPy (intrinsic ZYX)."""
    R = Rotation.from_euler("ZYX", pose[5:2:-1]).as_matrix()
    return np.linalg.norm(base - platform @ R.T - pose[:3], axis=1)


@pytest.fixture(scope="module", params=["case1", "cogiro"])
def robot_case(request: pytest.FixtureRequest) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                         np.ndarray]:
    model = load_scenario(SCENARIOS / f"{request.param}.yaml").model
    arrays = robot_arrays(model)
    base = arrays["base_points"]
    if model.robot.frame is not None:
        lo, hi = np.array(model.robot.frame.min), np.array(model.robot.frame.max)
    else:
        lo, hi = base.min(axis=0), base.max(axis=0)
    return base, arrays["platform_points"], lo, hi


def test_ik_matches_scipy_rotation_and_wrench_matrix(robot_case) -> None:
    """Lengths equal SciPy's rigid transform; W is exactly geometry's; u_i = W's force rows."""
    base, platform, lo, hi = robot_case
    rng = np.random.default_rng(0)
    for pose in _random_poses(rng, 200, lo, hi):
        ik = inverse_kinematics(pose, base, platform)
        np.testing.assert_allclose(ik.lengths, _scipy_lengths(pose, base, platform),
                                   rtol=0, atol=1e-12)
        np.testing.assert_array_equal(ik.W, wrench_matrix(pose, base, platform))
        np.testing.assert_allclose(np.linalg.norm(ik.unit_vectors, axis=1), 1.0, atol=1e-14)
        np.testing.assert_array_equal(ik.unit_vectors, ik.W[:3].T)


def test_jacobian_is_the_derivative_of_the_lengths(robot_case) -> None:
    """J = dl/dX by central differences (Euler angles), and -W^T is the gradient with
    respect to the position and the world-frame rotation vector (left perturbation)."""
    base, platform, lo, hi = robot_case
    rng = np.random.default_rng(1)
    h = 1e-6
    for pose in _random_poses(rng, 20, lo, hi):
        ik = inverse_kinematics(pose, base, platform)
        fd = np.empty((base.shape[0], 6))
        for a in range(6):
            step = np.zeros(6)
            step[a] = h
            fd[:, a] = (_scipy_lengths(pose + step, base, platform)
                        - _scipy_lengths(pose - step, base, platform)) / (2 * h)
        np.testing.assert_allclose(ik.jacobian, fd, atol=1e-8)
        R = Rotation.from_euler("ZYX", pose[5:2:-1])
        grad = np.empty((base.shape[0], 3))
        for a in range(3):
            w = np.zeros(3)
            w[a] = h

            def lengths(rot: Rotation, pose: np.ndarray = pose) -> np.ndarray:
                return np.linalg.norm(base - platform @ rot.as_matrix().T - pose[:3], axis=1)

            grad[:, a] = (lengths(Rotation.from_rotvec(w) * R)
                          - lengths(Rotation.from_rotvec(-w) * R)) / (2 * h)
        np.testing.assert_allclose(-ik.W[3:].T, grad, atol=1e-8)
        np.testing.assert_allclose(-ik.W[:3].T, fd[:, :3], atol=1e-8)


def test_fk_of_ik_round_trip_10000_poses(robot_case) -> None:
    """10,000 random poses in the frame (angles +-0.5 rad), FK from a guess 0.1 m and
    0.1 rad away (norms of the position and angle errors): every one back to 1e-10."""
    base, platform, lo, hi = robot_case
    rng = np.random.default_rng(2)
    poses = _random_poses(rng, 10_000, lo, hi)
    lengths = np.array([_scipy_lengths(p, base, platform) for p in poses])
    d = rng.normal(size=poses.shape)
    d[:, :3] *= 0.1 / np.linalg.norm(d[:, :3], axis=1, keepdims=True)
    d[:, 3:] *= 0.1 / np.linalg.norm(d[:, 3:], axis=1, keepdims=True)
    X, status, iters, resid = forward_kinematics_batch(lengths, base, platform, poses + d)
    assert np.all(status == FK_CONVERGED)
    assert np.abs(X - poses).max() < 1e-10
    assert resid.max() < 1e-12
    assert iters.max() <= 10


def test_fk_warm_started_along_a_path(robot_case) -> None:
    """Warm start from the previous solve along a smooth path (1 mm / 1 mrad apart): exact,
    and two to three Gauss-Newton iterations per solve."""
    base, platform, lo, hi = robot_case
    t = np.linspace(0.0, 1.0, 2001)[:, None]
    mid = 0.5 * (lo + hi)
    span = 0.3 * (hi - lo)
    poses = np.hstack([mid + span * np.sin(2 * np.pi * t * [1, 2, 3]),
                       0.2 * np.sin(2 * np.pi * t * [1, 1, 2])])
    lengths = np.array([_scipy_lengths(p, base, platform) for p in poses])
    X, status, iters, _ = forward_kinematics_batch(lengths, base, platform, poses[0], warm=True)
    assert np.all(status == FK_CONVERGED)
    assert np.abs(X - poses).max() < 1e-10
    assert np.median(iters[1:]) <= 3


def test_basin_of_convergence(robot_case) -> None:
    """Measured basin (docs/sensing-control.md): from guesses 0.2 m and 0.2 rad away every
    solve returns the true pose but for <= 0.1 %; at 1 m and 1 rad away, fewer do (a
    converged solve may then be another pose with the same lengths, or a local minimum)."""
    base, platform, lo, hi = robot_case
    rng = np.random.default_rng(3)
    poses = _random_poses(rng, 2000, lo, hi)
    lengths = np.array([_scipy_lengths(p, base, platform) for p in poses])
    found = {}
    for r in (0.2, 1.0):
        d = rng.normal(size=poses.shape)
        d[:, :3] *= r / np.linalg.norm(d[:, :3], axis=1, keepdims=True)
        d[:, 3:] *= r / np.linalg.norm(d[:, 3:], axis=1, keepdims=True)
        X, status, _, _ = forward_kinematics_batch(lengths, base, platform, poses + d)
        true = np.abs(X - poses).max(axis=1) < 1e-10
        assert np.all(status[true] == FK_CONVERGED)
        found[r] = true.mean()
    assert found[0.2] >= 0.999
    assert found[1.0] < found[0.2]


@pytest.mark.parametrize("lengths", [np.full(8, 0.05), np.full(8, 10.0),
                                     np.array([1.0, 1, 1, 1, 1, 1, 1, 1]),
                                     np.full(8, np.nan)])
def test_unreachable_lengths_give_a_status(robot, lengths: np.ndarray) -> None:
    """Lengths no pose has (too short for the frame, too long, NaN): a status, no exception,
    and a residual that says how far off they are."""
    res = forward_kinematics(lengths, robot["base_points"], robot["platform_points"],
                             np.array([1.0, 1.0, 2.0, 0.0, 0.0, 0.0]))
    assert not res.converged
    if np.all(np.isfinite(lengths)):
        assert res.residual > 1e-3
        assert np.all(np.isfinite(res.pose))


def test_inconsistent_lengths_are_flagged_and_least_squares(robot) -> None:
    """Lengths of a pose with one cable 1 mm longer: no exact pose; FK returns the
    least-squares pose (zero gradient, checked against SciPy's least_squares) with
    status inconsistent."""
    from scipy.optimize import least_squares

    base, platform = robot["base_points"], robot["platform_points"]
    pose = np.array([1.1, 0.9, 2.2, 0.05, -0.02, 0.1])
    lengths = _scipy_lengths(pose, base, platform)
    lengths[3] += 1e-3
    res = forward_kinematics(lengths, base, platform, pose)
    assert res.status == FK_INCONSISTENT
    ref = least_squares(lambda x: _scipy_lengths(x, base, platform) - lengths, pose,
                        xtol=1e-15, ftol=1e-15, gtol=1e-15)
    np.testing.assert_allclose(res.pose, ref.x, atol=1e-10)


def test_velocity_from_length_rates(robot) -> None:
    """The Jacobian route: Xd = LS solution of J Xd = l_dot recovers the pose rate exactly
    (8 consistent rates), with l_dot from central differences of SciPy lengths."""
    base, platform = robot["base_points"], robot["platform_points"]
    rng = np.random.default_rng(4)
    for _ in range(20):
        pose = np.concatenate([rng.uniform(0.5, 1.5, 2), rng.uniform(1, 3, 1),
                               rng.uniform(-0.3, 0.3, 3)])
        v = rng.normal(size=6)
        h = 1e-6
        rates = (_scipy_lengths(pose + h * v, base, platform)
                 - _scipy_lengths(pose - h * v, base, platform)) / (2 * h)
        np.testing.assert_allclose(velocity_from_rates(pose, rates, base, platform), v,
                                   atol=1e-7)


@pytest.mark.parametrize("radius,tilt", [(0.045, 0.0), (0.2, 0.7)])
def test_fk_with_swivel_pulleys(radius: float, tilt: float) -> None:
    """CAROCA's layout with swivel pulleys (CASPR's with_rotating_pulleys set; tilted axes
    and a 0.2 m radius to stress it): lengths equal the geometry's pulley lengths (straight
    part + wrapped arc), J equals their central differences, and FK recovers 1,000 random
    poses to 1e-10 from guesses 0.05 m / 0.05 rad away."""
    from cdpr_cli.model.geometry import cable_lengths_pulley, pulley_table

    base = np.array([[1.659, -2.85, 3.221], [1.35, -3.159, 3.221], [-1.35, -3.159, 3.221],
                     [-1.659, -2.85, 3.221], [-1.659, 2.85, 3.221], [-1.35, 3.159, 3.221],
                     [1.359, 3.159, 3.221], [1.659, 2.85, 3.221]])
    platform = np.array([[0.16, 0.14, 0.105], [-0.13, -0.21, -0.105], [0.13, -0.21, 0.105],
                         [-0.16, 0.14, -0.105], [-0.16, -0.14, 0.105], [0.13, 0.21, -0.105],
                         [-0.13, 0.21, 0.105], [0.16, -0.14, -0.105]])
    rng = np.random.default_rng(6)
    axes = np.array([[0.0, 0.0, 1.0]]) + rng.uniform(-tilt, tilt, (8, 3)) * [1, 1, 0]
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    pulleys = pulley_table(np.full(8, radius), axes, base)
    poses = np.column_stack([rng.uniform([-1, -1.5, 0.5], [1, 1.5, 2.5], (1000, 3)),
                             rng.uniform(-0.3, 0.3, (1000, 3))])
    lengths = np.array([cable_lengths_pulley(p, base, platform, pulleys) for p in poses])
    h = 1e-6
    for pose in poses[:20]:
        ik = inverse_kinematics(pose, base, platform, pulleys)
        np.testing.assert_allclose(ik.lengths, cable_lengths_pulley(pose, base, platform,
                                                                    pulleys), atol=1e-14)
        fd = np.column_stack([(cable_lengths_pulley(pose + h * e, base, platform, pulleys)
                               - cable_lengths_pulley(pose - h * e, base, platform, pulleys))
                              / (2 * h) for e in np.eye(6)])
        np.testing.assert_allclose(ik.jacobian, fd, atol=1e-7)
    ideal = inverse_kinematics(poses[0], base, platform).lengths
    assert np.abs(ideal - lengths[0]).max() > 1e-3  # the pulleys matter
    d = rng.normal(size=poses.shape)
    d[:, :3] *= 0.05 / np.linalg.norm(d[:, :3], axis=1, keepdims=True)
    d[:, 3:] *= 0.05 / np.linalg.norm(d[:, 3:], axis=1, keepdims=True)
    X, status, _, _ = forward_kinematics_batch(lengths, base, platform, poses + d,
                                               pulleys=pulleys)
    assert np.all(status == FK_CONVERGED)
    assert np.abs(X - poses).max() < 1e-10
