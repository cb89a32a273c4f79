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

from cdpr_cli.jit import NO_REFCOUNTS

FloatArray = NDArray[np.float64]


@numba.njit(cache=True, **NO_REFCOUNTS)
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


@numba.njit(cache=True, inline="always")
def inverse_dynamics_into(mass: float, inertia: FloatArray, gravity: FloatArray,
                          vel: FloatArray, a: FloatArray, U: FloatArray) -> None:
    """``U = A a + Q(vel) vel - P`` (6,) of the paper's model, N and N m, world frame.

    ``a`` (6,) is the pose acceleration (m/s^2, rad/s^2), ``vel`` (6,) the pose rate, the
    centre of mass at the platform origin (the controllers' common tail; an offset centre
    of mass and the Newton-Euler model are added by
    :func:`cdpr_cli.plant.step.model_wrench_into`).
    """
    coriolis_into(inertia, vel, U)  # U = Q(v) v, then add A a - P
    for i in range(3):
        U[i] += mass * (a[i] - gravity[i])
    for i in range(3):
        U[3 + i] += inertia[i, 0] * a[3] + inertia[i, 1] * a[4] + inertia[i, 2] * a[5]


@numba.njit(cache=True, **NO_REFCOUNTS)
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


# --- centre of mass off the platform origin -------------------------------------------------
#
# With the centre of mass G at r = R c from the platform origin O (c in the platform frame),
# Newton at G and Euler about G, in the paper's convention (omega = Euler-angle rates, T the
# inertia about G as given), read for the origin's acceleration a and angular acceleration alpha:
#   alpha = T^-1 (M_O - r x F - omega x (T omega)),   a = F/m + g - alpha x r - omega x (omega x r)
# with F, M_O the wrench of cables and disturbance (moments about O; gravity at G has no moment
# about G). Inverted, the wrench the cables must produce for (a, alpha) is
#   U_F = m (a + alpha x r + omega x (omega x r) - g),
#   U_M = T alpha + omega x (T omega) + r x U_F.
# With c = 0 both are the paper's eq. (7)-(8); the kernels below are used only when c != 0.


@numba.njit(cache=True, **NO_REFCOUNTS)
def _cross_into(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float,
                out: FloatArray) -> None:
    out[0] = a1 * b2 - a2 * b1
    out[1] = a2 * b0 - a0 * b2
    out[2] = a0 * b1 - a1 * b0


@numba.njit(cache=True, **NO_REFCOUNTS)
def acceleration_com_into(mass: float, inertia: FloatArray, inertia_inv: FloatArray,
                          gravity: FloatArray, com: FloatArray, R: FloatArray, W: FloatArray,
                          tau: FloatArray, H: FloatArray, vel: FloatArray, f: FloatArray,
                          out: FloatArray) -> None:
    """:func:`acceleration_into` with the centre of mass at ``com`` (platform frame, m).

    ``R`` (3, 3) is the rotation at the current pose, ``f`` (6,) scratch; the output is
    the acceleration of the platform origin and the Euler-angle accelerations.
    """
    r0 = R[0, 0] * com[0] + R[0, 1] * com[1] + R[0, 2] * com[2]
    r1 = R[1, 0] * com[0] + R[1, 1] * com[1] + R[1, 2] * com[2]
    r2 = R[2, 0] * com[0] + R[2, 1] * com[1] + R[2, 2] * com[2]
    for row in range(6):
        s = H[row]
        for j in range(tau.shape[0]):
            s += W[row, j] * tau[j]
        f[row] = s
    wx, wy, wz = vel[3], vel[4], vel[5]
    tx = inertia[0, 0] * wx + inertia[0, 1] * wy + inertia[0, 2] * wz
    ty = inertia[1, 0] * wx + inertia[1, 1] * wy + inertia[1, 2] * wz
    tz = inertia[2, 0] * wx + inertia[2, 1] * wy + inertia[2, 2] * wz
    # moment about G: M_O - r x F, minus omega x (T omega)
    m0 = f[3] - (r1 * f[2] - r2 * f[1]) - (wy * tz - wz * ty)
    m1 = f[4] - (r2 * f[0] - r0 * f[2]) - (wz * tx - wx * tz)
    m2 = f[5] - (r0 * f[1] - r1 * f[0]) - (wx * ty - wy * tx)
    al0 = inertia_inv[0, 0] * m0 + inertia_inv[0, 1] * m1 + inertia_inv[0, 2] * m2
    al1 = inertia_inv[1, 0] * m0 + inertia_inv[1, 1] * m1 + inertia_inv[1, 2] * m2
    al2 = inertia_inv[2, 0] * m0 + inertia_inv[2, 1] * m1 + inertia_inv[2, 2] * m2
    # omega x r, then omega x (omega x r)
    v0, v1, v2 = wy * r2 - wz * r1, wz * r0 - wx * r2, wx * r1 - wy * r0
    c0, c1, c2 = wy * v2 - wz * v1, wz * v0 - wx * v2, wx * v1 - wy * v0
    out[0] = f[0] / mass + gravity[0] - (al1 * r2 - al2 * r1) - c0
    out[1] = f[1] / mass + gravity[1] - (al2 * r0 - al0 * r2) - c1
    out[2] = f[2] / mass + gravity[2] - (al0 * r1 - al1 * r0) - c2
    out[3] = al0
    out[4] = al1
    out[5] = al2


