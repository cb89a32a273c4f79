"""Cable interference: cable-cable distances, cables through the platform, cables on obstacles.

Geometry
--------
Every cable is modelled as the straight segment from its *start* to its *end*, world
frame, m:

- start: the base point ``C_i`` of an ideal cable, or the point where a cable leaves its
  swivel pulley (``L`` of :mod:`cdpr_cli.model.geometry`, which depends on the pose);
- end: the platform point ``D_i = R D_i,s + lambda``, ``R = Rz Ry Rx`` (eq. 4).

The rotation and the pulley geometry are those of :mod:`cdpr_cli.model.geometry`
(:func:`~cdpr_cli.model.geometry.rotation_into`, ``_pulley_cable``); nothing is
re-derived here.

Three checks, each with its own bit in the returned code:

- ``CABLE_CABLE`` (1): the distance between the centre lines of two cables is at most
  the cable diameter ``d`` (``robot.cable_diameter``, m). With ``d = 0`` (the default)
  only cables that touch or cross count. Pairs that share an end point by design (the
  same base point, or the same platform point) are skipped: they always meet there.
- ``CABLE_PLATFORM`` (2): a cable passes through the interior of the platform, taken as
  the convex hull of the platform's attachment points (the only body geometry every
  scenario has; ``platform.size`` is optional and describes the inertia, not the shape).
  The hull is shrunk by ``HULL_TOL`` so that a cable leaving its attachment vertex
  outwards, or running along a face, does not count. A planar set of attachment points
  (a flat plate) has no interior: a straight cable ending on the plate's plane can only
  cross it at its end, so the check is off for such robots.
- ``CABLE_OBSTACLE`` (4): the distance from a cable's centre line to an obstacle
  (axis-aligned box or sphere, ``environment.obstacles``) is at most ``d / 2``.

Distances are exact (closed form, no sampling): segment-segment by minimising the convex
quadratic over the unit square (interior critical point, else the best of the four edge
point-segment distances); segment-box by splitting the segment where it crosses the box's
planes, so that the squared distance is one quadratic per piece.

All kernels are compiled with numba (``cache=True``); :func:`interference_of_poses` runs in
parallel over numba's thread pool, every pose independently (results do not depend on the
number of threads).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.geometry import _pulley_cable, rotation_into

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

CABLE_CABLE = 1
"""Code bit: two cables closer than the cable diameter."""
CABLE_PLATFORM = 2
"""Code bit: a cable through the platform's convex hull."""
CABLE_OBSTACLE = 4
"""Code bit: a cable closer than half a diameter to an obstacle."""

HULL_TOL = 1e-9
"""The platform hull is shrunk by this much (m) before the cable-platform test."""
SHARED_TOL = 1e-9
"""Two cables whose base (or platform) points are closer than this (m) share that end."""


# --- closed-form distances -------------------------------------------------------------------


@numba.njit(cache=True, **NO_REFCOUNTS)
def _point_segment_sq(px: float, py: float, pz: float, ax: float, ay: float, az: float,
                      dx: float, dy: float, dz: float, dd: float) -> float:
    """Squared distance from point P to the segment A + t d, t in [0, 1] (``dd = d.d``)."""
    wx, wy, wz = px - ax, py - ay, pz - az
    t = 0.0
    if dd > 0.0:
        t = (wx * dx + wy * dy + wz * dz) / dd
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    ex, ey, ez = wx - t * dx, wy - t * dy, wz - t * dz
    return ex * ex + ey * ey + ez * ez


