"""Platform dynamics of the paper, eq. (2), (7), (8).

``A Xdd + Q(Xd) Xd = W tau + P + H`` with

- ``A = diag(m I3, T)`` (kg, kg m^2), T the 3x3 inertia about the platform centre
- ``Q(Xd) Xd = [0; omega x (T omega)]`` with ``omega = Xd[3:6]`` (rad/s): the paper's
  model takes the Euler-angle rates as the angular velocity
- ``P = [m g; 0]`` (N), g the gravity vector (m/s^2)
- ``H = [F_d; M_d]`` the external disturbance wrench (N, N m), world frame
  (the paper's eq. 7 lists moment first; forces first is what eq. 2 says).

The compiled kernels (``*_into``) serve the closed loop; the NumPy functions wrap
them or are plain formulas, for analysis code (workspace, reports).
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


@numba.njit(cache=True)
def coriolis_into(inertia: FloatArray, vel: FloatArray, out: FloatArray) -> None:
    """``out = Q(vel) vel = [0; omega x (T omega)]`` (6,), N m; ``vel`` (6,) in m/s, rad/s."""
    wx, wy, wz = vel[3], vel[4], vel[5]
    tx = inertia[0, 0] * wx + inertia[0, 1] * wy + inertia[0, 2] * wz
    ty = inertia[1, 0] * wx + inertia[1, 1] * wy + inertia[1, 2] * wz
    tz = inertia[2, 0] * wx + inertia[2, 1] * wy + inertia[2, 2] * wz
    out[0] = 0.0
    out[1] = 0.0
    out[2] = 0.0
    out[3] = wy * tz - wz * ty
    out[4] = wz * tx - wx * tz
    out[5] = wx * ty - wy * tx


@numba.njit(cache=True)
def acceleration_into(mass: float, inertia: FloatArray, inertia_inv: FloatArray,
                      gravity: FloatArray, W: FloatArray, tau: FloatArray, H: FloatArray,
                      vel: FloatArray, f: FloatArray, out: FloatArray) -> None:
    """``out = A^-1 (W tau + P + H - Q(vel) vel)`` (6,), m/s^2 and rad/s^2.

    ``W`` (6, m) is the wrench matrix at the current pose, ``tau`` (m,) tensions in
    N, ``H`` (6,) the disturbance wrench, ``f`` (6,) scratch.
    """
    coriolis_into(inertia, vel, f)
    for r in range(6):
        s = H[r] - f[r]
        for j in range(tau.shape[0]):
            s += W[r, j] * tau[j]
        f[r] = s
    for a in range(3):
        out[a] = f[a] / mass + gravity[a]
    for a in range(3):
        out[3 + a] = inertia_inv[a, 0] * f[3] + inertia_inv[a, 1] * f[4] + inertia_inv[a, 2] * f[5]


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
    T = np.ascontiguousarray(inertia, dtype=np.float64)
    v = np.asarray(velocity, dtype=np.float64)
    flat = np.ascontiguousarray(v.reshape(-1, 6))
    out = np.empty_like(flat)
    for k in range(flat.shape[0]):
        coriolis_into(T, flat[k], out[k])
    return out.reshape(v.shape)
