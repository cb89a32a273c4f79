"""Bounded-variable least squares with a unique, continuous answer.

Phase 1 is Stark & Parker's BVLS (Computational Statistics 10(2), 1995), in the
form SciPy uses (``scipy/optimize/_lsq/bvls.py``): start from the clipped
minimum-norm least-squares point, free variables whose gradient points inward one
at a time, re-solve least squares on the free set, step back to the first bound
crossed. It returns *a* minimiser ``tau*`` of ``||W tau - U||`` with
``min <= tau <= max``.

The optimal wrench ``W tau*`` is unique but when ``U`` is feasible (or the free
columns are rank-deficient) every tension in ``{tau : W tau = W tau*, bounds}`` is a
minimiser, and which one phase 1 returns is an accident of its path: tensions
then jump along a trajectory. Phase 2 therefore projects ``reference`` onto that
set: ``min ||tau - reference||`` over ``tau* + N lam`` (N an orthonormal null-space
basis of W) subject to the bounds, by a primal active-set method started at the
feasible point ``lam = 0``. The result is the unique minimiser nearest
``reference``, continuous in ``W`` and ``U``.

Tensions in N, wrenches in N and N m.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation._linalg import (
    LsqWork,
    apply_q,
    cholesky_solve,
    householder_qr,
    make_lsq_work,
    minnorm_from_wide_qr,
    minnorm_lstsq,
    normal_equations_into,
    sum_squares,
)
from cdpr_cli.allocation.status import (
    RESIDUAL_RTOL,
    STATUS_MAX_ITER,
    STATUS_OK,
    STATUS_RESIDUAL,
    STATUS_SINGULAR,
    residual_norm,
)
from cdpr_cli.jit import NO_REFCOUNTS, call

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


# slots of the packed scratch arrays of BvlsWork
N_, WT, VN, QW, LW, GRAM, CHOL = range(7)  # matrices (n, n)
Z, GRAD, RHS, BETAN, LAM, LT, STEP, MU, WTU = range(9)  # vectors (n,)
ONB, COLS, PERMN, WSET, RANK = range(5)  # integer vectors (n,)


class BvlsWork(NamedTuple):
    """Scratch space for problems of m cables (reused across problems), n = max(m, 6).

    Packed in a few arrays because numba increfs every array of a tuple it
    passes to a function: fewer, bigger arrays are cheaper per call.

    - ``mat[N_]`` null-space basis (first d columns); ``mat[WT]``, ``mat[VN]`` W^T
      being factorised and its reflectors; ``mat[QW]``, ``mat[LW]`` working-set
      normals and Gram-Schmidt/Cholesky factors; ``mat[GRAM]`` W^T W;
      ``mat[CHOL]`` its Cholesky factor on the free set
    - ``vec[Z]`` least-squares solution on the free set, ``vec[GRAD]`` W^T (W x - U),
      ``vec[RHS]`` right-hand side, ``vec[BETAN]`` reflector scales, ``vec[LAM]``,
      ``vec[LT]``, ``vec[STEP]`` null-space coordinates, target and step,
      ``vec[MU]`` multipliers, ``vec[WTU]`` W^T U
    - ``ivec[ONB]`` -1 at lower bound, +1 at upper, 0 free; ``ivec[COLS]`` free
      columns; ``ivec[PERMN]`` pivots; ``ivec[WSET]`` working set; ``ivec[RANK, 0]``
      rank of W found by :func:`null_space`
    - ``aux`` (8, 2n + 8): rows 0-3 polygon vertices (:mod:`~cdpr_cli.allocation.polygon`),
      rows 4-7 the tension-rate limit's state (:mod:`~cdpr_cli.allocation.compiled`)

    All allocators share it (one work per run), whence the name is only historical.
    """

    lsq: LsqWork
    mat: FloatArray
    vec: FloatArray
    ivec: IntArray
    aux: FloatArray


def make_bvls_work(m: int) -> BvlsWork:
    """Scratch space for problems with ``m`` cables (6 wrench rows)."""
    n = max(m, 6)
    return BvlsWork(make_lsq_work(n), np.zeros((7, n, n)), np.zeros((9, n)),
                    np.zeros((5, n), np.int64), np.zeros((8, 2 * n + 8)))


@numba.njit(cache=True, inline="always", error_model="numpy")
def _cholesky_free(x: FloatArray, wk: BvlsWork, nf: int) -> bool:
    """Normal equations ``G_FF z = c_F - G_FB x_B`` by Cholesky; False if G_FF is singular.

    Only for ``nf <= 6`` free columns: squaring the condition number costs
    nothing at the condition numbers of wrench matrices, and a full-rank pivot
    test sends the rest to the QR path.
    """
    # namedtuple fields are read once: every attribute access costs a refcount pair
    G, L, z, c = wk.mat[GRAM], wk.mat[CHOL], wk.vec[Z], wk.vec[WTU]
    cols, onb = wk.ivec[COLS], wk.ivec[ONB]
    m = x.shape[0]
    gmax = 0.0
    for a in range(nf):
        gmax = max(gmax, G[cols[a], cols[a]])
    for a in range(nf):
        ja = cols[a]
        for b in range(a + 1):
            s = G[ja, cols[b]]
            for k in range(b):
                s -= L[a, k] * L[b, k]
            if a == b:
                if s <= 1e-10 * gmax:
                    return False
                L[a, a] = np.sqrt(s)
            else:
                L[a, b] = s / L[b, b]
        # right-hand side c_F - G_FB x_B
        s = c[ja]
        for j in range(m):
            if onb[j] != 0:
                s -= G[ja, j] * x[j]
        z[a] = s
    cholesky_solve(L, nf, z)
    return True


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def _solve_free(W: FloatArray, U: FloatArray, x: FloatArray, wk: BvlsWork) -> int:
    """Least squares on the free columns, the bound ones fixed; solution in ``wk.vec[Z]``."""
    p, m = W.shape
    onb, cols, rhs = wk.ivec[ONB], wk.ivec[COLS], wk.vec[RHS]
    nf = 0
    for j in range(m):
        if onb[j] == 0:
            cols[nf] = j
            nf += 1
    if nf == 0 or (nf <= p and _cholesky_free(x, wk, nf)):
        return nf
    for r in range(p):
        rhs[r] = U[r]
    for j in range(m):
        if onb[j] != 0:
            for r in range(p):
                rhs[r] -= W[r, j] * x[j]
    call(minnorm_lstsq, W, cols, nf, rhs, wk.vec[Z], wk.lsq)
    return nf


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def _gradient(W: FloatArray, U: FloatArray, x: FloatArray, g: FloatArray) -> float:
    """``g = W^T (W x - U)``; return the cost ``0.5 ||W x - U||^2``."""
    p, m = W.shape
    cost = 0.0
    for j in range(m):
        g[j] = 0.0
    for r in range(p):
        s = -U[r]
        for j in range(m):
            s += W[r, j] * x[j]
        cost += 0.5 * s * s
        for j in range(m):
            g[j] += W[r, j] * s
    return cost


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def bvls_phase1(W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray, x: FloatArray,
                wk: BvlsWork, max_iter: int, tol: float, have_qr: bool = False) -> int:
    """Stark-Parker BVLS: write a minimiser of ``||W x - U||`` within bounds into ``x``.

    Returns a status (``STATUS_MAX_ITER`` when the iteration cap was hit).
    ``tol`` bounds the KKT violation of the gradient (N^2 scale of ``W^T r``).
    ``have_qr`` says :func:`null_space` already factorised this W (its first
    least-squares point, ``W+ U``, then costs two triangular solves).
    """
    p, m = W.shape
    # namedtuple fields are read once: every attribute access costs a refcount pair
    onb, cols = wk.ivec[ONB], wk.ivec[COLS]
    z, g, G, c = wk.vec[Z], wk.vec[GRAD], wk.mat[GRAM], wk.vec[WTU]
    normal_equations_into(W, U, G, c)  # for the normal-equation solves
    # start: clipped minimum-norm least-squares point, then shrink the free set
    # until the least-squares point on it is within bounds (SciPy's initialisation)
    for j in range(m):
        onb[j] = 0
        cols[j] = j
    first = True
    while True:
        if first and have_qr and wk.ivec[RANK, 0] == p:
            _minnorm_from_qr(wk, p, m, p, U, z)
            nf = m
        else:
            nf = call(_solve_free, W, U, x, wk)
        first = False
        if nf == 0:
            break
        violated = False
        for k in range(nf):
            j = cols[k]
            zj = z[k]
            if zj <= lo[j]:
                x[j] = lo[j]
                onb[j] = -1
                violated = True
            elif zj >= hi[j]:
                x[j] = hi[j]
                onb[j] = 1
                violated = True
            else:
                x[j] = zj
        if not violated:
            break
    status = STATUS_OK
    cost = _gradient(W, U, x, g)
    for _ in range(max_iter):
        # KKT: at lower bound g >= 0, at upper g <= 0, free g = 0
        best = -1
        bestv = tol
        for j in range(m):
            v = onb[j] * g[j]  # > 0: the cost decreases into the box
            if v > bestv:
                bestv = v
                best = j
        if best < 0:
            break
        onb[best] = 0
        # inner loop: at most m reflections back onto a bound
        for _inner in range(m + 1):
            nf = call(_solve_free, W, U, x, wk)
            alpha = 2.0
            hit = -1
            hit_side = 0
            for k in range(nf):
                j = cols[k]
                zj = z[k]
                if zj < lo[j]:
                    a = (lo[j] - x[j]) / (zj - x[j]) if zj != x[j] else 0.0
                    if a < alpha:
                        alpha, hit, hit_side = a, j, -1
                elif zj > hi[j]:
                    a = (hi[j] - x[j]) / (zj - x[j]) if zj != x[j] else 0.0
                    if a < alpha:
                        alpha, hit, hit_side = a, j, 1
            if hit < 0:
                for k in range(nf):
                    x[cols[k]] = z[k]
                break
            alpha = max(0.0, min(alpha, 1.0))
            for k in range(nf):
                j = cols[k]
                x[j] += alpha * (z[k] - x[j])
            onb[hit] = hit_side
            x[hit] = lo[hit] if hit_side < 0 else hi[hit]
        new_cost = _gradient(W, U, x, g)
        # no progress: the gradient that freed the variable was rounding noise
        # of a degenerate optimum (SciPy's second termination test)
        if cost - new_cost <= 1e-15 * cost:
            cost = new_cost
            break
        cost = new_cost
    else:
        status = STATUS_MAX_ITER
    for j in range(m):  # rounding in the interpolation may overshoot by an ulp
        x[j] = min(max(x[j], lo[j]), hi[j])
    return status


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def null_space(W: FloatArray, wk: BvlsWork) -> int:
    """Orthonormal null-space basis of W into ``wk.mat[N_][:, :d]``; return ``m - rank W``."""
    p, m = W.shape
    Wt, Vn, betan, N = wk.mat[WT], wk.mat[VN], wk.vec[BETAN], wk.mat[N_]
    for j in range(m):
        for r in range(p):
            Wt[j, r] = W[r, j]
    rank = householder_qr(Wt, m, p, Vn, betan, wk.ivec[PERMN], True)
    wk.ivec[RANK, 0] = rank
    d = m - rank
    col = wk.vec[STEP]
    for k in range(d):
        for j in range(m):
            col[j] = 0.0
        col[rank + k] = 1.0
        apply_q(Vn, betan, rank, m, col)
        for j in range(m):
            N[j, k] = col[j]
    return d


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def numerical_rank(W: FloatArray, wk: BvlsWork) -> int:
    """Numerical rank of W (pivoted QR, :data:`~cdpr_cli.allocation._linalg.RANK_RTOL`)."""
    return W.shape[1] - null_space(W, wk)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _minnorm_from_qr(wk: BvlsWork, p: int, m: int, rank: int, b: FloatArray,
                     out: FloatArray) -> None:
    """``out = W+ b`` from the factorisation left by :func:`null_space` (needs rank == p)."""
    minnorm_from_wide_qr(wk.mat[WT], wk.mat[VN], wk.vec[BETAN], wk.ivec[PERMN], rank, m, b,
                         out)


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def dual_projection(W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                    ref: FloatArray, out: FloatArray, wk: BvlsWork, max_iter: int) -> int:
    """Project ``ref`` onto ``{tau : W tau = U, lo <= tau <= hi}`` when that set is not empty.

    Goldfarb-Idnani dual active-set method (Math. Programming 27, 1983) with the
    identity Hessian, in null-space coordinates ``tau = tau_t + N y``, ``tau_t =
    ref + W+ (U - W ref)`` (the nearest point of the affine set) and N an
    orthonormal basis of null(W): minimise ``0.5 ||y||^2`` subject to
    ``+-N_j y <= e``. Being dual, it starts from the unconstrained optimum and
    needs no feasible point, so it settles feasible problems without BVLS.

    Returns 0 when solved (``out`` holds the answer), 1 when the set is empty
    (U is out of reach), 2 when W is rank-deficient or the iteration cap was hit.
    """
    p, m = W.shape
    d = call(null_space, W, wk)
    rank = m - d
    if rank < p:
        return 2
    # tau_t = ref + W+ (U - W ref)
    rhs = wk.vec[RHS]
    for r in range(p):
        s = U[r]
        for j in range(m):
            s -= W[r, j] * ref[j]
        rhs[r] = s
    _minnorm_from_qr(wk, p, m, rank, rhs, out)
    inside = True
    for j in range(m):
        out[j] += ref[j]
        if out[j] < lo[j] or out[j] > hi[j]:
            inside = False
    if inside or d == 0:
        return 0 if inside else 1
    N, G, y, z, u = wk.mat[N_], wk.mat[LW], wk.vec[LAM], wk.vec[STEP], wk.vec[MU]
    act = wk.ivec[WSET]
    rvec, nrm = wk.vec[LT], wk.mat[QW]  # nrm[i] = normal of active constraint i
    scale = 0.0
    for j in range(m):
        scale = max(scale, abs(lo[j]), abs(hi[j]), abs(out[j]))
    tol = 1e-12 * (1.0 + scale)
    for k in range(d):
        y[k] = 0.0
    na = 0
    for _ in range(max_iter):
        # most violated constraint: id j (upper bound of cable j) or m + j (lower)
        worst = tol
        cp = -1
        for j in range(m):
            t = out[j]
            for k in range(d):
                t += N[j, k] * y[k]
            if t - hi[j] > worst:
                worst, cp = t - hi[j], j
            elif lo[j] - t > worst:
                worst, cp = lo[j] - t, m + j
        if cp < 0:
            for j in range(m):
                t = out[j]
                for k in range(d):
                    t += N[j, k] * y[k]
                out[j] = min(max(t, lo[j]), hi[j])
            return 0
        jp = cp if cp < m else cp - m
        sp = 1.0 if cp < m else -1.0
        viol = worst
        up = 0.0
        while True:
            # r = (Na^T Na)^-1 Na^T n_p, z = n_p - Na r  (Cholesky of the small Gram matrix)
            for i in range(na):
                s = 0.0
                for k in range(d):
                    s += nrm[i, k] * sp * N[jp, k]
                rvec[i] = s
                for i2 in range(i + 1):
                    g = 0.0
                    for k in range(d):
                        g += nrm[i, k] * nrm[i2, k]
                    G[i, i2] = g
            for i in range(na):  # in-place Cholesky, lower triangle
                gii = G[i, i]
                for i2 in range(i + 1):
                    s = G[i, i2]
                    for k in range(i2):
                        s -= G[i, k] * G[i2, k]
                    if i == i2:
                        # dependent active normals (near-singular W): leave it to BVLS
                        if not s > 1e-12 * gii:
                            return 2
                        G[i, i] = np.sqrt(s)
                    else:
                        G[i, i2] = s / G[i2, i2]
            cholesky_solve(G, na, rvec)
            zz = 0.0
            for k in range(d):
                s = sp * N[jp, k]
                for i in range(na):
                    s -= nrm[i, k] * rvec[i]
                z[k] = s
                zz += s * s
            t1 = np.inf
            drop = -1
            for i in range(na):
                if rvec[i] > 1e-14 and u[i] / rvec[i] < t1:
                    t1 = u[i] / rvec[i]
                    drop = i
            t2 = viol / zz if zz > 1e-24 else np.inf
            t = min(t1, t2)
            if t == np.inf:
                return 1
            if t2 < np.inf:
                for k in range(d):
                    y[k] -= t * z[k]
                viol -= t * zz
            for i in range(na):
                u[i] -= t * rvec[i]
            up += t
            if t2 <= t1:
                for k in range(d):
                    nrm[na, k] = sp * N[jp, k]
                u[na] = up
                act[na] = cp
                na += 1
                break
            for i in range(drop, na - 1):  # partial step: drop the blocking constraint
                act[i] = act[i + 1]
                u[i] = u[i + 1]
                for k in range(d):
                    nrm[i, k] = nrm[i + 1, k]
            na -= 1
    return 2


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def project_nearest(W: FloatArray, lo: FloatArray, hi: FloatArray, ref: FloatArray,
                    x: FloatArray, wk: BvlsWork, max_iter: int, d: int = -1) -> int:
    """Move the feasible ``x`` to the point of ``{x + N lam} within bounds`` nearest ``ref``.

    Primal active-set method on ``min 0.5 ||lam - lt||^2``, ``lt = N^T (ref - x)``,
    subject to ``lo <= x + N lam <= hi`` (constraint id j: upper bound of cable j,
    id m + j: lower bound). ``d >= 0`` says ``wk.mat[N_][:, :d]`` already holds the null
    space of this W. Returns a status.
    """
    m = x.shape[0]
    if d < 0:
        d = call(null_space, W, wk)
    if d == 0:
        return STATUS_OK
    N, lam, lt, p = wk.mat[N_], wk.vec[LAM], wk.vec[LT], wk.vec[STEP]
    Qw, Lw, ws, mu = wk.mat[QW], wk.mat[LW], wk.ivec[WSET], wk.vec[MU]
    for k in range(d):
        lam[k] = 0.0
        s = 0.0
        for j in range(m):
            s += N[j, k] * (ref[j] - x[j])
        lt[k] = s
    nws = 0
    status = STATUS_OK
    eps = 1e-12 * (1.0 + np.sqrt(sum_squares(ref, m)) + np.sqrt(sum_squares(x, m)))
    done = False
    singular = False
    for _ in range(max_iter):
        # orthonormalise the working-set normals (rows a_c = +-N[j, :]) by Gram-Schmidt
        for i in range(nws):
            c = ws[i]
            sgn = 1.0 if c < m else -1.0
            j = c if c < m else c - m
            for k in range(d):
                Qw[i, k] = sgn * N[j, k]
            for i2 in range(i):
                s = 0.0
                for k in range(d):
                    s += Qw[i2, k] * Qw[i, k]
                Lw[i, i2] = s
                for k in range(d):
                    Qw[i, k] -= s * Qw[i2, k]
            s = np.sqrt(sum_squares(Qw[i], d))
            if not s > 1e-12:
                # a working-set normal depends on the others (near-singular W): the
                # current point is feasible, stop there and say so
                singular = True
                break
            Lw[i, i] = s
            for k in range(d):
                Qw[i, k] /= s
        if singular:
            break
        # step p = projection of (lt - lam) onto the null space of the working set
        pn = 0.0
        for k in range(d):
            p[k] = lt[k] - lam[k]
        for i in range(nws):
            s = 0.0
            for k in range(d):
                s += Qw[i, k] * p[k]
            mu[i] = s  # Q (lt - lam), reused below when p = 0
            for k in range(d):
                p[k] -= s * Qw[i, k]
        for k in range(d):
            pn += p[k] * p[k]
        if np.sqrt(pn) <= eps:
            # multipliers: A^T mu = lt - lam with A = L Q  =>  L^T mu = Q (lt - lam)
            for i in range(nws - 1, -1, -1):
                s = mu[i]
                for i2 in range(i + 1, nws):
                    s -= Lw[i2, i] * mu[i2]
                mu[i] = s / Lw[i, i]
            drop = -1
            most = -eps
            for i in range(nws):
                if mu[i] < most:
                    most = mu[i]
                    drop = i
            if drop < 0:
                done = True
                break
            for i in range(drop, nws - 1):
                ws[i] = ws[i + 1]
            nws -= 1
            continue
        # longest step along p up to 1 that keeps every constraint satisfied
        alpha = 1.0
        block = -1
        for j in range(m):
            ap = 0.0
            tj = x[j]
            for k in range(d):
                ap += N[j, k] * p[k]
                tj += N[j, k] * lam[k]
            if ap > 0.0:
                c = j
                slack = max(hi[j] - tj, 0.0)
            elif ap < 0.0:
                c = m + j
                slack = max(tj - lo[j], 0.0)
                ap = -ap
            else:
                continue
            inws = False
            for i in range(nws):
                if ws[i] == c:
                    inws = True
            if not inws and slack < alpha * ap:
                alpha = slack / ap
                block = c
        for k in range(d):
            lam[k] += alpha * p[k]
        if block >= 0 and nws < d:
            ws[nws] = block
            nws += 1
    if singular:
        status = STATUS_SINGULAR
    elif not done:
        status = STATUS_MAX_ITER
    for j in range(m):
        t = x[j]
        for k in range(d):
            t += N[j, k] * lam[k]
        x[j] = min(max(t, lo[j]), hi[j])
    return status


# inlined into the family kernel: one call level less to compile (numba links, optimises
# and generates code for every callee again at each level above it)
@numba.njit(cache=True, inline="always", error_model="numpy")
def bvls_nearest(W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                 ref: FloatArray, out: FloatArray, wk: BvlsWork, max_iter: int) -> int:
    """Minimiser of ``||W tau - U||`` within bounds nearest ``ref`` into ``out`` (N).

    Returns status bits: ``STATUS_RESIDUAL`` when the residual exceeds
    ``1e-6 (1 + ||U||)`` (the wrench is out of reach), ``STATUS_MAX_ITER``.
    """
    unorm = np.sqrt(sum_squares(U, U.shape[0]))
    if call(dual_projection, W, U, lo, hi, ref, out, wk, max_iter) == 0 and (
        residual_norm(W, U, out) <= RESIDUAL_RTOL * (1.0 + unorm)
    ):
        return STATUS_OK  # U is reachable: its minimisers are exactly {W tau = U} in bounds
    p, m = W.shape
    rank = wk.ivec[RANK, 0]
    d = m - rank  # dual_projection left null(W) in wk.mat[N_]
    status = call(bvls_phase1, W, U, lo, hi, out, wk, max_iter, 1e-13 * (1.0 + unorm), True)
    status |= call(project_nearest, W, lo, hi, ref, out, wk, max_iter, d)
    if rank < p:
        status |= STATUS_SINGULAR
    return status | call(finish_status, W, U, lo, hi, ref, out, unorm)


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def finish_status(W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                  ref: FloatArray, out: FloatArray, unorm: float) -> int:
    """Residual bit of a bounded answer; a non-finite answer (a zero pivot that slipped
    through) becomes ``clip(ref)`` with the singular bit, never an exception or a NaN."""
    status = STATUS_OK
    for j in range(out.shape[0]):
        if not np.isfinite(out[j]):
            for i in range(out.shape[0]):
                out[i] = min(max(ref[i], lo[i]), hi[i])
            status = STATUS_SINGULAR
            break
    if not residual_norm(W, U, out) <= RESIDUAL_RTOL * (1.0 + unorm):
        status |= STATUS_RESIDUAL
    return status


@numba.njit(cache=True, **NO_REFCOUNTS)  # no arithmetic here: safe under any error model
def kernel(user: object, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
           ref: FloatArray, out: FloatArray, wk: BvlsWork, max_iter: int,
           params: FloatArray) -> int:
    """The closed loop's kernel (the family's signature, :mod:`cdpr_cli.allocation.compiled`)."""
    return bvls_nearest(W, U, lo, hi, ref, out, wk, max_iter)
