"""What the controller sees: true state plus noise, or encoder lengths through forward kinematics.

Per control period k (compiled, inside the closed loop, after the true state and the
``noise:`` block's measurement ``X + sigma n`` have been written):

- ``type: state``: the measurement of period ``k - delay`` is used (the first one
  while ``k < delay``). With ``delay: 0`` nothing changes: the loop is bit-identical
  to the one without a ``sensing:`` block.
- ``type: encoders``: the raw lengths ``L_k = res round((l_i(X_k) + o_i + s n_k,i) / res)``
  (``res = 0``: no rounding) are recorded (``sensing/lengths``); the lengths of period
  ``k - delay`` go through forward kinematics (:func:`~cdpr_cli.model.kinematics.fk_solve_into`),
  warm-started from the previous estimate, the first from the scenario's initial pose
  (the robot is homed there). A solve that ends without a pose (status max_iter,
  singular) keeps the previous estimate; the status is recorded (``sensing/fk_status``).
  The velocity is either the difference of successive FK poses or the least-squares
  ``Xd`` of ``J(X_meas) Xd = l_dot`` from differences of the used lengths, each through
  a first-order low-pass ``y += a (x - y)``, ``a = 1 - exp(-2 pi f_c dt)`` (``a = 1``
  without a cut-off); both are zero at the first period (the robot starts at rest).
- ``type: encoders`` on catenary cables (``robot.cable_model: catenary``): the encoders
  count the unstrained length paid out by each winch (the length the winch set at the
  last sample, held since, :mod:`cdpr_cli.plant.catenary`), with the same offsets, noise
  and rounding; each winch's tension loop reports its cable's platform-end tension at the
  same instant (the catenary's on that length at the true pose, no noise). Forward
  kinematics inverts the sag-aware length model: the pose at which catenaries of those
  tensions have those unstrained lengths (:func:`~cdpr_cli.model.catenary.catenary_fk_into`,
  the same Levenberg-Marquardt solve). Sample 0 comes before the winches first set their
  lengths: the estimate is the home pose. ``velocity: jacobian`` (straight-cable length
  rates) is refused with catenary cables.

Randomness: the length noise and the relative-encoder offsets come from two more child
streams of the scenario's ``SeedSequence`` (children 3 and 4; the runner's children 0-2
are unchanged, so runs without encoders give the same results as before).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.catenary import OK as CAT_OK
from cdpr_cli.model.catenary import catenary_fk_into, end_force, plane_of
from cdpr_cli.model.geometry import cable_lengths_pulley_into, rotation_into
from cdpr_cli.model.kinematics import (
    DEFAULT_MAX_ITER,
    DEFAULT_XTOL,
    FK_CONVERGED,
    FK_INCONSISTENT,
    FK_INVALID,
    FkWork,
    fk_solve_into,
    length_jacobian_into,
    make_fk_work,
    velocity_from_rates_into,
)

if TYPE_CHECKING:
    from cdpr_cli.scenario.models import Scenario

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

STATE, ENCODERS = 0, 1
DIFFERENCE, JACOBIAN, AIDED = 0, 1, 2
NOISE_STREAM, OFFSET_STREAM = 3, 4
"""Child indices of ``SeedSequence(seed)`` used here (0-2 are the runner's)."""


class SensingSetup(NamedTuple):
    """Constant sensing parameters of a run (kernel form)."""

    resolution: float  # m per count, 0 = no rounding
    noise_std: float  # m
    offsets: FloatArray  # (m,) m
    delay: int  # periods
    velocity: int  # DIFFERENCE or JACOBIAN
    alpha: float  # low-pass coefficient a in (0, 1]
    dt: float  # s
    home: FloatArray  # (6,) first FK guess, m and rad
    max_iter: int
    xtol: float
    residual_tol: float  # m: FK residuals above this are status inconsistent
    accel_var: FloatArray  # (6,) EKF process noise, (m/s^2)^2 and (rad/s^2)^2
    meas_var: float  # EKF length variance, m^2
    initial_var: FloatArray  # (12,) EKF initial covariance diagonal (pose, velocity)
    # catenary cables (robot.cable_model: catenary): the encoders count unstrained length
    catenary: bool = False
    weight: FloatArray = np.zeros(0)  # (m,) N per m of unstrained cable
    EA: FloatArray = np.zeros(0)  # (m,) N
    up: FloatArray = np.zeros(3)  # (3,) unit vertical, world frame


class SensingWork(NamedTuple):
    """Sensing state carried from period to period (and chunk to chunk)."""

    k: IntArray  # (1,) periods measured so far
    ring_len: FloatArray  # (delay+1, m) raw lengths
    ring_pose: FloatArray  # (delay+1, 6) state measurements
    ring_vel: FloatArray  # (delay+1, 6)
    l_true: FloatArray  # (m,)
    est: FloatArray  # (6,) current FK estimate
    prev_pose: FloatArray  # (6,) previous FK estimate
    prev_len: FloatArray  # (m,) previous used lengths
    vel_f: FloatArray  # (6,) filtered pose rate
    rate_f: FloatArray  # (m,) filtered length rates
    rate_raw: FloatArray  # (m,)
    R: FloatArray  # (3, 3)
    fk: FkWork
    N: FloatArray  # (6, 6)
    g: FloatArray  # (6,)
    v: FloatArray  # (6,)
    ekf_x: FloatArray  # (12,) EKF state at the period whose lengths were used last
    ekf_P: FloatArray  # (12, 12) its covariance
    ekf_xc: FloatArray  # (12,) predicted to the current period
    ekf_Pc: FloatArray  # (12, 12)
    acc_ring: FloatArray  # (delay+1, 6) commanded accelerations of the last periods
    PHt: FloatArray  # (12, m) EKF scratch
    S: FloatArray  # (m, m)
    K: FloatArray  # (12, m)
    y: FloatArray  # (m,)
    rest: FloatArray  # (m,) catenary cables: unstrained lengths on the drums now, m (the loop
    #                   copies them after each record; 0 before the winches first set them)
    ring_tau: FloatArray  # (delay+1, m) platform-end tensions at the lengths' instants, N
    cat_warm: FloatArray  # (3, m) Newton's starts (H, V, L0) of the measurement's catenaries
    fk_warm: FloatArray  # (3, m) the same for the forward kinematics
    cat_buf: FloatArray  # (9,)


INITIAL_STD = (1e-3, 1e-3)
"""EKF initial standard deviations of the pose (m, rad) and velocity (m/s, rad/s): the
robot starts homed at rest at ``initial.pose``, known to about a millimetre (the first
update with the lengths then sets the pose to the encoders' accuracy)."""
MEASUREMENT_FLOOR = 1e-9
"""m: the least length standard deviation the EKF assumes (FK's consistency tolerance);
with ideal lengths (no resolution, no noise) the 8x8 innovation covariance of 6 pose
states would otherwise be singular."""


def ekf_noise(s: Any) -> tuple[FloatArray, float]:
    """The EKF's process variance (6,) and length variance (m^2) of a ``sensing:`` block.

    ``acceleration_std`` is a scalar (every DOF) or 6 values; ``measurement_std`` defaults
    to the encoder's own: ``sqrt(noise_std^2 + resolution^2 / 12 + floor^2)`` (rounding to
    a count is a uniform error of variance ``res^2 / 12``).
    """
    acc = s.acceleration_std
    acc6 = np.array(acc if isinstance(acc, tuple | list) else [acc] * 6, dtype=float)
    if s.measurement_std is not None:
        meas = float(s.measurement_std) ** 2 + MEASUREMENT_FLOOR ** 2
    else:
        meas = (float(s.noise_std) ** 2 + float(s.resolution) ** 2 / 12.0
                + MEASUREMENT_FLOOR ** 2)
    return acc6 ** 2, meas


def sensing_setup(scenario: Scenario, m: int) -> SensingSetup:
    """Kernel parameters of ``scenario.sensing`` (``None`` is ``type: state``, no delay)."""
    s = scenario.sensing
    dt = float(scenario.simulation.dt)
    home = np.array(scenario.initial.pose, dtype=float)
    p0, v0 = INITIAL_STD
    initial = np.array([p0 ** 2] * 6 + [v0 ** 2] * 6)
    if s is None:
        return SensingSetup(0.0, 0.0, np.zeros(m), 0, DIFFERENCE, 1.0, dt, home,
                            DEFAULT_MAX_ITER, DEFAULT_XTOL, 1e-9, np.zeros(6), 0.0, initial)
    offsets = np.zeros(m)
    from cdpr_cli.sensing.registry import get_sensing

    if get_sensing(s.type).records_lengths and s.offset == "relative" and s.offset_std > 0:
        rng = np.random.default_rng(np.random.SeedSequence(scenario.seed).spawn(5)[OFFSET_STREAM])
        offsets = s.offset_std * rng.standard_normal(m)
    cutoff = s.velocity_cutoff
    alpha = 1.0 if cutoff is None else float(1.0 - np.exp(-2.0 * np.pi * cutoff * dt))
    # quantisation moves each length by <= res/2, noise by a few sigma, offsets by theirs:
    # FK residuals within these bounds are the sensor's, not a failure
    tol = 1e-9 + s.resolution + 5.0 * s.noise_std + 5.0 * s.offset_std
    accel_var, meas_var = ekf_noise(s)
    # a motion pattern's locked coordinates are known exactly: no process noise, no
    # initial uncertainty, so the EKF's gain leaves them at the initial pose
    mask = np.zeros(6)
    mask[list(scenario.robot.motion.pattern().free)] = 1.0
    accel_var = accel_var * mask
    initial = initial * np.concatenate([mask, mask])
    velocity = {"jacobian": JACOBIAN, "aided": AIDED}.get(s.velocity, DIFFERENCE)
    cat = _catenary_fields(scenario, m)
    return SensingSetup(float(s.resolution),
                        float(s.noise_std), offsets, int(s.delay),
                        velocity, alpha, dt, home,
                        DEFAULT_MAX_ITER, DEFAULT_XTOL, tol, accel_var, meas_var, initial,
                        *cat)


def _catenary_fields(scenario: Scenario, m: int) -> tuple[bool, FloatArray, FloatArray,
                                                          FloatArray]:
    """``(catenary, weight (m,) N/m, EA (m,) N, up (3,))`` of the scenario's cables: the
    catenary's when its cable model sags (its registry entry's ``sags``), else none."""
    from cdpr_cli.plant.cables import cable_EA
    from cdpr_cli.plant.registry import get_cable_model

    robot = scenario.robot
    if not get_cable_model(robot.cable_model.type).sags:
        return False, np.zeros(m), np.zeros(m), np.zeros(3)
    g = np.asarray(scenario.gravity, dtype=float)
    gn = float(np.linalg.norm(g))
    model = robot.cable_model
    EA = cable_EA(robot)
    weight = np.full(m, float(model.mass_per_length or 0.0) * gn)
    return True, weight, EA, -g / gn


def make_sensing_work(setup: SensingSetup, m: int,
                      free: tuple[int, ...] = (0, 1, 2, 3, 4, 5)) -> SensingWork:
    """Fresh sensing state for a run (nothing measured yet); ``free``: the motion
    pattern's free pose coordinates (forward kinematics solves for these, the others are
    held at ``setup.home``, the initial pose)."""
    d = setup.delay + 1
    n = 12
    return SensingWork(np.zeros(1, np.int64), np.zeros((d, m)), np.zeros((d, 6)),
                       np.zeros((d, 6)), np.zeros(m), setup.home.copy(), setup.home.copy(),
                       np.zeros(m), np.zeros(6), np.zeros(m), np.zeros(m), np.zeros((3, 3)),
                       make_fk_work(m, free), np.zeros((6, 6)), np.zeros(6), np.zeros(6),
                       np.zeros(n), np.zeros((n, n)), np.zeros(n), np.zeros((n, n)),
                       np.zeros((d, 6)), np.zeros((n, m)), np.zeros((m, m)), np.zeros((n, m)),
                       np.zeros(m), np.zeros(m), np.zeros((d, m)), np.zeros((3, m)),
                       np.zeros((3, m)), np.zeros(9))


def length_noise_stream(seed: int) -> np.random.Generator:
    """The generator of the encoders' length noise (child 3 of the scenario's seed)."""
    return np.random.default_rng(np.random.SeedSequence(seed).spawn(5)[NOISE_STREAM])


@numba.njit(cache=True, inline="always")
def measure_lengths_into(ss: SensingSetup, sw: SensingWork, base: FloatArray,
                         platform: FloatArray, pulleys: FloatArray, X: FloatArray,
                         noise: FloatArray, slot: int, lengths_out: FloatArray) -> None:
    """The encoders' lengths of this period (m) at the true pose ``X``: the true lengths
    (``sw.l_true``, wrapped arcs included) plus offsets and ``noise`` (m,) standard normals
    times the noise, rounded to the resolution; into ``sw.ring_len[slot]`` and
    ``lengths_out``."""
    ring, lt, offsets = sw.ring_len, sw.l_true, ss.offsets
    res, sigma = ss.resolution, ss.noise_std
    cable_lengths_pulley_into(X, base, platform, pulleys, lt, sw.R)
    for i in range(lt.shape[0]):
        v = lt[i] + offsets[i] + sigma * noise[i]
        if res > 0.0:
            v = res * np.round(v / res)
        ring[slot, i] = v
        lengths_out[i] = v


@numba.njit(cache=True, inline="always")
def measure_rest_lengths_into(ss: SensingSetup, sw: SensingWork, base: FloatArray,
                              platform: FloatArray, X: FloatArray, noise: FloatArray,
                              slot: int, lengths_out: FloatArray) -> None:
    """Catenary cables: the encoders' count of the unstrained lengths on the drums now
    (``sw.rest``, m) plus offsets and noise, rounded to the resolution, into
    ``sw.ring_len[slot]`` and ``lengths_out``; and the cables' platform-end tensions at the
    true pose ``X`` on those lengths (N, the catenary's, :func:`cdpr_cli.model.catenary.end_force`)
    into ``sw.ring_tau[slot]``: what the winches' tension loops report. Before the winches
    first set a length (sample 0) both are 0."""
    ring, taus, rest, offsets = sw.ring_len, sw.ring_tau, sw.rest, ss.offsets
    res, sigma, warm, buf, up = ss.resolution, ss.noise_std, sw.cat_warm, sw.cat_buf, ss.up
    R = sw.R
    rotation_into(X[3:6], R)
    for i in range(rest.shape[0]):
        L0 = rest[i]
        if not L0 > 0.0:
            ring[slot, i] = 0.0
            taus[slot, i] = 0.0
            lengths_out[i] = 0.0
            continue
        p0, p1, p2 = platform[i, 0], platform[i, 1], platform[i, 2]
        r0 = R[0, 0] * p0 + R[0, 1] * p1 + R[0, 2] * p2
        r1 = R[1, 0] * p0 + R[1, 1] * p1 + R[1, 2] * p2
        r2 = R[2, 0] * p0 + R[2, 1] * p1 + R[2, 2] * p2
        span, h, _, _, _ = plane_of(base[i, 0], base[i, 1], base[i, 2], X[0] + r0,
                                    X[1] + r1, X[2] + r2, up)
        H, V, st, _ = end_force(span, h, L0, ss.weight[i], ss.EA[i], warm[0, i], warm[1, i],
                                buf)
        if st != CAT_OK:
            H, V, st, _ = end_force(span, h, L0, ss.weight[i], ss.EA[i], 0.0, 0.0, buf)
        if st == CAT_OK:
            warm[0, i], warm[1, i] = H, V
            taus[slot, i] = np.sqrt(H * H + V * V)
        else:
            taus[slot, i] = 0.0  # slack or unsolved: no tension to invert with
        v = L0 + offsets[i] + sigma * noise[i]
        if res > 0.0:
            v = res * np.round(v / res)
        ring[slot, i] = v
        lengths_out[i] = v


@numba.njit(cache=True, **NO_REFCOUNTS)
def state_kernel(ss: SensingSetup, sw: SensingWork, base: FloatArray, platform: FloatArray,
                 pulleys: FloatArray, fk_base: FloatArray, fk_platform: FloatArray,
                 fk_pulleys: FloatArray, X: FloatArray, noise: FloatArray, accel: FloatArray,
                 mpose: FloatArray, mvel: FloatArray, lengths_out: FloatArray,
                 cov_out: FloatArray) -> int:
    """Sensing ``state``: the measurement ``mpose``/``mvel`` (6,) of period ``k - delay``.

    The family's signature (:mod:`cdpr_cli.sensing.registry`); see :func:`encoders_kernel`
    for the arguments. Returns ``FK_CONVERGED``.
    """
    delay = ss.delay
    k = sw.k[0]
    sw.k[0] = k + 1
    slot = k % (delay + 1)
    use = (k - delay) % (delay + 1) if k >= delay else 0
    if delay == 0:
        return FK_CONVERGED
    rp, rv = sw.ring_pose, sw.ring_vel
    for a in range(6):
        rp[slot, a] = mpose[a]
        rv[slot, a] = mvel[a]
    for a in range(6):
        mpose[a] = rp[use, a]
        mvel[a] = rv[use, a]
    return FK_CONVERGED


@numba.njit(cache=True, **NO_REFCOUNTS)
def encoders_kernel(ss: SensingSetup, sw: SensingWork, base: FloatArray, platform: FloatArray,
                 pulleys: FloatArray, fk_base: FloatArray, fk_platform: FloatArray,
                 fk_pulleys: FloatArray, X: FloatArray, noise: FloatArray, accel: FloatArray,
                 mpose: FloatArray, mvel: FloatArray, lengths_out: FloatArray,
                 cov_out: FloatArray) -> int:
    """Replace the state measurement ``mpose``/``mvel`` (6,) by what the sensors give.

    ``X`` (6,) is the true pose, measured on the true geometry ``base``/``platform``/
    ``pulleys`` (lengths include the wrapped arcs); FK and the Jacobian use the
    controller's geometry ``fk_base``/``fk_platform``/``fk_pulleys``
    (they differ with ``controller.model_error.anchor_std``). ``noise`` (m,) holds
    standard normals for the lengths, ``lengths_out`` (m,) receives the raw lengths of
    this period. ``accel`` (6,) is the pose acceleration the controller commanded over the
    previous period (m/s^2, rad/s^2; used by ``velocity: aided`` and the EKF),
    ``cov_out`` (12,) receives an estimator's covariance diagonal (untouched here).
    Returns the FK status (``FK_CONVERGED`` for state sensing).
    """
    delay = ss.delay
    k = sw.k[0]
    sw.k[0] = k + 1
    slot = k % (delay + 1)
    use = (k - delay) % (delay + 1) if k >= delay else 0
    # encoders: measure this period's lengths
    ring = sw.ring_len
    m = ring.shape[1]
    est, prev = sw.est, sw.prev_pose
    for a in range(6):
        prev[a] = est[a]
    if ss.catenary:
        measure_rest_lengths_into(ss, sw, base, platform, X, noise, slot, lengths_out)
        used = ring[use]
        tau = sw.ring_tau[use]
        paid, tensed = True, True
        for i in range(m):
            paid = paid and used[i] > 0.0
            tensed = tensed and tau[i] > 0.0
        if not paid:  # before the winches first set the lengths: homed, the estimate stands
            status = FK_CONVERGED
        elif not tensed:  # a slack cable: no catenary to invert, the estimate stands
            status = FK_INVALID
        else:
            status, _, _ = catenary_fk_into(used, tau, fk_base, fk_platform, ss.weight, ss.EA,
                                            ss.up, sw.fk_warm, sw.cat_buf, prev, est, sw.fk,
                                            ss.max_iter, ss.xtol, ss.residual_tol)
    else:
        measure_lengths_into(ss, sw, base, platform, pulleys, X, noise, slot, lengths_out)
        used = ring[use]
        status, _, _ = fk_solve_into(used, fk_base, fk_platform, fk_pulleys, prev, est, sw.fk,
                                     ss.max_iter, ss.xtol, ss.residual_tol)
    if status != FK_CONVERGED and status != FK_INCONSISTENT:
        for a in range(6):
            est[a] = prev[a]  # no pose from this solve: hold the last estimate
    alpha, dt = ss.alpha, ss.dt
    vf = sw.vel_f
    if ss.velocity == DIFFERENCE:
        if k > 0:
            for a in range(6):
                vf[a] += alpha * ((est[a] - prev[a]) / dt - vf[a])
    elif ss.velocity == AIDED:
        # complementary filter: the commanded acceleration of the period the difference
        # spans predicts the rate, the pose difference corrects it at the cut-off; the
        # difference is the mean rate over that period, a_j dt/2 behind its end
        acc, d1 = sw.acc_ring, delay + 1
        if k > 0:
            for a in range(6):
                acc[(k - 1) % d1, a] = accel[a]
        if k > 0 and k - delay >= 1:
            aj = acc[(k - delay - 1) % d1]
            for a in range(6):
                vf[a] += dt * aj[a]
                vf[a] += alpha * ((est[a] - prev[a]) / dt + 0.5 * dt * aj[a] - vf[a])
    else:
        pl, rf, raw = sw.prev_len, sw.rate_f, sw.rate_raw
        if k > 0:
            for i in range(m):
                rf[i] += alpha * ((used[i] - pl[i]) / dt - rf[i])
            for i in range(m):
                raw[i] = rf[i]
            fkw = sw.fk
            length_jacobian_into(est, fk_base, fk_platform, fk_pulleys, fkw.L, fkw.J, sw.R)
            if velocity_from_rates_into(fkw.J, raw, sw.v, sw.N, sw.g, fkw.free):
                for a in range(6):
                    vf[a] = sw.v[a]
        for i in range(m):
            pl[i] = used[i]
    for a in range(6):
        mpose[a] = est[a]
        mvel[a] = vf[a]
    return status
