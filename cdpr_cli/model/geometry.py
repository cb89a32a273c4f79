"""Cable geometry of the paper, eq. (3)-(6), as compiled kernels.

Conventions
-----------
Pose ``X = [x, y, z, phi_x, phi_y, phi_z]`` (m, rad), world frame ``Oxyz``.
``R = Rz(phi_z) @ Ry(phi_y) @ Rx(phi_x)`` (eq. 4) maps platform-frame vectors
to the world frame. For cable i with base point ``C_i`` (world, m) and platform
point ``D_i,s`` (platform frame, m):

- ``D_i = R @ D_i,s + lambda`` (eq. 3)
- ``u_i = (C_i - D_i) / |C_i - D_i|`` (eq. 5), the unit vector along the cable,
  pointing from the platform to the base
- ``rho_i = (R @ D_i,s) x u_i`` (eq. 6)
- ``W = [u; rho]`` (6 x m) so that ``W @ tau`` is the wrench ``[F; M]`` (N, N m)
  the cables exert on the platform, moment about the platform centre, world frame.

Every column of W is minus the gradient of the cable length with respect to the
platform's position and world-frame rotation vector.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.rotation import rzyx_entries

FloatArray = NDArray[np.float64]


_entries = numba.njit(cache=True, inline="always")(rzyx_entries)


@numba.njit(cache=True, fastmath=False, **NO_REFCOUNTS)
def rotation_into(phi: FloatArray, R: FloatArray) -> None:
    """Write the rotation matrix of eq. (4) for Euler angles ``phi`` (rad) into ``R`` (3x3)."""
    rows = _entries(np.cos(phi[0]), np.sin(phi[0]), np.cos(phi[1]), np.sin(phi[1]),
                    np.cos(phi[2]), np.sin(phi[2]))
    for i in range(3):
        for j in range(3):
            R[i, j] = rows[i][j]


@numba.njit(cache=True, inline="always")
def rotation_and_axes_into(phi_x: float, phi_y: float, phi_z: float,
                           R: FloatArray) -> tuple[float, float, float, float, float]:
    """Write ``R`` as :func:`rotation_into` does and return the entries
    ``(e00, e10, e20, e01, e11)`` of ``E(phi)``, whose columns are the world axes of the
    three Euler rotations (``omega = E phi_dot``; its third column is ``z``): for length
    Jacobians, which need both, from one evaluation of each sine and cosine (angles in
    rad)."""
    cy, sy = np.cos(phi_y), np.sin(phi_y)
    cz, sz = np.cos(phi_z), np.sin(phi_z)
    rows = _entries(np.cos(phi_x), np.sin(phi_x), cy, sy, cz, sz)
    for i in range(3):
        for j in range(3):
            R[i, j] = rows[i][j]
    return cz * cy, sz * cy, -sy, -sz, cz


@numba.njit(cache=True, **NO_REFCOUNTS)
def wrench_matrix_into(
    pose: FloatArray, base: FloatArray, platform: FloatArray, W: FloatArray, R: FloatArray
) -> float:
    """Write the wrench matrix ``W`` (6 x m) at ``pose``; return the shortest cable length (m).

    Parameters
    ----------
    pose : (6,) array
        Platform pose, m and rad.
    base : (m, 3) array
        Base points ``C_i``, world frame, m.
    platform : (m, 3) array
        Platform points ``D_i,s``, platform frame, m.
    W : (6, m) array
        Output.
    R : (3, 3) array
        Scratch space, receives the rotation matrix.

    Returns
    -------
    float
        ``min_i |C_i - D_i|`` in m. A zero-length cable leaves its column of W at zero.
    """
    rotation_into(pose[3:6], R)
    shortest = np.inf
    for i in range(base.shape[0]):
        # r = R D_i,s (world frame arm), d = C_i - D_i
        r0 = R[0, 0] * platform[i, 0] + R[0, 1] * platform[i, 1] + R[0, 2] * platform[i, 2]
        r1 = R[1, 0] * platform[i, 0] + R[1, 1] * platform[i, 1] + R[1, 2] * platform[i, 2]
        r2 = R[2, 0] * platform[i, 0] + R[2, 1] * platform[i, 1] + R[2, 2] * platform[i, 2]
        d0 = base[i, 0] - r0 - pose[0]
        d1 = base[i, 1] - r1 - pose[1]
        d2 = base[i, 2] - r2 - pose[2]
        length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        shortest = min(shortest, length)
        if length > 0.0:
            u0, u1, u2 = d0 / length, d1 / length, d2 / length
        else:
            u0 = u1 = u2 = 0.0
        W[0, i] = u0
        W[1, i] = u1
        W[2, i] = u2
        W[3, i] = r1 * u2 - r2 * u1
        W[4, i] = r2 * u0 - r0 * u2
        W[5, i] = r0 * u1 - r1 * u0
    return shortest


@numba.njit(cache=True, **NO_REFCOUNTS)
def cable_lengths_into(
    pose: FloatArray, base: FloatArray, platform: FloatArray, out: FloatArray, R: FloatArray
) -> None:
    """Write the cable lengths ``|C_i - D_i|`` (m) at ``pose`` into ``out`` (m,)."""
    rotation_into(pose[3:6], R)
    for i in range(base.shape[0]):
        s = 0.0
        for a in range(3):
            r = R[a, 0] * platform[i, 0] + R[a, 1] * platform[i, 1] + R[a, 2] * platform[i, 2]
            d = base[i, a] - r - pose[a]
            s += d * d
        out[i] = np.sqrt(s)


@numba.njit(cache=True)
def _wrench_matrices(poses: FloatArray, base: FloatArray, platform: FloatArray) -> FloatArray:
    K = poses.shape[0]
    out = np.empty((K, 6, base.shape[0]))
    R = np.empty((3, 3))
    for k in range(K):
        wrench_matrix_into(poses[k], base, platform, out[k], R)
    return out


def rotation_matrix(phi: FloatArray) -> FloatArray:
    """Rotation matrix of eq. (4) for Euler angles ``phi = [phi_x, phi_y, phi_z]`` (rad)."""
    R = np.empty((3, 3))
    rotation_into(np.ascontiguousarray(phi, dtype=np.float64), R)
    return R


def wrench_matrix(pose: FloatArray, base: FloatArray, platform: FloatArray) -> FloatArray:
    """Wrench matrix W (6 x m) of one pose; see the module docstring for frames and units."""
    return wrench_matrices(np.asarray(pose, dtype=np.float64)[None, :], base, platform)[0]


def wrench_matrices(poses: FloatArray, base: FloatArray, platform: FloatArray) -> FloatArray:
    """Wrench matrices of many poses.

    Parameters
    ----------
    poses : (K, 6) array
        Poses, m and rad.
    base, platform : (m, 3) arrays
        Base points (world frame) and platform points (platform frame), m.

    Returns
    -------
    (K, 6, m) array
    """
    return _wrench_matrices(
        np.ascontiguousarray(poses, dtype=np.float64),
        np.ascontiguousarray(base, dtype=np.float64),
        np.ascontiguousarray(platform, dtype=np.float64),
    )


def cable_lengths(pose: FloatArray, base: FloatArray, platform: FloatArray) -> FloatArray:
    """Cable lengths (m,) in m at one pose."""
    out = np.empty(np.shape(base)[0])
    cable_lengths_into(
        np.ascontiguousarray(pose, dtype=np.float64),
        np.ascontiguousarray(base, dtype=np.float64),
        np.ascontiguousarray(platform, dtype=np.float64),
        out,
        np.empty((3, 3)),
    )
    return out


# --- swivel pulleys ----------------------------------------------------------------------------
#
# A cable with a swivel pulley arrives at the fixed point F (world frame) travelling along the
# swivel axis a (unit), wraps around a pulley of radius r whose plane contains a and swivels
# about it to face the platform point D, and leaves it at L towards D. With e the unit
# component of D - F perpendicular to a, the pulley centre is C = F + r e; in the pulley
# plane (x along e, y along a, origin C) D is at (x, y) = (|D - F|_perp - r, (D - F).a),
# d = |(x, y)|, and the leave point is at the angle theta = atan2(y, x) + acos(r / d) (the
# tangent from D that the cable reaches going round from F, which is at angle pi, in the
# direction a). The straight part is s = sqrt(d^2 - r^2), the wrapped arc r * beta with
# beta = (pi - theta) mod 2 pi, and u = (L - D) / s. The length s + r beta then has gradient
# -u with respect to D (the arc takes up what the straight part gives), so W keeps its
# meaning: every column is minus the length's gradient. (CASPR's BaseRotatingPulleyAttachment
# computes the same C and L, but the arc as r * acos(n_F . n_L), which is wrong for wraps
# beyond pi.) pulleys rows: [r, a_x, a_y, a_z, F_x, F_y, F_z]; r = 0 is an ideal cable.

PULLEY_COLUMNS = 7
"""Columns of a pulley table row: radius (m), unit axis (3), entry point F (3, world, m)."""


@numba.njit(cache=True, **NO_REFCOUNTS)
def _pulley_cable(d0: float, d1: float, d2: float, row: FloatArray
                  ) -> tuple[float, float, float, float, float]:
    """Straight length s (m), whole length s + r beta (m) and u (3) of a pulley cable to the
    world point D = (d0, d1, d2). s = 0 (u = 0) when D is within the pulley or on its axis."""
    r = row[0]
    a0, a1, a2 = row[1], row[2], row[3]
    w0, w1, w2 = d0 - row[4], d1 - row[5], d2 - row[6]
    wa = w0 * a0 + w1 * a1 + w2 * a2
    p0, p1, p2 = w0 - wa * a0, w1 - wa * a1, w2 - wa * a2
    pn = np.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
    if pn <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    e0, e1, e2 = p0 / pn, p1 / pn, p2 / pn
    x = pn - r
    y = wa
    d = np.sqrt(x * x + y * y)
    if d <= r:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    theta = np.arctan2(y, x) + np.arccos(r / d)
    s = np.sqrt(d * d - r * r)
    beta = (np.pi - theta) % (2.0 * np.pi)
    c, sn = np.cos(theta), np.sin(theta)
    # L - D = (C + r (cos e + sin a)) - D, with C - D = -(x e + y a)
    l0 = (r * c - x) * e0 + (r * sn - y) * a0
    l1 = (r * c - x) * e1 + (r * sn - y) * a1
    l2 = (r * c - x) * e2 + (r * sn - y) * a2
    return s, s + r * beta, l0 / s, l1 / s, l2 / s


@numba.njit(cache=True, **NO_REFCOUNTS)
def cable_wrench_into(pose: FloatArray, base: FloatArray, platform: FloatArray,
                      pulleys: FloatArray, W: FloatArray, R: FloatArray) -> float:
    """:func:`wrench_matrix_into` with swivel pulleys; returns the shortest straight part (m).

    ``pulleys`` is (m, 7) (see ``PULLEY_COLUMNS``) or (0, 7) for a robot of ideal cables,
    which is then exactly :func:`wrench_matrix_into` (same operations, same bits).
    """
    if pulleys.shape[0] == 0:
        return wrench_matrix_into(pose, base, platform, W, R)
    rotation_into(pose[3:6], R)
    shortest = np.inf
    for i in range(base.shape[0]):
        r0 = R[0, 0] * platform[i, 0] + R[0, 1] * platform[i, 1] + R[0, 2] * platform[i, 2]
        r1 = R[1, 0] * platform[i, 0] + R[1, 1] * platform[i, 1] + R[1, 2] * platform[i, 2]
        r2 = R[2, 0] * platform[i, 0] + R[2, 1] * platform[i, 1] + R[2, 2] * platform[i, 2]
        if pulleys[i, 0] > 0.0:
            length, _, u0, u1, u2 = _pulley_cable(r0 + pose[0], r1 + pose[1], r2 + pose[2],
                                                  pulleys[i])
        else:
            d0 = base[i, 0] - r0 - pose[0]
            d1 = base[i, 1] - r1 - pose[1]
            d2 = base[i, 2] - r2 - pose[2]
            length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            if length > 0.0:
                u0, u1, u2 = d0 / length, d1 / length, d2 / length
            else:
                u0 = u1 = u2 = 0.0
        shortest = min(shortest, length)
        W[0, i] = u0
        W[1, i] = u1
        W[2, i] = u2
        W[3, i] = r1 * u2 - r2 * u1
        W[4, i] = r2 * u0 - r0 * u2
        W[5, i] = r0 * u1 - r1 * u0
    return shortest


@numba.njit(cache=True, **NO_REFCOUNTS)
def cable_lengths_pulley_into(pose: FloatArray, base: FloatArray, platform: FloatArray,
                              pulleys: FloatArray, out: FloatArray, R: FloatArray) -> None:
    """Cable lengths (m) with swivel pulleys (straight part + wrapped arc) into ``out``."""
    if pulleys.shape[0] == 0:
        cable_lengths_into(pose, base, platform, out, R)
        return
    rotation_into(pose[3:6], R)
    for i in range(base.shape[0]):
        q0 = R[0, 0] * platform[i, 0] + R[0, 1] * platform[i, 1] + R[0, 2] * platform[i, 2]
        q1 = R[1, 0] * platform[i, 0] + R[1, 1] * platform[i, 1] + R[1, 2] * platform[i, 2]
        q2 = R[2, 0] * platform[i, 0] + R[2, 1] * platform[i, 1] + R[2, 2] * platform[i, 2]
        if pulleys[i, 0] > 0.0:
            out[i] = _pulley_cable(q0 + pose[0], q1 + pose[1], q2 + pose[2], pulleys[i])[1]
        else:
            d0 = base[i, 0] - q0 - pose[0]
            d1 = base[i, 1] - q1 - pose[1]
            d2 = base[i, 2] - q2 - pose[2]
            out[i] = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@numba.njit(cache=True)
def _cable_wrench_matrices(poses: FloatArray, base: FloatArray, platform: FloatArray,
                           pulleys: FloatArray) -> FloatArray:
    out = np.empty((poses.shape[0], 6, base.shape[0]))
    R = np.empty((3, 3))
    for k in range(poses.shape[0]):
        cable_wrench_into(poses[k], base, platform, pulleys, out[k], R)
    return out


def no_pulleys() -> FloatArray:
    """The pulley table of a robot of ideal cables: shape (0, 7)."""
    return np.zeros((0, PULLEY_COLUMNS))


def pulley_table(radius: ArrayLike, axis: ArrayLike, point: ArrayLike) -> FloatArray:
    """Pulley table (m, 7) from radii (m,) in m, axes (m, 3) (normalised here) and entry
    points (m, 3) in the world frame (m); radius 0 marks an ideal cable."""
    r = np.asarray(radius, dtype=np.float64).reshape(-1)
    a = np.asarray(axis, dtype=np.float64).reshape(-1, 3)
    norms = np.linalg.norm(a, axis=1)
    a = np.where(norms[:, None] > 0, a / np.where(norms > 0, norms, 1.0)[:, None], 0.0)
    return np.ascontiguousarray(np.column_stack([r, a, np.asarray(point, float).reshape(-1, 3)]))


def cable_wrench_matrices(poses: ArrayLike, base: ArrayLike, platform: ArrayLike,
                          pulleys: ArrayLike | None = None) -> FloatArray:
    """Wrench matrices (K, 6, m) of poses (K, 6), with the pulley table ``pulleys`` (or none)."""
    table = no_pulleys() if pulleys is None else np.ascontiguousarray(pulleys, np.float64)
    return _cable_wrench_matrices(
        np.ascontiguousarray(np.atleast_2d(poses), dtype=np.float64),
        np.ascontiguousarray(base, dtype=np.float64),
        np.ascontiguousarray(platform, dtype=np.float64), table)


def cable_lengths_pulley(pose: ArrayLike, base: ArrayLike, platform: ArrayLike,
                         pulleys: ArrayLike | None = None) -> FloatArray:
    """Cable lengths (m,) in m at one pose, straight part + wrapped arc for pulley cables."""
    out = np.empty(np.shape(base)[0])
    table = no_pulleys() if pulleys is None else np.ascontiguousarray(pulleys, np.float64)
    cable_lengths_pulley_into(np.ascontiguousarray(pose, dtype=np.float64),
                              np.ascontiguousarray(base, dtype=np.float64),
                              np.ascontiguousarray(platform, dtype=np.float64), table, out,
                              np.empty((3, 3)))
    return out