@numba.njit(cache=True, **NO_REFCOUNTS)
def segment_distance_kernel(p0: FloatArray, p1: FloatArray, q0: FloatArray,
                            q1: FloatArray) -> float:
    """Distance (m) between the segments ``[p0, p1]`` and ``[q0, q1]`` (3-vectors, m).

    ``f(s, t) = |p0 + s d1 - q0 - t d2|^2`` is convex on the unit square: its minimum is
    the unconstrained critical point when that lies inside (and the lines are not
    parallel), else on an edge, where it is a point-segment distance.
    """
    d1x, d1y, d1z = p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]
    d2x, d2y, d2z = q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]
    rx, ry, rz = p0[0] - q0[0], p0[1] - q0[1], p0[2] - q0[2]
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    b = d1x * d2x + d1y * d2y + d1z * d2z
    c = d1x * rx + d1y * ry + d1z * rz
    f = d2x * rx + d2y * ry + d2z * rz
    denom = a * e - b * b
    best = np.inf
    if denom > 1e-12 * a * e and a > 0.0 and e > 0.0:
        s = (b * f - c * e) / denom
        t = (a * f - b * c) / denom
        if 0.0 < s < 1.0 and 0.0 < t < 1.0:
            ex = rx + s * d1x - t * d2x
            ey = ry + s * d1y - t * d2y
            ez = rz + s * d1z - t * d2z
            # the critical point of a convex function: the global minimum
            return float(np.sqrt(max(ex * ex + ey * ey + ez * ez, 0.0)))
    # the four edges: s = 0, s = 1 (an end of p against segment q) and t = 0, t = 1
    v = _point_segment_sq(p0[0], p0[1], p0[2], q0[0], q0[1], q0[2], d2x, d2y, d2z, e)
    best = min(best, v)
    v = _point_segment_sq(p1[0], p1[1], p1[2], q0[0], q0[1], q0[2], d2x, d2y, d2z, e)
    best = min(best, v)
    v = _point_segment_sq(q0[0], q0[1], q0[2], p0[0], p0[1], p0[2], d1x, d1y, d1z, a)
    best = min(best, v)
    v = _point_segment_sq(q1[0], q1[1], q1[2], p0[0], p0[1], p0[2], d1x, d1y, d1z, a)
    best = min(best, v)
    return float(np.sqrt(max(best, 0.0)))


@numba.njit(cache=True, **NO_REFCOUNTS)
def segment_box_distance_kernel(p0: FloatArray, p1: FloatArray, lo: FloatArray,
                                hi: FloatArray, ts: FloatArray) -> float:
    """Distance (m) from the segment ``[p0, p1]`` to the box ``[lo, hi]`` (0 if they meet).

    The segment is cut where a coordinate crosses a face plane (at most 6 cuts, ``ts``
    is (8,) scratch); on each piece every axis is either inside its slab or beyond one
    fixed face, so the squared distance is a quadratic in t, minimised in closed form.
    """
    n = 0
    ts[n] = 0.0
    n += 1
    ts[n] = 1.0
    n += 1
    for a in range(3):
        d = p1[a] - p0[a]
        if d != 0.0:
            for plane in (lo[a], hi[a]):
                t = (plane - p0[a]) / d
                if 0.0 < t < 1.0:
                    ts[n] = t
                    n += 1
    # insertion sort of ts[:n]
    for i in range(1, n):
        v = ts[i]
        j = i - 1
        while j >= 0 and ts[j] > v:
            ts[j + 1] = ts[j]
            j -= 1
        ts[j + 1] = v
    best = np.inf
    for k in range(n - 1):
        ta, tb = ts[k], ts[k + 1]
        tm = 0.5 * (ta + tb)
        qa = 0.0
        qb = 0.0
        qc = 0.0
        for a in range(3):
            d = p1[a] - p0[a]
            x = p0[a] + tm * d
            if x < lo[a]:
                off = p0[a] - lo[a]
            elif x > hi[a]:
                off = p0[a] - hi[a]
            else:
                continue
            qa += d * d
            qb += 2.0 * d * off
            qc += off * off
        t = ta  # qa = 0: no axis is active or moving, the distance is constant
        if qa > 0.0:
            t = min(max(-qb / (2.0 * qa), ta), tb)
        v = (qa * t + qb) * t + qc
        best = min(best, v)
    return float(np.sqrt(max(best, 0.0)))


# --- per pose ----------------------------------------------------------------------------------


