"""Model ``rigid_body``: exact Newton-Euler dynamics of the platform.

State inside the integrator: position ``x`` (m, world), unit quaternion ``q = (w, x, y, z)``
of ``R = Rz(phi_z) Ry(phi_y) Rx(phi_x)``, linear velocity ``v`` (m/s, world) and angular
velocity ``omega`` (rad/s, world frame)::

    m  v_dot            = F + m g                      F, M = W(X) tau + H  (M about the centre)
    I_w omega_dot       = M - omega x (I_w omega)      I_w = R T R^T (T: body-frame inertia)
    q_dot               = 1/2 (0, omega) (x) q         (world-frame omega multiplies on the left)

integrated by classical RK4 with the quaternion renormalised after every step (so the
orientation never drifts off SO(3)). The loop still sees the pose vector
``X = [x, phi]`` and its time derivative ``V = [v, phi_dot]``, with
``omega = E(phi) phi_dot``, ``E = [Rz Ry e_x, Rz e_y, e_z]`` for this Euler convention.
Every control period converts ``(X, V)`` to the integrator state and back (exact
formulas; the round trip costs ~1e-16), so ``(X, V)`` remain the whole state.
Euler angles are returned on the branch nearest the pose at the start of the period;
the conversion is singular at ``|phi_y| = pi/2`` (gimbal lock), as the pose vector is.

The controller may use the same model (``controller.model: rigid_body``):
:func:`rigid_wrench_into` gives the wrench that produces a pose acceleration ``a``,
``U = [m (a_lin - g); I_w (E a_rot + E_dot phi_dot) + omega x (I_w omega)]``.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.geometry import rotation_into, wrench_matrix_into
from cdpr_cli.plant.base import Plant, rk4_finish_into, rk4_stage_into

FloatArray = NDArray[np.float64]


class RigidWork(NamedTuple):
    """Scratch space of the ``rigid_body`` step: the 13-vector state x, q, v, omega."""

    W: FloatArray  # (6, m) wrench matrix at the stage pose
    R: FloatArray  # (3, 3)
    f: FloatArray  # (6,)
    pose: FloatArray  # (6,) stage pose
    y: FloatArray  # (13,)
    ys: FloatArray  # (13,) stage state
    ky: FloatArray  # (4, 13) stage derivatives


def make_work(m: int) -> RigidWork:
    """Scratch space for a robot with ``m`` cables."""
    return RigidWork(np.zeros((6, m)), np.zeros((3, 3)), np.zeros(6), np.zeros(6),
                     np.zeros(13), np.zeros(13), np.zeros((4, 13)))

NY = 13  # integrator state: x(3), q(4), v(3), omega(3)
TWO_PI = 2.0 * np.pi


@numba.njit(cache=True, inline="always")
def quaternion_from_euler_into(phi: FloatArray, q: FloatArray) -> None:
    """Unit quaternion ``(w, x, y, z)`` of ``Rz(phi[2]) Ry(phi[1]) Rx(phi[0])`` (rad) into ``q``."""
    cx, sx = np.cos(0.5 * phi[0]), np.sin(0.5 * phi[0])
    cy, sy = np.cos(0.5 * phi[1]), np.sin(0.5 * phi[1])
    cz, sz = np.cos(0.5 * phi[2]), np.sin(0.5 * phi[2])
    q[0] = cz * cy * cx + sz * sy * sx
    q[1] = cz * cy * sx - sz * sy * cx
    q[2] = cz * sy * cx + sz * cy * sx
    q[3] = sz * cy * cx - cz * sy * sx


@numba.njit(cache=True, inline="always")
def rotation_from_quaternion_into(q: FloatArray, R: FloatArray) -> None:
    """Rotation matrix of the quaternion ``q`` (normalised here) into ``R`` (3x3)."""
    n = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] / n, q[1] / n, q[2] / n, q[3] / n
    R[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[0, 1] = 2.0 * (x * y - w * z)
    R[0, 2] = 2.0 * (x * z + w * y)
    R[1, 0] = 2.0 * (x * y + w * z)
    R[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[1, 2] = 2.0 * (y * z - w * x)
    R[2, 0] = 2.0 * (x * z - w * y)
    R[2, 1] = 2.0 * (y * z + w * x)
    R[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@numba.njit(cache=True, inline="always")
def _near(angle: float, ref: float) -> float:
    """``angle + 2 pi k`` nearest ``ref`` (keeps the Euler angles continuous)."""
    return angle + TWO_PI * np.round((ref - angle) / TWO_PI)


@numba.njit(cache=True, inline="always")
def euler_from_rotation_into(R: FloatArray, ref: FloatArray, phi: FloatArray) -> None:
    """Euler angles (rad) of ``R = Rz Ry Rx`` into ``phi``, phi_x and phi_z nearest ``ref``.

    ``phi_y`` in [-pi/2, pi/2], from atan2 (accurate near the poles, unlike asin).
    """
    phi[1] = np.arctan2(-R[2, 0], np.sqrt(R[0, 0] * R[0, 0] + R[1, 0] * R[1, 0]))
    phi[0] = _near(np.arctan2(R[2, 1], R[2, 2]), ref[0])
    phi[2] = _near(np.arctan2(R[1, 0], R[0, 0]), ref[2])


@numba.njit(cache=True, inline="always")
def angular_velocity_into(phi: FloatArray, phid: FloatArray, omega: FloatArray) -> None:
    """World-frame angular velocity ``omega = E(phi) phid`` (rad/s) into ``omega`` (3,)."""
    cy, sy = np.cos(phi[1]), np.sin(phi[1])
    cz, sz = np.cos(phi[2]), np.sin(phi[2])
    omega[0] = cz * cy * phid[0] - sz * phid[1]
    omega[1] = sz * cy * phid[0] + cz * phid[1]
    omega[2] = -sy * phid[0] + phid[2]


@numba.njit(cache=True, inline="always")
def euler_rates_into(phi: FloatArray, omega: FloatArray, phid: FloatArray) -> None:
    """Euler-angle rates ``phid = E(phi)^-1 omega`` (rad/s); singular at cos(phi_y) = 0."""
    cy, sy = np.cos(phi[1]), np.sin(phi[1])
    cz, sz = np.cos(phi[2]), np.sin(phi[2])
    px = (cz * omega[0] + sz * omega[1]) / cy
    phid[0] = px
    phid[1] = -sz * omega[0] + cz * omega[1]
    phid[2] = omega[2] + sy * px


@numba.njit(cache=True, inline="always")
def pose_of_state_into(y: FloatArray, R: FloatArray, pose: FloatArray) -> None:
    """Pose vector (6,) of the integrator state ``y`` (its Euler angles on the branch
    nearest ``pose``'s); ``R`` (3x3) receives the rotation."""
    rotation_from_quaternion_into(y[3:7], R)
    for a in range(3):
        pose[a] = y[a]
    # the geometry is evaluated through the pose vector so that there is one W code path
    euler_from_rotation_into(R, pose[3:6], pose[3:6])


@numba.njit(cache=True, inline="always")
def rhs_given_w(mass: float, g: FloatArray, T: FloatArray, Tinv: FloatArray, y: FloatArray,
                tau: FloatArray, H: FloatArray, W: FloatArray, R: FloatArray, f: FloatArray,
                dy: FloatArray) -> None:
    """``dy = f(y)`` with the wrench matrix ``W`` and rotation ``R`` of ``y`` given; the
    platform's mass (kg), gravity (3,) (m/s^2), body inertia ``T`` and its inverse (3x3)."""
    for r in range(6):
        s = H[r]
        for j in range(tau.shape[0]):
            s += W[r, j] * tau[j]
        f[r] = s
    ox, oy, oz = y[10], y[11], y[12]
    for a in range(3):
        dy[a] = y[7 + a]
        dy[7 + a] = f[a] / mass + g[a]
    qw, qx, qy, qz = y[3], y[4], y[5], y[6]
    dy[3] = 0.5 * (-ox * qx - oy * qy - oz * qz)
    dy[4] = 0.5 * (ox * qw + oy * qz - oz * qy)
    dy[5] = 0.5 * (oy * qw + oz * qx - ox * qz)
    dy[6] = 0.5 * (oz * qw + ox * qy - oy * qx)
    # body frame: omega_b = R^T omega, M_b = R^T M; omega_b_dot = T^-1 (M_b - omega_b x T omega_b)
    wb0 = R[0, 0] * ox + R[1, 0] * oy + R[2, 0] * oz
    wb1 = R[0, 1] * ox + R[1, 1] * oy + R[2, 1] * oz
    wb2 = R[0, 2] * ox + R[1, 2] * oy + R[2, 2] * oz
    L0 = T[0, 0] * wb0 + T[0, 1] * wb1 + T[0, 2] * wb2
    L1 = T[1, 0] * wb0 + T[1, 1] * wb1 + T[1, 2] * wb2
    L2 = T[2, 0] * wb0 + T[2, 1] * wb1 + T[2, 2] * wb2
    m0 = R[0, 0] * f[3] + R[1, 0] * f[4] + R[2, 0] * f[5] - (wb1 * L2 - wb2 * L1)
    m1 = R[0, 1] * f[3] + R[1, 1] * f[4] + R[2, 1] * f[5] - (wb2 * L0 - wb0 * L2)
    m2 = R[0, 2] * f[3] + R[1, 2] * f[4] + R[2, 2] * f[5] - (wb0 * L1 - wb1 * L0)
    a0 = Tinv[0, 0] * m0 + Tinv[0, 1] * m1 + Tinv[0, 2] * m2
    a1 = Tinv[1, 0] * m0 + Tinv[1, 1] * m1 + Tinv[1, 2] * m2
    a2 = Tinv[2, 0] * m0 + Tinv[2, 1] * m1 + Tinv[2, 2] * m2
    for a in range(3):  # omega_dot = R omega_b_dot (R_dot omega_b = omega x omega = 0)
        dy[10 + a] = R[a, 0] * a0 + R[a, 1] * a1 + R[a, 2] * a2


@numba.njit(cache=True, inline="always")
def state_from_pose_into(X: FloatArray, V: FloatArray, y: FloatArray) -> None:
    """The integrator state ``y[:13] = [x, q, v, omega]`` of pose ``X`` and its rate ``V``."""
    for a in range(3):
        y[a] = X[a]
        y[7 + a] = V[a]
    quaternion_from_euler_into(X[3:6], y[3:7])
    angular_velocity_into(X[3:6], V[3:6], y[10:13])


@numba.njit(cache=True, inline="always")
def normalise_quaternion(y: FloatArray) -> None:
    """Back to a unit quaternion ``y[3:7]`` after an integration step."""
    n = np.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6])
    for a in range(3, 7):
        y[a] /= n


