"""The elastic catenary (Irvine 1981, *Cable Structures*, ch. 2), one cable in its vertical plane.

Conventions
-----------
A cable of unstrained length ``L0`` (m), axial stiffness ``EA`` (N) and weight ``w``
(N per m of unstrained cable: ``mass_per_length * |g|``) hangs between its *platform
point* ``D`` and its *anchor* ``C`` (the base point), both world frame, m. Its plane is
vertical ("up" is ``-g / |g|``) and holds both points; in it ``x`` is the horizontal
distance from ``D`` towards ``C`` and ``z`` the height above ``D``, so the anchor is at
``(span, h)``: ``span >= 0`` the horizontal span, ``h`` the height of ``C`` above ``D``.

``s`` in ``[0, L0]`` is the unstrained arc length from ``D``. The cable pulls the
platform with the force ``H e_h + V e_z`` (``e_h`` the horizontal unit vector from ``D``
towards ``C``): ``H > 0`` the horizontal component (the same all along the cable),
``V`` the vertical one at the platform end, ``T0 = sqrt(H^2 + V^2)`` the platform-end
tension. The segment ``[0, s]`` is in equilibrium under that force, its weight ``w s``
and the tension at ``s``, so the tension there is ``T(s) = sqrt(H^2 + (V + w s)^2)``
along ``(H, V + w s)``, and with Hooke's law ``ds_strained = (1 + T / EA) ds``::

    x(s) = H s / EA + (H / w) [asinh((V + w s) / H) - asinh(V / H)]
    z(s) = (V s + w s^2 / 2) / EA + (T(s) - T0) / w

(Irvine's eqs. 2.7-2.8 with the origin at the lower support). The anchor tension is
``TA = T(L0)``, the force on the anchor ``-(H e_h + (V + w L0) e_z)``.

Both are evaluated in a form without ``1 / w``, so that ``w -> 0`` gives the straight
elastic cable ``T0 = EA (|C - D| / L0 - 1)`` to rounding: ``asinh(a) - asinh(b) =
asinh((a - b)(a + b) / (a sqrt(1 + b^2) + b sqrt(1 + a^2)))`` and ``T(s) - T0 = w s (2 V +
w s) / (T(s) + T0)``.

Problems solved (Newton's method on the two span equations, analytical Jacobian):

- :func:`end_force`: end points and ``L0`` -> ``(H, V)`` (the cable model of the
  dynamics and of the forward problem);
- :func:`statics_given_force`: the platform point, the anchor and ``(H, V)`` -> ``L0``,
  the shape (:func:`profile`), the anchor tension, the direction;
- :func:`tension_state`: end points and the platform-end tension ``T0`` -> ``(H, V,
  L0)`` (the inverse kinematics of a cable under a given tension, used by the workspace
  and the static inverse kinematics);
- :func:`static_fixed_point`: a pose, its static wrench and an allocator -> tensions and
  force directions consistent with each other (the directions depend on the tensions);
- :func:`catenary_fk_into`: unstrained lengths and platform-end tensions -> the pose (the
  forward kinematics of the encoders on sagging cables).

Sag: the largest vertical distance between the cable and its chord, at the point where
the cable's slope ``(V + w s) / H`` equals the chord's ``h / span`` (closed form).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.geometry import rotation_and_axes_into
from cdpr_cli.model.kinematics import FkWork, lm_solve_into

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

NEWTON_TOL = 1e-13
"""Newton stops when the span residual is below this times ``L0 + span + |h|`` (m/m)."""
MAX_NEWTON = 60
"""Newton iterations before a solve is reported as not converged."""

OK, NOT_CONVERGED, SLACK = 0, 1, 2
"""Status codes of the solves: converged; Newton did not converge; a weightless cable
longer than its chord (no tension, no direction)."""


@numba.njit(cache=True, inline="always")
def _asinhc(x: float) -> float:
    """``asinh(x) / x`` (1 at 0)."""
    if abs(x) < 1e-8:
        return 1.0 - x * x / 6.0
    return np.arcsinh(x) / x


@numba.njit(cache=True, inline="always")
def span_and_jacobian(H: float, V: float, L0: float, w: float, EA: float,
                      out: FloatArray) -> None:
    """End point ``(x, z)`` (m) of the cable at ``s = L0`` and its derivatives.

    Writes ``out = [x, z, dx/dH, dx/dV, dz/dH, dz/dV, dx/dL0, dz/dL0, TA]`` (m, m/N, 1,
    N); ``H > 0``, ``w >= 0``.
    """
    s = L0
    ws = w * s
    T0 = np.sqrt(H * H + V * V)
    V1 = V + ws
    TA = np.sqrt(H * H + V1 * V1)
    a = V1 / H
    b = V / H
    if a * b > 0.0:
        D = a * np.sqrt(1.0 + b * b) + b * np.sqrt(1.0 + a * a)
        delta = (ws / H) * (a + b) / D
        xc = s * (a + b) / D * _asinhc(delta)
    else:  # opposite signs (or one zero): the difference adds magnitudes, no cancellation
        if w > 0.0:
            xc = H / w * (np.arcsinh(a) - np.arcsinh(b))
        else:
            xc = s * H / T0
    zc = s * (2.0 * V + ws) / (TA + T0)
    # gd = ((V + w s) / TA - V / T0) / w, the same without 1 / w when V, V + ws agree
    if V * V1 > 0.0:
        gd = H * H * s * (2.0 * V + ws) / (TA * T0 * (V1 * T0 + V * TA))
    elif w * s > 0.0:
        gd = (V1 / TA - V / T0) / w
    else:
        gd = H * H * s / (T0 * T0 * T0)
    xv = -H * s * (2.0 * V + ws) / ((TA + T0) * TA * T0)
    out[0] = H * s / EA + xc
    out[1] = (V * s + 0.5 * ws * s) / EA + zc
    out[2] = s / EA + xc / H - gd
    out[3] = xv
    out[4] = xv
    out[5] = s / EA + gd
    out[6] = H / EA + H / TA
    out[7] = V1 / EA + V1 / TA
    out[8] = TA


@numba.njit(cache=True, inline="always")
def point_at(H: float, V: float, s: float, w: float, EA: float) -> tuple[float, float]:
    """``(x(s), z(s))`` (m) of the cable from its platform end, any ``0 <= s <= L0``."""
    out = np.empty(9)
    span_and_jacobian(H, V, s, w, EA, out)
    return out[0], out[1]


@numba.njit(cache=True, inline="always")
def _initial_guess(span: float, h: float, L0: float, w: float, EA: float) -> tuple[float, float]:
    """Starting ``(H, V)`` (N): the straight elastic cable's tension where the cable is
    shorter than its chord, else the catenary estimate ``H = w span / (2 lambda)``,
    ``lambda = sqrt(3 ((L0^2 - h^2) / span^2 - 1))`` (0.2 for taut cables); ``V`` from the
    mean slope, ``(V + w L0 / 2) / H = h / span``."""
    c = np.sqrt(span * span + h * h)
    t = EA * (c / L0 - 1.0) if L0 < c else 0.0
    ratio = (L0 * L0 - h * h) / (span * span) - 1.0
    lam = np.sqrt(3.0 * ratio) if ratio > 0.0 else 0.2
    H = max(t * span / c, w * span / (2.0 * lam), 1e-9 * (EA + 1.0))
    V = H * h / span - 0.5 * w * L0
    return H, V


@numba.njit(cache=True, **NO_REFCOUNTS)
def end_force(span: float, h: float, L0: float, w: float, EA: float, H0: float, V0: float,
              work: FloatArray) -> tuple[float, float, int, int]:
    """``(H, V)`` (N) of the cable with horizontal span ``span`` (m), height ``h`` (m) and
    unstrained length ``L0`` (m); Newton from ``(H0, V0)`` when ``H0 > 0``, else from
    :func:`_initial_guess`. Returns ``(H, V, status, iterations)``; ``work`` (9,) scratch.

    A weightless cable (``w = 0``) no shorter than its chord is slack: ``(0, 0, SLACK)``.
    """
    c = np.sqrt(span * span + h * h)
    if w == 0.0 and L0 >= c:
        return 0.0, 0.0, SLACK, 0
    if span <= 1e-12 * c:  # vertical cable: no horizontal force
        V = (h - L0) * EA / L0 - 0.5 * w * L0
        return 0.0, max(V, 0.0), OK, 0
    if H0 > 0.0:
        H, V = H0, V0
    else:
        H, V = _initial_guess(span, h, L0, w, EA)
    scale = NEWTON_TOL * (L0 + span + abs(h))
    for it in range(MAX_NEWTON):
        span_and_jacobian(H, V, L0, w, EA, work)
        r0 = work[0] - span
        r1 = work[1] - h
        if abs(r0) <= scale and abs(r1) <= scale:
            return H, V, OK, it
        det = work[2] * work[5] - work[3] * work[4]
        dH = -(work[5] * r0 - work[3] * r1) / det
        dV = -(-work[4] * r0 + work[2] * r1) / det
        if H + dH <= 0.0:  # keep H positive: at most a tenfold drop per step
            f = 0.9 * H / -dH
            dH *= f
            dV *= f
        H += dH
        V += dV
    return H, V, NOT_CONVERGED, MAX_NEWTON


@numba.njit(cache=True, **NO_REFCOUNTS)
def tension_state(span: float, h: float, T: float, w: float, EA: float, H0: float, V0: float,
                  L00: float, work: FloatArray) -> tuple[float, float, float, int]:
    """``(H, V, L0, status)``: the cable spanning ``(span, h)`` (m) whose platform-end tension
    ``sqrt(H^2 + V^2)`` is ``T`` (N). Newton on ``x = span``, ``z = h``, ``H^2 + V^2 = T^2``
    from ``(H0, V0, L00)`` when ``L00 > 0``, else from the straight elastic cable.

    No catenary through the two points has a platform-end tension below some minimum
    (the cable's own weight must be held); below it the status is ``NOT_CONVERGED``.
    """
    c = np.sqrt(span * span + h * h)
    if span <= 1e-12 * c:  # vertical: z(L0) = h with V = T
        # (V L0 + w L0^2 / 2) / EA + L0 = h, a quadratic in L0
        qa = 0.5 * w / EA
        qb = 1.0 + T / EA
        L0 = h / qb if qa == 0.0 else (-qb + np.sqrt(qb * qb + 4.0 * qa * h)) / (2.0 * qa)
        return 0.0, T, L0, OK
    if L00 > 0.0:
        H, V, L0 = H0, V0, L00
    else:
        L0 = c / (1.0 + T / EA)
        H = T * span / c
        V = T * h / c - 0.5 * w * L0
        n = np.sqrt(H * H + V * V)
        H *= T / n
        V *= T / n
    scale = NEWTON_TOL * (L0 + span + abs(h))
    for _ in range(MAX_NEWTON):
        span_and_jacobian(H, V, L0, w, EA, work)
        r0 = work[0] - span
        r1 = work[1] - h
        n = np.sqrt(H * H + V * V)
        r2 = n - T
        if abs(r0) <= scale and abs(r1) <= scale and abs(r2) <= 1e-13 * T:
            return H, V, L0, OK
        # J = [[xH, xV, xL], [zH, zV, zL], [H/n, V/n, 0]]; Cramer's rule
        a00, a01, a02 = work[2], work[3], work[6]
        a10, a11, a12 = work[4], work[5], work[7]
        a20, a21 = H / n, V / n
        det = (a00 * (a11 * 0.0 - a12 * a21) - a01 * (a10 * 0.0 - a12 * a20)
               + a02 * (a10 * a21 - a11 * a20))
        if det == 0.0:
            return H, V, L0, NOT_CONVERGED
        b0, b1, b2 = -r0, -r1, -r2
        dH = (b0 * (a11 * 0.0 - a12 * a21) - a01 * (b1 * 0.0 - a12 * b2)
              + a02 * (b1 * a21 - a11 * b2)) / det
        dV = (a00 * (b1 * 0.0 - a12 * b2) - b0 * (a10 * 0.0 - a12 * a20)
              + a02 * (a10 * b2 - b1 * a20)) / det
        dL = (a00 * (a11 * b2 - b1 * a21) - a01 * (a10 * b2 - b1 * a20)
              + b0 * (a10 * a21 - a11 * a20)) / det
        f = 1.0
        if H + dH <= 0.0:
            f = min(f, 0.9 * H / -dH)
        if L0 + dL <= 0.0:
            f = min(f, 0.9 * L0 / -dL)
        H += f * dH
        V += f * dV
        L0 += f * dL
    return H, V, L0, NOT_CONVERGED


@numba.njit(cache=True, inline="always")
def plane_of(anchor0: float, anchor1: float, anchor2: float, p0: float, p1: float, p2: float,
             up: FloatArray) -> tuple[float, float, float, float, float]:
    """The cable's vertical plane: ``(span, h, e0, e1, e2)``, the horizontal span and height
    (m) of the anchor from the platform point and the horizontal unit vector ``e_h``
    (world) towards the anchor (any horizontal unit vector when ``span = 0``). ``up`` (3,)
    is the unit vertical."""
    d0, d1, d2 = anchor0 - p0, anchor1 - p1, anchor2 - p2
    h = d0 * up[0] + d1 * up[1] + d2 * up[2]
    q0, q1, q2 = d0 - h * up[0], d1 - h * up[1], d2 - h * up[2]
    span = np.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
    if span > 0.0:
        return span, h, q0 / span, q1 / span, q2 / span
    # any horizontal direction: up x (1, 0, 0) or up x (0, 1, 0)
    e0, e1, e2 = 0.0, up[2], -up[1]
    n = np.sqrt(e1 * e1 + e2 * e2)
    if n < 1e-6:
        e0, e1, e2 = -up[2], 0.0, up[0]
        n = np.sqrt(e0 * e0 + e2 * e2)
    return 0.0, h, e0 / n, e1 / n, e2 / n


@numba.njit(cache=True, inline="always")
def sag_of(H: float, V: float, L0: float, w: float, EA: float, span: float, h: float) -> float:
    """Largest vertical distance (m) of the cable below its chord: at the point where the
    slope ``dz/dx = (V + w s) / H`` equals the chord's ``h / span``."""
    if w == 0.0 or span <= 0.0 or H <= 0.0:
        return 0.0
    s = (H * h / span - V) / w
    s = min(max(s, 0.0), L0)
    x, z = point_at(H, V, s, w, EA)
    return h * x / span - z


@numba.njit(cache=True)
def _tension_states(anchors: FloatArray, points: FloatArray, T: FloatArray, w: FloatArray,
                    EA: FloatArray, up: FloatArray, warm: FloatArray, out: FloatArray,
                    status: IntArray) -> None:
    """Every row of :func:`tension_state` for cables ``(n,)``, Newton from ``warm`` (n, 3)
    ``H, V, L0`` where its ``L0 > 0``; ``out`` (n, 10) gets ``H, V, L0, TA, sag, span, h,
    direction (3)`` and ``status`` (n,) the solve's."""
    work = np.empty(9)
    for k in range(T.shape[0]):
        span, h, e0, e1, e2 = plane_of(anchors[k, 0], anchors[k, 1], anchors[k, 2],
                                    points[k, 0], points[k, 1], points[k, 2], up)
        H, V, L0, st = tension_state(span, h, T[k], w[k], EA[k], warm[k, 0], warm[k, 1],
                                     warm[k, 2], work)
        if st != OK and warm[k, 2] > 0.0:
            H, V, L0, st = tension_state(span, h, T[k], w[k], EA[k], 0.0, 0.0, 0.0, work)
        status[k] = st
        V1 = V + w[k] * L0
        out[k, 0] = H
        out[k, 1] = V
        out[k, 2] = L0
        out[k, 3] = np.sqrt(H * H + V1 * V1)
        out[k, 4] = sag_of(H, V, L0, w[k], EA[k], span, h)
        out[k, 5] = span
        out[k, 6] = h
        n = np.sqrt(H * H + V * V)
        if n > 0.0:
            for a, e in enumerate((e0, e1, e2)):
                out[k, 7 + a] = (H * e + V * up[a]) / n
        else:
            for a in range(3):
                out[k, 7 + a] = 0.0


@numba.njit(cache=True)
def _end_forces(anchors: FloatArray, points: FloatArray, L0: FloatArray, w: FloatArray,
                EA: FloatArray, up: FloatArray, out: FloatArray, status: IntArray) -> None:
    """Every row of :func:`end_force`; ``out`` (n, 10) as in :func:`_tension_states`,
    column 2 the given ``L0``."""
    work = np.empty(9)
    for k in range(L0.shape[0]):
        span, h, e0, e1, e2 = plane_of(anchors[k, 0], anchors[k, 1], anchors[k, 2],
                                    points[k, 0], points[k, 1], points[k, 2], up)
        H, V, st, _ = end_force(span, h, L0[k], w[k], EA[k], 0.0, 0.0, work)
        status[k] = st
        V1 = V + w[k] * L0[k]
        out[k, 0] = H
        out[k, 1] = V
        out[k, 2] = L0[k]
        out[k, 3] = np.sqrt(H * H + V1 * V1) if st != SLACK else 0.0
        out[k, 4] = sag_of(H, V, L0[k], w[k], EA[k], span, h)
        out[k, 5] = span
        out[k, 6] = h
        n = np.sqrt(H * H + V * V)
        for a, e in enumerate((e0, e1, e2)):
            out[k, 7 + a] = (H * e + V * up[a]) / n if n > 0.0 else 0.0


@dataclass(frozen=True)
class CableStatics:
    """Static state of n cables (arrays of shape (n,), SI; see the module docstring).

    Attributes
    ----------
    H, V : arrays
        Horizontal and vertical components of the force on the platform, N.
    rest_length : array
        Unstrained length L0, m.
    tension : array
        Platform-end tension ``sqrt(H^2 + V^2)``, N.
    anchor_tension : array
        Tension at the anchor, N.
    sag : array
        Largest vertical distance below the chord, m.
    span, height : arrays
        Horizontal span ``span`` and height ``h`` of the anchor above the platform point, m.
    direction : (n, 3) array
        Unit vector of the force on the platform, world frame (zero for a slack cable).
    status : (n,) int array
        ``OK``, ``NOT_CONVERGED`` or ``SLACK``.
    """

    H: FloatArray
    V: FloatArray
    rest_length: FloatArray
    tension: FloatArray
    anchor_tension: FloatArray
    sag: FloatArray
    span: FloatArray
    height: FloatArray
    direction: FloatArray
    status: IntArray


def _up(gravity: ArrayLike) -> FloatArray:
    g = np.asarray(gravity, dtype=np.float64).reshape(3)
    n = float(np.linalg.norm(g))
    if n == 0.0:
        raise ValueError("the catenary needs gravity: its plane and weight follow it")
    return np.ascontiguousarray(-g / n)


def _statics(out: FloatArray, status: IntArray) -> CableStatics:
    return CableStatics(out[:, 0].copy(), out[:, 1].copy(), out[:, 2].copy(),
                        np.hypot(out[:, 0], out[:, 1]), out[:, 3].copy(), out[:, 4].copy(),
                        out[:, 5].copy(), out[:, 6].copy(), out[:, 7:10].copy(), status)


def _rows(anchors: ArrayLike, points: ArrayLike, values: ArrayLike, mass_per_length: ArrayLike,
          EA: ArrayLike) -> tuple[FloatArray, ...]:
    A = np.ascontiguousarray(np.asarray(anchors, dtype=np.float64).reshape(-1, 3))
    P = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
    n = A.shape[0]
    if P.shape[0] != n:
        raise ValueError(f"{n} anchors but {P.shape[0]} platform points")

    def row(v: ArrayLike) -> FloatArray:
        return np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=np.float64), (n,)))

    return A, P, row(values), row(mass_per_length), row(EA)