@numba.njit(cache=True, **NO_REFCOUNTS)
def cable_ends_into(pose: FloatArray, base: FloatArray, platform: FloatArray,
                    pulleys: FloatArray, ends: FloatArray, R: FloatArray) -> None:
    """Write the cable segments at ``pose`` into ``ends`` (m, 6): start (3) and end (3), world.

    The start is ``base[i]`` for an ideal cable, the pulley's leave point for a pulley
    cable (``pulleys[i, 0] > 0``), computed by :mod:`cdpr_cli.model.geometry`.
    """
    rotation_into(pose[3:6], R)
    has_pulleys = pulleys.shape[0] > 0
    for i in range(base.shape[0]):
        r0 = R[0, 0] * platform[i, 0] + R[0, 1] * platform[i, 1] + R[0, 2] * platform[i, 2]
        r1 = R[1, 0] * platform[i, 0] + R[1, 1] * platform[i, 1] + R[1, 2] * platform[i, 2]
        r2 = R[2, 0] * platform[i, 0] + R[2, 1] * platform[i, 1] + R[2, 2] * platform[i, 2]
        d0, d1, d2 = r0 + pose[0], r1 + pose[1], r2 + pose[2]
        if has_pulleys and pulleys[i, 0] > 0.0:
            s, _, u0, u1, u2 = _pulley_cable(d0, d1, d2, pulleys[i])
            ends[i, 0], ends[i, 1], ends[i, 2] = d0 + s * u0, d1 + s * u1, d2 + s * u2
        else:
            ends[i, 0], ends[i, 1], ends[i, 2] = base[i, 0], base[i, 1], base[i, 2]
        ends[i, 3], ends[i, 4], ends[i, 5] = d0, d1, d2


@numba.njit(cache=True, **NO_REFCOUNTS)
def _inside_hull(pose: FloatArray, R: FloatArray, ends: FloatArray, i: int,
                 normals: FloatArray, offsets: FloatArray) -> bool:
    """Does cable i pass through the interior of the (shrunk) hull ``normals x <= offsets``
    (platform frame)? Cyrus-Beck clipping of the segment in the platform frame."""
    # segment in the platform frame: x(t) = a + t (b - a), a = R^T (start - p), b = R^T (end - p)
    w0, w1, w2 = ends[i, 0] - pose[0], ends[i, 1] - pose[1], ends[i, 2] - pose[2]
    a0 = R[0, 0] * w0 + R[1, 0] * w1 + R[2, 0] * w2
    a1 = R[0, 1] * w0 + R[1, 1] * w1 + R[2, 1] * w2
    a2 = R[0, 2] * w0 + R[1, 2] * w1 + R[2, 2] * w2
    w0, w1, w2 = ends[i, 3] - pose[0], ends[i, 4] - pose[1], ends[i, 5] - pose[2]
    b0 = R[0, 0] * w0 + R[1, 0] * w1 + R[2, 0] * w2
    b1 = R[0, 1] * w0 + R[1, 1] * w1 + R[2, 1] * w2
    b2 = R[0, 2] * w0 + R[1, 2] * w1 + R[2, 2] * w2
    e0, e1, e2 = b0 - a0, b1 - a1, b2 - a2
    t_in, t_out = 0.0, 1.0
    for f in range(normals.shape[0]):
        num = offsets[f] - (normals[f, 0] * a0 + normals[f, 1] * a1 + normals[f, 2] * a2)
        den = normals[f, 0] * e0 + normals[f, 1] * e1 + normals[f, 2] * e2
        if den == 0.0:
            if num <= 0.0:
                return False
        elif den > 0.0:
            t_out = min(t_out, num / den)
        else:
            t_in = max(t_in, num / den)
        if t_in >= t_out:
            return False
    return t_out > t_in


