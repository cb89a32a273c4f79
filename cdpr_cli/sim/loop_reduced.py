"""The closed loop of a motion pattern other than ``3R3T`` (:mod:`cdpr_cli.model.motion`).

The closed loop of :mod:`cdpr_cli.sim.loop` with one step between control and
allocation: :func:`reduce_step` keeps the free rows of the
controller's wrench ``U`` and of ``W(X_meas)`` (``S U``, ``S W``) for the allocator,
and zeroes the locked ones in ``U`` and ``W`` so that the recorded wrench and the
residual ``||S (W tau - U)||`` are those of the n free coordinates. The controllers
compute their law on all six coordinates; with the locked coordinates at their
reference (no error, no rate) and ``A`` block-diagonal, ``S U`` is exactly the n-DOF
law (``S A v = (S A S^T)(S v)`` for ``v`` zero in the locked entries). The plant step
bound to this loop is one of :mod:`cdpr_cli.plant.restricted` or, for patterns with at
most one free rotation, of :mod:`cdpr_cli.plant.fixed_axis` (chosen by
:meth:`cdpr_cli.sim.plan.RunPlan.binding`). A 6-DOF configuration's
generated module binds ``reduced = False``, so its loop never runs this code.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@numba.njit(cache=True, inline="always")
def reduce_step(free: Any, W: FloatArray, U: FloatArray, Wn: FloatArray,
                Un: FloatArray) -> None:
    """``Wn = S W``, ``Un = S U`` (rows ``free``); then the locked rows of ``W`` and ``U``
    are set to zero."""
    m = W.shape[1]
    r = 0
    for a in range(6):
        if r < free.shape[0] and free[r] == a:
            Un[r] = U[a]
            for j in range(m):
                Wn[r, j] = W[a, j]
            r += 1
        else:
            U[a] = 0.0
            for j in range(m):
                W[a, j] = 0.0
