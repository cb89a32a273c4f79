"""Platform dynamics and RK4: physics invariants rather than a second copy of the formulas."""

from __future__ import annotations

import numpy as np

from cdpr_cli.model.dynamics import (
    acceleration_into,
    box_inertia,
    coriolis_wrench,
    gravity_wrench,
    mass_matrix,
)
from cdpr_cli.plant.base import Plant, make_rk4_work, rk4_step


def test_box_inertia_of_eq7() -> None:
    np.testing.assert_allclose(np.diag(box_inertia(12.0, [1.0, 2.0, 3.0])),
                               [13.0, 10.0, 5.0])


def test_coriolis_is_omega_cross_t_omega() -> None:
    T = np.array([[2.0, 0.1, 0.0], [0.1, 3.0, 0.2], [0.0, 0.2, 4.0]])
    v = np.array([[0.3, -1, 2, 0.5, -0.7, 1.1], [0, 0, 0, 1.0, 2.0, 3.0]])
    out = coriolis_wrench(T, v)
    np.testing.assert_allclose(out[:, :3], 0.0)
    for k in range(2):
        w = v[k, 3:]
        np.testing.assert_allclose(out[k, 3:], np.cross(w, T @ w), atol=1e-14)


def test_acceleration_solves_the_equation_of_motion() -> None:
    rng = np.random.default_rng(0)
    T = np.diag([0.5, 0.6, 0.7])
    W = rng.standard_normal((6, 8))
    tau, H, v = rng.uniform(0, 50, 8), rng.standard_normal(6), rng.standard_normal(6)
    g = np.array([0, 0, -9.8])
    out = np.empty(6)
    acceleration_into(10.0, T, np.linalg.inv(T), g, W, tau, H, v, np.empty(6), out)
    lhs = mass_matrix(10.0, T) @ out + coriolis_wrench(T, v)
    np.testing.assert_allclose(lhs, W @ tau + gravity_wrench(10.0, g) + H, atol=1e-12)


def _free_plant(inertia: np.ndarray) -> Plant:
    # a cable-less plant: no wrench, so the platform obeys Euler's equations alone
    return Plant(2.0, inertia, np.linalg.inv(inertia), np.zeros(3), np.zeros((0, 3)),
                 np.zeros((0, 3)), np.zeros((0, 7)), np.zeros(3))


def test_rk4_torque_free_rotation_conserves_energy_and_momentum() -> None:
    T = np.diag([1.0, 2.0, 3.0])
    plant = _free_plant(T)
    X = np.zeros(6)
    V = np.array([0.1, -0.2, 0.3, 0.5, 1.0, -0.4])
    wk = make_rk4_work(0)
    energy0 = 0.5 * V[3:] @ T @ V[3:]
    momentum0 = np.linalg.norm(T @ V[3:])
    for _ in range(5000):
        rk4_step(plant, X, V, np.zeros(0), np.zeros(6), 1e-3, wk)
    assert abs(0.5 * V[3:] @ T @ V[3:] - energy0) < 1e-9 * energy0
    assert abs(np.linalg.norm(T @ V[3:]) - momentum0) < 1e-9 * momentum0
    np.testing.assert_allclose(X[:3], 5.0 * np.array([0.1, -0.2, 0.3]), atol=1e-12)


def test_rk4_is_fourth_order() -> None:
    """Halving the step divides the error of a ballistic-with-spin motion by ~16."""
    T = np.diag([1.0, 2.0, 3.0])
    plant = Plant(2.0, T, np.linalg.inv(T), np.array([0.0, 0.0, -9.8]), np.zeros((0, 3)),
                  np.zeros((0, 3)), np.zeros((0, 7)), np.zeros(3))

    def final(h: float) -> np.ndarray:
        X, V = np.zeros(6), np.array([0.0, 0.0, 0.0, 0.5, 1.0, -0.4])
        wk = make_rk4_work(0)
        for _ in range(round(1.0 / h)):
            rk4_step(plant, X, V, np.zeros(0), np.zeros(6), h, wk)
        return np.r_[X, V]

    ref = final(1e-4)
    e1 = np.abs(final(0.02) - ref).max()
    e2 = np.abs(final(0.01) - ref).max()
    assert 12 < e1 / e2 < 20