@numba.njit(cache=True, **NO_REFCOUNTS)
def interference_one(pose: FloatArray, base: FloatArray, platform: FloatArray,
                     pulleys: FloatArray, skip: BoolArray, diameter: float,
                     hull_normals: FloatArray, hull_offsets: FloatArray, spheres: FloatArray,
                     boxes: FloatArray, ends: FloatArray, R: FloatArray, ts: FloatArray,
                     pair: IntArray) -> tuple[float, int]:
    """Interference at one pose.

    Parameters
    ----------
    pose : (6,) array
        m, rad.
    base, platform : (m, 3) arrays
        ``C_i`` (world) and ``D_i,s`` (platform frame), m.
    pulleys : (m, 7) or (0, 7) array
        Pulley table of :mod:`cdpr_cli.model.geometry`.
    skip : (m, m) bool array
        Pairs not checked (they share an end point).
    diameter : float
        Cable diameter d, m.
    hull_normals, hull_offsets : (F, 3), (F,) arrays
        Platform hull ``n . x <= h`` (platform frame, shrunk), F = 0 for no check.
    spheres : (S, 4) array
        Centre (m, world) and radius (m).
    boxes : (B, 6) array
        ``min`` (3) and ``max`` (3), m, world.
    ends, R, ts : scratch (m, 6), (3, 3), (8,).
    pair : (2,) int64 array
        Output: the closest checked pair (-1, -1 if none).

    Returns
    -------
    distance : float
        Smallest centre-line distance over the checked pairs, m (inf if none).
    code : int
        Bits ``CABLE_CABLE | CABLE_PLATFORM | CABLE_OBSTACLE`` of the checks that fail.
    """
    cable_ends_into(pose, base, platform, pulleys, ends, R)
    m = base.shape[0]
    best = np.inf
    pair[0] = -1
    pair[1] = -1
    for i in range(m):
        for j in range(i + 1, m):
            if skip[i, j]:
                continue
            # the gap between the two bounding boxes is a lower bound of the distance
            gap2 = 0.0
            for a in range(3):
                lo_i, hi_i = min(ends[i, a], ends[i, a + 3]), max(ends[i, a], ends[i, a + 3])
                lo_j, hi_j = min(ends[j, a], ends[j, a + 3]), max(ends[j, a], ends[j, a + 3])
                g = max(lo_i - hi_j, lo_j - hi_i, 0.0)
                gap2 += g * g
            if gap2 >= best * best:
                continue
            dist = segment_distance_kernel(ends[i, 0:3], ends[i, 3:6], ends[j, 0:3],
                                           ends[j, 3:6])
            if dist < best:
                best = dist
                pair[0] = i
                pair[1] = j
    code = 0
    if best <= diameter:
        code |= CABLE_CABLE
    if hull_normals.shape[0] > 0:
        for i in range(m):
            if _inside_hull(pose, R, ends, i, hull_normals, hull_offsets):
                code |= CABLE_PLATFORM
                break
    radius = 0.5 * diameter
    hit = False
    for i in range(m):
        if hit:
            break
        ax, ay, az = ends[i, 0], ends[i, 1], ends[i, 2]
        dx, dy, dz = ends[i, 3] - ax, ends[i, 4] - ay, ends[i, 5] - az
        dd = dx * dx + dy * dy + dz * dz
        for k in range(spheres.shape[0]):
            lim = spheres[k, 3] + radius
            gap2 = 0.0
            for a in range(3):
                lo_, hi_ = min(ends[i, a], ends[i, a + 3]), max(ends[i, a], ends[i, a + 3])
                g = max(lo_ - spheres[k, a], spheres[k, a] - hi_, 0.0)
                gap2 += g * g
            if gap2 > lim * lim:
                continue
            if _point_segment_sq(spheres[k, 0], spheres[k, 1], spheres[k, 2], ax, ay, az,
                                 dx, dy, dz, dd) <= lim * lim:
                hit = True
                break
        if not hit:
            for k in range(boxes.shape[0]):
                gap2 = 0.0
                for a in range(3):
                    lo_ = min(ends[i, a], ends[i, a + 3])
                    hi_ = max(ends[i, a], ends[i, a + 3])
                    g = max(lo_ - boxes[k, a + 3], boxes[k, a] - hi_, 0.0)
                    gap2 += g * g
                if gap2 > radius * radius:
                    continue
                if segment_box_distance_kernel(ends[i, 0:3], ends[i, 3:6], boxes[k, 0:3],
                                               boxes[k, 3:6], ts) <= radius:
                    hit = True
                    break
    if hit:
        code |= CABLE_OBSTACLE
    return best, code