@numba.njit(cache=True, inline="always")
def pose_from_state_into(y: FloatArray, X: FloatArray, V: FloatArray, R: FloatArray) -> None:
    """Pose ``X`` (Euler angles nearest the previous ones in ``X``) and rate ``V`` of the
    state ``y[:13]``; ``R`` (3, 3) is scratch."""
    rotation_from_quaternion_into(y[3:7], R)
    euler_from_rotation_into(R, X[3:6], X[3:6])
    for a in range(3):
        X[a] = y[a]
        V[a] = y[7 + a]
    euler_rates_into(X[3:6], y[10:13], V[3:6])


@numba.njit(cache=True, inline="always")
def platform_state_into(rigid: bool, X: FloatArray, V: FloatArray, z: FloatArray) -> None:
    """The platform's part ``z[:13]`` of an integrator state: ``[x, q, v, omega]`` for the
    rigid body (``rigid``), else ``[X, V, 0]`` (model ``paper``)."""
    if rigid:
        state_from_pose_into(X, V, z)
    else:
        for a in range(6):
            z[a] = X[a]
            z[6 + a] = V[a]
        z[12] = 0.0


@numba.njit(cache=True, inline="always")
def platform_state_out(rigid: bool, z: FloatArray, X: FloatArray, V: FloatArray,
                       R: FloatArray) -> None:
    """Pose ``X`` and rate ``V`` of the platform's part of ``z`` (:func:`platform_state_into`);
    ``R`` (3, 3) scratch."""
    if rigid:
        pose_from_state_into(z, X, V, R)
    else:
        for a in range(6):
            X[a] = z[a]
            V[a] = z[6 + a]


