"""Small dense linear algebra for the compiled allocators (numba, no allocation per call).

LAPACK through ``np.linalg`` costs microseconds of call overhead for 6 x 8
matrices; these Householder routines work in caller-provided scratch space so the
closed loop and the batch API allocate nothing per problem.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

RANK_RTOL = 1e-10
"""A pivot ``|R_jj| <= RANK_RTOL * |R_00|`` ends the numerical rank."""


class LsqWork(NamedTuple):
    """Scratch space of :func:`minnorm_lstsq` for problems up to ``n x n``.

    Packed in three arrays because numba increfs every array of a tuple it passes
    to a function: fewer, bigger arrays are cheaper per call.
    """

    mat: FloatArray  # (4, n, n): M, V (first factorisation), M2, V2 (second)
    vec: FloatArray  # (4, n): beta, beta2, rhs, w
    ivec: IntArray  # (2, n): perm, perm2


# The routines the allocators share are compiled for one signature each, when this module
# is imported. Lazily typed, numba compiles a routine once per literal argument its callers
# pass (a constant 0 count, True/False pivoting): five copies of the QR, measured.
_F1, _F2, _I1 = numba.float64[::1], numba.float64[:, ::1], numba.int64[::1]
_I = numba.int64
_LSQ = numba.typeof(LsqWork(np.zeros((1, 1, 1)), np.zeros((1, 1)), np.zeros((1, 1), np.int64)))


def make_lsq_work(n: int) -> LsqWork:
    """Scratch space for least-squares problems with at most ``n`` rows and ``n`` columns."""
    return LsqWork(np.zeros((4, n, n)), np.zeros((4, n)), np.zeros((2, n), np.int64))


@numba.njit(_I(_F2, _I, _I, _F2, _F1, _I1, numba.boolean), cache=True, error_model="numpy",
            **NO_REFCOUNTS)
def householder_qr(M: FloatArray, nr: int, nc: int, V: FloatArray, beta: FloatArray,
                   perm: IntArray, pivot: bool) -> int:
    """Factorise ``M[:nr, :nc] P = Q R`` in place; return the numerical rank.

    On return the upper triangle of ``M`` holds R (columns in pivoted order),
    ``V[:, j]`` / ``beta[j]`` the j-th reflector ``I - beta v v^T`` acting on rows
    ``j:nr``, and ``perm[j]`` the original index of pivoted column j. With
    ``pivot``, ``beta`` (length >= nc) first serves for the downdated column norms.
    """
    for j in range(nc):
        perm[j] = j
    kmax = min(nr, nc)
    r00 = 0.0
    if pivot:  # squared column norms, downdated as rows are eliminated
        for c in range(nc):
            s = 0.0
            for r in range(nr):
                s += M[r, c] * M[r, c]
            beta[c] = s
    for j in range(kmax):
        if pivot:
            best = j
            for c in range(j + 1, nc):
                if beta[c] > beta[best]:
                    best = c
            if best != j:
                for r in range(nr):
                    M[r, j], M[r, best] = M[r, best], M[r, j]
                perm[j], perm[best] = perm[best], perm[j]
                beta[j], beta[best] = beta[best], beta[j]
        alpha = 0.0
        for r in range(j, nr):
            alpha += M[r, j] * M[r, j]
        alpha = np.sqrt(alpha)
        if j == 0:
            r00 = alpha
        if alpha <= RANK_RTOL * r00 or alpha == 0.0:
            return j
        x0 = M[j, j]
        sgn = 1.0 if x0 >= 0.0 else -1.0
        vnorm2 = 0.0
        for r in range(j, nr):
            V[r, j] = M[r, j]
        V[j, j] = x0 + sgn * alpha
        for r in range(j, nr):
            vnorm2 += V[r, j] * V[r, j]
        b = 2.0 / vnorm2
        M[j, j] = -sgn * alpha
        for r in range(j + 1, nr):
            M[r, j] = 0.0
        for c in range(j + 1, nc):
            s = 0.0
            for r in range(j, nr):
                s += V[r, j] * M[r, c]
            s *= b
            for r in range(j, nr):
                M[r, c] -= s * V[r, j]
            if pivot:
                beta[c] -= M[j, c] * M[j, c]
        beta[j] = b
    return kmax


@numba.njit(numba.void(_F2, _F1, _I, _I, _F1), cache=True, error_model="numpy", **NO_REFCOUNTS)
def apply_qt(V: FloatArray, beta: FloatArray, k: int, nr: int, x: FloatArray) -> None:
    """``x[:nr] <- Q^T x`` for the first ``k`` reflectors of :func:`householder_qr`."""
    for j in range(k):
        s = 0.0
        for r in range(j, nr):
            s += V[r, j] * x[r]
        s *= beta[j]
        for r in range(j, nr):
            x[r] -= s * V[r, j]


@numba.njit(numba.void(_F2, _F1, _I, _I, _F1), cache=True, error_model="numpy", **NO_REFCOUNTS)
def apply_q(V: FloatArray, beta: FloatArray, k: int, nr: int, x: FloatArray) -> None:
    """``x[:nr] <- Q x`` for the first ``k`` reflectors of :func:`householder_qr`."""
    for j in range(k - 1, -1, -1):
        s = 0.0
        for r in range(j, nr):
            s += V[r, j] * x[r]
        s *= beta[j]
        for r in range(j, nr):
            x[r] -= s * V[r, j]


@numba.njit(numba.void(_F2, _F2, _F1, _I1, _I, _I, _F1, _F1), cache=True,
            error_model="numpy", **NO_REFCOUNTS)
def minnorm_from_wide_qr(R: FloatArray, V: FloatArray, beta: FloatArray, perm: IntArray,
                         nr: int, nc: int, b: FloatArray, w: FloatArray) -> None:
    """Minimum-norm solution ``w`` (nc,) of ``A w = b`` from ``A^T P = Q R`` of full rank nr.

    ``A = P R^T Q^T``, so ``R^T y = P^T b`` (forward substitution) and ``w = Q [y; 0]``.
    """
    for j in range(nr):
        s = b[perm[j]]
        for c in range(j):
            s -= R[c, j] * w[c]
        w[j] = s / R[j, j]
    for j in range(nr, nc):
        w[j] = 0.0
    apply_q(V, beta, nr, nc, w)


@numba.njit(cache=True, inline="always")
def sum_squares(v: FloatArray, n: int) -> float:
    """``v[0]^2 + ... + v[n-1]^2``, summed in order (as ``np.sum(v[:n] ** 2)``, without the
    temporary array)."""
    s = 0.0
    for i in range(n):
        s += v[i] * v[i]
    return s


@numba.njit(cache=True, inline="always")
def normal_equations_into(A: FloatArray, b: FloatArray, G: FloatArray, c: FloatArray) -> None:
    """The Gram matrix ``G = A^T A`` (both triangles) and ``c = A^T b`` of ``A`` (r, n)."""
    nr, nc = A.shape
    for ca in range(nc):
        s = 0.0
        for r in range(nr):
            s += A[r, ca] * b[r]
        c[ca] = s
        for cb in range(ca + 1):
            s = 0.0
            for r in range(nr):
                s += A[r, ca] * A[r, cb]
            G[ca, cb] = s
            G[cb, ca] = s


@numba.njit(cache=True, inline="always")
def cholesky_factor(S: FloatArray, n: int) -> bool:
    """Lower Cholesky factor of the symmetric ``S[:n, :n]`` in place (the lower triangle is
    read and overwritten); False when it is not numerically positive definite."""
    for j in range(n):
        s = S[j, j]
        for k in range(j):
            s -= S[j, k] * S[j, k]
        if not s > 0.0:
            return False
        d = np.sqrt(s)
        S[j, j] = d
        for i in range(j + 1, n):
            t = S[i, j]
            for k in range(j):
                t -= S[i, k] * S[j, k]
            S[i, j] = t / d
    return True


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def cholesky_solve(L: FloatArray, n: int, z: FloatArray) -> None:
    """``z <- (L L^T)^-1 z`` for the lower-triangular ``L[:n, :n]``."""
    for a in range(n):
        s = z[a]
        for k in range(a):
            s -= L[a, k] * z[k]
        z[a] = s / L[a, a]
    for a in range(n - 1, -1, -1):
        s = z[a]
        for k in range(a + 1, n):
            s -= L[k, a] * z[k]
        z[a] = s / L[a, a]


@numba.njit(_I(_F2, _I1, _I, _F1, _F1, _LSQ), cache=True, error_model="numpy", **NO_REFCOUNTS)
def minnorm_lstsq(A: FloatArray, cols: IntArray, nc: int, b: FloatArray, z: FloatArray,
                  wk: LsqWork) -> int:
    """Minimum-norm least-squares solution of ``A[:, cols[:nc]] z = b``; return the rank.

    Works for tall, wide and rank-deficient systems (as ``np.linalg.lstsq``):
    a column-pivoted QR gives the rank r and ``R_top z' = c``; when ``r < nc``
    a second QR of ``R_top^T`` gives the minimum-norm solution of that
    underdetermined system. ``z[:nc]`` receives the solution (in ``cols`` order).
    """
    nr = A.shape[0]
    # namedtuple fields are read once: every attribute access costs a refcount pair
    M, V, M2, V2 = wk.mat[0], wk.mat[1], wk.mat[2], wk.mat[3]
    beta, beta2, rhs, w = wk.vec[0], wk.vec[1], wk.vec[2], wk.vec[3]
    perm, perm2 = wk.ivec[0], wk.ivec[1]
    if nc > nr:
        # wide: one QR of A^T P = Q R (pivoting over A's rows) gives the minimum-norm
        # solution when A has full row rank: R^T y = P^T b, z = Q [y; 0]
        for j in range(nc):
            cj = cols[j]
            for r in range(nr):
                M[j, r] = A[r, cj]
        rank = householder_qr(M, nc, nr, V, beta, perm, True)
        if rank == nr:
            minnorm_from_wide_qr(M, V, beta, perm, nr, nc, b, w)
            for j in range(nc):
                z[j] = w[j]
            return rank
    for j in range(nc):
        cj = cols[j]
        for r in range(nr):
            M[r, j] = A[r, cj]
    for r in range(nr):
        rhs[r] = b[r]
    rank = householder_qr(M, nr, nc, V, beta, perm, True)
    apply_qt(V, beta, rank, nr, rhs)
    if rank == nc:
        for j in range(nc - 1, -1, -1):
            s = rhs[j]
            for c in range(j + 1, nc):
                s -= M[j, c] * w[c]
            w[j] = s / M[j, j]
    elif rank == 0:
        for j in range(nc):
            w[j] = 0.0
    else:
        # R_top (rank x nc) has full row rank: factorise its transpose, R_top^T = Q2 R2
        for j in range(nc):
            for r in range(rank):
                M2[j, r] = M[r, j]
        householder_qr(M2, nc, rank, V2, beta2, perm2, False)
        # R2^T y = c (forward substitution), then w = Q2 [y; 0]
        for j in range(rank):
            s = rhs[j]
            for c in range(j):
                s -= M2[c, j] * w[c]
            w[j] = s / M2[j, j]
        for j in range(rank, nc):
            w[j] = 0.0
        apply_q(V2, beta2, rank, nc, w)
    for j in range(nc):
        z[perm[j]] = w[j]
    return rank