@numba.njit(cache=True, parallel=True)
def _interference_of_poses(poses: FloatArray, base: FloatArray, platform: FloatArray,
                           pulleys: FloatArray, skip: BoolArray, diameter: float,
                           hull_normals: FloatArray, hull_offsets: FloatArray,
                           spheres: FloatArray, boxes: FloatArray, nchunk: int,
                           out_distance: FloatArray, out_pair: IntArray,
                           out_code: NDArray[np.int8]) -> None:
    n = poses.shape[0]
    m = base.shape[0]
    for c in numba.prange(nchunk):
        lo = c * n // nchunk
        hi = (c + 1) * n // nchunk
        ends = np.empty((m, 6))
        R = np.empty((3, 3))
        ts = np.empty(8)
        pair = np.empty(2, dtype=np.int64)
        for k in range(lo, hi):
            dist, code = interference_one(poses[k], base, platform, pulleys, skip, diameter,
                                          hull_normals, hull_offsets, spheres, boxes, ends, R,
                                          ts, pair)
            out_distance[k] = dist
            out_pair[k, 0] = pair[0]
            out_pair[k, 1] = pair[1]
            out_code[k] = code


# --- Python API ----------------------------------------------------------------------------------


def _points(values: ArrayLike, name: str) -> FloatArray:
    arr = np.ascontiguousarray(values, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must be an (m, 3) array, got shape {arr.shape}")
    return arr


def platform_hull(platform: ArrayLike, shrink: float = HULL_TOL) -> tuple[FloatArray, FloatArray]:
    """Half-spaces ``n . x <= h`` (F, 3), (F,) of the convex hull of the platform points
    (platform frame, m), shrunk by ``shrink`` (m); (0, 3), (0,) when the points are planar
    (or fewer than 4), where no cable can pass through the platform."""
    from scipy.spatial import ConvexHull, QhullError

    pts = _points(platform, "platform")
    centred = pts - pts.mean(axis=0)
    scale = float(np.max(np.abs(centred))) if pts.size else 0.0
    if pts.shape[0] < 4 or scale == 0.0 or np.linalg.matrix_rank(centred, tol=1e-9 * scale) < 3:
        return np.zeros((0, 3)), np.zeros(0)
    try:
        hull = ConvexHull(pts)
    except QhullError:  # pragma: no cover - rank checked above
        return np.zeros((0, 3)), np.zeros(0)
    eq = np.asarray(hull.equations)  # n . x + c <= 0 inside, |n| = 1
    return np.ascontiguousarray(eq[:, :3]), np.ascontiguousarray(-eq[:, 3] - shrink)


def shared_end_pairs(base: ArrayLike, platform: ArrayLike, pulleys: ArrayLike | None = None,
                     tol: float = SHARED_TOL) -> BoolArray:
    """(m, m) bool: pairs of cables with the same base point (pulley entry point for pulley
    cables) or the same platform point, within ``tol`` (m). They meet there by design."""
    b = _points(base, "base").copy()
    p = _points(platform, "platform")
    table = np.zeros((0, 7)) if pulleys is None else np.asarray(pulleys, dtype=np.float64)
    if table.shape[0]:
        with_pulley = table[:, 0] > 0
        b[with_pulley] = table[with_pulley, 4:7]
    same_b = np.linalg.norm(b[:, None, :] - b[None, :, :], axis=2) < tol
    same_p = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=2) < tol
    return np.ascontiguousarray(same_b | same_p)


def interference_requested(scenario: Any) -> bool:
    """Whether a validated scenario asks for interference checks: it sets
    ``robot.cable_diameter > 0`` or ``environment.obstacles``.

    With the default diameter 0 only cables that touch or cross exactly would count, and
    the paper's case 1 has two cables crossing whenever its platform is at x = 1 m (most
    of its path): the preflight and the run's interference record stay off then.
    """
    env = getattr(scenario, "environment", None)
    return bool(float(getattr(scenario.robot, "cable_diameter", 0.0)) > 0
                or (env is not None and env.obstacles))


