"""Platform dynamics of the paper, eq. (2), (7), (8).

``A Xdd + Q(Xd) Xd = W tau + P + H`` with

- ``A = diag(m I3, T)`` (kg, kg m^2), T the 3x3 inertia about the platform centre
- ``Q(Xd) Xd = [0; omega x (T omega)]`` with ``omega = Xd[3:6]`` (rad/s); the paper's
  model takes the Euler-angle rates as the angular velocity
- ``P = [m g; 0]`` (N), g the gravity vector (m/s^2)
- ``H = [F_d; M_d]`` the external disturbance wrench (N, N m), world frame.

These NumPy functions serve the analysis code (workspace, reports); the closed
loop uses the compiled equivalents in :mod:`cdpr_cli.sim.kernels`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def box_inertia(mass: float, size: ArrayLike) -> FloatArray:
    """Inertia (3x3, kg m^2) of a solid box of ``mass`` (kg) and sides ``p, q, r`` (m), eq. (7)."""
    p, q, r = (float(v) for v in np.asarray(size, dtype=float))
    return np.diag([mass / 12 * (q * q + r * r), mass / 12 * (p * p + r * r),
                    mass / 12 * (p * p + q * q)])


def mass_matrix(mass: float, inertia: ArrayLike) -> FloatArray:
    """``A`` (6x6) of eq. (7) from mass (kg) and 3x3 inertia (kg m^2)."""
    A = np.zeros((6, 6))
    A[:3, :3] = mass * np.eye(3)
    A[3:, 3:] = np.asarray(inertia, dtype=float)
    return A


def gravity_wrench(mass: float, gravity: ArrayLike) -> FloatArray:
    """``P = [m g; 0]`` (6,) in N."""
    P = np.zeros(6)
    P[:3] = mass * np.asarray(gravity, dtype=float)
    return P


def coriolis_wrench(inertia: ArrayLike, velocity: ArrayLike) -> FloatArray:
    """``Q(Xd) Xd`` (..., 6) in N and N m for velocities ``Xd`` of shape (..., 6)."""
    v = np.asarray(velocity, dtype=float)
    omega = v[..., 3:6]
    out = np.zeros_like(v)
    out[..., 3:6] = np.cross(omega, omega @ np.asarray(inertia, dtype=float).T)
    return out
