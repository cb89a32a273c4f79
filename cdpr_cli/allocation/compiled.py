"""The compiled allocators' common call: the tension-rate limit around a family kernel.

Every compiled allocator has a kernel of one signature (see :func:`allocate_with`),
defined in its own module and named by its registry entry; the closed loop and the batch
API receive the chosen kernel as an argument, so that numba compiles only the allocator a
configuration uses.

``params`` carries an allocator's numeric options (:func:`allocator_params`):
``params[P_OBJECTIVE]`` the polygon objective code, ``params[P_RATE]`` the tension-rate
limit ``max_rate * dt`` (N per step, ``inf`` for none). The rate limit keeps the previous
answer in ``wk.aux`` (rows ``PREV``, ``RLO``, ``RHI``; ``aux[FLAG, 0]`` says it is set), so
one work array must serve one sequence of problems (one run, one batch).
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation.bvls import BvlsWork
from cdpr_cli.allocation.polygon import OBJECTIVES
from cdpr_cli.allocation.status import STATUS_RATE_LIMITED
from cdpr_cli.jit import NO_REFCOUNTS, call

FloatArray = NDArray[np.float64]

P_OBJECTIVE, P_RATE = 0, 1
N_PARAMS = 2
PREV, RLO, RHI, FLAG = 4, 5, 6, 7  # rows of wk.aux used by the rate limit


def allocator_params(options: dict[str, Any], dt: float | None) -> FloatArray:
    """The ``params`` array of an allocator's options; ``dt`` (s) is needed with ``max_rate``."""
    params = np.zeros(N_PARAMS)
    params[P_OBJECTIVE] = OBJECTIVES.get(options.get("objective") or "norm2", 0)
    rate = options.get("max_rate")
    if rate is None:
        params[P_RATE] = np.inf
    else:
        if dt is None:
            raise ValueError("max_rate needs the time step dt between problems (s)")
        params[P_RATE] = float(rate) * float(dt)
    return params


@numba.njit(cache=True, **NO_REFCOUNTS)
def python_level_kernel(user: Any, W: FloatArray, U: FloatArray, lo: FloatArray,
                        hi: FloatArray, ref: FloatArray, out: FloatArray, wk: BvlsWork,
                        max_iter: int, params: FloatArray) -> int:
    """The kernel slot of a Python-level allocator (qp, LP): never called, since their loop
    runs in Python around the same compiled steps; it only keeps the loop's types whole."""
    return 0


# inlined: a function called with a plugin (a dispatcher) as argument cannot be cached
@numba.njit(cache=True, inline="always")
def plugin_kernel(user: Any, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                  ref: FloatArray, out: FloatArray, wk: BvlsWork, max_iter: int,
                  params: FloatArray) -> int:
    """The kernel of a plugin allocator: calls its ``user(W, U, lo, hi, ref, out) -> int``."""
    return user(W, U, lo, hi, ref, out)


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def rate_bounds(lo: FloatArray, hi: FloatArray, rate: float, wk: BvlsWork) -> bool:
    """Rate-narrowed bounds into ``wk.aux[RLO], wk.aux[RHI]``; False if no previous tension."""
    aux = wk.aux
    if aux[FLAG, 0] == 0.0:
        return False
    prev, rlo, rhi = aux[PREV], aux[RLO], aux[RHI]
    for j in range(lo.shape[0]):
        a = max(lo[j], prev[j] - rate)
        b = min(hi[j], prev[j] + rate)
        if a > b:  # the previous tension left the bounds (a non-enforcing answer): bounds win
            a, b = lo[j], hi[j]
        rlo[j], rhi[j] = a, b
    return True


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def rate_limited_status(lo: FloatArray, hi: FloatArray, out: FloatArray, wk: BvlsWork) -> int:
    """``STATUS_RATE_LIMITED`` when a tension sits at a bound the rate limit narrowed."""
    aux = wk.aux
    rlo, rhi = aux[RLO], aux[RHI]
    for j in range(out.shape[0]):
        eps = 1e-9 * (1.0 + abs(out[j]))
        if (rlo[j] > lo[j] and out[j] <= rlo[j] + eps) or (
                rhi[j] < hi[j] and out[j] >= rhi[j] - eps):
            return STATUS_RATE_LIMITED
    return 0


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def remember(out: FloatArray, wk: BvlsWork) -> None:
    """Store ``out`` as the previous tension of the rate limit."""
    aux = wk.aux
    for j in range(out.shape[0]):
        aux[PREV, j] = out[j]
    aux[FLAG, 0] = 1.0


@numba.njit(cache=True, inline="always")
def allocate_with(kernel: Any, user: Any, W: FloatArray, U: FloatArray, lo: FloatArray,
                  hi: FloatArray, ref: FloatArray, out: FloatArray, wk: BvlsWork,
                  max_iter: int, params: FloatArray) -> int:
    """Solve one allocation problem with the allocator ``kernel``; tensions (N) into ``out``.

    ``kernel`` is a registry entry's compiled kernel, called by its address
    (:func:`cdpr_cli.jit.call`) as
    ``kernel(user, W, U, lo, hi, ref, out, wk, max_iter, params) -> status`` (``user``:
    the plugin's function, or ``0``). ``W`` (n, m) is the
    wrench matrix, ``U`` (n,) the wanted wrench (N, N m), ``lo``/``hi``/``ref`` (m,) the
    bounds and reference tension (N; zeros for pinv). The tension-rate limit
    ``params[P_RATE]`` narrows the bounds around the previous answer. Returns status bits.
    """
    rate = params[P_RATE]
    if rate < np.inf:
        if rate_bounds(lo, hi, rate, wk):
            aux = wk.aux  # full rows (2m + 8 long): the kernels take m from W, not from lo
            status = call(kernel, user, W, U, aux[RLO], aux[RHI], ref, out, wk, max_iter,
                          params)
            status |= rate_limited_status(lo, hi, out, wk)
        else:
            status = call(kernel, user, W, U, lo, hi, ref, out, wk, max_iter, params)
        remember(out, wk)
        return status
    return call(kernel, user, W, U, lo, hi, ref, out, wk, max_iter, params)