@dataclass(frozen=True)
class InterferenceModel:
    """What the interference checks need, as arrays.

    Attributes
    ----------
    base : (m, 3) array
        Base points ``C_i``, world frame, m.
    platform : (m, 3) array
        Platform points ``D_i,s``, platform frame, m.
    pulleys : (m, 7) or (0, 7) array
        Pulley table of :mod:`cdpr_cli.model.geometry`.
    diameter : float
        Cable diameter d, m (>= 0).
    spheres : (S, 4) array
        Spherical obstacles: centre (world, m) and radius (m).
    boxes : (B, 6) array
        Axis-aligned box obstacles: ``min`` and ``max`` corners, world, m.
    platform_check : bool
        Test cables against the platform's convex hull (default True).
    obstacle_ids : tuple of int
        The index in ``environment.obstacles`` of each sphere, then of each box (default
        spheres 0..S-1, then boxes S..S+B-1); used in messages.
    """

    base: FloatArray
    platform: FloatArray
    pulleys: FloatArray = field(default_factory=lambda: np.zeros((0, 7)))
    diameter: float = 0.0
    spheres: FloatArray = field(default_factory=lambda: np.zeros((0, 4)))
    boxes: FloatArray = field(default_factory=lambda: np.zeros((0, 6)))
    platform_check: bool = True
    obstacle_ids: tuple[int, ...] = ()
    skip: BoolArray = field(init=False)
    hull_normals: FloatArray = field(init=False)
    hull_offsets: FloatArray = field(init=False)

    def __post_init__(self) -> None:
        base = _points(self.base, "base")
        platform = _points(self.platform, "platform")
        if base.shape != platform.shape:
            raise ValueError("base and platform must have the same shape")
        pulleys = np.ascontiguousarray(self.pulleys, dtype=np.float64).reshape(-1, 7)
        if pulleys.shape[0] not in (0, base.shape[0]):
            raise ValueError(f"pulleys must be (0, 7) or ({base.shape[0]}, 7)")
        if not (float(self.diameter) >= 0.0):
            raise ValueError(f"cable diameter must be >= 0 m, got {self.diameter}")
        object.__setattr__(self, "base", base)
        object.__setattr__(self, "platform", platform)
        object.__setattr__(self, "pulleys", pulleys)
        object.__setattr__(self, "diameter", float(self.diameter))
        object.__setattr__(self, "spheres",
                           np.ascontiguousarray(self.spheres, dtype=np.float64).reshape(-1, 4))
        object.__setattr__(self, "boxes",
                           np.ascontiguousarray(self.boxes, dtype=np.float64).reshape(-1, 6))
        object.__setattr__(self, "skip", shared_end_pairs(base, platform, pulleys))
        n_obstacles = self.spheres.shape[0] + self.boxes.shape[0]
        if not self.obstacle_ids:
            object.__setattr__(self, "obstacle_ids", tuple(range(n_obstacles)))
        elif len(self.obstacle_ids) != n_obstacles:
            raise ValueError("obstacle_ids must name every sphere and box")
        if self.platform_check:
            n, h = platform_hull(platform)
        else:
            n, h = np.zeros((0, 3)), np.zeros(0)
        object.__setattr__(self, "hull_normals", n)
        object.__setattr__(self, "hull_offsets", h)

    @property
    def n_cables(self) -> int:
        """Number of cables m."""
        return int(self.base.shape[0])

    @classmethod
    def from_scenario(cls, scenario: Any) -> InterferenceModel:
        """From a validated :class:`cdpr_cli.scenario.models.Scenario`: its cables, pulleys,
        ``robot.cable_diameter`` and ``environment.obstacles``."""
        from cdpr_cli.model.geometry import no_pulleys, pulley_table

        robot = scenario.robot
        cables = robot.cables
        if all(c.pulley is None for c in cables):
            pulleys = no_pulleys()
        else:  # the table of cdpr_cli.sim.runner.pulley_array, built here to keep the layers
            pulleys = pulley_table(
                [0.0 if c.pulley is None else c.pulley.radius for c in cables],
                [(0.0, 0.0, 1.0) if c.pulley is None else c.pulley.axis for c in cables],
                [c.base if c.pulley is None or c.pulley.point is None else c.pulley.point
                 for c in cables])
        spheres: list[list[float]] = []
        boxes: list[list[float]] = []
        sphere_ids: list[int] = []
        box_ids: list[int] = []
        env = getattr(scenario, "environment", None)
        for k, ob in enumerate(env.obstacles if env is not None else ()):
            if ob.type == "sphere":
                spheres.append([*ob.center, ob.radius])
                sphere_ids.append(k)
            else:
                boxes.append([*ob.min, *ob.max])
                box_ids.append(k)
        return cls(
            base=np.array([c.base for c in robot.cables], dtype=np.float64),
            platform=np.array([c.platform for c in robot.cables], dtype=np.float64),
            pulleys=pulleys,
            diameter=float(getattr(robot, "cable_diameter", 0.0)),
            spheres=np.array(spheres, dtype=np.float64).reshape(-1, 4),
            boxes=np.array(boxes, dtype=np.float64).reshape(-1, 6),
            obstacle_ids=tuple(sphere_ids + box_ids),
        )


