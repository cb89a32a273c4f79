"""Status bits of an allocation and the residual test shared by all allocators."""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS

STATUS_OK = 0
STATUS_RESIDUAL = 1
"""``||W tau - U|| > RESIDUAL_RTOL (1 + ||U||)``: the wrench was not met (within bounds)."""
STATUS_MAX_ITER = 2
"""An active-set phase hit its iteration cap; the answer is the best found."""
STATUS_OUT_OF_BOUNDS = 4
"""The requested tensions leave ``[min, max]`` (allocators that do not enforce bounds)."""
STATUS_SOLVER_FAILED = 8
"""An external solver returned no solution; the bounded least-squares answer was used."""
STATUS_SINGULAR = 16
"""W is numerically rank-deficient (rank < 6) or a solve met a zero pivot: the answer is a
least-squares one on what W can reach; informational unless ``STATUS_RESIDUAL`` is set too."""
STATUS_RATE_LIMITED = 32
"""The tension-rate limit ``max_rate``, not the bounds or the wrench, decided the answer:
a tension sits at a rate-narrowed bound."""

RESIDUAL_RTOL = 1e-6


def is_feasible(status: NDArray[np.int64]) -> NDArray[np.bool_]:
    """True where the wrench was met within the bounds."""
    return (np.asarray(status) & (STATUS_RESIDUAL | STATUS_OUT_OF_BOUNDS)) == 0


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def residual_norm(W: NDArray[np.float64], U: NDArray[np.float64],
                  tau: NDArray[np.float64]) -> float:
    """``||W tau - U||`` in N (mixed N and N m components, as the paper's least squares)."""
    res = 0.0
    for r in range(W.shape[0]):
        s = -U[r]
        for j in range(W.shape[1]):
            s += W[r, j] * tau[j]
        res += s * s
    return float(np.sqrt(res))
