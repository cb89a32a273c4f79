"""Extended Kalman filter on the platform model, from encoder lengths (``sensing: {type: ekf}``).

State ``x = [X, Xd]`` (12,): the pose (m, rad, world frame, Euler angles ``R = Rz Ry Rx``)
and its derivative (m/s, rad/s of the Euler angles). Per control period ``dt``:

- **Predict** with the platform's commanded pose acceleration ``a`` of the previous period
  (what the controller asked the cables for, :mod:`cdpr_cli.controllers`): on the
  controller's model, a wrench the cables meet moves the platform by exactly that
  acceleration plus the disturbance's, so ``X += dt Xd + dt^2/2 a``, ``Xd += dt a``,
  ``F = [[I, dt I], [0, I]]``. What the commanded acceleration does not explain
  (disturbances, model error, a missed wrench) is the process noise: a white
  acceleration held over the period with standard deviation ``sigma_a`` per DOF (the
  discrete white-noise-acceleration model of Bar-Shalom, Li and Kirubarajan, *Estimation
  with Applications to Tracking and Navigation*, 2001, sec. 6.3.2):
  ``Q_j = sigma_a,j^2 [[dt^4/4, dt^3/2], [dt^3/2, dt^2]]``.
- **Update** with the encoder lengths ``z`` (m,) through the inverse kinematics ``l(X)``
  (with swivel pulleys, the pulley lengths), ``H = [dl/dX, 0]``
  (:func:`~cdpr_cli.model.kinematics.length_jacobian_into`), measurement covariance
  ``sigma_l^2 I``: ``S = H P H^T + R``, ``K = P H^T S^-1``, ``x += K (z - l(X))``,
  ``P -= K H P`` (then symmetrised).

A sensor delay of ``d`` periods is handled by filtering the lengths at the time they
were taken (a lagged filter at period ``k - d``) and predicting the result forward over
the last ``d`` commanded accelerations, so the controller gets an estimate of the
current state. The results file records the estimate (``measured/*``) beside the truth
and the diagonal of its covariance (``sensing/covariance``).
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation._linalg import cholesky_factor, cholesky_solve
from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.kinematics import FK_CONVERGED, FK_INVALID, FK_SINGULAR, length_jacobian_into
from cdpr_cli.sensing.kernels import measure_lengths_into

FloatArray = NDArray[np.float64]

N_STATE = 12


@numba.njit(cache=True, **NO_REFCOUNTS)
def ekf_predict(x: FloatArray, P: FloatArray, a: FloatArray, q: FloatArray,
                dt: float) -> None:
    """Advance the state ``x`` (12,) and covariance ``P`` (12, 12) by one period ``dt`` (s).

    ``a`` (6,) is the known pose acceleration over the period (m/s^2, rad/s^2), ``q`` (6,)
    the variance of the unknown one ((m/s^2)^2, (rad/s^2)^2).
    """
    h = 0.5 * dt * dt
    for j in range(6):
        x[j] += dt * x[6 + j] + h * a[j]
        x[6 + j] += dt * a[j]
    # P <- F P F^T with F = [[I, dt I], [0, I]]: first P F^T (columns), then F (rows)
    for r in range(N_STATE):
        for j in range(6):
            P[r, j] += dt * P[r, 6 + j]
    for j in range(6):
        for c in range(N_STATE):
            P[j, c] += dt * P[6 + j, c]
    for j in range(6):
        qj = q[j]
        P[j, j] += qj * h * h
        P[j, 6 + j] += qj * h * dt
        P[6 + j, j] += qj * h * dt
        P[6 + j, 6 + j] += qj * dt * dt


@numba.njit(cache=True, **NO_REFCOUNTS)
def ekf_update(x: FloatArray, P: FloatArray, z: FloatArray, h: FloatArray, J: FloatArray,
               r: float, PHt: FloatArray, S: FloatArray, K: FloatArray, y: FloatArray) -> bool:
    """Fold the measurement ``z`` (m,) with prediction ``h`` (m,) and ``H = [J, 0]`` in.

    ``J`` (m, 6) is ``dh/dX`` at the prior pose, ``r`` the measurement variance (m^2, the
    same for every cable); ``PHt`` (12, m), ``S`` (m, m), ``K`` (12, m), ``y`` (m,) are
    scratch. Returns False (and changes nothing) when ``S`` is not positive definite.
    """
    m = z.shape[0]
    for rr in range(N_STATE):  # P H^T: only the pose columns of H are non-zero
        for i in range(m):
            s = 0.0
            for c in range(6):
                s += P[rr, c] * J[i, c]
            PHt[rr, i] = s
    for i in range(m):
        for k in range(i + 1):
            s = 0.0
            for c in range(6):
                s += J[i, c] * PHt[c, k]
            S[i, k] = s
            S[k, i] = s
        S[i, i] += r
    if not cholesky_factor(S, m):
        return False
    # K = P H^T S^-1: row by row, S symmetric
    for rr in range(N_STATE):
        for i in range(m):
            y[i] = PHt[rr, i]
        cholesky_solve(S, m, y)
        for i in range(m):
            K[rr, i] = y[i]
    for i in range(m):
        y[i] = z[i] - h[i]
    for rr in range(N_STATE):
        s = 0.0
        for i in range(m):
            s += K[rr, i] * y[i]
        x[rr] += s
    # P <- P - K (P H^T)^T, symmetrised
    for rr in range(N_STATE):
        for c in range(rr, N_STATE):
            s = 0.0
            for i in range(m):
                s += K[rr, i] * PHt[c, i]
            v = 0.5 * ((P[rr, c] - s) + (P[c, rr] - s))
            P[rr, c] = v
            P[c, rr] = v
    return True


@numba.njit(cache=True, **NO_REFCOUNTS)
def kernel(ss: Any, sw: Any, base: FloatArray, platform: FloatArray, pulleys: FloatArray,
           fk_base: FloatArray, fk_platform: FloatArray, fk_pulleys: FloatArray,
           X: FloatArray, noise: FloatArray, accel: FloatArray, mpose: FloatArray,
           mvel: FloatArray, lengths_out: FloatArray, cov_out: FloatArray) -> int:
    """Sensing ``ekf``: measure the encoder lengths and replace ``mpose``/``mvel`` (6,) by
    the filter's estimate of the current state.

    The family's signature (:func:`cdpr_cli.sensing.kernels.encoders_kernel` describes the
    arguments); ``accel`` (6,) is the commanded pose acceleration of the previous period,
    ``cov_out`` (12,) receives the diagonal of the estimate's covariance (m^2, rad^2,
    (m/s)^2, (rad/s)^2). Returns ``FK_CONVERGED`` after an update, ``FK_SINGULAR`` when the
    innovation covariance was not positive definite and ``FK_INVALID`` for non-finite
    lengths (both skip the update: the prediction stands).
    """
    delay = ss.delay
    d1 = delay + 1
    k = sw.k[0]
    sw.k[0] = k + 1
    slot = k % d1
    # measure this period's lengths on the true robot (as encoders_kernel does)
    measure_lengths_into(ss, sw, base, platform, pulleys, X, noise, slot, lengths_out)
    ring = sw.ring_len
    m = ring.shape[1]
    xl, Pl, acc, q, dt = sw.ekf_x, sw.ekf_P, sw.acc_ring, ss.accel_var, ss.dt
    if k > 0:  # the acceleration commanded over [t_k-1, t_k)
        prev = (k - 1) % d1
        for a in range(6):
            acc[prev, a] = accel[a]
    status = FK_CONVERGED
    j = k - delay  # the period whose lengths are used now
    update = k == 0 or j >= 1
    if k == 0:  # homed at rest at the scenario's initial pose
        for a in range(6):
            xl[a] = ss.home[a]
            xl[6 + a] = 0.0
        for a in range(N_STATE):
            for b in range(N_STATE):
                Pl[a, b] = 0.0
            Pl[a, a] = ss.initial_var[a]
    elif j >= 1:
        ekf_predict(xl, Pl, acc[(j - 1) % d1], q, dt)
    if update:
        z = ring[max(j, 0) % d1]
        finite = True
        for i in range(m):
            if not np.isfinite(z[i]):
                finite = False
        fk = sw.fk
        if not finite:
            status = FK_INVALID
        else:
            length_jacobian_into(xl[:6], fk_base, fk_platform, fk_pulleys, fk.L, fk.J, sw.R)
            if not ekf_update(xl, Pl, z, fk.L, fk.J, ss.meas_var, sw.PHt, sw.S, sw.K, sw.y):
                status = FK_SINGULAR
    # the current estimate: the lagged one predicted over the accelerations since
    xc, Pc = sw.ekf_xc, sw.ekf_Pc
    for a in range(N_STATE):
        xc[a] = xl[a]
        for b in range(N_STATE):
            Pc[a, b] = Pl[a, b]
    for p in range(max(j, 0), k):
        ekf_predict(xc, Pc, acc[p % d1], q, dt)
    for a in range(6):
        mpose[a] = xc[a]
        mvel[a] = xc[6 + a]
    for a in range(N_STATE):
        cov_out[a] = Pc[a, a]
    return status
