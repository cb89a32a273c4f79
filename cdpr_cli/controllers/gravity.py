"""Controller ``none``: no feedback, ``U = -P = [-m g; 0]`` (N), the static wrench that holds
the platform against gravity (the plant's static test uses it)."""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.plant.base import Plant
from cdpr_cli.plant.step import exact_model_needed, model_wrench_into

FloatArray = NDArray[np.float64]


@numba.njit(cache=True, inline="always")
def gravity_only_into(mass: float, gravity: FloatArray, U_out: FloatArray) -> None:
    """``U_out = -P`` (6,): ``-m g`` (N) and zero moment (N m)."""
    for i in range(3):
        U_out[i] = -mass * gravity[i]
        U_out[3 + i] = 0.0


def setup(plan: Any) -> float:
    """``none`` has no gains (a placeholder of the kernel's signature)."""
    return 0.0


@numba.njit(cache=True, **NO_REFCOUNTS)
def kernel(user: Any, gains: float, belief: Plant, com: FloatArray, pose: FloatArray,
           vel: FloatArray, ref_pose: FloatArray, ref_vel: FloatArray, ref_acc: FloatArray,
           s_out: FloatArray, U_out: FloatArray, a: FloatArray, R: FloatArray) -> None:
    """The closed loop's kernel (the family's signature, :mod:`cdpr_cli.controllers`):
    the static wrench at the measured pose, with zero velocity and acceleration."""
    for i in range(s_out.shape[0]):
        s_out[i] = 0.0
        a[i] = 0.0  # no commanded acceleration, and the pose is taken at rest
    gravity_only_into(belief.mass, belief.gravity, U_out)
    if exact_model_needed(belief.model, com):
        model_wrench_into(belief, com, pose, a, a, U_out, R)
