"""Computed-torque control with PD feedback (the field's standard baseline; CASPR's
``ComputedTorqueController``).

Sign convention: the same error as the SMC of :mod:`cdpr_cli.controllers.smc`,
``e = X_meas - X_d`` and ``e_dot = Xd_meas - Xd_d``, so the feedback enters with a minus:

``U = A (Xdd_d - Kd e_dot - Kp e) + Q(Xd_meas) Xd_meas - P``

With the model ``A Xdd + Q Xd = W tau + P + H`` and ``W tau = U`` this gives the
error dynamics ``e_ddot + Kd e_dot + Kp e = A^-1 H`` per DOF: positive gains are
stable, ``Kp = wn^2`` and ``Kd = 2 zeta wn`` for natural frequency ``wn`` (rad/s) and
damping ratio ``zeta``. U is the wrench ``[F; M]`` (N, N m, world frame).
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


class CtcGains(NamedTuple):
    """Diagonal PD gains of computed-torque control.

    Attributes
    ----------
    Kp : (6,) array
        1/s^2.
    Kd : (6,) array
        1/s.
    """

    Kp: FloatArray
    Kd: FloatArray


def gains_from_frequency(natural_frequency: float | FloatArray,
                         damping_ratio: float | FloatArray) -> CtcGains:
    """``Kp = wn^2``, ``Kd = 2 zeta wn`` (wn in rad/s, zeta dimensionless), per DOF."""
    wn = np.broadcast_to(np.asarray(natural_frequency, dtype=float), (6,))
    zeta = np.broadcast_to(np.asarray(damping_ratio, dtype=float), (6,))
    return CtcGains(np.ascontiguousarray(wn * wn), np.ascontiguousarray(2.0 * zeta * wn))


@numba.njit(cache=True, inline="always")
def ctc_into(gains: CtcGains, mass: float, inertia: FloatArray, gravity: FloatArray,
             pose: FloatArray, vel: FloatArray, ref_pose: FloatArray, ref_vel: FloatArray,
             ref_acc: FloatArray, U_out: FloatArray, a: FloatArray) -> None:
    """Wrench ``U`` (6,) of computed torque for the measured ``pose``/``vel``; ``a`` scratch."""
    Kp, Kd = gains.Kp, gains.Kd
    for i in range(6):
        a[i] = ref_acc[i] - Kd[i] * (vel[i] - ref_vel[i]) - Kp[i] * (pose[i] - ref_pose[i])
    inverse_dynamics_into(mass, inertia, gravity, vel, a, U_out)


def ctc_wrench(gains: CtcGains, mass: float, inertia: FloatArray, gravity: FloatArray,
               pose: FloatArray, vel: FloatArray, ref_pose: FloatArray, ref_vel: FloatArray,
               ref_acc: FloatArray) -> FloatArray:
    """NumPy-facing :func:`ctc_into` for one sample: returns U (6,)."""
    U = np.empty(6)
    f = np.ascontiguousarray
    _ctc(gains, float(mass), f(inertia, dtype=np.float64), f(gravity, dtype=np.float64),
         f(pose, dtype=np.float64), f(vel, dtype=np.float64), f(ref_pose, dtype=np.float64),
         f(ref_vel, dtype=np.float64), f(ref_acc, dtype=np.float64), U, np.empty(6))
    return U


@numba.njit(cache=True, **NO_REFCOUNTS)
def _ctc(gains: CtcGains, mass: float, inertia: FloatArray, gravity: FloatArray,
         pose: FloatArray, vel: FloatArray, ref_pose: FloatArray, ref_vel: FloatArray,
         ref_acc: FloatArray, U_out: FloatArray, a: FloatArray) -> None:
    ctc_into(gains, mass, inertia, gravity, pose, vel, ref_pose, ref_vel, ref_acc, U_out, a)


def setup(plan: Any) -> CtcGains:
    """The kernel's gains from the run plan's ``controller`` section."""
    kp, kd = plan.scenario.controller.gains()
    return CtcGains(np.array(kp, dtype=float), np.array(kd, dtype=float))


@numba.njit(cache=True, **NO_REFCOUNTS)
def kernel(user: Any, gains: CtcGains, belief: Plant, com: FloatArray, pose: FloatArray,
           vel: FloatArray, ref_pose: FloatArray, ref_vel: FloatArray, ref_acc: FloatArray,
           s_out: FloatArray, U_out: FloatArray, a: FloatArray, R: FloatArray) -> None:
    """The closed loop's kernel (the family's signature, :mod:`cdpr_cli.controllers`);
    computed torque has no sliding surface: ``s_out`` is zero."""
    for i in range(s_out.shape[0]):
        s_out[i] = 0.0
    ctc_into(gains, belief.mass, belief.inertia, belief.gravity, pose, vel, ref_pose, ref_vel,
             ref_acc, U_out, a)
    if exact_model_needed(belief.model, com):
        model_wrench_into(belief, com, pose, vel, a, U_out, R)
