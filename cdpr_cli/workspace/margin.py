"""Capacity margin by hyperplane shifting, compiled and vectorised over poses.

Definitions
-----------
For a pose X with wrench matrix ``W`` (6 x m, :mod:`cdpr_cli.model.geometry`) the
*available wrench set* is the zonotope ``Z = {W tau : tau_min <= tau <= tau_max}``
and the *required wrench set* is the box ``R = c + [-d, d]`` (``c`` the wrench to
produce, e.g. the gravity compensation ``-P``, ``d`` the half-widths). Before any
distance is taken the moment rows of ``W``, ``c`` and ``d`` are divided by a
characteristic length ``L`` (m), so every distance is in N.

The *capacity margin* (Bouchard, Gosselin & Moore 2010; Guay et al. 2014) is::

    margin = min over facets F of Z of  (h_F - max_{w in R} n_F . w) / |n_F|

with ``n_F`` the outer normal and ``h_F`` the offset of the facet. It is the
distance from ``R`` to the boundary of ``Z`` when ``R`` is inside ``Z`` and
negative otherwise (then ``-margin`` is the largest violation of a facet
inequality, a lower bound of the distance from ``R`` to ``Z``). ``R`` can be
produced within the bounds iff ``margin >= 0``.

Facets (hyperplane shifting). Every facet of ``Z`` is parallel to the span of
five linearly independent columns of ``W``; for a 5-column subset with normal
``n`` the two facets have offsets ``h(+n)`` and ``h(-n)``, with the support
function ``h(n) = sum_j max(n.w_j tau_min_j, n.w_j tau_max_j)
= n.W tau_mid + sum_j |n.w_j| (tau_max_j - tau_min_j) / 2``. It is evaluated over
*all* columns (those of the subset contribute ~0), so that every computed
direction, even a badly conditioned one, gives a valid supporting half-space of
``Z``: it can never make an infeasible set look feasible, nor lower the margin
of a feasible one. Subsets whose normal vanishes (the five columns
span less than a hyperplane) are skipped; no facet is lost, since every facet is
spanned by some five independent columns. The nearer of the two parallel facets
is at ``(sum_j |n.w_j| (tau_max_j - tau_min_j) / 2 - |n.(W tau_mid - c)| - sum_i |n_i| d_i)
/ |n|``; the box term is the support function of ``R``.

Fast normals. Rather than 336 cofactor determinants per pose, ``W`` is reduced
by Gauss-Jordan elimination with complete pivoting to ``G = B^-1 W``, whose
basis columns are unit vectors. A subset then misses ``s + 1`` basis columns
``M`` and contains ``s`` non-basis columns ``T``; its normal in ``G`` space,
``mu``, lives on ``M`` and is the generalised cross product of the ``g_j[M]``,
``j in T`` (``s <= 2`` for 8 cables: a unit vector, a 2-D perpendicular or a
3-D cross product). The world-space (scaled) normal is ``n = B^-T mu``, and
``n . w_j = mu . g_j``, ``n . c = mu . (B^-1 c)``.

Rank deficiency. When the elimination finds a pivot below ``rank_tol`` times
the first one, W is treated as rank deficient: ``Z`` has no 6-D interior and the
kernel flags the pose instead of returning a value. :func:`capacity_margin`
then settles it with an LP per corner of ``R``: the margin is 0 when every corner
is in ``Z`` (feasible, on the boundary), else minus the largest L-infinity
distance (scaled units, N) of a corner to ``Z``. Wrench closure is false there.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdpr_cli.jit import call
from cdpr_cli.model.geometry import cable_wrench_into, cable_wrench_matrices
from cdpr_cli.workspace.robot import WorkspaceRobot, boundary_band

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

RANK_TOL = 1e-10
"""Relative pivot below which W is taken as rank deficient."""

STATUS_OK = 0
STATUS_RANK_DEFICIENT = 1


class SubsetTables(NamedTuple):
    """The 5-column subsets of a 6 x m matrix in pivot coordinates.

    Attributes
    ----------
    s : (S,) int64
        Number of non-basis columns in the subset.
    missing : (S, 6) int64
        Basis positions (0..5) not in the subset, ``s + 1`` of them, padded with -1.
    nonbasis : (S, 5) int64
        Non-basis positions (0..m-7) in the subset, ``s`` of them, padded with -1.
    """

    s: IntArray
    missing: IntArray
    nonbasis: IntArray


@lru_cache(maxsize=4)
def subset_tables(m: int) -> SubsetTables:
    """Enumerate the C(m, 5) five-column subsets as (missing basis, non-basis) pairs.

    Cached (read-only arrays): with 30 cables building them takes ~1 s, more than the
    margins of a few poses, and the path checks call this once per slice of poses.
    """
    if m < 6:
        raise ValueError("need at least 6 columns")
    r = m - 6
    rows_s: list[int] = []
    rows_m: list[list[int]] = []
    rows_t: list[list[int]] = []
    for s in range(0, min(5, r) + 1):
        for miss in combinations(range(6), s + 1):
            for nb in combinations(range(r), s):
                rows_s.append(s)
                rows_m.append([*miss] + [-1] * (6 - len(miss)))
                rows_t.append([*nb] + [-1] * (5 - len(nb)))
    tables = SubsetTables(
        np.array(rows_s, dtype=np.int64),
        np.array(rows_m, dtype=np.int64).reshape(-1, 6),
        np.array(rows_t, dtype=np.int64).reshape(-1, 5),
    )
    for array in tables:
        array.flags.writeable = False
    return tables


@numba.njit(cache=True)
def _det_inplace(a: FloatArray, n: int) -> float:
    """Determinant of the leading n x n block of ``a`` (destroyed), partial pivoting."""
    det = 1.0
    for k in range(n):
        p = k
        best = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > best:
                best = abs(a[i, k])
                p = i
        if best == 0.0:
            return 0.0
        if p != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
            det = -det
        det *= a[k, k]
        for i in range(k + 1, n):
            f = a[i, k] / a[k, k]
            for j in range(k + 1, n):
                a[i, j] -= f * a[k, j]
    return det


@numba.njit(cache=True)
def _normal_in_g(
    A: FloatArray, s: int, miss: IntArray, tcols: IntArray, mu: FloatArray, scratch: FloatArray
) -> None:
    """Generalised cross product of the rows ``g_j[miss]``, ``j in tcols``; into ``mu[:s+1]``.

    ``A[:, tcols[k]]`` are the non-basis columns of G (matrix columns, not positions).
    """
    if s == 0:
        mu[0] = 1.0
    elif s == 1:
        c = tcols[0]
        mu[0] = A[miss[1], c]
        mu[1] = -A[miss[0], c]
    elif s == 2:
        c0 = tcols[0]
        c1 = tcols[1]
        a0, a1, a2 = A[miss[0], c0], A[miss[1], c0], A[miss[2], c0]
        b0, b1, b2 = A[miss[0], c1], A[miss[1], c1], A[miss[2], c1]
        mu[0] = a1 * b2 - a2 * b1
        mu[1] = a2 * b0 - a0 * b2
        mu[2] = a0 * b1 - a1 * b0
    else:
        sign = 1.0
        for i in range(s + 1):
            for r in range(s):
                cc = 0
                for q in range(s + 1):
                    if q == i:
                        continue
                    scratch[r, cc] = A[miss[q], tcols[r]]
                    cc += 1
            mu[i] = sign * _det_inplace(scratch, s)
            sign = -sign


class MarginWork(NamedTuple):
    """Scratch space of :func:`margin_one` for m cables."""

    A: FloatArray  # (6, m + 7)
    basis: IntArray  # (6,)
    nonbasis: IntArray  # (max(m - 6, 1),)
    used: NDArray[np.bool_]  # (m,)
    mu: FloatArray  # (6,)
    tcols: IntArray  # (5,)
    scratch: FloatArray  # (5, 5)
    gram: FloatArray  # (6, 6)
    rows: IntArray  # (6,)


@numba.njit(cache=True, inline="always")
def margin_work(m: int) -> MarginWork:
    """Fresh scratch space of :func:`margin_one` for ``m`` cables."""
    return MarginWork(np.empty((6, m + 7)), np.empty(6, dtype=np.int64),
                      np.empty(max(m - 6, 1), dtype=np.int64), np.empty(m, dtype=np.bool_),
                      np.empty(6), np.empty(5, dtype=np.int64), np.empty((5, 5)),
                      np.empty((6, 6)), np.empty(6, dtype=np.int64))


@numba.njit(cache=True)
def margin_one(
    W: FloatArray,
    centre: FloatArray,
    half: FloatArray,
    tmin: FloatArray,
    tmax: FloatArray,
    inv_length: float,
    sub_s: IntArray,
    sub_miss: IntArray,
    sub_nb: IntArray,
    rank_tol: float,
    work: MarginWork,
) -> tuple[float, int]:
    """Capacity margin (N, scaled units) of one wrench matrix; see the module docstring.

    Parameters
    ----------
    W : (6, m) array
        Wrench matrix, rows ``[F; M]`` in N and N m per N of tension.
    centre, half : (6,) arrays
        Centre and half-widths of the required wrench box (N, N m), unscaled.
    tmin, tmax : (m,) arrays
        Tension bounds, N.
    inv_length : float
        ``1 / L`` (1/m), the factor applied to moment rows.
    sub_s, sub_miss, sub_nb : arrays
        :func:`subset_tables` of m.
    rank_tol : float
        Relative pivot threshold for rank deficiency.
    work : MarginWork
        Scratch space (:func:`margin_work`).

    Returns
    -------
    margin : float
        Capacity margin in N; NaN when rank deficient.
    status : int
        ``STATUS_OK`` or ``STATUS_RANK_DEFICIENT``.
    """
    A, basis, nonbasis, used, mu, tcols, scratch, gram, rows = work
    m = W.shape[1]
    ncol = m + 7
    for i in range(6):
        f = 1.0 if i < 3 else inv_length
        acc = -centre[i]
        for j in range(m):
            A[i, j] = W[i, j] * f
            acc += W[i, j] * 0.5 * (tmin[j] + tmax[j])
        for j in range(6):
            A[i, m + j] = 1.0 if i == j else 0.0
        A[i, m + 6] = acc * f  # W tau_mid - c: offset of the set's centre from the wrench
    for j in range(m):
        used[j] = False
    # Gauss-Jordan with complete pivoting: A -> [B^-1 W | B^-1 | B^-1 c]
    first = 0.0
    for k in range(6):
        best = -1.0
        bi = k
        bj = 0
        for i in range(k, 6):
            for j in range(m):
                if not used[j]:
                    v = abs(A[i, j])
                    if v > best:
                        best = v
                        bi = i
                        bj = j
        if k == 0:
            first = best
        if not (best > rank_tol * first) or not (first > 0.0):
            return np.nan, 1
        if bi != k:
            for j in range(ncol):
                tmp = A[k, j]
                A[k, j] = A[bi, j]
                A[bi, j] = tmp
        used[bj] = True
        basis[k] = bj
        piv = 1.0 / A[k, bj]
        for j in range(ncol):
            A[k, j] *= piv
        A[k, bj] = 1.0
        for i in range(6):
            if i != k:
                f = A[i, bj]
                if f != 0.0:
                    for j in range(ncol):
                        A[i, j] -= f * A[k, j]
                    A[i, bj] = 0.0
    q = 0
    for j in range(m):
        if not used[j]:
            nonbasis[q] = j
            q += 1
    r = m - 6
    # Gram matrix of the rows of B^-1: |n|^2 = mu^T (B^-1 B^-T)[M, M] mu
    for i in range(6):
        for j in range(i, 6):
            acc = 0.0
            for q in range(6):
                acc += A[i, m + q] * A[j, m + q]
            gram[i, j] = acc
            gram[j, i] = acc
    has_box = False
    for i in range(6):
        if half[i] != 0.0:
            has_box = True
    margin = np.inf
    for t in range(sub_s.shape[0]):
        s = sub_s[t]
        for a in range(s + 1):
            rows[a] = sub_miss[t, a]
        # normal in G coordinates, on the missing basis rows (no array views: no refcounts)
        if s == 0:
            mu[0] = 1.0
        elif s == 1:
            c0 = nonbasis[sub_nb[t, 0]]
            mu[0] = A[rows[1], c0]
            mu[1] = -A[rows[0], c0]
        elif s == 2:
            c0 = nonbasis[sub_nb[t, 0]]
            c1 = nonbasis[sub_nb[t, 1]]
            a0, a1, a2 = A[rows[0], c0], A[rows[1], c0], A[rows[2], c0]
            b0, b1, b2 = A[rows[0], c1], A[rows[1], c1], A[rows[2], c1]
            mu[0] = a1 * b2 - a2 * b1
            mu[1] = a2 * b0 - a0 * b2
            mu[2] = a0 * b1 - a1 * b0
        else:
            for a in range(s):
                tcols[a] = nonbasis[sub_nb[t, a]]
            _normal_in_g(A, s, rows, tcols, mu, scratch)
        size = 0.0
        for a in range(s + 1):
            size += abs(mu[a])
        if not (size > 1e-14):
            continue  # degenerate subset: the 5 columns span less than a hyperplane
        # support function h(+-n) = +-n.W tau_mid + sum_j |n.w_j| (tmax_j - tmin_j) / 2
        rho = 0.0
        for a in range(s + 1):  # basis columns in M: n . w = mu_a
            col = basis[rows[a]]
            rho += abs(mu[a]) * (tmax[col] - tmin[col])
        for b in range(r):  # non-basis columns (those in T give ~0)
            col = nonbasis[b]
            c = 0.0
            for a in range(s + 1):
                c += mu[a] * A[rows[a], col]
            rho += abs(c) * (tmax[col] - tmin[col])
        e = 0.0  # n . (W tau_mid - c)
        nn = 0.0
        for a in range(s + 1):
            e += mu[a] * A[rows[a], m + 6]
            for b in range(s + 1):
                nn += mu[a] * mu[b] * gram[rows[a], rows[b]]
        box = 0.0
        if has_box:
            for i in range(6):
                ni = 0.0
                for a in range(s + 1):
                    ni += mu[a] * A[rows[a], m + i]
                box += abs(ni) * half[i] * (1.0 if i < 3 else inv_length)
        if not (nn > 0.0):
            continue
        d = (0.5 * rho - abs(e) - box) / np.sqrt(nn)  # the nearer of the two facets
        if d < margin:
            margin = d
    return margin, 0


@numba.njit(cache=True, parallel=True)
def _margins_of_poses(
    poses: FloatArray,
    centres: FloatArray,
    half: FloatArray,
    base: FloatArray,
    platform: FloatArray,
    pulleys: FloatArray,
    tmin: FloatArray,
    tmax: FloatArray,
    inv_length: float,
    sub_s: IntArray,
    sub_miss: IntArray,
    sub_nb: IntArray,
    rank_tol: float,
    nchunk: int,
    out_margin: FloatArray,
    out_status: NDArray[np.int8],
) -> None:
    n = poses.shape[0]
    m = base.shape[0]
    per_centre = centres.shape[0] > 1
    for c in numba.prange(nchunk):
        lo = c * n // nchunk
        hi = (c + 1) * n // nchunk
        W = np.empty((6, m))
        R = np.empty((3, 3))
        work = margin_work(m)
        for k in range(lo, hi):
            cable_wrench_into(poses[k], base, platform, pulleys, W, R)
            ci = k if per_centre else 0
            val, st = margin_one(W, centres[ci], half, tmin, tmax, inv_length, sub_s, sub_miss,
                                 sub_nb, rank_tol, work)
            out_margin[k] = val
            out_status[k] = st


@numba.njit(cache=True)
def _margins_of_matrices(
    Ws: FloatArray,
    centres: FloatArray,
    half: FloatArray,
    tmin: FloatArray,
    tmax: FloatArray,
    inv_length: float,
    sub_s: IntArray,
    sub_miss: IntArray,
    sub_nb: IntArray,
    rank_tol: float,
    out_margin: FloatArray,
    out_status: NDArray[np.int8],
) -> None:
    n = Ws.shape[0]
    m = Ws.shape[2]
    per_centre = centres.shape[0] > 1
    work = margin_work(m)
    for k in range(n):
        ci = k if per_centre else 0
        val, st = call(margin_one, Ws[k], centres[ci], half, tmin, tmax, inv_length, sub_s,
                       sub_miss, sub_nb, rank_tol, work)
        out_margin[k] = val
        out_status[k] = st


@dataclass(frozen=True)
class MarginResult:
    """Capacity margins of a batch of poses.

    Attributes
    ----------
    margin : (N,) array
        Capacity margin, N (moments divided by ``moment_length``); feasible iff >= 0.
    rank_deficient : (N,) bool array
        Poses where W had rank < 6 (margin settled by LP, never > 0).
    moment_length : float
        The length L (m) used to scale moments.
    """

    margin: FloatArray
    rank_deficient: BoolArray
    moment_length: float

    @property
    def feasible(self) -> BoolArray:
        """``margin >= 0``."""
        return np.asarray(self.margin >= 0.0)


def _as_centres(centres: ArrayLike, n: int) -> FloatArray:
    c = np.ascontiguousarray(np.atleast_2d(np.asarray(centres, dtype=np.float64)))
    if c.shape[1] != 6 or c.shape[0] not in (1, n):
        raise ValueError(f"centres must be (6,), (1, 6) or ({n}, 6), got {c.shape}")
    return c


def _as_half(half_widths: ArrayLike | None) -> FloatArray:
    if half_widths is None:
        return np.zeros(6)
    h = np.ascontiguousarray(np.abs(np.asarray(half_widths, dtype=np.float64)).reshape(6))
    return h


def _settle_rank_deficient(
    Ws: FloatArray,
    centres: FloatArray,
    half: FloatArray,
    tmin: FloatArray,
    tmax: FloatArray,
    length: float,
    tol: float,
) -> FloatArray:
    """Margins of rank-deficient W by LP: 0 if every corner is reachable, else -L_inf distance."""
    from cdpr_cli.workspace.oracle import box_corners, linf_distance

    scale = np.array([1.0, 1.0, 1.0, 1.0 / length, 1.0 / length, 1.0 / length])
    out = np.empty(Ws.shape[0])
    for k in range(Ws.shape[0]):
        c = centres[k] if centres.shape[0] > 1 else centres[0]
        worst = 0.0
        for w in box_corners(c, half):
            worst = max(worst, linf_distance(Ws[k] * scale[:, None], w * scale, tmin, tmax))
        out[k] = 0.0 if worst <= tol else -worst
    return out


def capacity_margin(
    poses: ArrayLike,
    robot: WorkspaceRobot,
    centres: ArrayLike | None = None,
    half_widths: ArrayLike | None = None,
    *,
    tension_bounds: tuple[ArrayLike, ArrayLike] | None = None,
    rank_tol: float = RANK_TOL,
    settle: bool = True,
    parallel: bool = True,
) -> MarginResult:
    """Capacity margins of poses (compiled; parallel over the numba thread pool unless
    ``parallel`` is False).

    Parameters
    ----------
    poses : (N, 6) array
        Platform poses ``[x, y, z, phi_x, phi_y, phi_z]`` (m, rad).
    robot : WorkspaceRobot
        Geometry, bounds, mass and the moment length L.
    centres : (6,) or (N, 6) array, optional
        Centre of the required wrench box (world frame, N and N m), one for all
        poses or one per pose. Default: the static wrench ``-P`` of ``robot`` (per
        pose when its centre of mass is off the origin).
    half_widths : (6,) array, optional
        Half-widths of the required box (N, N m); default zero.
    tension_bounds : (min, max), optional
        Override the robot's tension bounds (N), e.g. ``(0, 1)`` for wrench closure.
    rank_tol : float
        Relative pivot threshold below which W counts as rank deficient.
    settle : bool
        Resolve rank-deficient poses by LP (default); if False they stay NaN.
    parallel : bool
        Use the parallel kernel (default). False computes the same margins with the serial
        kernel, which compiles in a fraction of the time: for a few thousand poses, as in a
        path check before a run, the compile is most of the cost.

    Returns
    -------
    MarginResult
        Margins in N (moments divided by ``robot.moment_length``).

    Notes
    -----
    The number of threads is numba's current setting (see
    :func:`cdpr_cli.workspace.grid.numba_threads`); results do not depend on it.
    """
    P = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 6))
    n = P.shape[0]
    c = _as_centres(robot.static_wrench(P) if centres is None else centres, n)
    h = _as_half(half_widths)
    if tension_bounds is None:
        tmin, tmax = robot.tension_min, robot.tension_max
    else:
        m = robot.n_cables
        tmin = np.ascontiguousarray(np.broadcast_to(np.asarray(tension_bounds[0], float), (m,)))
        tmax = np.ascontiguousarray(np.broadcast_to(np.asarray(tension_bounds[1], float), (m,)))
    tables = subset_tables(robot.n_cables)
    margin = np.empty(n)
    status = np.empty(n, dtype=np.int8)
    if n and parallel:
        _margins_of_poses(P, c, h, robot.base, robot.platform, robot.pulleys, tmin, tmax,
                          1.0 / robot.moment_length, tables.s, tables.missing, tables.nonbasis,
                          float(rank_tol), min(n, 16 * numba.get_num_threads()), margin, status)
    elif n:
        _margins_of_matrices(cable_wrench_matrices(P, robot.base, robot.platform,
                                                   robot.pulleys),
                             c, h, tmin, tmax, 1.0 / robot.moment_length, tables.s,
                             tables.missing, tables.nonbasis, float(rank_tol), margin, status)
    bad = status == STATUS_RANK_DEFICIENT
    if settle and np.any(bad):
        idx = np.flatnonzero(bad)
        Ws = cable_wrench_matrices(P[idx], robot.base, robot.platform, robot.pulleys)
        cc = c[idx] if c.shape[0] > 1 else c
        tol = boundary_band(tmin, tmax)
        margin[idx] = _settle_rank_deficient(Ws, cc, h, tmin, tmax, robot.moment_length, tol)
    return MarginResult(margin, bad, robot.moment_length)


def margin_of_matrices(
    Ws: ArrayLike,
    centres: ArrayLike,
    tension_min: ArrayLike,
    tension_max: ArrayLike,
    half_widths: ArrayLike | None = None,
    *,
    moment_length: float = 1.0,
    rank_tol: float = RANK_TOL,
    settle: bool = True,
) -> MarginResult:
    """Capacity margins of given wrench matrices (serial; for tests and small problems).

    Parameters
    ----------
    Ws : (N, 6, m) or (6, m) array
        Wrench matrices (N, N m per N of tension).
    centres : (6,) or (N, 6) array
        Centres of the required wrench boxes, N and N m.
    tension_min, tension_max : scalar or (m,) arrays
        Tension bounds, N.
    half_widths : (6,) array, optional
        Half-widths of the required box, N and N m.
    moment_length : float
        L (m): moments are divided by it before distances are taken.
    rank_tol : float
        Relative pivot threshold for rank deficiency.
    settle : bool
        Resolve rank-deficient matrices by LP.

    Returns
    -------
    MarginResult
    """
    W = np.ascontiguousarray(np.asarray(Ws, dtype=np.float64))
    if W.ndim == 2:
        W = W[None]
    n, six, m = W.shape
    if six != 6 or m < 6:
        raise ValueError(f"wrench matrices must be (N, 6, m >= 6), got {W.shape}")
    c = _as_centres(centres, n)
    h = _as_half(half_widths)
    tmin = np.ascontiguousarray(np.broadcast_to(np.asarray(tension_min, float), (m,)))
    tmax = np.ascontiguousarray(np.broadcast_to(np.asarray(tension_max, float), (m,)))
    tables = subset_tables(m)
    margin = np.empty(n)
    status = np.empty(n, dtype=np.int8)
    _margins_of_matrices(W, c, h, tmin, tmax, 1.0 / moment_length, tables.s, tables.missing,
                         tables.nonbasis, float(rank_tol), margin, status)
    bad = status == STATUS_RANK_DEFICIENT
    if settle and np.any(bad):
        idx = np.flatnonzero(bad)
        cc = c[idx] if c.shape[0] > 1 else c
        tol = boundary_band(tmin, tmax)
        margin[idx] = _settle_rank_deficient(W[idx], cc, h, tmin, tmax, moment_length, tol)
    return MarginResult(margin, bad, float(moment_length))


def closure_margin(poses: ArrayLike, robot: WorkspaceRobot) -> MarginResult:
    """Wrench-closure margin: capacity margin of the zero wrench with tensions in [0, 1].

    The origin is interior to ``{W tau : 0 <= tau <= 1}`` iff rank W = 6 and
    ``W tau = 0`` has a strictly positive solution (the columns positively span
    R^6), so wrench closure holds iff this margin is > 0 (beyond the band
    ``1e-9 m``). It is dimensionless (N per N of tension; moments divided by L);
    rank-deficient poses get 0.

    Parameters
    ----------
    poses : (N, 6) array
        Poses (m, rad).
    robot : WorkspaceRobot
        Geometry (tension bounds and mass are ignored).

    Returns
    -------
    MarginResult
    """
    res = capacity_margin(poses, robot, centres=np.zeros(6), tension_bounds=(0.0, 1.0),
                          settle=False)
    margin = np.where(res.rank_deficient, 0.0, res.margin)
    return MarginResult(margin, res.rank_deficient, res.moment_length)


def closure_tolerance(robot: WorkspaceRobot) -> float:
    """Boundary band of the closure margin: ``1e-9 * m`` (dimensionless)."""
    return 1e-9 * robot.n_cables