def statics_given_tension(anchors: ArrayLike, points: ArrayLike, tension: ArrayLike,
                          mass_per_length: ArrayLike, EA: ArrayLike,
                          gravity: ArrayLike = (0.0, 0.0, -9.81),
                          start: CableStatics | None = None) -> CableStatics:
    """Cables from ``points`` to ``anchors`` ((n, 3), world, m) pulling the platform with
    the platform-end ``tension`` (N): shape parameters, unstrained length, anchor tension,
    force direction and sag.

    Parameters
    ----------
    anchors, points : (n, 3) arrays
        Anchors ``C_i`` and platform points ``D_i`` (world frame), m.
    tension : scalar or (n,) array
        Platform-end tensions ``T0``, N.
    mass_per_length : scalar or (n,) array
        kg per m of unstrained cable.
    EA : scalar or (n,) array
        Axial stiffness, N.
    gravity : (3,) array
        m/s^2, world frame.
    start : CableStatics, optional
        Newton's starting point (the same cables at nearby tensions); default the
        straight elastic cable.
    """
    A, P, T, mu, ea = _rows(anchors, points, tension, mass_per_length, EA)
    up = _up(gravity)
    w = np.ascontiguousarray(mu * float(np.linalg.norm(np.asarray(gravity, float))))
    out = np.empty((A.shape[0], 10))
    status = np.empty(A.shape[0], dtype=np.int64)
    warm = np.zeros((A.shape[0], 3))
    if start is not None:
        good = start.status == OK
        warm[good] = np.column_stack([start.H, start.V, start.rest_length])[good]
    _tension_states(A, P, T, w, ea, up, warm, out, status)
    return _statics(out, status)


