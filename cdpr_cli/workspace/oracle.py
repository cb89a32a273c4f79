"""Slow, independent reference tests of wrench feasibility (LP, BVLS, SVD-based margin).

Used by the test-suite and the benchmark as oracles for the compiled kernels of
:mod:`cdpr_cli.workspace.margin`, and by that module for the rare rank-deficient
poses. SciPy is imported inside the functions.
"""

from __future__ import annotations

from itertools import combinations, product

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def box_corners(centre: ArrayLike, half_widths: ArrayLike | None = None) -> FloatArray:
    """Distinct corners of the box ``centre + [-d, d]`` (only nonzero half-widths vary).

    Parameters
    ----------
    centre : (6,) array
        Box centre, N and N m.
    half_widths : (6,) array, optional
        Half-widths d >= 0; default zero (one corner).

    Returns
    -------
    (2^k, 6) array
        k the number of nonzero half-widths.
    """
    c = np.asarray(centre, dtype=np.float64).reshape(6)
    d = np.zeros(6) if half_widths is None else np.abs(np.asarray(half_widths, float).reshape(6))
    axes = np.flatnonzero(d > 0)
    out = np.repeat(c[None, :], 2 ** len(axes), axis=0)
    for row, signs in enumerate(product((-1.0, 1.0), repeat=len(axes))):
        out[row, axes] += np.asarray(signs) * d[axes]
    return out


def _bounds(tmin: ArrayLike, tmax: ArrayLike, m: int) -> list[tuple[float, float]]:
    lo = np.broadcast_to(np.asarray(tmin, float), (m,))
    hi = np.broadcast_to(np.asarray(tmax, float), (m,))
    return [(float(a), float(b)) for a, b in zip(lo, hi, strict=True)]


def lp_feasible(W: ArrayLike, wrench: ArrayLike, tmin: ArrayLike, tmax: ArrayLike) -> bool:
    """Is there ``tau`` with ``W tau = wrench`` and ``tmin <= tau <= tmax``? (HiGHS LP).

    Parameters
    ----------
    W : (6, m) array
        Wrench matrix.
    wrench : (6,) array
        Wrench to produce, N and N m.
    tmin, tmax : scalar or (m,) arrays
        Tension bounds, N.

    Returns
    -------
    bool
        True iff HiGHS reports an optimal (feasible) solution, with its default
        feasibility tolerance (1e-7).
    """
    from scipy.optimize import linprog

    A = np.asarray(W, dtype=np.float64)
    m = A.shape[1]
    res = linprog(np.zeros(m), A_eq=A, b_eq=np.asarray(wrench, float),
                  bounds=_bounds(tmin, tmax, m), method="highs")
    return bool(res.status == 0)


def linf_distance(W: ArrayLike, wrench: ArrayLike, tmin: ArrayLike, tmax: ArrayLike) -> float:
    """``min_tau ||W tau - wrench||_inf`` over ``tmin <= tau <= tmax`` (HiGHS LP).

    Returns the L-infinity distance from ``wrench`` to the available wrench set,
    in the units of the rows of W and ``wrench``; 0 when feasible.
    """
    from scipy.optimize import linprog

    A = np.asarray(W, dtype=np.float64)
    w = np.asarray(wrench, dtype=np.float64)
    n, m = A.shape
    # variables [tau (m), t]; A tau - t <= w, -A tau - t <= -w
    ones = np.ones((n, 1))
    A_ub = np.block([[A, -ones], [-A, -ones]])
    b_ub = np.concatenate([w, -w])
    c = np.zeros(m + 1)
    c[-1] = 1.0
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=[*_bounds(tmin, tmax, m), (0.0, None)],
                  method="highs")
    if res.status != 0:  # pragma: no cover - bounded feasible LP
        raise RuntimeError(f"L-inf distance LP failed: {res.message}")
    return max(0.0, float(res.x[-1]))


def bvls_feasible(
    W: ArrayLike, wrench: ArrayLike, tmin: ArrayLike, tmax: ArrayLike, rtol: float = 1e-9
) -> bool:
    """Feasibility by ``scipy.optimize.lsq_linear(method="bvls")``: residual <= rtol (1 + |w|)."""
    from scipy.optimize import lsq_linear

    A = np.asarray(W, dtype=np.float64)
    w = np.asarray(wrench, dtype=np.float64)
    m = A.shape[1]
    lo = np.broadcast_to(np.asarray(tmin, float), (m,))
    hi = np.broadcast_to(np.asarray(tmax, float), (m,))
    res = lsq_linear(A, w, bounds=(lo, hi), method="bvls")
    return bool(np.linalg.norm(A @ res.x - w) <= rtol * (1.0 + np.linalg.norm(w)))


