"""A monotonic nanosecond clock callable from compiled kernels.

``clock_gettime`` is bound by symbol name (not through a ctypes pointer) so the
kernels that call it stay cacheable by numba. ~20 ns per call on Linux (vDSO).
"""

from __future__ import annotations

import numba
import numpy as np
from numba import types
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS

_CLOCK_MONOTONIC = 1
_clock_gettime = types.ExternalFunction("clock_gettime", types.int32(types.int32, types.voidptr))


@numba.njit(cache=True, **NO_REFCOUNTS)
def monotonic_ns(buf: NDArray[np.int64]) -> int:
    """Nanoseconds of CLOCK_MONOTONIC; ``buf`` is a scratch (2,) int64 array (a timespec)."""
    _clock_gettime(_CLOCK_MONOTONIC, buf.ctypes)  # type: ignore[call-overload]
    return buf[0] * 1_000_000_000 + buf[1]
