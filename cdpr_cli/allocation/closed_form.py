"""Closed-form allocators that do not enforce the bounds: ``pinv`` and ``nullspace``.

``pinv``: ``tau = W+ U``, the minimum-norm tension meeting U.
``nullspace`` (the paper's SMC-NSM baseline, Pott's closed form):
``tau = tau_ref + W+ (U - W tau_ref)``, the tension meeting U nearest ``tau_ref``
(mid-range of the bounds by default). Tensions in N.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation._linalg import LsqWork, minnorm_lstsq, sum_squares
from cdpr_cli.allocation.bvls import COLS, RHS, BvlsWork
from cdpr_cli.allocation.status import (
    RESIDUAL_RTOL,
    STATUS_OK,
    STATUS_OUT_OF_BOUNDS,
    STATUS_RESIDUAL,
    STATUS_SINGULAR,
    residual_norm,
)
from cdpr_cli.jit import NO_REFCOUNTS

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def bound_and_residual_status(W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                              tau: FloatArray) -> int:
    """Status bits of a tension that was computed without the bounds."""
    status = STATUS_OK
    for j in range(tau.shape[0]):
        if not lo[j] <= tau[j] <= hi[j]:  # NaN is out of bounds too
            status |= STATUS_OUT_OF_BOUNDS
            break
    if not residual_norm(W, U, tau) <= RESIDUAL_RTOL * (1.0 + np.sqrt(sum_squares(U, U.shape[0]))):
        status |= STATUS_RESIDUAL
    return status


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def nullspace_into(W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                   ref: FloatArray, out: FloatArray, cols: IntArray, rhs: FloatArray,
                   wk: LsqWork) -> int:
    """``out = ref + W+ (U - W ref)``; ``cols`` (m,) and ``rhs`` (6,) are scratch."""
    p, m = W.shape
    for r in range(p):
        s = U[r]
        for j in range(m):
            s -= W[r, j] * ref[j]
        rhs[r] = s
    for j in range(m):
        cols[j] = j
    rank = minnorm_lstsq(W, cols, m, rhs, out, wk)
    for j in range(m):
        out[j] += ref[j]
    return bound_and_residual_status(W, U, lo, hi, out) | (STATUS_SINGULAR if rank < p else 0)


@numba.njit(cache=True, **NO_REFCOUNTS)  # no arithmetic here: safe under any error model
def kernel(user: object, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
           ref: FloatArray, out: FloatArray, wk: BvlsWork, max_iter: int,
           params: FloatArray) -> int:
    """The closed loop's kernel (the family's signature, :mod:`cdpr_cli.allocation.compiled`)."""
    return nullspace_into(W, U, lo, hi, ref, out, wk.ivec[COLS], wk.vec[RHS], wk.lsq)