def lp_closure(W: ArrayLike) -> float:
    """``max s`` s.t. ``W tau = 0``, ``s <= tau_i <= 1``.

    > 0 iff ``W tau = 0`` has a strictly positive solution.
    """
    from scipy.optimize import linprog

    A = np.asarray(W, dtype=np.float64)
    n, m = A.shape
    # variables [tau, s]; maximise s; s - tau_i <= 0
    c = np.zeros(m + 1)
    c[-1] = -1.0
    A_eq = np.hstack([A, np.zeros((n, 1))])
    A_ub = np.hstack([-np.eye(m), np.ones((m, 1))])
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(m), A_eq=A_eq, b_eq=np.zeros(n),
                  bounds=[*[(0.0, 1.0)] * m, (None, 1.0)], method="highs")
    if res.status != 0:  # pragma: no cover - tau = 0, s = 0 is always feasible
        raise RuntimeError(f"closure LP failed: {res.message}")
    return float(res.x[-1])


def ray_length(
    W: ArrayLike, wrench: ArrayLike, direction: ArrayLike, tmin: ArrayLike, tmax: ArrayLike
) -> float:
    """``max t`` such that ``wrench + t * direction`` is feasible (HiGHS LP); -inf if none is.

    With a unit ``direction`` (in the units of W's rows) this bounds the
    capacity margin from above: ``margin <= ray_length`` in every direction.
    """
    from scipy.optimize import linprog

    A = np.asarray(W, dtype=np.float64)
    w = np.asarray(wrench, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    m = A.shape[1]
    # variables [tau, t]: A tau - t d = w, maximise t
    A_eq = np.hstack([A, -d[:, None]])
    c = np.zeros(m + 1)
    c[-1] = -1.0
    res = linprog(c, A_eq=A_eq, b_eq=w, bounds=[*_bounds(tmin, tmax, m), (None, None)],
                  method="highs")
    if res.status == 2:
        return -np.inf
    if res.status != 0:  # pragma: no cover
        raise RuntimeError(f"ray LP failed: {res.message}")
    return float(res.x[-1])


def margin_by_svd(
    W: ArrayLike,
    centre: ArrayLike,
    tmin: ArrayLike,
    tmax: ArrayLike,
    half_widths: ArrayLike | None = None,
    moment_length: float = 1.0,
) -> tuple[float, FloatArray]:
    """Textbook hyperplane shifting, for testing: SVD normal of every 5-column subset.

    Parameters
    ----------
    W : (6, m) array
        Wrench matrix.
    centre : (6,) array
        Centre of the required wrench box, N and N m.
    tmin, tmax : scalar or (m,) arrays
        Tension bounds, N.
    half_widths : (6,) array, optional
        Half-widths of the box.
    moment_length : float
        L (m); moments are divided by it.

    Returns
    -------
    margin : float
        Capacity margin in scaled units (N).
    normal : (6,) array
        Unit outer normal (scaled space) of the facet that attains it.
    """
    S = np.diag([1.0, 1.0, 1.0, 1.0 / moment_length, 1.0 / moment_length, 1.0 / moment_length])
    A = S @ np.asarray(W, dtype=np.float64)
    c = S @ np.asarray(centre, dtype=np.float64)
    d = S @ (np.zeros(6) if half_widths is None else np.abs(np.asarray(half_widths, float)))
    m = A.shape[1]
    lo = np.broadcast_to(np.asarray(tmin, float), (m,))
    hi = np.broadcast_to(np.asarray(tmax, float), (m,))
    best = np.inf
    best_n = np.zeros(6)
    for sub in combinations(range(m), 5):
        u, sv, _ = np.linalg.svd(A[:, sub], full_matrices=True)
        if sv[-1] <= 1e-12 * sv[0]:
            continue  # the five columns do not span a hyperplane
        n = u[:, 5]
        for sign in (1.0, -1.0):
            nn = sign * n
            proj = nn @ A
            h = float(np.sum(np.maximum(proj * lo, proj * hi)))
            dist = h - float(nn @ c) - float(np.abs(nn) @ d)
            if dist < best:
                best, best_n = dist, nn
    return best, best_n
