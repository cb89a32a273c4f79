"""Geometry (eq. 3-6) against independent derivations: SciPy rotations, finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cdpr_cli.model.geometry import cable_lengths, rotation_matrix, wrench_matrices, wrench_matrix


def test_rotation_is_zyx_euler_of_scipy() -> None:
    rng = np.random.default_rng(0)
    for _ in range(50):
        phi = rng.uniform(-np.pi, np.pi, 3)
        expected = Rotation.from_euler("ZYX", phi[::-1]).as_matrix()  # Rz @ Ry @ Rx
        np.testing.assert_allclose(rotation_matrix(phi), expected, atol=1e-14)


def _rotate_world(pose: np.ndarray, rotvec: np.ndarray) -> np.ndarray:
    """Pose whose orientation is exp(rotvec^) R(pose): a world-frame rotation."""
    R = Rotation.from_rotvec(rotvec) * Rotation.from_euler("ZYX", pose[5:2:-1])
    out = pose.copy()
    out[3:] = R.as_euler("ZYX")[::-1]
    return out


@pytest.mark.parametrize("seed", range(5))
def test_columns_are_minus_gradient_of_cable_lengths(robot: dict, seed: int) -> None:
    rng = np.random.default_rng(seed)
    base, plat = robot["base_points"], robot["platform_points"]
    pose = np.r_[rng.uniform(0.5, 1.5, 2), rng.uniform(1.0, 3.0), rng.uniform(-0.4, 0.4, 3)]
    W = wrench_matrix(pose, base, plat)
    h = 1e-6
    grad = np.zeros((6, base.shape[0]))
    for a in range(3):  # position
        d = np.zeros(6)
        d[a] = h
        grad[a] = (cable_lengths(pose + d, base, plat) - cable_lengths(pose - d, base, plat)) / (
            2 * h)
    for a in range(3):  # world-frame rotation vector
        e = np.zeros(3)
        e[a] = h
        plus = cable_lengths(_rotate_world(pose, e), base, plat)
        minus = cable_lengths(_rotate_world(pose, -e), base, plat)
        grad[3 + a] = (plus - minus) / (2 * h)
    np.testing.assert_allclose(W, -grad, atol=1e-8)


def test_unit_directions_and_batch_agree(robot: dict) -> None:
    rng = np.random.default_rng(3)
    poses = np.c_[rng.uniform(0.2, 1.8, (20, 2)), rng.uniform(0.2, 3.8, 20),
                  rng.uniform(-1, 1, (20, 3))]
    Ws = wrench_matrices(poses, robot["base_points"], robot["platform_points"])
    np.testing.assert_allclose(np.linalg.norm(Ws[:, :3, :], axis=1), 1.0, atol=1e-14)
    for k in (0, 7, 19):
        np.testing.assert_array_equal(
            Ws[k], wrench_matrix(poses[k], robot["base_points"], robot["platform_points"]))


def test_case1_layout_has_full_rank_at_the_centre(robot: dict) -> None:
    W = wrench_matrix(np.array([1.0, 1.0, 2.0, 0, 0, 0]), robot["base_points"],
                      robot["platform_points"])
    assert np.linalg.matrix_rank(W) == 6
