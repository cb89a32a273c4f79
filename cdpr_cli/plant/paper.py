"""Model ``paper``: the platform dynamics of the paper, eq. (2)/(7), integrated by RK4.

``A Xdd + Q(Xd) Xd = W tau + P + H`` with the Euler-angle rates taken as the angular
velocity and the body inertia T used in the world frame (see
:mod:`cdpr_cli.model.dynamics`). This is exactly the plant the project had before the
registry existed; :func:`kernel` is the same arithmetic, so runs stay bit-identical.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.plant.base import Plant, Rk4Work, rk4_step

FloatArray = NDArray[np.float64]


@numba.njit(cache=True, **NO_REFCOUNTS)
def kernel(plant: Plant, cab: Any, X: FloatArray, V: FloatArray, tau: FloatArray,
           H: FloatArray, dt: float, substeps: int, wk: Rk4Work) -> None:
    """The closed loop's plant step (the family's signature, :mod:`cdpr_cli.plant.registry`):
    advance pose ``X`` (m, rad) and its derivative ``V`` by one control period ``dt`` (s)
    in ``substeps`` RK4 steps, tensions ``tau`` (N) and disturbance ``H`` held."""
    h = dt / substeps
    for _ in range(substeps):
        rk4_step(plant, X, V, tau, H, h, wk)