@dataclass(frozen=True)
class InterferenceResult:
    """Interference at a batch of poses.

    Attributes
    ----------
    distance : (N,) array
        Smallest centre-line distance between two checked cables, m (inf if no pair).
    pair : (N, 2) int64 array
        The two cables (0-based) at that distance.
    code : (N,) int8 array
        Failing checks: bits ``CABLE_CABLE``, ``CABLE_PLATFORM``, ``CABLE_OBSTACLE``.
    diameter : float
        The cable diameter used, m.
    """

    distance: FloatArray
    pair: IntArray
    code: NDArray[np.int8]
    diameter: float

    @property
    def free(self) -> BoolArray:
        """(N,): no check fails."""
        return np.asarray(self.code == 0)

    @property
    def clearance(self) -> FloatArray:
        """(N,): ``distance - diameter``, m; <= 0 where two cables collide."""
        return np.asarray(self.distance - self.diameter)

    @property
    def n_colliding(self) -> int:
        """Poses where any check fails."""
        return int(np.count_nonzero(self.code))


def interference_of_poses(poses: ArrayLike, model: InterferenceModel) -> InterferenceResult:
    """Interference checks at many poses (compiled, parallel over numba's thread pool).

    Parameters
    ----------
    poses : (N, 6) array
        ``[x, y, z, phi_x, phi_y, phi_z]``, m and rad.
    model : InterferenceModel

    Returns
    -------
    InterferenceResult
    """
    P = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 6))
    n = P.shape[0]
    dist = np.empty(n)
    pair = np.empty((n, 2), dtype=np.int64)
    code = np.empty(n, dtype=np.int8)
    if n:
        _interference_of_poses(P, model.base, model.platform, model.pulleys, model.skip,
                               model.diameter, model.hull_normals, model.hull_offsets,
                               model.spheres, model.boxes, min(n, 16 * numba.get_num_threads()),
                               dist, pair, code)
    return InterferenceResult(dist, pair, code, model.diameter)


@dataclass(frozen=True)
class PathInterference:
    """Interference along a pose series (a run's recorded poses, or a reference path).

    Attributes
    ----------
    min_distance : (n,) array
        Smallest cable-cable centre-line distance per sample, m.
    pair : (n, 2) int64 array
        The two cables (0-based) at that distance.
    code : (n,) int8 array
        Failing checks per sample (bits as :class:`InterferenceResult`).
    n_colliding : int
        Samples where any check fails.
    """

    min_distance: FloatArray
    pair: IntArray
    code: NDArray[np.int8]
    n_colliding: int


