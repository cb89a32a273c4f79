"""Compiled dispatch of the controllers on their registry code
(:mod:`cdpr_cli.controllers.registry`)."""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.controllers.smc import SmcGains, smc_into
from cdpr_cli.controllers.ctc import CtcGains, ctc_into
from cdpr_cli.controllers.gravity import gravity_only_into
from cdpr_cli.controllers.registry import CTC, SMC

FloatArray = NDArray[np.float64]


@numba.njit(cache=True)
def control_into(code: int, smc: SmcGains, ctc: CtcGains, mass: float, inertia: FloatArray,
                 gravity: FloatArray, pose: FloatArray, vel: FloatArray, ref_pose: FloatArray,
                 ref_vel: FloatArray, ref_acc: FloatArray, s_out: FloatArray,
                 U_out: FloatArray, a: FloatArray) -> None:
    """Wrench ``U`` (6,) of controller ``code`` for the measured ``pose``/``vel``.

    ``s_out`` receives SMC's sliding surface; the other controllers have none and
    write zeros. ``a`` (6,) receives the commanded pose acceleration (zero for
    ``none``), from which the loop recomputes U with the controller's believed model
    (:func:`cdpr_cli.plant.step.model_wrench_into`; no change for the paper's model
    with the centre of mass at the origin).
    """
    if code == SMC:
        smc_into(smc, mass, inertia, gravity, pose, vel, ref_pose, ref_vel, ref_acc, s_out,
                 U_out, a)
        return
    for i in range(6):
        s_out[i] = 0.0
    if code == CTC:
        ctc_into(ctc, mass, inertia, gravity, pose, vel, ref_pose, ref_vel, ref_acc, U_out, a)
    else:
        for i in range(6):
            a[i] = 0.0  # no commanded acceleration (the loop's model step reads it)
        gravity_only_into(mass, gravity, U_out)
