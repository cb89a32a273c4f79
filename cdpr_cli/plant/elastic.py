"""Elastic cables on winches (``robot.cable_model: {type: elastic}``, ``robot.winches``).

Cable i is a tension-only spring-damper between its exit point and its platform point::

    tau_i = max(0, (EA_i / L0_i)(L_i - L0_i) + (c_i / L0_i)(L_dot_i - L0_dot_i))

with ``L_i`` the geometric length (m) and ``L0_i = L0_i(0) + r theta_i`` the unstretched
length paid out by winch i (drum angle ``theta_i`` in rad, **positive pays cable out**).
The drum (inertia J at the drum, kg m^2) obeys::

    J theta_ddot = r tau_i - T_i - b theta_dot - f_c tanh(theta_dot / eps)

``T_i`` the motor torque at the drum (N m, **positive reels cable in**), ``b`` viscous
(N m s/rad) and ``f_c`` Coulomb (N m) friction, smoothed over ``eps`` (rad/s). The torque
saturates at ``+-torque_max`` and the drum speed at ``speed_max / r``: at the speed limit
an acceleration beyond it is cut to zero. The cut is made at each RK4 stage, so a substep
that starts below the limit can end above it by less than ``h |theta_ddot|`` (the stages
evaluated below it still accelerate); beyond it the drum can only slow down. Clamping the
speed after the substep would break ``theta_dot = d theta / dt``, so the tolerance is kept
and documented (docs/plant-models.md: 4e-4 of the limit measured).

The low-level tension law turns the desired tension ``tau_d`` (the allocator's request,
clipped to [0, max]) into a torque::

    T_i = r (tau_d + k_p (tau_d - tau_i) - k_d tau_dot_i)

with the measured tension ``tau_i`` (an ideal load cell) and
``tau_dot_i = (EA/L0)(L_dot_i - r theta_dot_i)``, the rate of the spring term, which the
drive computes from the drum speed and the cable length rate of the platform's
kinematics. It is used also when the cable is slack: then ``k_d`` brakes the drum to
follow the cable (a free drum would keep paying out slack) and ``tau_d (1 + k_p)`` reels
the slack in. For a fixed platform the tension error obeys
``tau_ddot = -w_n^2 ((1 + k_p)(tau - tau_d) + k_d tau_dot)``, ``w_n^2 = r^2 EA / (L0 J)``:
``k_d`` defaults to a damping ratio of 0.7 at the initial rest lengths (see
:func:`default_kd`), so that stiff cables and a fast drum approach the ideal plant.

Integration: the platform state of the plant model (``paper``: X, V; ``rigid_body``:
x, q, v, omega) and the winch states ``(theta, theta_dot)`` go through the same RK4
step, with tensions re-evaluated at every stage; ``tau_d`` is held over the control
period. The winch state persists in the plant's scratch between control periods.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.dynamics import acceleration_into
from cdpr_cli.model.geometry import cable_lengths_into, wrench_matrix_into
from cdpr_cli.plant.base import Plant, rk4_finish_into, rk4_stage_into
from cdpr_cli.plant.registry import IDEAL, RIGID_BODY
from cdpr_cli.plant.rigid_body import (
    angular_velocity_into,
    normalise_quaternion,
    platform_state_into,
    platform_state_out,
    pose_of_state_into,
    rhs_given_w,
)

FloatArray = NDArray[np.float64]

NP = 13  # platform part of the elastic integrator state (paper uses the first 12)
PD_LAW, CASCADED = 0, 1
"""``robot.winches.tension_loop``: ``pd`` (fixed k_p, k_d) or ``cascaded``."""


class ElasticWork(NamedTuple):
    """Scratch space of the elastic step: the platform part (13) and drum angles and rates."""

    W: FloatArray  # (6, m)
    R: FloatArray  # (3, 3)
    f: FloatArray  # (6,)
    pose: FloatArray  # (6,) stage pose
    length: FloatArray  # (m,) cable lengths, m
    omega: FloatArray  # (3,)
    tau: FloatArray  # (m,) stage tensions, N
    tau_d: FloatArray  # (m,) desired tensions held over the period, N
    accw: FloatArray  # (m,)
    winch: FloatArray  # (2m,) drum angles (rad) and rates (rad/s): state kept between periods
    z: FloatArray  # (13 + 2m,)
    zs: FloatArray
    kz: FloatArray  # (4, 13 + 2m)
    free: FloatArray  # (6,) 1 for a free pose coordinate (all ones but on a motion pattern)


def make_work(m: int, free: FloatArray | None = None) -> ElasticWork:
    """Scratch space for a robot with ``m`` cables (``free``: a motion pattern's mask)."""
    n = NP + 2 * m
    mask = np.ones(6) if free is None else np.asarray(free, dtype=np.float64).copy()
    return ElasticWork(np.zeros((6, m)), np.zeros((3, 3)), np.zeros(6), np.zeros(6),
                       np.zeros(m), np.zeros(3), np.zeros(m), np.zeros(m), np.zeros(m),
                       np.zeros(2 * m), np.zeros(n), np.zeros(n), np.zeros((4, n)), mask)


class Cables(NamedTuple):
    """Cable and winch parameters in kernel form (SI, at the drum; see module docstring)."""

    model: int  # IDEAL | ELASTIC
    EA: FloatArray  # (m,) N
    damping: FloatArray  # (m,) N s
    rest0: FloatArray  # (m,) L0(0), m
    radius: float  # m
    inertia: float  # kg m^2
    viscous: float  # N m s/rad
    coulomb: float  # N m
    coulomb_eps: float  # rad/s
    torque_max: float  # N m
    speed_max: float  # rad/s of the drum
    kp: float  # 1
    kd: float  # s
    locked: bool
    weight: FloatArray  # (m,) N per m of unstrained cable (catenary cables; else zeros)
    loop: int = 0  # PD_LAW | CASCADED (the drum's tension loop, module docstring)
    bandwidth: float = 0.0  # rad/s, w_c of the cascaded loop
    zeta: float = 0.0  # damping ratio of the cascaded loop


class Drive(NamedTuple):
    """The scalar winch parameters of :class:`Cables` (SI, at the drum): a tuple without
    arrays, which numba binds to an argument at no reference-counting cost."""

    radius: float
    inertia: float
    viscous: float
    coulomb: float
    coulomb_eps: float
    torque_max: float
    speed_max: float
    kp: float
    kd: float
    locked: bool
    loop: int
    bandwidth: float
    zeta: float


@numba.njit(cache=True, inline="always")
def drive_of(cab: Cables) -> Drive:
    """The winch parameters of ``cab``."""
    return Drive(cab.radius, cab.inertia, cab.viscous, cab.coulomb, cab.coulomb_eps,
                 cab.torque_max, cab.speed_max, cab.kp, cab.kd, cab.locked, cab.loop,
                 cab.bandwidth, cab.zeta)


def ideal_cables(m: int) -> Cables:
    """Kernel parameters of ideal (inextensible) cables: only lengths are recorded."""
    z = np.zeros(m)
    return Cables(IDEAL, z, z.copy(), z.copy(), 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
                  False, z.copy(), PD_LAW, 0.0, 0.0)


def rest_lengths(EA: FloatArray, length: FloatArray, tension: FloatArray) -> FloatArray:
    """Unstretched lengths (m) giving ``tension`` (N) at ``length`` (m): ``EA L / (EA + tau)``."""
    return EA * length / (EA + tension)


def default_kd(EA: FloatArray, rest: FloatArray, radius: float, inertia: float, kp: float,
               zeta: float = 0.7) -> float:
    """Tension-rate gain (s) for damping ratio ``zeta`` of the stiffest cable's tension loop:
    ``k_d = 2 zeta sqrt(1 + k_p) / w_n``, ``w_n = sqrt(r^2 EA / (L0 J))``."""
    wn = float(np.sqrt(radius**2 * np.max(EA / rest) / inertia))
    return 2.0 * zeta * np.sqrt(1.0 + kp) / wn


def fastest_mode(cab: Cables, mass: float) -> float:
    """Largest natural rate (rad/s) of the cable/winch dynamics, for the substep rule.

    The platform on its cables (``sqrt(sum EA/L0 / m)``, all cables stiffening one
    direction at most) and, with turning drums, the closed tension loop: for a
    fixed platform its poles are the roots of ``s^2 + w_n^2 k_d s + w_n^2 (1 + k_p)``.
    """
    k = cab.EA / cab.rest0
    rate = float(np.sqrt(np.sum(k) / mass))
    if not cab.locked and cab.loop == CASCADED:
        rate = max(rate, cab.bandwidth)  # its poles have modulus w_c at every length
    elif not cab.locked:
        wn2 = cab.radius**2 * float(np.max(k)) / cab.inertia
        roots = np.roots([1.0, wn2 * cab.kd, wn2 * (1.0 + cab.kp)])
        rate = max(rate, float(np.max(np.abs(roots))))
    return rate


@numba.njit(cache=True, inline="always")
def cascaded_torque(inertia: float, w: float, zeta: float, r: float, EA: float, L0: float,
                    tau: float, tau_d: float, Ld: float, L0d: float) -> float:
    """Motor torque (N m, positive reels in) of the cascaded tension loop of one winch of
    drum ``inertia`` (kg m^2) and radius ``r`` (m), bandwidth ``w`` (rad/s) and damping
    ratio ``zeta``.

    Outer loop: the drum speed reference pays out the cable's length rate plus a
    correction of the tension error, ``theta_dot_ref = (L_dot + K_t (tau - tau_d) / k) / r``;
    inner loop: the measured cable torque ``r tau`` is compensated and the drum speed
    follows its reference with gain ``K_v``, ``T = r tau + J K_v (theta_dot -
    theta_dot_ref)``. With ``K_v = 2 zeta w_c`` and ``K_t = w_c / (2 zeta)`` the tension
    error of a fixed platform obeys ``e'' + 2 zeta w_c e' + w_c^2 e = 0`` whatever the
    cable's length, EA, the drum's inertia J and radius r: written with the tension rate,
    ``T = r tau - J (2 zeta w_c tau_dot + w_c^2 (tau - tau_d)) / (r k)``.

    ``k`` is the tension's sensitivity to the paid-out length, ``-d tau / d L0 = EA L /
    L0^2 = EA / L0 + tau / L0`` (N/m; ``EA / L0`` when slack), so that the design holds
    exactly in the linearisation; ``tau_dot = (EA / L0) L_dot - k L0_dot`` (N/s) from the
    cable length rate ``Ld`` (the platform's kinematics, m/s) and ``L0d = r theta_dot``.
    """
    ks = EA / L0
    k = ks + tau / L0 if tau > 0.0 else ks
    rate = ks * Ld - k * L0d
    return r * tau - inertia * (2.0 * zeta * w * rate + w * w * (tau - tau_d)) / (r * k)


@numba.njit(cache=True, inline="always")
def cable_forces_into(W: FloatArray, L: FloatArray, v0: float, v1: float, v2: float,
                      o0: float, o1: float, o2: float, s: FloatArray, i_theta: int,
                      i_rate: int, tau_d: FloatArray, EA: FloatArray, c: FloatArray,
                      rest0: FloatArray, dr: Drive, tau: FloatArray, acc: FloatArray,
                      i_acc: int) -> None:
    """Tensions ``tau`` (N) and drum accelerations ``acc[i_acc:]`` (rad/s^2) of the cables of
    wrench matrix ``W`` and lengths ``L`` (m), platform velocity ``v`` (m/s) and angular
    velocity ``o`` (rad/s, world); drum angles (rad) and rates (rad/s) are
    ``s[i_theta:]`` and ``s[i_rate:]``; ``dr`` the drive. No tuple of arrays: this runs at
    every RK4 stage, and numba increfs every array of a tuple bound to an argument."""
    r, inertia, torque_max, speed_max = dr.radius, dr.inertia, dr.torque_max, dr.speed_max
    for i in range(L.shape[0]):
        # L_dot = -w_i . [v; omega]: W's columns are minus the length gradients
        Ld = -(W[0, i] * v0 + W[1, i] * v1 + W[2, i] * v2
               + W[3, i] * o0 + W[4, i] * o1 + W[5, i] * o2)
        thetad = s[i_rate + i]
        L0 = rest0[i] + r * s[i_theta + i]
        L0d = r * thetad
        k = EA[i] / L0
        spring = k * (L[i] - L0)
        t = spring + c[i] / L0 * (Ld - L0d)
        tau[i] = t if t > 0.0 else 0.0
        if dr.locked:
            acc[i_acc + i] = 0.0
            continue
        # the rate term acts on the speed mismatch also when slack: it keeps the drum
        # following the cable instead of spinning freely and paying out slack
        rate = k * (Ld - L0d)
        if dr.loop == CASCADED:
            T = cascaded_torque(inertia, dr.bandwidth, dr.zeta, r, EA[i], L0, tau[i], tau_d[i],
                                Ld, L0d)
        else:
            T = r * (tau_d[i] + dr.kp * (tau_d[i] - tau[i]) - dr.kd * rate)
        T = min(max(T, -torque_max), torque_max)
        a = (r * tau[i] - T - dr.viscous * thetad
             - dr.coulomb * np.tanh(thetad / dr.coulomb_eps)) / inertia
        if (thetad >= speed_max and a > 0.0) or (thetad <= -speed_max and a < 0.0):
            a = 0.0
        acc[i_acc + i] = a


@numba.njit(cache=True, inline="always")
def elastic_step(plant: Plant, cab: Cables, X: FloatArray, V: FloatArray, tau_d: FloatArray,
                 H: FloatArray, dt: float, substeps: int, wk: ElasticWork,
                 inertia_inv: FloatArray, rigid: bool, held: bool) -> None:
    """Advance platform (``X``, ``V``) and winches (``wk.winch``) by ``dt`` (s) in
    ``substeps`` RK4 steps; desired tensions ``tau_d`` (N) and ``H`` held.

    ``rigid``: the platform obeys the Newton-Euler equations (``held``: with its centre
    fixed, a ``3R`` pattern), else the paper model with the rotational inertia inverse
    ``inertia_inv`` (3, 3) and the pose rates of the coordinates that ``wk.free`` locks
    zeroed (a motion pattern's restricted dynamics; the plant's own inverse and all ones
    in 6 DOF).
    """
    # tuple fields are read once and the stages run in this body (see plant.base.rk4_step)
    mass, inertia, gravity = plant.mass, plant.inertia, plant.gravity
    base, platform = plant.base, plant.platform
    EA, damping, rest0, dr = cab.EA, cab.damping, cab.rest0, drive_of(cab)
    W, R, f, pose, L, omega, tau = wk.W, wk.R, wk.f, wk.pose, wk.length, wk.omega, wk.tau
    z, zs, k, winch, free = wk.z, wk.zs, wk.kz, wk.winch, wk.free
    m = tau_d.shape[0]
    n = NP + 2 * m
    platform_state_into(rigid, X, V, z)
    for i in range(2 * m):
        z[NP + i] = winch[i]
    h = dt / substeps
    for _ in range(substeps):
        for stage in range(4):
            rk4_stage_into(z, k, stage, h, n, zs)
            dz = k[stage]
            if rigid:
                pose_of_state_into(zs, R, pose)
                v0, v1, v2 = zs[7], zs[8], zs[9]
                for a in range(3):
                    omega[a] = zs[10 + a]
            else:
                for a in range(6):
                    pose[a] = zs[a]
                v0, v1, v2 = zs[6], zs[7], zs[8]
                angular_velocity_into(zs[3:6], zs[9:12], omega)
            wrench_matrix_into(pose, base, platform, W, R)
            cable_lengths_into(pose, base, platform, L, R)
            cable_forces_into(W, L, v0, v1, v2, omega[0], omega[1], omega[2], zs, NP, NP + m,
                              tau_d, EA, damping, rest0, dr, tau, dz, NP + m)
            for i in range(m):
                dz[NP + i] = zs[NP + m + i]
            if rigid:
                rhs_given_w(mass, gravity, inertia, inertia_inv, zs, tau, H, W, R, f, dz)
                if held:  # the centre is fixed: the joint carries the force rows
                    for a in range(3):
                        dz[a] = 0.0
                        dz[7 + a] = 0.0
            else:
                for a in range(6):
                    dz[a] = zs[6 + a]
                acceleration_into(mass, inertia, inertia_inv, gravity, W, tau, H, zs[6:12], f,
                                  dz[6:12])
                for a in range(6):
                    dz[6 + a] *= free[a]
                dz[12] = 0.0
        rk4_finish_into(z, k, h, n)
        if rigid:
            normalise_quaternion(z)
    platform_state_out(rigid, z, X, V, R)
    for i in range(2 * m):
        winch[i] = z[NP + i]


@numba.njit(cache=True, inline="always")
def lengths_rates_into(X: FloatArray, V: FloatArray, base: FloatArray, platform: FloatArray,
                       length: FloatArray, velocity: FloatArray, omega: FloatArray,
                       i: int) -> None:
    """Row ``i`` of ``length`` (m), ``velocity`` (m/s) and ``omega`` (rad/s, world): cable
    lengths, their rates and the angular velocity of the state ``(X, V)`` in one pass
    (one set of sines and cosines, no array views: this runs every step).

    ``L_dot_j = -u_j . (v + omega x (R D_j,s))``, ``omega = E(phi) phi_dot``.
    """
    cx, sx = np.cos(X[3]), np.sin(X[3])
    cy, sy = np.cos(X[4]), np.sin(X[4])
    cz, sz = np.cos(X[5]), np.sin(X[5])
    o0 = cz * cy * V[3] - sz * V[4]
    o1 = sz * cy * V[3] + cz * V[4]
    o2 = -sy * V[3] + V[5]
    omega[i, 0], omega[i, 1], omega[i, 2] = o0, o1, o2
    R00, R01, R02 = cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx
    R10, R11, R12 = sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx
    R20, R21, R22 = -sy, cy * sx, cy * cx
    for j in range(base.shape[0]):
        p0, p1, p2 = platform[j, 0], platform[j, 1], platform[j, 2]
        r0 = R00 * p0 + R01 * p1 + R02 * p2
        r1 = R10 * p0 + R11 * p1 + R12 * p2
        r2 = R20 * p0 + R21 * p1 + R22 * p2
        d0 = base[j, 0] - r0 - X[0]
        d1 = base[j, 1] - r1 - X[1]
        d2 = base[j, 2] - r2 - X[2]
        L = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        length[i, j] = L
        # velocity of the platform point: v + omega x r
        w0 = V[0] + o1 * r2 - o2 * r1
        w1 = V[1] + o2 * r0 - o0 * r2
        w2 = V[2] + o0 * r1 - o1 * r0
        velocity[i, j] = -(d0 * w0 + d1 * w1 + d2 * w2) / L if L > 0.0 else 0.0


@numba.njit(cache=True, inline="always")
def record_elastic(plant: Plant, cab: Cables, X: FloatArray, V: FloatArray,
                   applied: FloatArray, velocity: FloatArray, omega: FloatArray,
                   rest: FloatArray, angle: FloatArray, speed: FloatArray,
                   torque: FloatArray, wk: ElasticWork) -> None:
    """Elastic cables at a sample: move the desired tensions from ``applied`` to
    ``wk.tau_d``, write the tensions the cables exert now into ``applied`` and record
    rest lengths (m), drum angles (rad), speeds (rad/s) and the motor torques (N m) the
    low-level law applies at this instant; ``velocity`` (m,) and ``omega`` (3,) are the
    sample's cable rates and angular velocity."""
    m = applied.shape[0]
    pose = wk.pose
    for a in range(6):
        pose[a] = X[a]
    winch, tau_d = wk.winch, wk.tau_d
    for j in range(m):
        tau_d[j] = applied[j]
    W, L = wk.W, wk.length
    wrench_matrix_into(pose, plant.base, plant.platform, W, wk.R)
    cable_lengths_into(pose, plant.base, plant.platform, L, wk.R)
    cable_forces_into(W, L, V[0], V[1], V[2], omega[0], omega[1], omega[2], winch, 0, m, tau_d,
                      cab.EA, cab.damping, cab.rest0, drive_of(cab), applied, wk.accw,
                      0)  # drum accelerations, unused here
    r = cab.radius
    for j in range(m):
        rest[j] = cab.rest0[j] + r * winch[j]
        angle[j] = winch[j]
        speed[j] = winch[m + j]
        if cab.locked:
            torque[j] = r * applied[j]  # the brake holds the cable's pull
        else:
            k = cab.EA[j] / rest[j]
            rate = k * (velocity[j] - r * speed[j])
            if cab.loop == CASCADED:
                T = cascaded_torque(cab.inertia, cab.bandwidth, cab.zeta, r, cab.EA[j],
                                    rest[j], applied[j], tau_d[j], velocity[j], r * speed[j])
            else:
                T = r * (tau_d[j] + cab.kp * (tau_d[j] - applied[j]) - cab.kd * rate)
            torque[j] = min(max(T, -cab.torque_max), cab.torque_max)


@numba.njit(cache=True, **NO_REFCOUNTS)
def step_kernel(plant: Plant, cab: Cables, X: FloatArray, V: FloatArray, tau: FloatArray,
                H: FloatArray, dt: float, substeps: int, wk: ElasticWork) -> None:
    """The closed loop's plant step with elastic cables: the platform (model
    ``plant.model``) and the winches; the desired tensions are ``wk.tau_d`` (set by
    :func:`record_kernel`), ``tau`` is not read."""
    elastic_step(plant, cab, X, V, wk.tau_d, H, dt, substeps, wk, plant.inertia_inv,
                 plant.model == RIGID_BODY, False)


@numba.njit(cache=True, **NO_REFCOUNTS)
def record_kernel(plant: Plant, cab: Cables, X: FloatArray, V: FloatArray,
                  applied: FloatArray, rec: Any, i: int, wk: ElasticWork) -> None:
    """Sample ``i`` of the chunk's cable series ``rec``
    (:class:`~cdpr_cli.sim.loop.CableSeries`): cable lengths and rates, the angular
    velocity, the applied (elastic) tensions and the winch series."""
    omega = rec.angular_velocity
    velocity = rec.cable_velocity
    lengths_rates_into(X, V, plant.base, plant.platform, rec.cable_length, velocity, omega, i)
    record_elastic(plant, cab, X, V, applied, velocity[i], omega[i], rec.rest_length[i],
                   rec.winch_angle[i], rec.winch_speed[i], rec.winch_torque[i], wk)