def statics_given_length(anchors: ArrayLike, points: ArrayLike, rest_length: ArrayLike,
                         mass_per_length: ArrayLike, EA: ArrayLike,
                         gravity: ArrayLike = (0.0, 0.0, -9.81)) -> CableStatics:
    """Cables of unstrained length ``rest_length`` (m) between ``points`` and ``anchors``
    ((n, 3), world, m): the end forces (Newton on Irvine's two span equations), anchor
    tension, direction and sag. Parameters as :func:`statics_given_tension`."""
    A, P, L0, mu, ea = _rows(anchors, points, rest_length, mass_per_length, EA)
    up = _up(gravity)
    w = np.ascontiguousarray(mu * float(np.linalg.norm(np.asarray(gravity, float))))
    out = np.empty((A.shape[0], 10))
    status = np.empty(A.shape[0], dtype=np.int64)
    _end_forces(A, P, L0, w, ea, up, out, status)
    return _statics(out, status)


@numba.njit(cache=True, **NO_REFCOUNTS)
def length_for_span(span: float, H: float, V: float, w: float, EA: float,
                    work: FloatArray) -> tuple[float, float, float, int]:
    """The cable that leaves its platform point with the force ``(H, V)`` (N), ``H > 0``:
    its unstrained length ``L0`` (m) to the horizontal distance ``span`` (m), the height
    ``z(L0)`` (m) it reaches there and its tension ``TA`` (N) at that point; Newton on
    ``x(L0) = span`` (``dx/ds = H/EA + H/T(s) > 0``: one root). Returns ``(L0, z, TA,
    status)``."""
    T0 = np.sqrt(H * H + V * V)
    L0 = span / (H / EA + H / T0)  # the straight cable's
    for _ in range(MAX_NEWTON):
        span_and_jacobian(H, V, L0, w, EA, work)
        r = work[0] - span
        if abs(r) <= NEWTON_TOL * (L0 + span):
            return L0, work[1], work[8], OK
        step = r / work[6]
        L0 = L0 - step if L0 - step > 0.0 else 0.5 * L0
    return L0, work[1], work[8], NOT_CONVERGED


