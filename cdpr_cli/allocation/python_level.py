"""Allocators that run as Python calls (one per problem): ``qp`` and the LP methods.

:func:`make_python_allocator` returns a callable ``(W, U, lo, hi, ref, out) -> status``
used by the batch API and by the closed loop's Python-level path
(:func:`cdpr_cli.sim.runner._python_chunk`). It applies the tension-rate limit
``max_rate`` the same way as the compiled dispatch (:mod:`cdpr_cli.allocation.compiled`).
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation.status import STATUS_RATE_LIMITED

FloatArray = NDArray[np.float64]


class PythonAllocator(Protocol):
    """``(W, U, lo, hi, ref, out) -> status bits``; tensions (N) into ``out``."""

    def __call__(self, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                 ref: FloatArray, out: FloatArray) -> int: ...


class RateLimited:
    """Wrap an allocator with the tension-rate limit ``rate_dt`` (N per call)."""

    def __init__(self, inner: PythonAllocator, rate_dt: float) -> None:
        self.inner = inner
        self.rate_dt = rate_dt
        self.prev: FloatArray | None = None

    def __call__(self, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                 ref: FloatArray, out: FloatArray) -> int:
        """As the wrapped allocator, within ``prev +- rate_dt`` after the first call."""
        if self.prev is None:
            status = self.inner(W, U, lo, hi, ref, out)
        else:
            rlo = np.maximum(lo, self.prev - self.rate_dt)
            rhi = np.minimum(hi, self.prev + self.rate_dt)
            bad = rlo > rhi  # previous tension outside the bounds: the bounds win
            rlo[bad], rhi[bad] = lo[bad], hi[bad]
            status = self.inner(W, U, rlo, rhi, ref, out)
            eps = 1e-9 * (1.0 + np.abs(out))
            if np.any(((rlo > lo) & (out <= rlo + eps)) | ((rhi < hi) & (out >= rhi - eps))):
                status |= STATUS_RATE_LIMITED
        self.prev = out.copy()
        return int(status)


def make_python_allocator(method: str, m: int, options: dict[str, Any], max_iter: int = 100,
                          dt: float | None = None) -> PythonAllocator:
    """The callable of a non-compiled allocator with validated ``options``."""
    from cdpr_cli.allocation.registry import get_allocator
    from cdpr_cli.registry import resolve

    alloc: PythonAllocator = resolve(get_allocator(method).python)(m, options, max_iter)
    rate = options.get("max_rate")
    if rate is not None:
        if dt is None:
            raise ValueError("max_rate needs the time step dt between problems (s)")
        alloc = RateLimited(alloc, float(rate) * float(dt))
    return alloc