@numba.njit(cache=True, **NO_REFCOUNTS)
def com_wrench_into(mass: float, inertia: FloatArray, gravity: FloatArray, com: FloatArray,
                    R: FloatArray, vel: FloatArray, acc: FloatArray, U: FloatArray) -> None:
    """Wrench ``U`` (6,) the cables must produce for the accelerations ``acc`` (origin, Euler
    angles) at velocity ``vel``, centre of mass at ``com`` (platform frame), rotation ``R``."""
    r0 = R[0, 0] * com[0] + R[0, 1] * com[1] + R[0, 2] * com[2]
    r1 = R[1, 0] * com[0] + R[1, 1] * com[1] + R[1, 2] * com[2]
    r2 = R[2, 0] * com[0] + R[2, 1] * com[1] + R[2, 2] * com[2]
    wx, wy, wz = vel[3], vel[4], vel[5]
    a0, a1, a2 = acc[3], acc[4], acc[5]
    v0, v1, v2 = wy * r2 - wz * r1, wz * r0 - wx * r2, wx * r1 - wy * r0
    c0, c1, c2 = wy * v2 - wz * v1, wz * v0 - wx * v2, wx * v1 - wy * v0
    f0 = mass * (acc[0] + (a1 * r2 - a2 * r1) + c0 - gravity[0])
    f1 = mass * (acc[1] + (a2 * r0 - a0 * r2) + c1 - gravity[1])
    f2 = mass * (acc[2] + (a0 * r1 - a1 * r0) + c2 - gravity[2])
    tx = inertia[0, 0] * wx + inertia[0, 1] * wy + inertia[0, 2] * wz
    ty = inertia[1, 0] * wx + inertia[1, 1] * wy + inertia[1, 2] * wz
    tz = inertia[2, 0] * wx + inertia[2, 1] * wy + inertia[2, 2] * wz
    U[0], U[1], U[2] = f0, f1, f2
    for i in range(3):
        U[3 + i] = inertia[i, 0] * a0 + inertia[i, 1] * a1 + inertia[i, 2] * a2
    U[3] += (wy * tz - wz * ty) + (r1 * f2 - r2 * f1)
    U[4] += (wz * tx - wx * tz) + (r2 * f0 - r0 * f2)
    U[5] += (wx * ty - wy * tx) + (r0 * f1 - r1 * f0)


def has_com_offset(com: ArrayLike | None) -> bool:
    """True when a centre of mass is given and is not the platform origin."""
    return com is not None and bool(np.any(np.asarray(com, dtype=float) != 0.0))


def gravity_wrenches(mass: float, gravity: ArrayLike, com: ArrayLike, poses: ArrayLike
                     ) -> FloatArray:
    """``P(X) = [m g; (R c) x m g]`` (N, 6) in N and N m for poses (N, 6): gravity's wrench
    about the platform origin with the centre of mass at ``c`` (platform frame, m)."""
    from cdpr_cli.model.geometry import rotation_matrix

    X = np.atleast_2d(np.asarray(poses, dtype=float))
    mg = mass * np.asarray(gravity, dtype=float)
    c = np.asarray(com, dtype=float)
    out = np.empty((X.shape[0], 6))
    out[:, :3] = mg
    for k in range(X.shape[0]):
        out[k, 3:] = np.cross(rotation_matrix(X[k, 3:]) @ c, mg)
    return out


def com_required_wrenches(mass: float, inertia: ArrayLike, gravity: ArrayLike, com: ArrayLike,
                          poses: ArrayLike, velocities: ArrayLike, accelerations: ArrayLike
                          ) -> FloatArray:
    """:func:`com_wrench_into` for many samples (N, 6) (no disturbance)."""
    from cdpr_cli.model.geometry import rotation_matrix

    X = np.atleast_2d(np.asarray(poses, dtype=float))
    V = np.atleast_2d(np.asarray(velocities, dtype=float))
    A = np.atleast_2d(np.asarray(accelerations, dtype=float))
    T = np.ascontiguousarray(inertia, dtype=float)
    g = np.ascontiguousarray(gravity, dtype=float)
    c = np.ascontiguousarray(com, dtype=float)
    out = np.empty((X.shape[0], 6))
    for k in range(X.shape[0]):
        com_wrench_into(float(mass), T, g, c, rotation_matrix(X[k, 3:]),
                        np.ascontiguousarray(V[k]), np.ascontiguousarray(A[k]), out[k])
    return out