def statics_given_force(anchor: ArrayLike, point: ArrayLike, H: float, V: float,
                        mass_per_length: float, EA: float,
                        gravity: ArrayLike = (0.0, 0.0, -9.81)) -> dict[str, Any]:
    """The cable from ``point`` towards ``anchor`` ((3,), world, m) that pulls the platform
    with the horizontal and vertical components ``H``, ``V`` (N) at the platform end.

    Returns ``rest_length`` (m, the unstrained length reaching the anchor's horizontal
    distance), ``height`` (m, the height it reaches there above the platform point),
    ``height_error`` (m, that height minus the anchor's: zero when ``(H, V)`` is this
    pair of points' catenary), ``anchor_tension`` (N), ``sag`` (m) and ``direction``
    ((3,), the force's unit vector on the platform).
    """
    A, P, _, _, _ = _rows(anchor, point, 0.0, mass_per_length, EA)
    up = _up(gravity)
    w = float(mass_per_length) * float(np.linalg.norm(np.asarray(gravity, float)))
    span, h, e0, e1, e2 = plane_of(A[0, 0], A[0, 1], A[0, 2], P[0, 0], P[0, 1], P[0, 2], up)
    L0, z, TA, st = length_for_span(span, float(H), float(V), w, float(EA), np.empty(9))
    if st != OK:
        raise ValueError("no unstrained length reaches the anchor's horizontal distance")
    n = float(np.hypot(H, V))
    e = np.array([e0, e1, e2])
    return {"rest_length": L0, "height": z, "height_error": z - h, "anchor_tension": TA,
            "sag": sag_of(float(H), float(V), L0, w, float(EA), span, z),
            "direction": (H * e + V * up) / n}


