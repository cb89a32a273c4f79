"""Plant integration: classical RK4 on ``(X, Xd)`` with the wrench matrix re-evaluated
at every stage; tensions and disturbance held over the step (zero-order hold)."""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.model.dynamics import acceleration_com_into, acceleration_into
from cdpr_cli.model.geometry import cable_wrench_into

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
    pulleys : (m, 7) or (0, 7) array
        Swivel pulley table of :mod:`cdpr_cli.model.geometry` ((0, 7): ideal cables).
    com : (3,) array
        Centre of mass in the platform frame, m; zeros: at the platform origin (eq. 7).
    model : int
        Dynamics model, a code of :mod:`cdpr_cli.plant.registry` (0: ``paper``).
    """

    mass: float
    inertia: FloatArray
    inertia_inv: FloatArray
    gravity: FloatArray
    base: FloatArray
    platform: FloatArray
    pulleys: FloatArray
    com: FloatArray
    model: int = 0


class Rk4Work(NamedTuple):
    """Scratch space of :func:`rk4_step` (model ``paper``).

    Each dynamics and cable model has its own work tuple with only the arrays its kernels
    use (:func:`cdpr_cli.plant.registry.make_work`): numba increfs every array of a tuple
    passed to a kernel, on every call.
    """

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


@numba.njit(cache=True, inline="always")
def rk4_stage_into(z: FloatArray, k: FloatArray, stage: int, h: float, n: int,
                   zs: FloatArray) -> None:
    """RK4's state at ``stage`` (0-3) of a step of ``h`` seconds from ``z`` (n,): ``z`` itself,
    then ``z + c h k[stage - 1]`` with ``c`` = 1/2, 1/2, 1; ``k`` (4, n) the stage rates."""
    if stage == 0:
        for a in range(n):
            zs[a] = z[a]
    else:
        c = 1.0 if stage == 3 else 0.5
        for a in range(n):
            zs[a] = z[a] + c * h * k[stage - 1, a]


@numba.njit(cache=True, inline="always")
def rk4_finish_into(z: FloatArray, k: FloatArray, h: float, n: int) -> None:
    """``z += h/6 (k0 + 2 k1 + 2 k2 + k3)``: the end of an RK4 step of ``h`` seconds."""
    for a in range(n):
        z[a] += h / 6.0 * (k[0, a] + 2.0 * k[1, a] + 2.0 * k[2, a] + k[3, a])


@numba.njit(cache=True, inline="always")
def rk4_pair_stage_into(X: FloatArray, V: FloatArray, kx: FloatArray, kv: FloatArray,
                        stage: int, h: float, xs: FloatArray, vs: FloatArray) -> None:
    """:func:`rk4_stage_into` for a state kept as pose ``X`` and rate ``V`` (6,) with their
    stage rates ``kx``, ``kv`` (4, 6): into ``xs``, ``vs``."""
    if stage == 0:
        for a in range(6):
            xs[a] = X[a]
            vs[a] = V[a]
    else:
        c = 1.0 if stage == 3 else 0.5
        for a in range(6):
            xs[a] = X[a] + c * h * kx[stage - 1, a]
            vs[a] = V[a] + c * h * kv[stage - 1, a]


@numba.njit(cache=True, inline="always")
def rk4_pair_finish_into(X: FloatArray, V: FloatArray, kx: FloatArray, kv: FloatArray,
                         h: float) -> None:
    """:func:`rk4_finish_into` for a state kept as pose ``X`` and rate ``V``."""
    for a in range(6):
        X[a] += h / 6.0 * (kx[0, a] + 2.0 * kx[1, a] + 2.0 * kx[2, a] + kx[3, a])
        V[a] += h / 6.0 * (kv[0, a] + 2.0 * kv[1, a] + 2.0 * kv[2, a] + kv[3, a])


@numba.njit(cache=True, inline="always")
def rk4_step(plant: Plant, X: FloatArray, V: FloatArray, tau: FloatArray, H: FloatArray,
             h: float, wk: Rk4Work) -> None:
    """Advance pose ``X`` (m, rad) and velocity ``V`` in place by ``h`` seconds."""
    # Tuple fields are read once and the four stages run in this body, not in a helper:
    # numba increfs every array of a tuple each time it is read or bound to an argument,
    # and per step those atomic operations cost more than the arithmetic.
    mass, inertia, inertia_inv, gravity = plant.mass, plant.inertia, plant.inertia_inv, \
        plant.gravity
    base, platform, pulleys, com = plant.base, plant.platform, plant.pulleys, plant.com
    W, R, f, kx, kv, xs, vs = wk.W, wk.R, wk.f, wk.kx, wk.kv, wk.xs, wk.vs
    at_origin = com[0] == 0.0 and com[1] == 0.0 and com[2] == 0.0
    for stage in range(4):
        rk4_pair_stage_into(X, V, kx, kv, stage, h, xs, vs)
        cable_wrench_into(xs, base, platform, pulleys, W, R)
        if at_origin:
            acceleration_into(mass, inertia, inertia_inv, gravity, W, tau, H, vs, f, kv[stage])
        else:  # R holds the rotation at xs (cable_wrench_into wrote it)
            acceleration_com_into(mass, inertia, inertia_inv, gravity, com, R, W, tau, H, vs,
                                  f, kv[stage])
        for a in range(6):
            kx[stage, a] = vs[a]
    rk4_pair_finish_into(X, V, kx, kv, h)
