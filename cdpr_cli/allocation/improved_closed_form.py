"""``improved_closed_form``: Pott's closed form with the most violated cable fixed, repeated.

Pott, Bruckmann & Mikelsons, "Closed-form force distribution for parallel wire robots",
Computational Kinematics 2009 (Springer), pp. 25-34. Start from the closed form
``tau = tau_m + W+ (U - W tau_m)`` (``tau_m`` the reference, mid-range by default: the
``nullspace`` allocator). While a tension leaves its bounds, fix the cable with the
**largest** violation (N) at the bound it crossed, move its share ``W_j tau_j`` to the
right-hand side and solve the closed form again on the free cables only:
``tau_F = tau_mF + W_F+ (U - W_B tau_B - W_F tau_mF)``. A fixed cable stays fixed.

It fails when fewer than 6 free cables remain or ``W_F`` loses rank; the answer is then the
last iterate clipped to the bounds, with ``STATUS_RESIDUAL`` (it does not meet U), and
``STATUS_SINGULAR`` when it was the rank that failed. It is not complete: it misses a few
feasible wrenches (0.1-0.25 % of random ones in the literature; see docs/allocators.md).

Published implementations take the last violating cable instead of the worst, and
mis-map the indices of the reduced system after a removal; here the free set is an
explicit index list into the full W (``cols``), never a renumbered copy.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation._linalg import minnorm_lstsq
from cdpr_cli.allocation.bvls import COLS, ONB, RHS, BvlsWork, Z
from cdpr_cli.allocation.closed_form import bound_and_residual_status
from cdpr_cli.allocation.status import STATUS_SINGULAR
from cdpr_cli.jit import NO_REFCOUNTS

FloatArray = NDArray[np.float64]


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def improved_closed_form(W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                         ref: FloatArray, out: FloatArray, wk: BvlsWork) -> int:
    """Improved closed form into ``out`` (N); returns status bits.

    Parameters
    ----------
    W : (6, m) array
        Wrench matrix.
    U : (6,) array
        Wrench, N and N m.
    lo, hi : (m,) arrays
        Bounds, N.
    ref : (m,) array
        ``tau_m``, the reference tension (N), mid-range unless the options say otherwise.
    out : (m,) array
        Receives the tensions.
    wk : BvlsWork
        Scratch space (``make_bvls_work(m)``).
    """
    p, m = W.shape
    fixed, cols, rhs, z = wk.ivec[ONB], wk.ivec[COLS], wk.vec[RHS], wk.vec[Z]
    for j in range(m):
        fixed[j] = 0
        out[j] = ref[j]
    singular = 0
    for _ in range(m + 1):  # at most m - p + 1 fixes before too few cables are free
        nf = 0
        for j in range(m):
            if fixed[j] == 0:
                cols[nf] = j
                nf += 1
        if nf < p:
            break
        # right-hand side: U minus the fixed cables' share, minus W_F tau_mF
        for r in range(p):
            s = U[r]
            for j in range(m):
                s -= W[r, j] * (out[j] if fixed[j] != 0 else ref[j])
            rhs[r] = s
        rank = minnorm_lstsq(W, cols, nf, rhs, z, wk.lsq)
        for k in range(nf):
            out[cols[k]] = ref[cols[k]] + z[k]
        if rank < p:
            singular = STATUS_SINGULAR
            break
        worst = 0.0
        jw = -1
        for k in range(nf):
            j = cols[k]
            v = max(lo[j] - out[j], out[j] - hi[j])
            if v > worst:
                worst, jw = v, j
        if jw < 0:
            break
        if out[jw] < lo[jw]:
            out[jw], fixed[jw] = lo[jw], -1
        else:
            out[jw], fixed[jw] = hi[jw], 1
    for j in range(m):
        if not np.isfinite(out[j]):
            out[j] = ref[j]
            singular = STATUS_SINGULAR
        out[j] = min(max(out[j], lo[j]), hi[j])
    # a failure is reported by what the clipped tension does: it misses U (the residual
    # bit), unless the clipping moved it by less than the residual tolerance
    return bound_and_residual_status(W, U, lo, hi, out) | singular


@numba.njit(cache=True, **NO_REFCOUNTS)  # no arithmetic here: safe under any error model
def kernel(user: object, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
           ref: FloatArray, out: FloatArray, wk: BvlsWork, max_iter: int,
           params: FloatArray) -> int:
    """The closed loop's kernel (the family's signature, :mod:`cdpr_cli.allocation.compiled`)."""
    return improved_closed_form(W, U, lo, hi, ref, out, wk)