def profile(H: float, V: float, rest_length: float, mass_per_length: float, EA: float,
            gravity: float = 9.81, n: int = 201) -> FloatArray:
    """Points ``(s, x, z)`` (n, 3) along a cable, m: unstrained arc length from the
    platform end, horizontal distance towards the anchor and height above the platform
    point. ``gravity`` is ``|g|``, m/s^2."""
    w = float(mass_per_length) * float(gravity)
    s = np.linspace(0.0, float(rest_length), int(n))
    out = np.empty((s.size, 3))
    for k, sk in enumerate(s):
        x, z = point_at(float(H), float(V), float(sk), w, float(EA))
        out[k] = (sk, x, z)
    return out


def platform_points(pose: ArrayLike, platform: ArrayLike) -> FloatArray:
    """World positions (m, 3) of the platform points ``D_i = R D_i,s + lambda`` at ``pose``."""
    from cdpr_cli.model.geometry import rotation_matrix

    X = np.asarray(pose, dtype=np.float64).reshape(6)
    R = rotation_matrix(X[3:6])
    return np.asarray(platform, dtype=np.float64) @ R.T + X[:3]


def sagged_wrench_matrix(pose: ArrayLike, base: ArrayLike, platform: ArrayLike,
                         directions: ArrayLike) -> FloatArray:
    """W (6, m) of force directions ``directions`` (m, 3) at the platform points: columns
    ``[d_i; (R D_i,s) x d_i]`` (moments about the platform origin, world frame)."""
    from cdpr_cli.model.geometry import rotation_matrix

    X = np.asarray(pose, dtype=np.float64).reshape(6)
    r = np.asarray(platform, dtype=np.float64) @ rotation_matrix(X[3:6]).T
    d = np.asarray(directions, dtype=np.float64)
    return np.vstack([d.T, np.cross(r, d).T])


