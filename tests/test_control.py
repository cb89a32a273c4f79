"""Sliding-mode control law, eq. (9)-(11), (15)."""

from __future__ import annotations

import numpy as np

from cdpr_cli.controllers.smc import SAT, SIGN, SmcGains, smc_wrench
from cdpr_cli.model.dynamics import coriolis_wrench, gravity_wrench, mass_matrix

T = np.diag([0.067, 0.067, 0.067])
G = np.array([0.0, 0.0, -9.8])
C = np.array([4, 4, 4, 3, 3, 3], float)
ALPHA = np.array([8, 8, 8, 5, 5, 5], float)


def test_on_the_reference_the_law_is_the_computed_torque() -> None:
    rng = np.random.default_rng(0)
    X, V, A = rng.standard_normal(6), rng.standard_normal(6), rng.standard_normal(6)
    s, U = smc_wrench(SmcGains(C, ALPHA, SAT, 0.05), 10.0, T, G, X, V, X, V, A)
    np.testing.assert_array_equal(s, 0.0)
    expected = mass_matrix(10.0, T) @ A - gravity_wrench(10.0, G) + coriolis_wrench(T, V)
    np.testing.assert_allclose(U, expected, atol=1e-12)


def test_switching_term_sign_and_saturation() -> None:
    X = np.zeros(6)
    e = np.array([1e-3, -1e-3, 0.0, 1.0, -1.0, 0.0])  # pose error, zero velocity error
    zeros = np.zeros(6)
    A = mass_matrix(10.0, T)
    for switching, delta in ((SIGN, 0.05), (SAT, 0.05), (SAT, 1e-9)):
        s, U = smc_wrench(SmcGains(C, ALPHA, switching, delta), 10.0, T, G, X + e, zeros, X,
                          zeros, zeros)
        np.testing.assert_allclose(s, C * e)
        sw = np.sign(s) if switching == SIGN else np.clip(s / delta, -1, 1)
        np.testing.assert_allclose(U, A @ (-ALPHA * sw) - gravity_wrench(10.0, G), atol=1e-12)