def path_interference(poses: ArrayLike, model: InterferenceModel) -> PathInterference:
    """Minimum cable-cable distance (m) per sample and the number of colliding samples.

    Parameters
    ----------
    poses : (n, 6) array
        The pose series, m and rad (e.g. the ``pose`` dataset of a results file).
    model : InterferenceModel
        :meth:`InterferenceModel.from_scenario` of the run's scenario.
    """
    res = interference_of_poses(poses, model)
    return PathInterference(res.distance, res.pair, res.code, res.n_colliding)


def segment_distance(p0: ArrayLike, p1: ArrayLike, q0: ArrayLike, q1: ArrayLike) -> float:
    """Distance (m) between the segments ``[p0, p1]`` and ``[q0, q1]`` (points in m)."""
    def v(x: ArrayLike) -> FloatArray:
        return np.ascontiguousarray(np.asarray(x, dtype=np.float64).reshape(3))

    return float(segment_distance_kernel(v(p0), v(p1), v(q0), v(q1)))


def segment_box_distance(p0: ArrayLike, p1: ArrayLike, lower: ArrayLike,
                         upper: ArrayLike) -> float:
    """Distance (m) from the segment ``[p0, p1]`` to the box ``[lower, upper]`` (m)."""
    def v(x: ArrayLike) -> FloatArray:
        return np.ascontiguousarray(np.asarray(x, dtype=np.float64).reshape(3))

    return float(segment_box_distance_kernel(v(p0), v(p1), v(lower), v(upper), np.empty(8)))


def cable_segments(pose: ArrayLike, model: InterferenceModel) -> FloatArray:
    """The cable segments (m, 6) at one pose: start (3) and end (3), world frame, m."""
    ends = np.empty((model.n_cables, 6))
    cable_ends_into(np.ascontiguousarray(pose, dtype=np.float64).reshape(6), model.base,
                    model.platform, model.pulleys, ends, np.empty((3, 3)))
    return ends


def describe_code(code: int) -> str:
    """Human-readable list of the failing checks of a code."""
    names = [name for bit, name in ((CABLE_CABLE, "cable-cable"),
                                    (CABLE_PLATFORM, "cable-platform"),
                                    (CABLE_OBSTACLE, "cable-obstacle")) if code & bit]
    return ", ".join(names) if names else "none"


def collisions_at(pose: ArrayLike, model: InterferenceModel) -> list[tuple[str, int, int]]:
    """Every failing check at one pose, for messages: ``(kind, i, j)`` with ``kind`` one of
    ``"cable-cable"`` (cables i and j), ``"cable-platform"`` (cable i, j = -1) and
    ``"cable-obstacle"`` (cable i, obstacle j of ``environment.obstacles``)."""
    P = np.ascontiguousarray(pose, dtype=np.float64).reshape(6)
    ends = cable_segments(P, model)
    R = np.empty((3, 3))
    rotation_into(P[3:6], R)
    found: list[tuple[str, int, int]] = []
    m = model.n_cables
    for i in range(m):
        for j in range(i + 1, m):
            if not model.skip[i, j] and segment_distance(
                    ends[i, :3], ends[i, 3:], ends[j, :3], ends[j, 3:]) <= model.diameter:
                found.append(("cable-cable", i, j))
    if model.hull_normals.shape[0]:
        for i in range(m):
            if _inside_hull(P, R, ends, i, model.hull_normals, model.hull_offsets):
                found.append(("cable-platform", i, -1))
    r = 0.5 * model.diameter
    for i in range(m):
        for k, sphere in enumerate(model.spheres):
            d = segment_distance(ends[i, :3], ends[i, 3:], sphere[:3], sphere[:3])
            if d <= sphere[3] + r:
                found.append(("cable-obstacle", i, model.obstacle_ids[k]))
        for k, box in enumerate(model.boxes):
            if segment_box_distance(ends[i, :3], ends[i, 3:], box[:3], box[3:]) <= r:
                found.append(("cable-obstacle", i,
                              model.obstacle_ids[len(model.spheres) + k]))
    return found
