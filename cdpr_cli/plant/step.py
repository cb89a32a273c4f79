"""What the loop asks of the plant besides its step: the controller's model wrench and the
recording of ideal cables (the elastic ones record in :mod:`cdpr_cli.plant.elastic`)."""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.geometry import rotation_into
from cdpr_cli.plant.base import Plant
from cdpr_cli.plant.elastic import Cables, lengths_rates_into
from cdpr_cli.plant.registry import RIGID_BODY
from cdpr_cli.plant.rigid_body import rigid_wrench_into

FloatArray = NDArray[np.float64]


def plant_step(plant: Plant, cab: Cables, X: FloatArray, V: FloatArray, tau: FloatArray,
               H: FloatArray, dt: float, substeps: int, wk: Any) -> None:
    """Advance ``X``, ``V`` (pose, m and rad, and its derivative) by one control period
    ``dt`` (s) with the model ``plant.model``; tensions ``tau`` (N) and ``H`` held.

    A Python-level convenience over the registries' kernels (the closed loop receives the
    kernel itself). ``wk`` is the scratch space of
    :func:`cdpr_cli.plant.registry.make_work` for the two models; with elastic cables the
    desired tensions are ``wk.tau_d``.
    """
    from cdpr_cli.plant.registry import step_kernel

    step_kernel(plant.model, cab.model)(plant, cab, X, V, tau, H, dt, substeps, wk)


@numba.njit(cache=True, inline="always")
def exact_model_needed(model: int, com: FloatArray) -> bool:
    """Whether :func:`model_wrench_into` changes the paper model's wrench: the ``rigid_body``
    model, or a centre of mass ``com`` (3,) off the platform origin. The controllers test it
    first, so that the usual case does not pay for binding the belief's arrays."""
    return model == RIGID_BODY or com[0] != 0.0 or com[1] != 0.0 or com[2] != 0.0


@numba.njit(cache=True, inline="always")
def model_wrench_into(belief: Plant, com: FloatArray, pose: FloatArray, vel: FloatArray,
                      a: FloatArray, U: FloatArray, R: FloatArray) -> None:
    """Rewrite the SMC wrench ``U`` for the controller's model ``belief.model`` and its
    believed centre-of-mass offset ``com`` (3,) (platform frame, m).

    :func:`~cdpr_cli.controllers.smc.smc_into` computes ``U`` with the paper's model and leaves
    the commanded pose acceleration ``a`` (6,) in its scratch; for ``rigid_body`` the
    wrench producing ``a`` is recomputed with the Newton-Euler model. With a centre of
    mass at ``r = R com`` from the platform origin O (the point whose pose is tracked)
    the exact wrench about O is ``U_F = m (a_O + alpha x r + omega x (omega x r) - g)``,
    ``U_M = I alpha + omega x I omega + r x U_F`` (I about the centre of mass), with the
    model's own ``omega``/``alpha`` (paper: the Euler rates and ``a_rot``; rigid_body:
    ``E phid`` and ``E a_rot + E_dot phid``). ``R`` (3x3) is scratch.
    """
    rigid = belief.model == RIGID_BODY
    if rigid:
        rigid_wrench_into(belief.mass, belief.inertia, belief.gravity, pose, vel, a, U, R)
    if com[0] == 0.0 and com[1] == 0.0 and com[2] == 0.0:
        return
    rotation_into(pose[3:6], R)
    r0 = R[0, 0] * com[0] + R[0, 1] * com[1] + R[0, 2] * com[2]
    r1 = R[1, 0] * com[0] + R[1, 1] * com[1] + R[1, 2] * com[2]
    r2 = R[2, 0] * com[0] + R[2, 1] * com[1] + R[2, 2] * com[2]
    px, py, pz = vel[3], vel[4], vel[5]
    if rigid:
        cy, sy = np.cos(pose[4]), np.sin(pose[4])
        cz, sz = np.cos(pose[5]), np.sin(pose[5])
        o0 = cz * cy * px - sz * py
        o1 = sz * cy * px + cz * py
        o2 = -sy * px + pz
        al0 = cz * cy * a[3] - sz * a[4] + (-sz * cy * pz - cz * sy * py) * px - cz * pz * py
        al1 = sz * cy * a[3] + cz * a[4] + (cz * cy * pz - sz * sy * py) * px - sz * pz * py
        al2 = -sy * a[3] + a[5] - cy * py * px
    else:
        o0, o1, o2 = px, py, pz
        al0, al1, al2 = a[3], a[4], a[5]
    # omega x r, then omega x (omega x r) and alpha x r
    w0, w1, w2 = o1 * r2 - o2 * r1, o2 * r0 - o0 * r2, o0 * r1 - o1 * r0
    m = belief.mass
    U[0] += m * ((al1 * r2 - al2 * r1) + (o1 * w2 - o2 * w1))
    U[1] += m * ((al2 * r0 - al0 * r2) + (o2 * w0 - o0 * w2))
    U[2] += m * ((al0 * r1 - al1 * r0) + (o0 * w1 - o1 * w0))
    U[3] += r1 * U[2] - r2 * U[1]
    U[4] += r2 * U[0] - r0 * U[2]
    U[5] += r0 * U[1] - r1 * U[0]


@numba.njit(cache=True, **NO_REFCOUNTS)
def record_ideal(plant: Plant, cab: Cables, X: FloatArray, V: FloatArray,
                 applied: FloatArray, rec: Any, i: int, wk: Any) -> None:
    """Sample ``i`` of the chunk's cable series ``rec``
    (:class:`~cdpr_cli.sim.loop.CableSeries`) with ideal cables: cable lengths and rates and
    the angular velocity of the true state ``(X, V)``."""
    lengths_rates_into(X, V, plant.base, plant.platform, rec.cable_length, rec.cable_velocity,
                       rec.angular_velocity, i)
