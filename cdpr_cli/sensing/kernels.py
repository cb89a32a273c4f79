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

Randomness: the length noise and the relative-encoder offsets come from two more child
streams of the scenario's ``SeedSequence`` (children 3 and 4; the runner's children 0-2
are unchanged, so runs without encoders give the same results as before).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.model.geometry import cable_lengths_pulley_into
from cdpr_cli.model.kinematics import (
    DEFAULT_MAX_ITER,
    DEFAULT_XTOL,
    FK_CONVERGED,
    FK_INCONSISTENT,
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
    return SensingSetup(float(s.resolution),
                        float(s.noise_std), offsets, int(s.delay),
                        velocity, alpha, dt, home,
                        DEFAULT_MAX_ITER, DEFAULT_XTOL, tol, accel_var, meas_var, initial)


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
                       np.zeros(m))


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


@numba.njit(cache=True)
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


@numba.njit(cache=True)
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
    measure_lengths_into(ss, sw, base, platform, pulleys, X, noise, slot, lengths_out)
    ring = sw.ring_len
    m = ring.shape[1]
    used = ring[use]
    est, prev = sw.est, sw.prev_pose
    for a in range(6):
        prev[a] = est[a]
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