@numba.njit(cache=True, inline="always")
def rigid_body_step(plant: Plant, X: FloatArray, V: FloatArray, tau: FloatArray,
                    H: FloatArray, dt: float, substeps: int, wk: RigidWork,
                    held: bool = False) -> None:
    """Advance pose ``X`` (m, rad) and its derivative ``V`` by ``dt`` (s) in ``substeps``
    RK4 steps of the Newton-Euler equations; ``tau`` (N) and ``H`` (N, N m) held.
    ``held``: the centre is fixed (a ``3R`` pattern), its rates are zero."""
    # tuple fields are read once and the stages run in this body (see plant.base.rk4_step)
    mass, g, T, Tinv = plant.mass, plant.gravity, plant.inertia, plant.inertia_inv
    base, platform = plant.base, plant.platform
    W, R, f, pose, y, ys, k = wk.W, wk.R, wk.f, wk.pose, wk.y, wk.ys, wk.ky
    state_from_pose_into(X, V, y)
    h = dt / substeps
    for _ in range(substeps):
        for stage in range(4):
            rk4_stage_into(y, k, stage, h, NY, ys)
            pose_of_state_into(ys, R, pose)
            wrench_matrix_into(pose, base, platform, W, R)
            rhs_given_w(mass, g, T, Tinv, ys, tau, H, W, R, f, k[stage])
            if held:  # the joint carries the force rows
                for a in range(3):
                    k[stage, a] = 0.0
                    k[stage, 7 + a] = 0.0
        rk4_finish_into(y, k, h, NY)
        normalise_quaternion(y)
    pose_from_state_into(y, X, V, R)


