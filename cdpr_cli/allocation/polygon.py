"""``polygon``: the feasible tensions of m = 6 + 2 cables as a convex polygon in the null space.

Gouttefarde, Lamaury, Reichert & Bruckmann, "A versatile tension distribution algorithm for
n-DOF parallel robots driven by n+2 cables", IEEE T-RO 31(6):1444-1457, 2015. Every tension
meeting U is ``tau = tau_p + N lam`` with ``tau_p = W+ U`` and N an orthonormal 8 x 2 basis
of null(W); the bounds make ``lam`` lie in the intersection of 8 strips
``lo_j - tau_pj <= N_j lam <= hi_j - tau_pj``, a convex polygon (at most 16 edges).

The paper walks the polygon's boundary vertex by vertex; here the polygon is built by
clipping a square that contains it (``|lam| = |N lam| <= |tau - tau_p|``, bounded by the
box) against the 16 half-planes, Sutherland-Hodgman style: no division by a difference of
nearly parallel directions (an intersection parameter is ``d0 / (d0 - d1)`` with d0, d1 of
strictly opposite signs), no iteration cap, vertices kept in order. The half-planes are
relaxed by ``tol`` = 1e-12 of the tension scale (rounding), and when that leaves nothing,
once more by 1e-9, so that zero-area polygons (a strip of zero width, ``min == max``,
strips touching at a vertex) survive as segments or points; the answer is clipped to the
bounds, which moves it by at most ``tol``.

Objectives (``objective`` option):

- ``norm2`` (code 0): nearest ``reference`` (default 0: the minimum-norm tension); the
  projection of ``N^T (reference - tau_p)`` onto the polygon.
- ``norm1`` (code 1): least ``sum(tau)`` (the 1-norm when the bounds are >= 0), a vertex;
  when an edge is optimal, its midpoint (so the answer does not flip between its ends).
- ``centroid`` (code 2): the polygon's area centroid (shoelace formula on the ordered
  vertices), not the vertex mean; for a zero-area polygon the midpoint of its extent.

An empty polygon means no tension within bounds meets U: the answer is then the bounded
least-squares tension nearest ``reference`` (:func:`~cdpr_cli.allocation.bvls.bvls_nearest`)
with its residual status. A rank-deficient W (null space not 2-D) gets the same answer plus
``STATUS_SINGULAR``. Only for m = 8 (validation rejects other robots).
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation.bvls import (
    N_,
    RANK,
    BvlsWork,
    Z,
    _minnorm_from_qr,
    bvls_nearest,
    null_space,
)
from cdpr_cli.allocation.closed_form import bound_and_residual_status
from cdpr_cli.allocation.status import STATUS_SINGULAR
from cdpr_cli.jit import NO_REFCOUNTS

FloatArray = NDArray[np.float64]

OBJECTIVES = {"norm2": 0, "norm1": 1, "centroid": 2}
NORM2, NORM1, CENTROID = 0, 1, 2
# rows of BvlsWork.aux holding the vertices (current and clipped copy)
PX, PY, QX, QY = 0, 1, 2, 3


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def _clip(px: FloatArray, py: FloatArray, nv: int, ax: float, ay: float, b: float,
          qx: FloatArray, qy: FloatArray, tol: float) -> int:
    """Clip the convex polygon ``p[:nv]`` by ``ax x + ay y <= b`` into ``q``; return its size.

    Consecutive vertices closer than ``tol`` are merged, so degenerate polygons keep
    few vertices and every kept edge has a length > tol.
    """
    nq = 0
    if nv == 0:
        return 0
    if nv == 1:
        if ax * px[0] + ay * py[0] - b <= 0.0:
            qx[0], qy[0] = px[0], py[0]
            return 1
        return 0
    for i in range(nv):
        i1 = i + 1 if i + 1 < nv else 0
        d0 = ax * px[i] + ay * py[i] - b
        d1 = ax * px[i1] + ay * py[i1] - b
        if d0 <= 0.0:
            qx[nq], qy[nq] = px[i], py[i]
            nq += 1
        if (d0 <= 0.0) != (d1 <= 0.0):
            t = d0 / (d0 - d1)  # d0, d1 of strictly opposite signs (one > 0, one <= 0)
            qx[nq] = px[i] + t * (px[i1] - px[i])
            qy[nq] = py[i] + t * (py[i1] - py[i])
            nq += 1
    # merge near-duplicates (including last-first)
    k = 0
    for i in range(nq):
        if k > 0 and abs(qx[i] - qx[k - 1]) <= tol and abs(qy[i] - qy[k - 1]) <= tol:
            continue
        qx[k], qy[k] = qx[i], qy[i]
        k += 1
    while k > 1 and abs(qx[k - 1] - qx[0]) <= tol and abs(qy[k - 1] - qy[0]) <= tol:
        k -= 1
    return k


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def feasible_polygon(W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                     wk: BvlsWork) -> tuple[int, float]:
    """Build the polygon of feasible ``lam`` in ``wk.aux[PX], wk.aux[PY]``.

    Returns ``(number of vertices, tol)``; -1 vertices when null(W) is not 2-D. Leaves
    ``tau_p`` in ``wk.vec[Z]`` and N in ``wk.mat[N_][:, :2]``.
    """
    p, m = W.shape
    d = null_space(W, wk)
    if d != 2 or wk.ivec[RANK, 0] < p:
        return -1, 0.0
    tp, N = wk.vec[Z], wk.mat[N_]
    _minnorm_from_qr(wk, p, m, p, U, tp)
    scale = 1.0
    r2 = 0.0
    for j in range(m):
        scale = max(scale, abs(lo[j]), abs(hi[j]), abs(tp[j]))
        r2 += max((hi[j] - tp[j]) ** 2, (tp[j] - lo[j]) ** 2)
    aux = wk.aux
    px, py, qx, qy = aux[PX], aux[PY], aux[QX], aux[QY]
    nv = 0
    tol = 0.0
    # exact half-planes first (exact vertices); relaxed by tol only when that leaves
    # nothing, which keeps zero-area polygons (pinned cables, touching strips)
    for relax in (1e-12, 1e-9):
        tol = relax * scale
        R = np.sqrt(r2) * 1.01 + 1e-9 * scale
        px[0], py[0] = -R, -R
        px[1], py[1] = R, -R
        px[2], py[2] = R, R
        px[3], py[3] = -R, R
        nv = 4
        for j in range(m):
            ax, ay = N[j, 0], N[j, 1]
            nv = _clip(px, py, nv, ax, ay, hi[j] - tp[j] + tol, qx, qy, tol)
            nv = _clip(qx, qy, nv, -ax, -ay, tp[j] - lo[j] + tol, px, py, tol)
            if nv == 0:
                break
        if nv > 0:
            break
    return nv, tol


@numba.njit(cache=True, error_model="numpy", **NO_REFCOUNTS)
def polygon(W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray, ref: FloatArray,
            out: FloatArray, wk: BvlsWork, objective: int, max_iter: int) -> int:
    """Polygon-method tensions (N) into ``out``; returns status bits.

    ``objective``: 0 norm2 (nearest ``ref``), 1 norm1, 2 area centroid.
    """
    m = W.shape[1]
    nv, tol = feasible_polygon(W, U, lo, hi, wk)
    if nv <= 0:
        status = bvls_nearest(W, U, lo, hi, ref, out, wk, max_iter)
        return status | (STATUS_SINGULAR if nv < 0 else 0)
    tp, N, aux = wk.vec[Z], wk.mat[N_], wk.aux
    px, py = aux[PX], aux[PY]
    lx, ly = px[0], py[0]
    if objective == NORM2:
        qx, qy = 0.0, 0.0  # N^T (ref - tau_p)
        for j in range(m):
            qx += N[j, 0] * (ref[j] - tp[j])
            qy += N[j, 1] * (ref[j] - tp[j])
        inside = True
        for j in range(m):
            t = tp[j] + N[j, 0] * qx + N[j, 1] * qy
            if t > hi[j] + tol or t < lo[j] - tol:
                inside = False
                break
        if inside or nv == 1:
            if inside:
                lx, ly = qx, qy
        else:
            best = np.inf
            for i in range(nv):
                i1 = i + 1 if i + 1 < nv else 0
                ex, ey = px[i1] - px[i], py[i1] - py[i]
                ee = ex * ex + ey * ey
                t = ((qx - px[i]) * ex + (qy - py[i]) * ey) / ee if ee > 0.0 else 0.0
                t = min(max(t, 0.0), 1.0)
                cx, cy = px[i] + t * ex, py[i] + t * ey
                dist = (cx - qx) ** 2 + (cy - qy) ** 2
                if dist < best:
                    best, lx, ly = dist, cx, cy
    elif objective == NORM1:
        cx, cy = 0.0, 0.0  # gradient of sum(tau) in lam
        for j in range(m):
            cx += N[j, 0]
            cy += N[j, 1]
        ib = 0
        fb = np.inf
        fmax = 0.0
        for i in range(nv):
            f = cx * px[i] + cy * py[i]
            fmax = max(fmax, abs(f))
            if f < fb:
                fb, ib = f, i
        lx, ly = px[ib], py[ib]
        # an optimal edge (the cost is flat along it): its midpoint
        ftol = 1e-12 * (fmax + tol)
        for i1 in (ib - 1 if ib > 0 else nv - 1, ib + 1 if ib + 1 < nv else 0):
            if i1 != ib and cx * px[i1] + cy * py[i1] <= fb + ftol:
                lx, ly = 0.5 * (px[ib] + px[i1]), 0.5 * (py[ib] + py[i1])
                break
    else:
        area = 0.0
        sx, sy = 0.0, 0.0
        ext = 0.0
        ox, oy = px[0], py[0]  # shoelace about a vertex: no cancellation on small polygons
        for i in range(nv):
            i1 = i + 1 if i + 1 < nv else 0
            x0, y0, x1, y1 = px[i] - ox, py[i] - oy, px[i1] - ox, py[i1] - oy
            cr = x0 * y1 - x1 * y0
            area += cr
            sx += (x0 + x1) * cr
            sy += (y0 + y1) * cr
        # extent: the two vertices farthest apart (a zero-area polygon is that segment)
        ia, ib2 = 0, 0
        for i in range(nv):
            for k in range(i + 1, nv):
                e = (px[i] - px[k]) ** 2 + (py[i] - py[k]) ** 2
                if e > ext:
                    ext, ia, ib2 = e, i, k
        if abs(area) > 1e-12 * ext and ext > 0.0:
            lx, ly = ox + sx / (3.0 * area), oy + sy / (3.0 * area)
        else:
            lx, ly = 0.5 * (px[ia] + px[ib2]), 0.5 * (py[ia] + py[ib2])
    for j in range(m):
        t = tp[j] + N[j, 0] * lx + N[j, 1] * ly
        out[j] = min(max(t, lo[j]), hi[j])
    return bound_and_residual_status(W, U, lo, hi, out)


@numba.njit(cache=True, **NO_REFCOUNTS)  # no arithmetic here: safe under any error model
def kernel(user: object, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
           ref: FloatArray, out: FloatArray, wk: BvlsWork, max_iter: int,
           params: FloatArray) -> int:
    """The closed loop's kernel (the family's signature, :mod:`cdpr_cli.allocation.compiled`)."""
    return polygon(W, U, lo, hi, ref, out, wk, int(params[0]), max_iter)
