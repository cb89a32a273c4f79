"""Plant integration: classical RK4 on ``(X, Xd)`` with the wrench matrix re-evaluated
at every stage; tensions and disturbance held over the step (zero-order hold)."""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.model.dynamics import acceleration_into
from cdpr_cli.model.geometry import wrench_matrix_into

FloatArray = NDArray[np.float64]


class Plant(NamedTuple):
    """The simulated robot (model ``paper``).

    Attributes
    ----------
    mass : float
        kg.
    inertia, inertia_inv : (3, 3) arrays
        kg m^2 and its inverse.
    gravity : (3,) array
        m/s^2.
    base : (m, 3) array
        Base points, world frame, m.
    platform : (m, 3) array
        Platform points, platform frame, m.
    """

    mass: float
    inertia: FloatArray
    inertia_inv: FloatArray
    gravity: FloatArray
    base: FloatArray
    platform: FloatArray


class Rk4Work(NamedTuple):
    """Scratch space of :func:`rk4_step`."""

    W: FloatArray  # (6, m)
    R: FloatArray  # (3, 3)
    f: FloatArray  # (6,)
    kx: FloatArray  # (4, 6) stage velocities
    kv: FloatArray  # (4, 6) stage accelerations
    xs: FloatArray  # (6,) stage pose
    vs: FloatArray  # (6,) stage velocity


def make_rk4_work(m: int) -> Rk4Work:
    """Scratch space for a robot with ``m`` cables."""
    return Rk4Work(np.zeros((6, m)), np.zeros((3, 3)), np.zeros(6), np.zeros((4, 6)),
                   np.zeros((4, 6)), np.zeros(6), np.zeros(6))


@numba.njit(cache=True)
def _stage(plant: Plant, x: FloatArray, v: FloatArray, tau: FloatArray, H: FloatArray,
           wk: Rk4Work, i: int) -> None:
    wrench_matrix_into(x, plant.base, plant.platform, wk.W, wk.R)
    acceleration_into(plant.mass, plant.inertia, plant.inertia_inv, plant.gravity, wk.W, tau, H,
                      v, wk.f, wk.kv[i])
    for a in range(6):
        wk.kx[i, a] = v[a]


@numba.njit(cache=True)
def rk4_step(plant: Plant, X: FloatArray, V: FloatArray, tau: FloatArray, H: FloatArray,
             h: float, wk: Rk4Work) -> None:
    """Advance pose ``X`` (m, rad) and velocity ``V`` in place by ``h`` seconds."""
    _stage(plant, X, V, tau, H, wk, 0)
    for stage, c in ((1, 0.5), (2, 0.5), (3, 1.0)):
        for a in range(6):
            wk.xs[a] = X[a] + c * h * wk.kx[stage - 1, a]
            wk.vs[a] = V[a] + c * h * wk.kv[stage - 1, a]
        _stage(plant, wk.xs, wk.vs, tau, H, wk, stage)
    for a in range(6):
        X[a] += h / 6.0 * (wk.kx[0, a] + 2.0 * wk.kx[1, a] + 2.0 * wk.kx[2, a] + wk.kx[3, a])
        V[a] += h / 6.0 * (wk.kv[0, a] + 2.0 * wk.kv[1, a] + 2.0 * wk.kv[2, a] + wk.kv[3, a])