@dataclass(frozen=True)
class FixedPoint:
    """Tensions and directions of :func:`static_fixed_point` at K poses.

    Attributes
    ----------
    tension : (K, m) array
        Platform-end tensions, N.
    W : (K, 6, m) array
        Wrench matrices of the sagged cables' end-force directions at those tensions.
    cables : CableStatics
        The cables' state at the final tensions, every array (K, m) (direction (K, m, 3)).
    iterations : (K,) int array
        Fixed-point iterations used.
    converged : (K,) bool array
        Tension change below the tolerance and every catenary solved.
    """

    tension: FloatArray
    W: FloatArray
    cables: CableStatics
    iterations: IntArray
    converged: NDArray[np.bool_]

    @property
    def statics(self) -> _PerPose:
        """``statics[k]``: the :class:`CableStatics` (arrays (m,)) of pose k."""
        return _PerPose(self.cables)


class _PerPose:
    """Index a (K, m) :class:`CableStatics` by pose."""

    def __init__(self, cables: CableStatics) -> None:
        self._c = cables

    def __len__(self) -> int:
        return int(self._c.H.shape[0])

    def __getitem__(self, k: int) -> CableStatics:
        c = self._c
        return CableStatics(c.H[k], c.V[k], c.rest_length[k], c.tension[k],
                            c.anchor_tension[k], c.sag[k], c.span[k], c.height[k],
                            c.direction[k], c.status[k])


