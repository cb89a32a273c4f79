"""The compiled closed loop: measure, control, allocate, clip, integrate; one chunk per call.

Sample k holds the true state at ``t_k = k dt``, the reference at ``t_k``, the
control computed at ``t_k`` and the tension applied over ``[t_k, t_k+1)``. The
loop body has three phases (measure and control; allocate; clip, record and integrate)
so that a Python-level allocator (``qp``) runs the very same code around its call. The
family kernels (controller, sensing, allocator, plant step, cable recording) are
arguments of the inlined :func:`chunk_loop`; each configuration's entry points, with
the kernels bound, are written by :mod:`cdpr_cli.compose`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli._clock import monotonic_ns
from cdpr_cli.allocation.bvls import BvlsWork
from cdpr_cli.allocation.compiled import allocate_with
from cdpr_cli.allocation.status import residual_norm
from cdpr_cli.model.geometry import cable_wrench_into
from cdpr_cli.plant.base import Plant
from cdpr_cli.plant.disturbance import disturbance_into
from cdpr_cli.plant.elastic import Cables
from cdpr_cli.sensing.kernels import SensingSetup, SensingWork
from cdpr_cli.sim.divergence import (
    LEFT_FRAME,
    NON_FINITE,
    OK,
    ORIENTATION_ERROR,
    PHI_Y_LIMIT,
    POSITION_ERROR,
    SINGULARITY,
)
from cdpr_cli.sim.loop_reduced import reduce_step
from cdpr_cli.trajectory import evaluate_into

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


class Setup(NamedTuple):
    """Everything constant over a run, in kernel form (units of the scenario: SI, rad)."""

    plant: Plant
    trajectory: FloatArray  # segment table of cdpr_cli.trajectory
    disturbances: FloatArray  # term table of cdpr_cli.plant.disturbance
    pose_std: FloatArray  # (6,)
    velocity_std: FloatArray  # (6,)
    tension_min: FloatArray  # (m,) N
    tension_max: FloatArray  # (m,) N
    reference: FloatArray  # (m,) allocator reference tension, N
    max_iter: int
    dt: float  # s
    substeps: int
    box_min: FloatArray  # (3,) the platform centre must stay inside, m
    box_max: FloatArray
    limits: FloatArray  # (2,) largest position error (m, norm) and orientation error (rad)
    alloc_params: FloatArray  # allocator's numeric options (cdpr_cli.allocation.compiled)
    controller_plant: Plant  # the controller's belief (model, parameters); plant = the truth
    controller_com: FloatArray  # (3,) believed centre-of-mass offset, platform frame, m
    cables: Cables  # cable model and winches (cdpr_cli.plant.elastic)
    gains: Any  # the controller's parameters: what its module's setup(plan) returns
    sensing: SensingSetup
    free: IntArray  # (n,) the motion pattern's free pose coordinates (cdpr_cli.model.motion)


class Chunk(NamedTuple):
    """Per-sample outputs of a chunk of n samples (the datasets of the results file)."""

    time: FloatArray  # (n,)
    pose: FloatArray  # (n, 6) true state
    velocity: FloatArray
    measured_pose: FloatArray
    measured_velocity: FloatArray
    reference_pose: FloatArray
    reference_velocity: FloatArray
    reference_acceleration: FloatArray
    sliding_surface: FloatArray
    wrench: FloatArray  # U
    disturbance: FloatArray  # H
    tension_requested: FloatArray  # (n, m)
    tension_applied: FloatArray
    residual: FloatArray  # (n,) ||W(X_meas) tau_applied - U||
    status: IntArray  # (n,) allocator status bits
    solve_time: FloatArray  # (n,) s
    angular_velocity: FloatArray  # (n, 3) true omega = E(phi) phi_dot, rad/s, world frame
    cable_length: FloatArray  # (n, m) m, at the true state
    cable_velocity: FloatArray  # (n, m) m/s
    rest_length: FloatArray  # (n, m) m, elastic cables only
    winch_angle: FloatArray  # (n, m) rad, positive pays out
    winch_speed: FloatArray  # (n, m) rad/s
    winch_torque: FloatArray  # (n, m) N m, positive reels in
    sensed_lengths: FloatArray  # (n, m) raw encoder lengths (zero with state sensing)
    fk_status: IntArray  # (n,) forward-kinematics status of cdpr_cli.model.kinematics
    estimate_covariance: FloatArray  # (n, 12) estimator's covariance diagonal (EKF only)


def make_chunk(n: int, m: int) -> Chunk:
    """Output buffers for ``n`` samples of a robot with ``m`` cables."""
    def z6() -> FloatArray:
        return np.zeros((n, 6))

    c1, c2, c3, c4, c5, c6 = (np.zeros((n, m)) for _ in range(6))
    return Chunk(np.zeros(n), z6(), z6(), z6(), z6(), z6(), z6(), z6(), z6(), z6(), z6(),
                 np.zeros((n, m)), np.zeros((n, m)), np.zeros(n), np.zeros(n, np.int64),
                 np.zeros(n), np.zeros((n, 3)), c1, c2, c3, c4, c5, c6,
                 np.zeros((n, m)), np.zeros(n, np.int64), np.zeros((n, 12)))


class Noise(NamedTuple):
    """Standard-normal draws for a chunk, from the run's seeded generators."""

    disturbance: FloatArray  # (n, R, 6)
    pose: FloatArray  # (n, 6)
    velocity: FloatArray  # (n, 6)
    lengths: FloatArray  # (n, m) encoder length noise (zeros when unused)


