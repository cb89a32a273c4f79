"""Batch allocation: K problems in one call, timed per problem.

``allocate_batch(method, W, U, tension_min, tension_max, **options)`` with W of
shape (K, 6, m) and U of shape (K, 6). The compiled allocators loop inside one
numba kernel; ``qp`` and the LP methods loop in Python (one solver call each).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdpr_cli._clock import monotonic_ns
from cdpr_cli.allocation.bvls import BvlsWork, make_bvls_work
from cdpr_cli.allocation.compiled import allocate_with, allocator_params
from cdpr_cli.allocation.registry import get_allocator
from cdpr_cli.allocation.status import is_feasible
from cdpr_cli.errors import UnsupportedRobotError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class BatchResult:
    """Result of :func:`allocate_batch`.

    Attributes
    ----------
    tension : (K, m) array
        Tensions, N.
    status : (K,) int array
        Status bits of :mod:`cdpr_cli.allocation.status`.
    solve_time : (K,) array
        Wall time of each solve, s.
    """

    tension: FloatArray
    status: IntArray
    solve_time: FloatArray

    @property
    def feasible(self) -> NDArray[np.bool_]:
        """True where the wrench was met within the bounds."""
        return is_feasible(self.status)


def per_cable(value: ArrayLike, m: int, what: str = "tension") -> FloatArray:
    """Broadcast a scalar or per-cable value (N) to shape (m,)."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        return np.full(m, float(arr))
    if arr.shape != (m,):
        raise ValueError(f"{what}: expected a scalar or {m} values, got shape {arr.shape}")
    return arr.copy()


def reference_tension(method: str, options: dict[str, Any], lo: FloatArray,
                      hi: FloatArray) -> FloatArray:
    """The reference tension (N) of an allocator with ``options`` for bounds ``lo``, ``hi``."""
    ref = options.get("reference")
    spec = get_allocator(method)
    if spec.zero_reference:
        return np.zeros_like(lo)
    if ref is None:
        mid = spec.options.mid_range_reference
        return 0.5 * (lo + hi) if mid else np.zeros_like(lo)
    return per_cable(ref, lo.shape[0], "reference")


@numba.njit(cache=True, inline="always")
def batch_loop(kernel: Any, user: Any, W: FloatArray, U: FloatArray, lo: FloatArray,
               hi: FloatArray, ref: FloatArray, tension: FloatArray, status: IntArray,
               solve_time: FloatArray, wk: BvlsWork, max_iter: int,
               params: FloatArray) -> None:
    """The body of a configuration's ``allocate_batch`` (:mod:`cdpr_cli.compose`): the K
    problems ``W[k]``, ``U[k]`` one after the other, each timed (s)."""
    buf = np.zeros(2, np.int64)
    for k in range(W.shape[0]):
        t0 = monotonic_ns(buf)
        status[k] = allocate_with(kernel, user, W[k], U[k], lo, hi, ref, tension[k], wk,
                                  max_iter, params)
        solve_time[k] = (monotonic_ns(buf) - t0) * 1e-9


def check_cables(method: str, m: int, n: int = 6) -> None:
    """Raise UnsupportedRobotError when ``method`` works only with another number of cables
    ``m`` for ``n`` degrees of freedom."""
    red = get_allocator(method).redundancy
    if red is not None and m - n != red:
        raise UnsupportedRobotError(f"allocator {method} works only with {n + red} cables "
                         f"({n} + {red}: a {red}-D null space); got {m}")


def allocate_batch(method: str, W: ArrayLike, U: ArrayLike, tension_min: ArrayLike,
                   tension_max: ArrayLike, *, dt: float | None = None,
                   **options: Any) -> BatchResult:
    """Allocate K wrenches to m cables each.

    Parameters
    ----------
    method : str
        Registry name (:func:`~cdpr_cli.allocation.registry.allocator_names`).
    W : (K, n, m) array
        Wrench matrices (see :mod:`cdpr_cli.model.geometry`), n <= 6 rows (a motion
        pattern's rows, :mod:`cdpr_cli.model.motion`).
    U : (K, n) array
        Wrenches to produce, N and N m.
    tension_min, tension_max : float or (m,) array
        Bounds, N.
    dt : float, optional
        Time (s) between consecutive problems; needed with ``max_rate``, which treats the
        K problems as consecutive steps of one path.
    **options
        The allocator's options (:mod:`cdpr_cli.allocation.options`), e.g.
        ``reference=50.0`` or ``solver="osqp"``.

    Returns
    -------
    BatchResult
    """
    spec = get_allocator(method)
    opts = spec.options(**options)
    # contiguous and writable: a read-only view would make numba compile the allocator once
    # more for that type (and the shared QR routines have one signature each)
    W = np.require(W, np.float64, ["C", "W"])
    U = np.require(U, np.float64, ["C", "W"])
    if W.ndim != 3 or not 1 <= W.shape[1] <= 6 or U.shape != W.shape[:2]:
        raise ValueError(f"expected W (K, n, m) and U (K, n), n <= 6; got {W.shape} and "
                         f"{U.shape}")
    K, n, m = W.shape
    check_cables(method, m, n)
    lo = per_cable(tension_min, m, "tension_min")
    hi = per_cable(tension_max, m, "tension_max")
    values = opts.model_dump()
    ref = reference_tension(method, values, lo, hi)
    tension = np.zeros((K, m))
    status = np.zeros(K, np.int64)
    solve_time = np.zeros(K)
    max_iter = int(getattr(opts, "max_iter", 100))
    if spec.compiled:
        from cdpr_cli.compose import Binding, module_for

        compiled = module_for(Binding(spec.kernel, spec.user_ref))
        compiled.allocate_batch(W, U, lo, hi, ref, tension, status, solve_time,
                                make_bvls_work(m), max_iter, allocator_params(values, dt))
    else:
        from time import perf_counter_ns

        from cdpr_cli.allocation.python_level import make_python_allocator

        alloc = make_python_allocator(method, m, values, max_iter, dt)
        for k in range(K):
            t0 = perf_counter_ns()
            status[k] = alloc(W[k], U[k], lo, hi, ref, tension[k])
            solve_time[k] = (perf_counter_ns() - t0) * 1e-9
    return BatchResult(tension, status, solve_time)