def static_fixed_point(poses: ArrayLike, base: ArrayLike, platform: ArrayLike,
                       wrench: ArrayLike, mass_per_length: ArrayLike, EA: ArrayLike,
                       allocate: Callable[[FloatArray, FloatArray], FloatArray],
                       gravity: ArrayLike = (0.0, 0.0, -9.81), tol: float = 1e-9,
                       max_iter: int = 100) -> FixedPoint:
    """Tensions and sagged directions consistent with each other at each pose.

    Starting from the straight cables' wrench matrix, repeat: allocate the tensions for
    ``wrench`` with the current matrix; solve each cable's catenary for its tension
    (:func:`statics_given_tension`); rebuild the matrix from the platform-end force
    directions; until the tensions change by less than ``tol`` times their largest
    value (or ``max_iter`` rounds).

    Parameters
    ----------
    poses : (K, 6) array
        Poses, m and rad.
    base, platform : (m, 3) arrays
        Anchors (world) and platform points (platform frame), m.
    wrench : (6,) or (K, 6) array
        The wrench the cables must produce (N, N m), e.g. ``-P``.
    mass_per_length, EA : scalar or (m,) arrays
        kg/m and N.
    allocate : callable
        ``allocate(W (K, 6, m), U (K, 6)) -> tensions (K, m)``, N.
    gravity : (3,) array
        m/s^2.
    tol : float
        Relative tension change that ends the iteration.
    max_iter : int
        Largest number of rounds.
    """
    from cdpr_cli.model.geometry import wrench_matrices

    X = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 6))
    B = np.ascontiguousarray(np.asarray(base, dtype=np.float64))
    Pl = np.ascontiguousarray(np.asarray(platform, dtype=np.float64))
    K, m = X.shape[0], B.shape[0]
    U = np.ascontiguousarray(np.broadcast_to(np.asarray(wrench, dtype=np.float64), (K, 6)))
    mu = np.broadcast_to(np.asarray(mass_per_length, dtype=np.float64), (m,))
    ea = np.broadcast_to(np.asarray(EA, dtype=np.float64), (m,))
    from cdpr_cli.model.geometry import rotation_matrix

    points = np.stack([Pl @ rotation_matrix(x[3:6]).T for x in X]) + X[:, None, :3]
    anchors = np.broadcast_to(B, (K, m, 3)).reshape(-1, 3)
    W = np.ascontiguousarray(wrench_matrices(X, B, Pl))
    tau = allocate(W, U)
    active = np.ones(K, dtype=np.bool_)
    iterations = np.zeros(K, dtype=np.int64)
    converged = np.zeros(K, dtype=np.bool_)
    st = statics_given_tension(anchors, points.reshape(-1, 3), tau.reshape(-1),
                               np.tile(mu, K), np.tile(ea, K), gravity)
    for _ in range(max_iter):
        d = st.direction.reshape(K, m, 3)
        r = points - X[:, None, :3]
        W = np.ascontiguousarray(np.concatenate(
            [np.transpose(d, (0, 2, 1)), np.transpose(np.cross(r, d), (0, 2, 1))], axis=1))
        new = tau.copy()
        idx = np.flatnonzero(active)
        new[idx] = allocate(np.ascontiguousarray(W[idx]), np.ascontiguousarray(U[idx]))
        change = np.max(np.abs(new - tau), axis=1)
        scale = np.maximum(np.max(np.abs(new), axis=1), 1e-300)
        iterations[idx] += 1
        tau = new
        st = statics_given_tension(anchors, points.reshape(-1, 3), tau.reshape(-1),
                                   np.tile(mu, K), np.tile(ea, K), gravity, start=st)
        done = active & (change <= tol * scale)
        converged |= done
        active &= ~done
        if not active.any():
            break
    # the final W, of the final tensions
    d = st.direction.reshape(K, m, 3)
    r = points - X[:, None, :3]
    W = np.ascontiguousarray(np.concatenate(
        [np.transpose(d, (0, 2, 1)), np.transpose(np.cross(r, d), (0, 2, 1))], axis=1))
    ok = (st.status == OK).reshape(K, m).all(axis=1)
    cables = CableStatics(*(getattr(st, f).reshape(K, m, *getattr(st, f).shape[1:]) for f in (
        "H", "V", "rest_length", "tension", "anchor_tension", "sag", "span", "height",
        "direction", "status")))
    return FixedPoint(tau, W, cables, iterations, converged & ok)


# --- forward kinematics on sagging cables ------------------------------------------------


@numba.njit(cache=True, **NO_REFCOUNTS)
def rest_lengths_into(margs: Any, X: FloatArray, L: FloatArray, J: FloatArray, R: FloatArray,
                      jacobian: bool) -> bool:
    """The sag-aware length model of the forward kinematics: at the pose ``X`` (m, rad),
    the unstrained lengths ``L`` (m,) in m of the catenaries whose platform-end tensions
    are ``T`` (:func:`tension_state`) and, when ``jacobian``, ``J = dL/dX`` (m, 6) (Euler
    angles, as :func:`cdpr_cli.model.kinematics.length_jacobian_into`).

    ``margs = (base, platform, T, w, EA, up, warm, buf)``: anchors (world) and platform
    points (platform frame) (m, 3), m; tensions (N), weights per length (N/m) and axial
    stiffnesses (N), each (m,); the unit vertical (3,); ``warm`` (3, m) Newton's start
    ``H, V, L0`` per cable, updated with each solve; ``buf`` (9,) scratch. Returns False
    when a cable has no catenary of its tension there (below the least tension that holds
    its weight between the two points).

    The derivative is the implicit one of the three equations ``x(L0) = span``, ``z(L0) =
    h``, ``|(H, V)| = T`` at fixed ``T``: ``dL0/d(span, h)`` is the last row of the
    inverse of their Jacobian, and ``dL0/dD = -dL0/dspan e_h - dL0/dh up`` (``h`` falls
    and the span shrinks as the platform point ``D`` moves up and towards the anchor);
    then ``dL0/dX = [q, (rho x q)^T E(phi)]`` with ``q = dL0/dD``, ``rho = R D_s``.
    """
    base, platform, T, w, EA, up, warm, buf = margs
    e00, e10, e20, e01, e11 = rotation_and_axes_into(X[3], X[4], X[5], R)
    for i in range(base.shape[0]):
        r0 = R[0, 0] * platform[i, 0] + R[0, 1] * platform[i, 1] + R[0, 2] * platform[i, 2]
        r1 = R[1, 0] * platform[i, 0] + R[1, 1] * platform[i, 1] + R[1, 2] * platform[i, 2]
        r2 = R[2, 0] * platform[i, 0] + R[2, 1] * platform[i, 1] + R[2, 2] * platform[i, 2]
        span, h, eh0, eh1, eh2 = plane_of(base[i, 0], base[i, 1], base[i, 2], X[0] + r0,
                                          X[1] + r1, X[2] + r2, up)
        H, V, L0, st = tension_state(span, h, T[i], w[i], EA[i], warm[0, i], warm[1, i],
                                     warm[2, i], buf)
        if st != OK and warm[2, i] > 0.0:
            H, V, L0, st = tension_state(span, h, T[i], w[i], EA[i], 0.0, 0.0, 0.0, buf)
        if st != OK or not L0 > 0.0:
            return False
        warm[0, i], warm[1, i], warm[2, i] = H, V, L0
        L[i] = L0
        if not jacobian:
            continue
        c = np.sqrt(span * span + h * h)
        if span <= 1e-12 * c:  # vertical (tension_state's closed form): L0 even in span
            qa = 0.5 * w[i] / EA[i]
            qb = 1.0 + T[i] / EA[i]
            dl_ds = 0.0
            dl_dh = 1.0 / qb if qa == 0.0 else 1.0 / np.sqrt(qb * qb + 4.0 * qa * h)
        else:  # buf holds span_and_jacobian at the solution
            a00, a01, a02 = buf[2], buf[3], buf[6]
            a10, a11, a12 = buf[4], buf[5], buf[7]
            n = np.sqrt(H * H + V * V)
            a20, a21 = H / n, V / n
            det = (-a00 * a12 * a21 + a01 * a12 * a20 + a02 * (a10 * a21 - a11 * a20))
            if det == 0.0:
                return False
            dl_ds = (a10 * a21 - a11 * a20) / det
            dl_dh = -(a00 * a21 - a01 * a20) / det
        q0 = -dl_ds * eh0 - dl_dh * up[0]
        q1 = -dl_ds * eh1 - dl_dh * up[1]
        q2 = -dl_ds * eh2 - dl_dh * up[2]
        p0 = r1 * q2 - r2 * q1
        p1 = r2 * q0 - r0 * q2
        p2 = r0 * q1 - r1 * q0
        J[i, 0] = q0
        J[i, 1] = q1
        J[i, 2] = q2
        J[i, 3] = p0 * e00 + p1 * e10 + p2 * e20
        J[i, 4] = p0 * e01 + p1 * e11
        J[i, 5] = p2
    return True


