"""Sliding-mode control of the paper, eq. (9)-(11) and (15).

``e = X_meas - X_d``, ``e_dot = Xd_meas - Xd_d``, ``s = C e + e_dot`` and

``U = A (Xdd_d - alpha sw(s) - C e_dot) - P + Q(Xd_meas) Xd_meas``

with ``sw = sign`` or ``sat(s / Delta)`` per component (eq. 15). U is the wrench
``[F; M]`` (N, N m, world frame) the cables must produce. C (1/s) and alpha
(m/s^2, rad/s^2) are diagonal gains given as 6-vectors.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.dynamics import inverse_dynamics_into
from cdpr_cli.plant.base import Plant
from cdpr_cli.plant.step import exact_model_needed, model_wrench_into

FloatArray = NDArray[np.float64]

SIGN, SAT = 0, 1
SWITCHING = {"sign": SIGN, "sat": SAT}


class SmcGains(NamedTuple):
    """Gains of the sliding-mode controller.

    Attributes
    ----------
    C : (6,) array
        Sliding-surface gains, 1/s.
    alpha : (6,) array
        Switching gains, m/s^2 (translation) and rad/s^2 (rotation).
    switching : int
        ``SIGN`` or ``SAT``.
    boundary_layer : float
        Delta of eq. (15), in the units of s (m/s, rad/s).
    """

    C: FloatArray
    alpha: FloatArray
    switching: int
    boundary_layer: float


@numba.njit(cache=True, inline="always")
def smc_into(gains: SmcGains, mass: float, inertia: FloatArray, gravity: FloatArray,
             pose: FloatArray, vel: FloatArray, ref_pose: FloatArray, ref_vel: FloatArray,
             ref_acc: FloatArray, s_out: FloatArray, U_out: FloatArray,
             a: FloatArray) -> None:
    """Sliding surface ``s`` (6,) and wrench ``U`` (6,) for the measured ``pose``/``vel``.

    ``a`` (6,) is scratch; ``gravity`` (3,) in m/s^2, inertia (3x3) in kg m^2.
    """
    # namedtuple fields are read once: every attribute access costs a refcount pair
    C, alpha, sign, delta = gains.C, gains.alpha, gains.switching == SIGN, gains.boundary_layer
    for i in range(6):
        e = pose[i] - ref_pose[i]
        ed = vel[i] - ref_vel[i]
        s = C[i] * e + ed
        s_out[i] = s
        if sign:
            sw = 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)
        else:
            sw = min(1.0, max(-1.0, s / delta))
        a[i] = ref_acc[i] - alpha[i] * sw - C[i] * ed
    inverse_dynamics_into(mass, inertia, gravity, vel, a, U_out)


def smc_wrench(gains: SmcGains, mass: float, inertia: FloatArray, gravity: FloatArray,
               pose: FloatArray, vel: FloatArray, ref_pose: FloatArray, ref_vel: FloatArray,
               ref_acc: FloatArray) -> tuple[FloatArray, FloatArray]:
    """NumPy-facing :func:`smc_into` for one sample: returns ``(s, U)``."""
    s, U = np.empty(6), np.empty(6)
    f = np.ascontiguousarray
    smc_into(gains, float(mass), f(inertia, dtype=np.float64), f(gravity, dtype=np.float64),
             f(pose, dtype=np.float64), f(vel, dtype=np.float64), f(ref_pose, dtype=np.float64),
             f(ref_vel, dtype=np.float64), f(ref_acc, dtype=np.float64), s, U, np.empty(6))
    return s, U


def setup(plan: Any) -> SmcGains:
    """The kernel's gains from the run plan's ``controller`` section."""
    c = plan.scenario.controller
    return SmcGains(np.array(c.C, dtype=float), np.array(c.alpha, dtype=float),
                    SWITCHING[c.switching], float(c.boundary_layer))


@numba.njit(cache=True, **NO_REFCOUNTS)
def kernel(user: Any, gains: SmcGains, belief: Plant, com: FloatArray, pose: FloatArray,
           vel: FloatArray, ref_pose: FloatArray, ref_vel: FloatArray, ref_acc: FloatArray,
           s_out: FloatArray, U_out: FloatArray, a: FloatArray, R: FloatArray) -> None:
    """The closed loop's kernel (the family's signature, :mod:`cdpr_cli.controllers`)."""
    smc_into(gains, belief.mass, belief.inertia, belief.gravity, pose, vel, ref_pose, ref_vel,
             ref_acc, s_out, U_out, a)
    if exact_model_needed(belief.model, com):
        model_wrench_into(belief, com, pose, vel, a, U_out, R)
