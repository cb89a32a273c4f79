"""The plant of a motion pattern that frees no rotation (``3T``, ``2T``): a translating body.

These patterns hold the three angles at zero (:func:`cdpr_cli.model.motion.pattern`), so
the platform only translates: ``R = I``, ``omega = 0``, and the paper's model and the
Newton-Euler model are both

``m xdd_a = sum_i u_a,i tau_i + F_d,a + m g_a``   for each free translation ``a``,

``u_i`` (3,) the unit vector of cable ``i`` from its platform point ``D_i = x + D_i,s``
towards its base point (or its swivel pulley's leave point), ``F_d`` the disturbance
force (N), ``g`` gravity (m/s^2); the locked translations and the moment rows are carried
by the joint. :func:`kernel` integrates that by the same RK4 as
:func:`cdpr_cli.plant.restricted.kernel` with the same operations in the same order on
the free rows (so a run is bit-identical), but computes only the force rows of ``W``: no
rotation matrix, no trigonometry, no Coriolis term, and a state of scalars (no scratch
arrays, whose reads cost reference counts).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.model.geometry import _pulley_cable
from cdpr_cli.plant.base import Plant

FloatArray = NDArray[np.float64]


class PointWork(NamedTuple):
    """The pattern's free translations (1.0 free, 0.0 locked): floats, so that passing the
    tuple to the kernel costs no reference counts."""

    free_x: float
    free_y: float
    free_z: float


def make_work(free: tuple[int, ...]) -> PointWork:
    """The scratch of :func:`kernel` for the free coordinates ``free`` (indices 0..2)."""
    if any(i >= 3 for i in free):
        raise ValueError(f"the point-mass step frees no rotation; got coordinates {free}")
    return PointWork(*(1.0 if a in free else 0.0 for a in range(3)))


@numba.njit(cache=True, inline="always")
def cable_force(x0: float, x1: float, x2: float, base: FloatArray, platform: FloatArray,
                pulleys: FloatArray, tau: FloatArray, H: FloatArray
                ) -> tuple[float, float, float]:
    """Force ``sum_i u_i tau_i + H[:3]`` (N, world frame) on a platform at position
    ``(x0, x1, x2)`` (m) with its rotation the identity: the force rows of
    :func:`cdpr_cli.model.geometry.cable_wrench_into` times the tensions ``tau`` (N),
    summed over the cables in their order."""
    s0, s1, s2 = H[0], H[1], H[2]
    ideal = pulleys.shape[0] == 0
    for i in range(base.shape[0]):
        r0, r1, r2 = platform[i, 0], platform[i, 1], platform[i, 2]
        if not ideal and pulleys[i, 0] > 0.0:
            _, _, u0, u1, u2 = _pulley_cable(r0 + x0, r1 + x1, r2 + x2, pulleys[i])
        else:
            d0 = base[i, 0] - r0 - x0
            d1 = base[i, 1] - r1 - x1
            d2 = base[i, 2] - r2 - x2
            length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            if length > 0.0:
                u0, u1, u2 = d0 / length, d1 / length, d2 / length
            else:
                u0 = u1 = u2 = 0.0
        t = tau[i]
        s0 += u0 * t
        s1 += u1 * t
        s2 += u2 * t
    return s0, s1, s2


@numba.njit(cache=True)
def kernel(plant: Plant, cab: Any, X: FloatArray, V: FloatArray, tau: FloatArray,
           H: FloatArray, dt: float, substeps: int, wk: PointWork) -> None:
    """Advance the position ``X[:3]`` (m) and velocity ``V[:3]`` (m/s) by one control period
    ``dt`` (s) in ``substeps`` RK4 steps, tensions ``tau`` (N) and disturbance ``H`` held;
    the locked translations of ``wk`` and the angles ``X[3:]`` (zero) are held."""
    h = dt / substeps
    mass, gravity = plant.mass, plant.gravity
    base, platform, pulleys = plant.base, plant.platform, plant.pulleys
    g0, g1, g2 = gravity[0], gravity[1], gravity[2]
    m0, m1, m2 = wk.free_x, wk.free_y, wk.free_z
    x0, x1, x2 = X[0], X[1], X[2]
    v0, v1, v2 = V[0], V[1], V[2]
    for _ in range(substeps):
        # stage rates of the previous stage (velocity, acceleration) and the weighted sums
        # k0 + 2 k1 + 2 k2 + k3 of plant.base.rk4_pair_finish_into, summed in that order
        pv0 = pv1 = pv2 = pa0 = pa1 = pa2 = 0.0
        sx0 = sx1 = sx2 = sv0 = sv1 = sv2 = 0.0
        for stage in range(4):
            if stage == 0:
                xs0, xs1, xs2, vs0, vs1, vs2 = x0, x1, x2, v0, v1, v2
            else:
                c = 1.0 if stage == 3 else 0.5
                xs0 = x0 + c * h * pv0
                xs1 = x1 + c * h * pv1
                xs2 = x2 + c * h * pv2
                vs0 = v0 + c * h * pa0
                vs1 = v1 + c * h * pa1
                vs2 = v2 + c * h * pa2
            f0, f1, f2 = cable_force(xs0, xs1, xs2, base, platform, pulleys, tau, H)
            pa0 = (f0 / mass + g0) * m0
            pa1 = (f1 / mass + g1) * m1
            pa2 = (f2 / mass + g2) * m2
            pv0, pv1, pv2 = vs0, vs1, vs2
            if stage == 0:
                sx0, sx1, sx2, sv0, sv1, sv2 = vs0, vs1, vs2, pa0, pa1, pa2
            else:
                w = 1.0 if stage == 3 else 2.0
                sx0 += w * vs0
                sx1 += w * vs1
                sx2 += w * vs2
                sv0 += w * pa0
                sv1 += w * pa1
                sv2 += w * pa2
        x0 += h / 6.0 * sx0
        x1 += h / 6.0 * sx1
        x2 += h / 6.0 * sx2
        v0 += h / 6.0 * sv0
        v1 += h / 6.0 * sv1
        v2 += h / 6.0 * sv2
    X[0], X[1], X[2] = x0, x1, x2
    V[0], V[1], V[2] = v0, v1, v2