@numba.njit(cache=True, inline="always")
def rigid_wrench_into(mass: float, inertia: FloatArray, gravity: FloatArray, pose: FloatArray,
                      vel: FloatArray, a: FloatArray, U: FloatArray, R: FloatArray) -> None:
    """Wrench ``U`` (N, N m, world) giving the pose acceleration ``a`` at ``(pose, vel)`` under
    the Newton-Euler model, less gravity: ``U = M(X) a + b(X, Xd) - P`` (module docstring).

    ``R`` (3x3) is scratch.
    """
    for i in range(3):
        U[i] = mass * (a[i] - gravity[i])
    phi, phid = pose[3:6], vel[3:6]
    rotation_into(phi, R)
    cy, sy = np.cos(phi[1]), np.sin(phi[1])
    cz, sz = np.cos(phi[2]), np.sin(phi[2])
    px, py, pz = phid[0], phid[1], phid[2]
    # omega = E phid; alpha = E a_rot + E_dot phid (world-frame angular acceleration)
    o0 = cz * cy * px - sz * py
    o1 = sz * cy * px + cz * py
    o2 = -sy * px + pz
    e0 = (-sz * cy * pz - cz * sy * py) * px - cz * pz * py
    e1 = (cz * cy * pz - sz * sy * py) * px - sz * pz * py
    e2 = -cy * py * px
    al0 = cz * cy * a[3] - sz * a[4] + e0
    al1 = sz * cy * a[3] + cz * a[4] + e1
    al2 = -sy * a[3] + a[5] + e2
    T = inertia
    # body frame: tau_b = T alpha_b + omega_b x T omega_b, then U_rot = R tau_b
    wb0 = R[0, 0] * o0 + R[1, 0] * o1 + R[2, 0] * o2
    wb1 = R[0, 1] * o0 + R[1, 1] * o1 + R[2, 1] * o2
    wb2 = R[0, 2] * o0 + R[1, 2] * o1 + R[2, 2] * o2
    ab0 = R[0, 0] * al0 + R[1, 0] * al1 + R[2, 0] * al2
    ab1 = R[0, 1] * al0 + R[1, 1] * al1 + R[2, 1] * al2
    ab2 = R[0, 2] * al0 + R[1, 2] * al1 + R[2, 2] * al2
    L0 = T[0, 0] * wb0 + T[0, 1] * wb1 + T[0, 2] * wb2
    L1 = T[1, 0] * wb0 + T[1, 1] * wb1 + T[1, 2] * wb2
    L2 = T[2, 0] * wb0 + T[2, 1] * wb1 + T[2, 2] * wb2
    t0 = T[0, 0] * ab0 + T[0, 1] * ab1 + T[0, 2] * ab2 + (wb1 * L2 - wb2 * L1)
    t1 = T[1, 0] * ab0 + T[1, 1] * ab1 + T[1, 2] * ab2 + (wb2 * L0 - wb0 * L2)
    t2 = T[2, 0] * ab0 + T[2, 1] * ab1 + T[2, 2] * ab2 + (wb0 * L1 - wb1 * L0)
    for i in range(3):
        U[3 + i] = R[i, 0] * t0 + R[i, 1] * t1 + R[i, 2] * t2


@numba.njit(cache=True, **NO_REFCOUNTS)
def kernel(plant: Plant, cab: Any, X: FloatArray, V: FloatArray, tau: FloatArray,
           H: FloatArray, dt: float, substeps: int, wk: RigidWork) -> None:
    """The closed loop's plant step (the family's signature, :mod:`cdpr_cli.plant.registry`)."""
    rigid_body_step(plant, X, V, tau, H, dt, substeps, wk)
