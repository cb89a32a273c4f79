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
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@numba.njit(cache=True, fastmath=False)
def rotation_into(phi: FloatArray, R: FloatArray) -> None:
    """Write the rotation matrix of eq. (4) for Euler angles ``phi`` (rad) into ``R`` (3x3)."""
    cx, sx = np.cos(phi[0]), np.sin(phi[0])
    cy, sy = np.cos(phi[1]), np.sin(phi[1])
    cz, sz = np.cos(phi[2]), np.sin(phi[2])
    R[0, 0] = cz * cy
    R[0, 1] = cz * sy * sx - sz * cx
    R[0, 2] = cz * sy * cx + sz * sx
    R[1, 0] = sz * cy
    R[1, 1] = sz * sy * sx + cz * cx
    R[1, 2] = sz * sy * cx - cz * sx
    R[2, 0] = -sy
    R[2, 1] = cy * sx
    R[2, 2] = cy * cx


@numba.njit(cache=True)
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


@numba.njit(cache=True)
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
