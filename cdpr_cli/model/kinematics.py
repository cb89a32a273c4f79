"""Inverse and forward kinematics of the ideal-cable robot (straight, massless cables).

Conventions are those of :mod:`cdpr_cli.model.geometry`: pose ``X = [x, y, z, phi_x,
phi_y, phi_z]`` (m, rad, world frame), ``R = Rz Ry Rx``, ``D_i = R D_i,s + lambda``,
``l_i = |C_i - D_i|``, ``u_i = (C_i - D_i) / l_i``, ``W = [u; (R D_i,s) x u]``.

Inverse kinematics (IK): pose -> lengths, unit vectors and W.

Forward kinematics (FK): measured lengths ``L`` -> pose, by Levenberg-Marquardt on
the length residual ``r(X) = l(X) - L`` (Nielsen's damping update, starting from
undamped Gauss-Newton steps so that a warm start converges quadratically). The
Jacobian with respect to the Euler angles is ``J = dl/dX = -[u^T, rho^T E(phi)]``
per cable, where ``E = [Rz Ry e_x, Rz e_y, e_z]`` maps Euler-angle rates to the
world-frame angular velocity (``omega = E phi_dot``); W's rows are the gradient
with respect to the world-frame rotation vector, hence the factor E.

A solve never raises: it returns a status (:data:`FK_CONVERGED`,
:data:`FK_INCONSISTENT` when it converged to a least-squares point whose largest
length residual exceeds the tolerance, i.e. no pose has these lengths nearby,
:data:`FK_MAX_ITER`, :data:`FK_SINGULAR`, :data:`FK_INVALID` for non-finite lengths or guess).

Velocity (the "Jacobian route", as CASPR's differential FK): ``Xd = argmin |J Xd -
l_dot|``, the least-squares Euler-rate vector from length rates.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation._linalg import (
    cholesky_factor,
    cholesky_solve,
    normal_equations_into,
)
from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.geometry import (
    _pulley_cable,
    cable_lengths_pulley_into,
    cable_wrench_into,
    no_pulleys,
    rotation_and_axes_into,
)

FloatArray = NDArray[np.float64]

FK_CONVERGED, FK_INCONSISTENT, FK_MAX_ITER, FK_SINGULAR, FK_INVALID = 0, 1, 2, 3, 4
FK_STATUS_NAMES = {FK_CONVERGED: "converged", FK_INCONSISTENT: "inconsistent",
                   FK_MAX_ITER: "max_iter", FK_SINGULAR: "singular",
                   FK_INVALID: "invalid_input"}

DEFAULT_XTOL = 1e-8
"""Step-size stop, relative to ``1 + |X|``: a step this small is taken and the solve ends
(lengths re-evaluated for the residual, no new Jacobian). Gauss-Newton is quadratic near
a zero-residual solution, so the error left is ~|step|^2 ~ 1e-15; with inconsistent
(quantised) lengths the convergence is linear with a rate that is small for small
residuals, and the estimate is within a fraction of the step of the least-squares pose,
far below the quantisation."""
FTOL = 1e-13
"""Residual stop (m): every |l_i(X) - L_i| below this ends the solve (exact lengths reach
it one iteration before the step test would, which saves an evaluation per period)."""
DEFAULT_RESIDUAL_TOL = 1e-9
"""Largest |l_i(X) - L_i| (m) accepted as consistent lengths (exact lengths reach ~1e-15)."""
DEFAULT_MAX_ITER = 50
GTOL = 1e-10
"""Stop at a stationary point of |r|^2: every |J_j^T r| <= GTOL |J_j| |r| (MINPACK's gtol);
this ends solves of inconsistent lengths, whose residual cannot reach zero."""


class FkWork(NamedTuple):
    """Scratch space of :func:`fk_solve_into` (robot with m cables)."""

    L: FloatArray  # (m,) lengths at the current iterate
    J: FloatArray  # (m, 6) dl/dX at the current iterate
    Lt: FloatArray  # (m,) at the trial point
    Jt: FloatArray  # (m, 6)
    R: FloatArray  # (3, 3)
    N: FloatArray  # (6, 6) damped normal matrix, then its Cholesky factor
    g: FloatArray  # (6,) J^T r
    d: FloatArray  # (6,) step
    xt: FloatArray  # (6,) trial pose
    free: FloatArray  # (6,) 1 for a pose coordinate FK solves for, 0 for one held at the guess


def make_fk_work(m: int, free: tuple[int, ...] = (0, 1, 2, 3, 4, 5)) -> FkWork:
    """Scratch space for a robot with ``m`` cables; ``free``: the pose coordinates FK
    solves for (a motion pattern's, :mod:`cdpr_cli.model.motion`), the others are held at
    the guess."""
    mask = np.zeros(6)
    mask[list(free)] = 1.0
    return FkWork(np.zeros(m), np.zeros((m, 6)), np.zeros(m), np.zeros((m, 6)),
                  np.zeros((3, 3)), np.zeros((6, 6)), np.zeros(6), np.zeros(6), np.zeros(6),
                  mask)


@numba.njit(cache=True, inline="always")
def hold_locked(free: FloatArray, N: FloatArray, g: FloatArray) -> None:
    """Restrict the normal equations ``N d = g`` (6x6, 6) to the coordinates with
    ``free[a] = 1``: a locked coordinate's row and column become those of the identity and
    its right-hand side 0, so that its step is 0 and the others solve the reduced system
    (the Gauss-Newton step of the pattern's n coordinates)."""
    for a in range(6):
        if free[a] == 0.0:
            for b in range(6):
                N[a, b] = 0.0
                N[b, a] = 0.0
            N[a, a] = 1.0
            g[a] = 0.0


@numba.njit(cache=True, **NO_REFCOUNTS)
def length_jacobian_into(pose: FloatArray, base: FloatArray, platform: FloatArray,
                         pulleys: FloatArray, L: FloatArray, J: FloatArray,
                         R: FloatArray) -> None:
    """Cable lengths ``L`` (m,) in m and ``J = dl/dX`` (m, 6) at ``pose`` (Euler angles).

    ``J[i, :3] = -u_i`` (1) and ``J[i, 3:] = -rho_i^T E(phi)`` (m/rad). A zero-length
    cable gets a zero row. ``pulleys`` is the swivel-pulley table of
    :mod:`cdpr_cli.model.geometry` ((0, 7) for ideal cables): a pulley cable's length is
    its straight part plus the wrapped arc and ``u_i`` its straight part's direction,
    which is minus the length's gradient there too.
    """
    has_pulleys = pulleys.shape[0] > 0
    e00, e10, e20, e01, e11 = rotation_and_axes_into(pose[3], pose[4], pose[5], R)
    for i in range(base.shape[0]):
        r0 = R[0, 0] * platform[i, 0] + R[0, 1] * platform[i, 1] + R[0, 2] * platform[i, 2]
        r1 = R[1, 0] * platform[i, 0] + R[1, 1] * platform[i, 1] + R[1, 2] * platform[i, 2]
        r2 = R[2, 0] * platform[i, 0] + R[2, 1] * platform[i, 1] + R[2, 2] * platform[i, 2]
        if has_pulleys and pulleys[i, 0] > 0.0:
            _, length, u0, u1, u2 = _pulley_cable(r0 + pose[0], r1 + pose[1], r2 + pose[2],
                                                  pulleys[i])
            L[i] = length
        else:
            d0 = base[i, 0] - r0 - pose[0]
            d1 = base[i, 1] - r1 - pose[1]
            d2 = base[i, 2] - r2 - pose[2]
            length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            L[i] = length
            if length > 0.0:
                u0, u1, u2 = d0 / length, d1 / length, d2 / length
            else:
                u0 = u1 = u2 = 0.0
        p0 = r1 * u2 - r2 * u1
        p1 = r2 * u0 - r0 * u2
        p2 = r0 * u1 - r1 * u0
        J[i, 0] = -u0
        J[i, 1] = -u1
        J[i, 2] = -u2
        J[i, 3] = -(p0 * e00 + p1 * e10 + p2 * e20)
        J[i, 4] = -(p0 * e01 + p1 * e11)
        J[i, 5] = -p2


@numba.njit(cache=True, inline="always")
def _cholesky_solve(N: FloatArray, b: FloatArray, x: FloatArray) -> bool:
    """Solve ``N x = b`` for symmetric positive-definite 6x6 ``N`` (overwritten by its factor).

    Returns False when N is not numerically positive definite.
    """
    if not cholesky_factor(N, 6):
        return False
    for i in range(6):
        x[i] = b[i]
    cholesky_solve(N, 6, x)
    return True


@numba.njit(cache=True, inline="always")
def lm_solve_into(lengths: FloatArray, model: Any, margs: Any, guess: FloatArray,
                  out: FloatArray, work: FkWork, max_iter: int, xtol: float,
                  residual_tol: float) -> tuple[int, int, float]:
    """The Levenberg-Marquardt solve of :func:`fk_solve_into` for any length model.

    ``model(margs, X, L, J, R, jacobian)`` (a compiled function) writes the model's
    lengths ``L`` (m,) at the pose ``X`` and, when ``jacobian``, ``J = dL/dX`` (m, 6);
    it returns False where it has no lengths (the solve then rejects that point, or ends
    with ``FK_INVALID`` at the guess, ``FK_SINGULAR`` at the last step). The other
    arguments and the result are those of :func:`fk_solve_into`.
    """
    L, J, Lt, Jt, R, N, g, d, xt = (work.L, work.J, work.Lt, work.Jt, work.R, work.N,
                                     work.g, work.d, work.xt)
    free = work.free
    n_free = 0.0
    for a in range(6):
        n_free += free[a]
    m = lengths.shape[0]
    for a in range(6):
        out[a] = guess[a]
        if not np.isfinite(guess[a]):
            return FK_INVALID, 0, np.inf
    for i in range(m):
        if not np.isfinite(lengths[i]):
            return FK_INVALID, 0, np.inf
    if not model(margs, out, L, J, R, True):
        return FK_INVALID, 0, np.inf
    cost = 0.0
    worst = 0.0
    for i in range(m):
        ri = L[i] - lengths[i]
        cost += ri * ri
        worst = max(worst, abs(ri))
    mu = 0.0  # undamped Gauss-Newton until a step fails
    nu = 2.0
    status = FK_CONVERGED if worst <= FTOL else FK_MAX_ITER
    it = 0
    while it < max_iter and status != FK_CONVERGED:
        it += 1
        # normal equations N = J^T J (+ mu I), g = J^T r
        for i in range(m):
            Lt[i] = L[i] - lengths[i]  # the residual r (Lt is free until the trial point)
        normal_equations_into(J, Lt, N, g)
        if n_free < 6.0:  # a motion pattern: the locked coordinates stay at the guess
            hold_locked(free, N, g)
        dmax = 0.0
        for a in range(6):
            if free[a] != 0.0:
                dmax = max(dmax, N[a, a])
        # stationary point (MINPACK's gtol test: cosine between r and every column of J)
        stationary = True
        for a in range(6):
            if abs(g[a]) > GTOL * np.sqrt(N[a, a] * cost):
                stationary = False
        if stationary:
            status = FK_CONVERGED
            break
        for a in range(6):
            N[a, a] += mu
            g[a] = -g[a]
        if not _cholesky_solve(N, g, d):
            if mu == 0.0:
                mu = 1e-6 * dmax if dmax > 0.0 else 1e-6
                continue
            status = FK_SINGULAR
            break
        step = 0.0
        xnorm = 0.0
        for a in range(6):
            xt[a] = out[a] + d[a]
            step += d[a] * d[a]
            xnorm += out[a] * out[a]
        step, xnorm = np.sqrt(step), np.sqrt(xnorm)
        if not np.isfinite(step):
            status = FK_SINGULAR
            break
        if step <= xtol * (1.0 + xnorm):
            # last step: take it without a new Jacobian (the error left is ~|d|^2 for exact
            # lengths, ~rate |d| for inconsistent ones); lengths only, for the residual
            for a in range(6):
                out[a] = xt[a]
            status = FK_CONVERGED if model(margs, out, L, J, R, False) else FK_SINGULAR
            break
        new_cost = 0.0
        new_worst = 0.0
        if model(margs, xt, Lt, Jt, R, True):
            for i in range(m):
                ri = Lt[i] - lengths[i]
                new_cost += ri * ri
                new_worst = max(new_worst, abs(ri))
        else:  # no lengths there: a failed step
            new_cost = np.inf
        # predicted decrease of the cost |r|^2: d^T (mu d - J^T r) with g = -J^T r
        pred = 0.0
        for a in range(6):
            pred += d[a] * (mu * d[a] + g[a])
        if new_cost <= cost:
            for a in range(6):
                out[a] = xt[a]
            for i in range(m):
                L[i] = Lt[i]
                for a in range(6):
                    J[i, a] = Jt[i, a]
            rho = (cost - new_cost) / pred if pred > 0.0 else 1.0
            cost = new_cost
            if mu > 0.0:
                t = 2.0 * rho - 1.0
                mu *= max(1.0 / 3.0, 1.0 - t * t * t)
                if mu < 1e-15 * dmax:
                    mu = 0.0
            nu = 2.0
            if step <= xtol * (1.0 + xnorm) or new_worst <= FTOL:
                status = FK_CONVERGED
                break
        else:
            if step <= xtol * (1.0 + xnorm):  # at the rounding floor: nothing left to gain
                status = FK_CONVERGED
                break
            if mu == 0.0:
                mu = 1e-3 * dmax
            else:
                mu *= nu
                nu *= 2.0
    worst = 0.0
    for i in range(m):
        worst = max(worst, abs(L[i] - lengths[i]))
    if status == FK_CONVERGED and not worst <= residual_tol:
        status = FK_INCONSISTENT
    return status, it, worst


@numba.njit(cache=True, inline="always")
def _straight_lengths(margs: Any, X: FloatArray, L: FloatArray, J: FloatArray,
                      R: FloatArray, jacobian: bool) -> bool:
    """The ideal cables' length model of :func:`lm_solve_into`: ``margs = (base, platform,
    pulleys)``."""
    base, platform, pulleys = margs
    if jacobian:
        length_jacobian_into(X, base, platform, pulleys, L, J, R)
    else:
        cable_lengths_pulley_into(X, base, platform, pulleys, L, R)
    return True


@numba.njit(cache=True, **NO_REFCOUNTS)
def fk_solve_into(lengths: FloatArray, base: FloatArray, platform: FloatArray,
                  pulleys: FloatArray, guess: FloatArray, out: FloatArray, work: FkWork,
                  max_iter: int, xtol: float, residual_tol: float) -> tuple[int, int, float]:
    """Forward kinematics: the pose whose cable lengths best match ``lengths`` (m,) in m.

    Parameters
    ----------
    lengths : (m,) array
        Cable lengths, m (m >= 6).
    base, platform : (m, 3) arrays
        Base points (world) and platform points (platform frame), m.
    pulleys : (m, 7) or (0, 7) array
        Swivel pulleys (:func:`cdpr_cli.model.geometry.pulley_table`), (0, 7) for none.
    guess : (6,) array
        Starting pose (m, rad), e.g. the previous period's estimate. May alias ``out``.
    out : (6,) array
        Receives the estimate (the last accepted iterate, whatever the status).
    work : FkWork
        Scratch.
    max_iter : int
        Iteration cap (one length/Jacobian evaluation per iteration).
    xtol : float
        Stop when the step is below ``xtol (1 + |X|)``.
    residual_tol : float
        Largest ``|l_i(X) - L_i|`` (m) for status converged; above it the status is
        ``FK_INCONSISTENT`` (the least-squares pose is still returned).

    Returns
    -------
    (status, iterations, residual)
        ``residual`` is ``max_i |l_i(X) - L_i|`` at ``out``, m.
    """
    return lm_solve_into(lengths, _straight_lengths, (base, platform, pulleys), guess, out,
                         work, max_iter, xtol, residual_tol)


@numba.njit(cache=True, **NO_REFCOUNTS)
def velocity_from_rates_into(J: FloatArray, rates: FloatArray, out: FloatArray,
                             N: FloatArray, g: FloatArray,
                             free: FloatArray | None = None) -> bool:
    """Least-squares pose rate ``out`` (6,) with ``J out ~ rates`` (length rates, m/s).

    ``J`` (m, 6) is ``dl/dX`` at the pose (:func:`length_jacobian_into`); ``N`` (6, 6)
    and ``g`` (6,) are scratch; ``free`` (6,), if given, holds the rates of the
    coordinates with ``free[a] = 0`` at 0 (a motion pattern's locked ones). Returns False
    (and leaves ``out`` alone) when J has rank < 6 (< n on the free coordinates).
    """
    normal_equations_into(J, rates, N, g)
    if free is not None:
        hold_locked(free, N, g)
    return _cholesky_solve(N, g, out)


@numba.njit(cache=True)
def _fk_batch(lengths: FloatArray, base: FloatArray, platform: FloatArray, pulleys: FloatArray,
              guesses: FloatArray, warm: bool, max_iter: int, xtol: float, residual_tol: float,
              poses: FloatArray,
              status: NDArray[np.int64], iters: NDArray[np.int64], resid: FloatArray) -> None:
    work = make_fk_work_jit(base.shape[0])
    for k in range(lengths.shape[0]):
        start = poses[k - 1] if (warm and k > 0) else guesses[k]
        s, n, r = fk_solve_into(lengths[k], base, platform, pulleys, start, poses[k], work,
                                max_iter, xtol, residual_tol)
        status[k] = s
        iters[k] = n
        resid[k] = r


@numba.njit(cache=True)
def make_fk_work_jit(m: int) -> FkWork:
    """:func:`make_fk_work` inside compiled code."""
    return FkWork(np.zeros(m), np.zeros((m, 6)), np.zeros(m), np.zeros((m, 6)),
                  np.zeros((3, 3)), np.zeros((6, 6)), np.zeros(6), np.zeros(6), np.zeros(6),
                  np.ones(6))


# --- NumPy-facing API ----------------------------------------------------------------------------


class IkResult(NamedTuple):
    """Inverse kinematics of one pose.

    Attributes
    ----------
    lengths : (m,) array
        Cable lengths, m.
    unit_vectors : (m, 3) array
        ``u_i``, from the platform attachment to the base point, world frame.
    W : (6, m) array
        Wrench matrix (N, N m per N of tension), world frame.
    jacobian : (m, 6) array
        ``dl/dX`` with respect to the pose with Euler angles (1 and m/rad).
    """

    lengths: FloatArray
    unit_vectors: FloatArray
    W: FloatArray
    jacobian: FloatArray


class FkResult(NamedTuple):
    """Forward kinematics of one set of lengths.

    Attributes
    ----------
    pose : (6,) array
        Estimate (m, rad); the last accepted iterate when not converged.
    status : int
        ``FK_CONVERGED``, ``FK_INCONSISTENT``, ``FK_MAX_ITER`` or ``FK_SINGULAR``.
    iterations : int
    residual : float
        ``max_i |l_i(pose) - L_i|``, m.
    """

    pose: FloatArray
    status: int
    iterations: int
    residual: float

    @property
    def converged(self) -> bool:
        """Whether the status is ``FK_CONVERGED``."""
        return self.status == FK_CONVERGED

    @property
    def status_name(self) -> str:
        """``"converged"``, ``"inconsistent"``, ``"max_iter"`` or ``"singular"``."""
        return FK_STATUS_NAMES[self.status]


def _f64(a: object) -> FloatArray:
    return np.ascontiguousarray(a, dtype=np.float64)


def _table(pulleys: object) -> FloatArray:
    return no_pulleys() if pulleys is None else _f64(pulleys)


def inverse_kinematics(pose: FloatArray, base: FloatArray, platform: FloatArray,
                       pulleys: FloatArray | None = None) -> IkResult:
    """Lengths, unit vectors, W and dl/dX of one pose (m, rad); see the module docstring.

    ``pulleys``: the robot's swivel-pulley table (:func:`cdpr_cli.model.robot.pulley_array`),
    None for ideal cables; the lengths then include the wrapped arcs and u_i is the straight part's.
    """
    pose, base, platform, table = _f64(pose), _f64(base), _f64(platform), _table(pulleys)
    m = base.shape[0]
    W = np.empty((6, m))
    R = np.empty((3, 3))
    cable_wrench_into(pose, base, platform, table, W, R)
    L, J = np.empty(m), np.empty((m, 6))
    length_jacobian_into(pose, base, platform, table, L, J, R)
    return IkResult(L, np.ascontiguousarray(W[:3].T), W, J)


def forward_kinematics(lengths: FloatArray, base: FloatArray, platform: FloatArray,
                       guess: FloatArray, *, pulleys: FloatArray | None = None,
                       max_iter: int = DEFAULT_MAX_ITER,
                       xtol: float = DEFAULT_XTOL,
                       residual_tol: float = DEFAULT_RESIDUAL_TOL,
                       free: tuple[int, ...] = (0, 1, 2, 3, 4, 5)) -> FkResult:
    """Pose (m, rad) whose cable lengths match ``lengths`` (m), starting from ``guess``.

    Never raises on bad lengths: the status says whether it converged (see
    :func:`fk_solve_into` for the parameters). ``free``: the pose coordinates solved for
    (a motion pattern's); the others keep their value in ``guess``.
    """
    base, platform = _f64(base), _f64(platform)
    out = np.empty(6)
    status, it, res = fk_solve_into(_f64(lengths), base, platform, _table(pulleys),
                                    _f64(guess), out,
                                    make_fk_work(base.shape[0], free), int(max_iter),
                                    float(xtol),
                                    float(residual_tol))
    return FkResult(out, int(status), int(it), float(res))


def forward_kinematics_batch(lengths: FloatArray, base: FloatArray, platform: FloatArray,
                             guesses: FloatArray, *, warm: bool = False,
                             pulleys: FloatArray | None = None,
                             max_iter: int = DEFAULT_MAX_ITER, xtol: float = DEFAULT_XTOL,
                             residual_tol: float = DEFAULT_RESIDUAL_TOL
                             ) -> tuple[FloatArray, NDArray[np.int64], NDArray[np.int64],
                                        FloatArray]:
    """FK of K sets of lengths (K, m) from guesses (K, 6), in one compiled call.

    With ``warm=True`` solve k starts from solve k-1's estimate (a trajectory) and
    only ``guesses[0]`` is used. Returns ``(poses, status, iterations, residual)``.
    """
    lengths = _f64(np.atleast_2d(lengths))
    K = lengths.shape[0]
    guesses = _f64(np.broadcast_to(guesses, (K, 6)))
    poses = np.empty((K, 6))
    status = np.empty(K, np.int64)
    iters = np.empty(K, np.int64)
    resid = np.empty(K)
    _fk_batch(lengths, _f64(base), _f64(platform), _table(pulleys), guesses, bool(warm),
              int(max_iter),
              float(xtol), float(residual_tol), poses, status, iters, resid)
    return poses, status, iters, resid


def velocity_from_rates(pose: FloatArray, rates: FloatArray, base: FloatArray,
                        platform: FloatArray, pulleys: FloatArray | None = None
                        ) -> FloatArray:
    """Least-squares pose rate (m/s, rad/s of the Euler angles) from length rates (m/s).

    Raises
    ------
    CdprError
        When the Jacobian at ``pose`` has rank < 6.
    """
    from cdpr_cli.errors import CdprError

    ik = inverse_kinematics(pose, base, platform, pulleys)
    out = np.empty(6)
    if not velocity_from_rates_into(ik.jacobian, _f64(rates), out, np.empty((6, 6)),
                                    np.empty(6)):
        raise CdprError("the length Jacobian has rank < 6 at this pose: the velocity is "
                        "not determined by the length rates")
    return out