class Scratch(NamedTuple):
    W: FloatArray  # (6, m) at the measured pose
    R: FloatArray
    a: FloatArray  # (6,)
    clock: IntArray  # (2,)
    rk4: Any  # the plant step's scratch (cdpr_cli.plant.registry.make_work)
    alloc: BvlsWork
    why: FloatArray  # (2,) value and limit behind the last divergence code (m or rad)
    sense: SensingWork
    Wn: FloatArray  # (n, m) the free rows of W (motion patterns: cdpr_cli.sim.loop_reduced)
    Un: FloatArray  # (n,) the free entries of U


CONTROL, ALLOCATE, APPLY = 1, 2, 4
"""Phases of :func:`chunk_loop`: measure and control; allocate; clip, record, integrate."""
ALL_PHASES = CONTROL | ALLOCATE | APPLY


class CableSeries(NamedTuple):
    """The per-cable series of a :class:`Chunk` (the cable models' ``record`` kernels write
    them; same names as in the chunk)."""

    cable_length: FloatArray
    cable_velocity: FloatArray
    angular_velocity: FloatArray
    rest_length: FloatArray
    winch_angle: FloatArray
    winch_speed: FloatArray
    winch_torque: FloatArray


@numba.njit(cache=True, inline="always")
def chunk_loop(setup: Setup, k0: int, i0: int, n: int, n_total: int, X: FloatArray,
               V: FloatArray, noise: Noise, out: Chunk, scr: Scratch, budget_ns: int,
               phases: int, reduced: bool, allocate: Any, allocate_user: Any, control: Any,
               control_user: Any, sense: Any, step: Any, record: Any) -> tuple[int, int]:
    """Simulate samples ``k0 + i`` for rows ``i = i0 .. i0+n-1`` of the chunk ``out``.

    The body of each configuration's entry points (:mod:`cdpr_cli.compose` writes them,
    with the family kernels as globals): ``run_chunk`` runs all ``phases`` of a chunk
    (``i0 = 0``); a Python-level allocator's loop calls one sample's ``CONTROL`` phase
    (which leaves W(X_meas) in ``scr.W``), solves, then its ``APPLY`` phase, so both
    paths run the very same code. ``X`` and ``V`` (6,) are the state at the first sample
    on entry and at the next sample on return. The chunk ends early once ``budget_ns`` of
    wall time have passed, so that the caller sees interrupts within that time whatever a
    step costs. Returns ``(samples done, divergence code)``: ``OK``, or why the run must
    stop (the tracking error beyond ``setup.limits``; after integration a non-finite
    state, the centre outside the box, or ``|phi_y|`` at the singularity), with the
    offending value and its limit in ``scr.why``.

    ``reduced`` (a constant of the generated module) is set for a motion pattern with
    fewer than six DOF: the allocator then sees the free rows ``S W`` and ``S U``
    (:func:`cdpr_cli.sim.loop_reduced.reduce_step`), and the recorded wrench and residual
    are those of the free rows.
    """
    # Every tuple field is read once, here: numba increfs each array of a tuple each time
    # the tuple is read or bound to an argument, and per step those atomic operations cost
    # more than the arithmetic (measured: 276 of the 607 increfs per step went away).
    plant, belief, cables, gains = setup.plant, setup.controller_plant, setup.cables, \
        setup.gains
    ss, com, trajectory, dist = setup.sensing, setup.controller_com, setup.trajectory, \
        setup.disturbances
    pose_std, vel_std, tmin, tmax, tref = setup.pose_std, setup.velocity_std, \
        setup.tension_min, setup.tension_max, setup.reference
    box_min, box_max, limits, params = setup.box_min, setup.box_max, setup.limits, \
        setup.alloc_params
    dt, substeps, max_iter = setup.dt, setup.substeps, setup.max_iter
    base, platform, pulleys = plant.base, plant.platform, plant.pulleys
    bbase, bplatform, bpulleys = belief.base, belief.platform, belief.pulleys
    o_time, o_pose, o_vel, o_mpose, o_mvel = out.time, out.pose, out.velocity, \
        out.measured_pose, out.measured_velocity
    o_rpose, o_rvel, o_racc, o_s, o_U, o_H = out.reference_pose, out.reference_velocity, \
        out.reference_acceleration, out.sliding_surface, out.wrench, out.disturbance
    o_req, o_tau, o_res, o_status, o_solve = out.tension_requested, out.tension_applied, \
        out.residual, out.status, out.solve_time
    o_sensed, o_fk, o_cov = out.sensed_lengths, out.fk_status, out.estimate_covariance
    rec = CableSeries(out.cable_length, out.cable_velocity, out.angular_velocity,
                      out.rest_length, out.winch_angle, out.winch_speed, out.winch_torque)
    W, R, acc, clock, rk4, wk, why, sw = scr.W, scr.R, scr.a, scr.clock, scr.rk4, \
        scr.alloc, scr.why, scr.sense
    free, Wn, Un = setup.free, scr.Wn, scr.Un
    # catenary cables: the encoders count the unstrained lengths the winches just set
    s_cat, s_rest, o_rest = ss.catenary, sw.rest, out.rest_length
    n_dist, n_pose, n_vel, n_len = noise.disturbance, noise.pose, noise.velocity, \
        noise.lengths
    m = tmax.shape[0]
    start = monotonic_ns(clock)
    for i in range(i0, i0 + n):
        k = k0 + i
        t = k * dt
        if phases & CONTROL:
            o_time[i] = t
            for a in range(6):
                o_pose[i, a] = X[a]
                o_vel[i, a] = V[a]
                o_mpose[i, a] = X[a] + pose_std[a] * n_pose[i, a]
                o_mvel[i, a] = V[a] + vel_std[a] * n_vel[i, a]
            mpose, mvel = o_mpose[i], o_mvel[i]
            # lengths are measured on the true robot; FK solves with the controller's
            # geometry; acc still holds the acceleration commanded over the last period
            o_fk[i] = sense(ss, sw, base, platform, pulleys, bbase, bplatform, bpulleys, X,
                            n_len[i], acc, mpose, mvel, o_sensed[i], o_cov[i])
            rpose, rvel, racc = o_rpose[i], o_rvel[i], o_racc[i]
            evaluate_into(trajectory, t, rpose, rvel, racc)
            # the controller computes U with its model (paper or rigid_body) and centre of
            # mass
            control(control_user, gains, belief, com, mpose, mvel, rpose, rvel, racc, o_s[i],
                    o_U[i], acc, R)
            cable_wrench_into(mpose, bbase, bplatform, bpulleys, W, R)
            disturbance_into(dist, t, n_dist[i], o_H[i])
            if reduced:
                reduce_step(free, W, o_U[i], Wn, Un)
        if phases & ALLOCATE:
            t0 = monotonic_ns(clock)
            if reduced:
                o_status[i] = allocate_with(allocate, allocate_user, Wn, Un, tmin, tmax, tref,
                                            o_req[i], wk, max_iter, params)
            else:
                o_status[i] = allocate_with(allocate, allocate_user, W, o_U[i], tmin, tmax,
                                            tref, o_req[i], wk, max_iter, params)
            o_solve[i] = (monotonic_ns(clock) - t0) * 1e-9
        if phases & APPLY:
            applied = o_tau[i]
            for j in range(m):
                # a cable cannot push, a winch saturates
                applied[j] = min(max(o_req[i, j], 0.0), tmax[j])
            record(plant, cables, X, V, applied, rec, i, rk4)
            if s_cat:
                for j in range(m):
                    s_rest[j] = o_rest[i, j]
            o_res[i] = residual_norm(W, o_U[i], applied)
            ep = 0.0
            for a in range(3):
                ep += (o_pose[i, a] - o_rpose[i, a]) ** 2
            ep = np.sqrt(ep)
            if ep > limits[0]:
                return i + 1 - i0, _diverged(why, POSITION_ERROR, ep, limits[0])
            eo = 0.0
            for a in range(3, 6):
                eo = max(eo, abs(o_pose[i, a] - o_rpose[i, a]))
            if eo > limits[1]:
                return i + 1 - i0, _diverged(why, ORIENTATION_ERROR, eo, limits[1])
            if k + 1 < n_total:
                step(plant, cables, X, V, applied, o_H[i], dt, substeps, rk4)
                code = _checked(X, V, box_min, box_max, why)
                if code != OK:
                    return i + 1 - i0, code
        if monotonic_ns(clock) - start > budget_ns:
            return i + 1 - i0, OK
    return n, OK


@numba.njit(cache=True, inline="always")
def _diverged(why: FloatArray, code: int, value: float, limit: float) -> int:
    why[0] = value
    why[1] = limit
    return code


@numba.njit(cache=True, inline="always")
def _checked(X: FloatArray, V: FloatArray, box_min: FloatArray, box_max: FloatArray,
             why: FloatArray) -> int:
    """``OK``, or the divergence code of the state just integrated (``why``: value, limit)."""
    for a in range(6):
        if not (np.isfinite(X[a]) and np.isfinite(V[a])):
            return _diverged(why, NON_FINITE, 0.0, 0.0)
    for a in range(3):
        if X[a] < box_min[a]:
            return _diverged(why, LEFT_FRAME, X[a], box_min[a])
        if X[a] > box_max[a]:
            return _diverged(why, LEFT_FRAME, X[a], box_max[a])
    if abs(X[4]) > PHI_Y_LIMIT:
        return _diverged(why, SINGULARITY, X[4], PHI_Y_LIMIT)
    return OK
