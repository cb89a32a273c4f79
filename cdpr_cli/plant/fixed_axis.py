"""The plant of the motion patterns whose orientation is fixed or turns about one fixed axis:
``3T`` and ``2T`` (:func:`point_kernel`), ``1R2T`` (:func:`planar_kernel`).

These patterns hold their locked angles at zero (:func:`cdpr_cli.model.motion.pattern`).
With no free rotation the platform only translates: ``R = I``, ``omega = 0``, and

``m xdd_a = sum_i u_a,i tau_i + F_d,a + m g_a``   for each free translation ``a``,

``u_i`` (3,) the unit vector of cable ``i`` from its platform point ``D_i = x + R D_i,s``
towards its base point (or its swivel pulley's leave point), ``F_d`` the disturbance force
(N), ``g`` gravity (m/s^2). With one free angle ``phi`` about the axis ``e`` (``1R2T``)
``R`` is the rotation about ``e`` alone, ``omega = phi_dot e``, the gyroscopic moment
``omega x (T omega)`` has no component along ``e``, and the rotation adds

``T_ee phi_dd = sum_i (R D_i,s x u_i)_e tau_i + M_d,e``.

Both are the restricted paper model of :mod:`cdpr_cli.plant.restricted` on these
patterns, which is also their exact rigid-body (Newton-Euler) dynamics, so every
dynamics model binds these steps there; the locked coordinates' rows are carried by the
joint. The kernels integrate by the same RK4 as :func:`cdpr_cli.plant.restricted.kernel`
with the same operations in the same order on the free rows (a run is bit-identical),
but compute only the rows they need: the force rows of ``W`` and the moment about ``e``;
one sine and cosine per stage (none without a free rotation) instead of three; no
Coriolis term; and a state of scalars (no scratch arrays, whose reads cost reference
counts in numba).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.geometry import _pulley_cable
from cdpr_cli.model.rotation import rzyx_entries
from cdpr_cli.plant.base import Plant

FloatArray = NDArray[np.float64]

_entries = numba.njit(cache=True, inline="always")(rzyx_entries)


class PointWork(NamedTuple):
    """The free translations of :func:`point_kernel` (1.0 free, 0.0 locked): floats, so
    that passing the tuple to the kernel costs no reference counts."""

    free_x: float
    free_y: float
    free_z: float


class PlanarWork(NamedTuple):
    """The free coordinates of :func:`planar_kernel`: the free translations (1.0 free, 0.0
    locked), the free angle's pose index ``axis`` (3, 4 or 5 for ``phi_x``, ``phi_y``,
    ``phi_z``) and ``inertia_inv``, the inverse of the inertia about that axis
    (1/(kg m^2))."""

    free_x: float
    free_y: float
    free_z: float
    axis: int
    inertia_inv: float


def make_point_work(free: tuple[int, ...]) -> PointWork:
    """The scratch of :func:`point_kernel` for the free coordinates ``free`` (indices 0..2).

    Raises
    ------
    ValueError
        ``free`` holds a rotation.
    """
    if any(i >= 3 for i in free):
        raise ValueError(f"the point-mass step frees no rotation; got coordinates {free}")
    mx, my, mz = (1.0 if a in free else 0.0 for a in range(3))
    return PointWork(mx, my, mz)


def make_planar_work(free: tuple[int, ...], rot_inv: FloatArray) -> PlanarWork:
    """The scratch of :func:`planar_kernel` for the free coordinates ``free`` (one angle,
    index 3..5) and the inverse inertia block ``rot_inv`` (3x3, 1/(kg m^2), zero outside
    the free angle's entry) of :func:`cdpr_cli.plant.restricted.tables`.

    Raises
    ------
    ValueError
        ``free`` does not hold exactly one rotation.
    """
    rotations = [i for i in free if i >= 3]
    if len(rotations) != 1:
        raise ValueError(f"the planar step frees one rotation; got coordinates {free}")
    axis = rotations[0]
    mx, my, mz = (1.0 if a in free else 0.0 for a in range(3))
    return PlanarWork(mx, my, mz, axis, float(rot_inv[axis - 3, axis - 3]))


@numba.njit(cache=True, inline="always")
def _stage_force(x0: float, x1: float, x2: float, phi: float, axis: int, base: FloatArray,
                 platform: FloatArray, pulleys: FloatArray, tau: FloatArray, H: FloatArray
                 ) -> tuple[float, float, float, float]:
    """Force ``sum_i u_i tau_i + H[:3]`` (N, world frame) on the platform at position
    ``(x0, x1, x2)`` (m) and, for ``axis`` 3..5, the moment about that axis
    ``sum_i (r_i x u_i)_e tau_i + H[axis]`` (N m) with the angle ``phi`` (rad) about it
    (the other angles zero); ``axis < 0``: no rotation (``R = I``), moment 0. The
    arithmetic of :func:`cdpr_cli.model.geometry.cable_wrench_into` (``R`` of
    :func:`~cdpr_cli.model.geometry.rotation_into` with cosine 1 and sine 0 for the
    locked angles) times the tensions ``tau`` (N), summed over the cables in order."""
    s0, s1, s2 = H[0], H[1], H[2]
    turning = axis >= 0
    ideal = pulleys.shape[0] == 0
    if turning:
        c, s = np.cos(phi), np.sin(phi)
        if axis == 3:
            rows = _entries(c, s, 1.0, 0.0, 1.0, 0.0)
        elif axis == 4:
            rows = _entries(1.0, 0.0, c, s, 1.0, 0.0)
        else:
            rows = _entries(1.0, 0.0, 1.0, 0.0, c, s)
        sm = H[axis]
    else:
        rows = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
        sm = 0.0
    (R00, R01, R02), (R10, R11, R12), (R20, R21, R22) = rows
    for i in range(base.shape[0]):
        p0, p1, p2 = platform[i, 0], platform[i, 1], platform[i, 2]
        if turning:
            r0 = R00 * p0 + R01 * p1 + R02 * p2
            r1 = R10 * p0 + R11 * p1 + R12 * p2
            r2 = R20 * p0 + R21 * p1 + R22 * p2
        else:
            r0, r1, r2 = p0, p1, p2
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
        if turning:
            if axis == 3:
                rho = r1 * u2 - r2 * u1
            elif axis == 4:
                rho = r2 * u0 - r0 * u2
            else:
                rho = r0 * u1 - r1 * u0
            sm += rho * t
    return s0, s1, s2, sm


@numba.njit(cache=True, inline="always")
def _advance(plant: Plant, X: FloatArray, V: FloatArray, tau: FloatArray, H: FloatArray,
             dt: float, substeps: int, m0: float, m1: float, m2: float, axis: int,
             inertia_inv: float) -> None:
    """``substeps`` RK4 steps over ``dt`` (s) of the free translations (masks ``m0..m2``)
    and, for ``axis`` 3..5, of that angle (inverse inertia ``inertia_inv`` about it)."""
    h = dt / substeps
    mass, gravity = plant.mass, plant.gravity
    base, platform, pulleys = plant.base, plant.platform, plant.pulleys
    g0, g1, g2 = gravity[0], gravity[1], gravity[2]
    turning = axis >= 0
    x0, x1, x2 = X[0], X[1], X[2]
    v0, v1, v2 = V[0], V[1], V[2]
    x3 = X[axis] if turning else 0.0
    v3 = V[axis] if turning else 0.0
    for _ in range(substeps):
        # the rates of the previous stage (velocity pv, acceleration pa) and the weighted
        # sums k0 + 2 k1 + 2 k2 + k3 of plant.base.rk4_pair_finish_into, in that order
        pv0 = pv1 = pv2 = pv3 = pa0 = pa1 = pa2 = pa3 = 0.0
        sx0 = sx1 = sx2 = sx3 = sv0 = sv1 = sv2 = sv3 = 0.0
        for stage in range(4):
            if stage == 0:
                xs0, xs1, xs2, xs3 = x0, x1, x2, x3
                vs0, vs1, vs2, vs3 = v0, v1, v2, v3
            else:
                c = 1.0 if stage == 3 else 0.5
                xs0 = x0 + c * h * pv0
                xs1 = x1 + c * h * pv1
                xs2 = x2 + c * h * pv2
                xs3 = x3 + c * h * pv3
                vs0 = v0 + c * h * pa0
                vs1 = v1 + c * h * pa1
                vs2 = v2 + c * h * pa2
                vs3 = v3 + c * h * pa3
            f0, f1, f2, f3 = _stage_force(xs0, xs1, xs2, xs3, axis, base, platform, pulleys,
                                          tau, H)
            pa0 = (f0 / mass + g0) * m0
            pa1 = (f1 / mass + g1) * m1
            pa2 = (f2 / mass + g2) * m2
            pa3 = inertia_inv * f3
            pv0, pv1, pv2, pv3 = vs0, vs1, vs2, vs3
            if stage == 0:
                sx0, sx1, sx2, sx3 = vs0, vs1, vs2, vs3
                sv0, sv1, sv2, sv3 = pa0, pa1, pa2, pa3
            else:
                w = 1.0 if stage == 3 else 2.0
                sx0 += w * vs0
                sx1 += w * vs1
                sx2 += w * vs2
                sx3 += w * vs3
                sv0 += w * pa0
                sv1 += w * pa1
                sv2 += w * pa2
                sv3 += w * pa3
        x0 += h / 6.0 * sx0
        x1 += h / 6.0 * sx1
        x2 += h / 6.0 * sx2
        x3 += h / 6.0 * sx3
        v0 += h / 6.0 * sv0
        v1 += h / 6.0 * sv1
        v2 += h / 6.0 * sv2
        v3 += h / 6.0 * sv3
    X[0], X[1], X[2] = x0, x1, x2
    V[0], V[1], V[2] = v0, v1, v2
    if turning:
        X[axis] = x3
        V[axis] = v3


@numba.njit(cache=True, **NO_REFCOUNTS)
def point_kernel(plant: Plant, cab: Any, X: FloatArray, V: FloatArray, tau: FloatArray,
                 H: FloatArray, dt: float, substeps: int, wk: PointWork) -> None:
    """Advance the position ``X[:3]`` (m) and velocity ``V[:3]`` (m/s) by one control period
    ``dt`` (s) in ``substeps`` RK4 steps, tensions ``tau`` (N) and disturbance ``H`` (N,
    N m) held; the locked translations of ``wk`` and the angles ``X[3:]`` (zero) are
    held. The plant step of ``3T`` and ``2T``."""
    _advance(plant, X, V, tau, H, dt, substeps, wk.free_x, wk.free_y, wk.free_z, -1, 0.0)


@numba.njit(cache=True, **NO_REFCOUNTS)
def planar_kernel(plant: Plant, cab: Any, X: FloatArray, V: FloatArray, tau: FloatArray,
                  H: FloatArray, dt: float, substeps: int, wk: PlanarWork) -> None:
    """:func:`point_kernel` with the angle ``X[wk.axis]`` (rad) free too (rate in rad/s):
    the plant step of ``1R2T``."""
    _advance(plant, X, V, tau, H, dt, substeps, wk.free_x, wk.free_y, wk.free_z, wk.axis,
             wk.inertia_inv)
