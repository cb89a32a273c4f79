"""``puncture``: from the minimum-norm tension towards the closed form until inside the box.

Mueller, Reichert & Bruckmann, "Analysis of a real-time capable cable force computation
method", CableCon 2015 (Springer, Mech. Machine Science 32), pp. 227-238. Both the
minimum-norm tension ``tau_0 = W+ U`` and Pott's closed-form point
``tau_1 = tau_m + W+ (U - W tau_m)`` (``tau_m`` mid-range by default) meet ``U``, so every
point of the segment ``tau(s) = tau_0 + s (tau_1 - tau_0)``, ``0 <= s <= 1`` does. The
answer is the first point of the segment inside the bounds: the smallest such ``s``
(the box is convex, so those ``s`` form one interval, found exactly cable by cable).

When the segment never enters the box (no ``s`` in [0, 1] puts every tension within its
bounds) the answer is the segment's point of least largest bound violation, clipped to
the bounds, and the status carries ``STATUS_RESIDUAL`` unless the clipped tension still
meets U. A rank-deficient W adds ``STATUS_SINGULAR`` (the two points are then
least-squares points).
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation._linalg import minnorm_lstsq
from cdpr_cli.allocation.bvls import (
    COLS,
    LT,
    N_,
    RHS,
    BvlsWork,
    Z,
    _minnorm_from_qr,
    null_space,
)
from cdpr_cli.allocation.closed_form import bound_and_residual_status
from cdpr_cli.allocation.status import STATUS_SINGULAR
from cdpr_cli.jit import NO_REFCOUNTS

FloatArray = NDArray[np.float64]


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def _largest_violation(t0: FloatArray, d: FloatArray, lo: FloatArray, hi: FloatArray,
                       s: float) -> float:
    v = -np.inf
    for j in range(t0.shape[0]):
        t = t0[j] + s * d[j]
        v = max(v, lo[j] - t, t - hi[j])
    return v


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def puncture(W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray, ref: FloatArray,
             out: FloatArray, wk: BvlsWork) -> int:
    """Puncture-method tensions into ``out`` (N); returns status bits.

    ``ref`` is ``tau_m`` (N). Parameters as :func:`~cdpr_cli.allocation.improved_closed_form.
    improved_closed_form`.
    """
    p, m = W.shape
    cols, rhs, d, N = wk.ivec[COLS], wk.vec[RHS], wk.vec[LT], wk.mat[N_]
    nd = null_space(W, wk)  # one QR of W^T: W+ by triangular solves, and null(W)
    rank = m - nd
    if rank == p:
        _minnorm_from_qr(wk, p, m, p, U, out)  # tau_0
        # tau_1 - tau_0 = (I - W+ W) tau_m = N N^T tau_m
        for j in range(m):
            d[j] = 0.0
        for k in range(nd):
            c = 0.0
            for j in range(m):
                c += N[j, k] * ref[j]
            for j in range(m):
                d[j] += c * N[j, k]
    else:  # rank-deficient: least-squares points
        for j in range(m):
            cols[j] = j
        for r in range(p):
            rhs[r] = U[r]
        minnorm_lstsq(W, cols, m, rhs, out, wk.lsq)
        for r in range(p):
            s = 0.0
            for j in range(m):
                s += W[r, j] * ref[j]
            rhs[r] = s
        z = wk.vec[Z]
        minnorm_lstsq(W, cols, m, rhs, z, wk.lsq)
        for j in range(m):
            d[j] = ref[j] - z[j]
    # s interval of each cable: lo_j <= tau_0j + s d_j <= hi_j, intersected with [0, 1]
    smin, smax = 0.0, 1.0
    for j in range(m):
        a, b = lo[j] - out[j], hi[j] - out[j]  # a <= s d_j <= b
        if d[j] > 0.0:
            smin = max(smin, a / d[j])
            smax = min(smax, b / d[j])
        elif d[j] < 0.0:
            smin = max(smin, b / d[j])
            smax = min(smax, a / d[j])
        elif a > 0.0 or b < 0.0:  # this cable does not move along the segment
            smin, smax = 1.0, 0.0
    if smin <= smax:
        s = smin
    else:
        # never inside: minimise the largest violation, a convex piecewise-linear function
        # of s, by golden-section search on [0, 1] (60 steps: |ds| < 1e-12)
        g = 0.5 * (np.sqrt(5.0) - 1.0)
        a, b = 0.0, 1.0
        c1, c2 = b - g * (b - a), a + g * (b - a)
        f1 = _largest_violation(out, d, lo, hi, c1)
        f2 = _largest_violation(out, d, lo, hi, c2)
        for _ in range(60):
            if f1 <= f2:
                b, c2, f2 = c2, c1, f1
                c1 = b - g * (b - a)
                f1 = _largest_violation(out, d, lo, hi, c1)
            else:
                a, c1, f1 = c1, c2, f2
                c2 = a + g * (b - a)
                f2 = _largest_violation(out, d, lo, hi, c2)
        s = 0.5 * (a + b)
    singular = 0
    for j in range(m):
        t = out[j] + s * d[j]
        if not np.isfinite(t):
            t = ref[j]
            singular = STATUS_SINGULAR
        out[j] = min(max(t, lo[j]), hi[j])  # clipping is rounding only when s is inside
    if rank < p:
        singular = STATUS_SINGULAR
    return bound_and_residual_status(W, U, lo, hi, out) | singular


@numba.njit(cache=True, **NO_REFCOUNTS)  # no arithmetic here: safe under any error model
def kernel(user: object, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
           ref: FloatArray, out: FloatArray, wk: BvlsWork, max_iter: int,
           params: FloatArray) -> int:
    """The closed loop's kernel (the family's signature, :mod:`cdpr_cli.allocation.compiled`)."""
    return puncture(W, U, lo, hi, ref, out, wk)
