"""Dispatch of the compiled allocators by registry code (used inside numba kernels)."""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation.bvls import COLS, RHS, BvlsWork, bvls_nearest
from cdpr_cli.allocation.closed_form import nullspace_into

FloatArray = NDArray[np.float64]

# the registry's codes (cdpr_cli.allocation.registry); pinv is nullspace with reference 0
CODE_BVLS = 0
CODE_NULLSPACE = 1
CODE_PINV = 2


@numba.njit(cache=True, inline="always")
def allocate_compiled(code: int, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                      ref: FloatArray, out: FloatArray, wk: BvlsWork, max_iter: int) -> int:
    """Solve one allocation problem with the allocator ``code``; tensions (N) into ``out``.

    ``ref`` is the reference tension of bvls/nullspace (zeros for pinv). Returns status bits.
    """
    if code == CODE_BVLS:
        return bvls_nearest(W, U, lo, hi, ref, out, wk, max_iter)
    return nullspace_into(W, U, lo, hi, ref, out, wk.ivec[COLS], wk.vec[RHS], wk.lsq)