@numba.njit(cache=True, **NO_REFCOUNTS)
def catenary_fk_into(rest_lengths: FloatArray, tensions: FloatArray, base: FloatArray,
                     platform: FloatArray, w: FloatArray, EA: FloatArray, up: FloatArray,
                     warm: FloatArray, buf: FloatArray, guess: FloatArray, out: FloatArray,
                     work: FkWork, max_iter: int, xtol: float,
                     residual_tol: float) -> tuple[int, int, float]:
    """Forward kinematics on sagging cables: the pose whose catenaries, at the platform-end
    ``tensions`` (m,) in N, have the unstrained lengths ``rest_lengths`` (m,) in m (what
    the winches' encoders count), by the Levenberg-Marquardt solve of
    :func:`cdpr_cli.model.kinematics.fk_solve_into` on the length model
    :func:`rest_lengths_into`. ``w`` (N/m), ``EA`` (N), ``up``, ``warm`` and ``buf`` as
    there; the other arguments and the result as :func:`~cdpr_cli.model.kinematics.fk_solve_into`
    (residuals in m of unstrained length). With ``w = 0`` it is the straight elastic
    cable: the chord ``l = L0 (1 + T / EA)``.
    """
    return lm_solve_into(rest_lengths, rest_lengths_into,
                         (base, platform, tensions, w, EA, up, warm, buf), guess, out, work,
                         max_iter, xtol, residual_tol)


def forward_kinematics_catenary(rest_lengths: ArrayLike, tensions: ArrayLike,
                                base: ArrayLike, platform: ArrayLike,
                                mass_per_length: ArrayLike, EA: ArrayLike, guess: ArrayLike,
                                gravity: ArrayLike = (0.0, 0.0, -9.81), max_iter: int = 50,
                                xtol: float = 1e-8,
                                residual_tol: float = 1e-9) -> tuple[FloatArray, int, float]:
    """:func:`catenary_fk_into` from Python: ``(pose (6,), status, residual)``.

    Parameters
    ----------
    rest_lengths, tensions : (m,) arrays
        Unstrained lengths (m) and platform-end tensions (N) of the cables.
    base, platform : (m, 3) arrays
        Anchors (world) and platform points (platform frame), m.
    mass_per_length, EA : scalar or (m,) arrays
        kg/m and N.
    guess : (6,) array
        Starting pose, m and rad.
    gravity : (3,) array
        m/s^2, world frame.
    max_iter, xtol, residual_tol
        As :func:`cdpr_cli.model.kinematics.fk_solve_into` (residual in m).
    """
    from cdpr_cli.model.kinematics import make_fk_work

    B = np.ascontiguousarray(np.asarray(base, dtype=np.float64))
    m = B.shape[0]
    _, P, L0, mu, ea = _rows(B, platform, rest_lengths, mass_per_length, EA)
    T = np.ascontiguousarray(np.broadcast_to(np.asarray(tensions, dtype=np.float64), (m,)))
    g = float(np.linalg.norm(np.asarray(gravity, float)))
    out = np.empty(6)
    st, _, res = catenary_fk_into(L0, T, B, P, np.ascontiguousarray(mu * g), ea, _up(gravity),
                                  np.zeros((3, m)), np.empty(9),
                                  np.asarray(guess, dtype=np.float64).reshape(6).copy(), out,
                                  make_fk_work(m), int(max_iter), float(xtol),
                                  float(residual_tol))
    return out, int(st), float(res)
