"""Grids of positions and the chunked, multi-threaded evaluation of a workspace map.

The grid splits each side of the bounds into ``n = ceil(length / resolution)``
equal cells and evaluates the centre of each cell, so the actual spacing is
``length / n <= resolution`` and every point stands for one cell of volume
``hx * hy * hz``: the feasible volume is the number of feasible points times it.

A *nodes* grid (``kind="nodes"``, ``cdpr workspace --grid nodes``) evaluates the
``n + 1`` cell corners per axis instead, bounds included, as CASPR's uniform grids
do (X in [-4, 4] at 0.1 m is 81 nodes). Each node stands for a box of the spacing
centred on it, so its volume estimate reaches half a step beyond the bounds.

Parallelism is numba's thread pool (``prange`` over blocks of poses); every pose
is computed independently with the same code, so the result does not depend on
the number of jobs or on the chunk size.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdpr_cli.workspace.robot import WorkspaceRobot

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

Criterion = Literal["wrench_feasible", "wrench_closure", "dynamic_feasible",
                    "interference_free"]
CRITERIA: tuple[str, ...] = ("wrench_feasible", "wrench_closure", "dynamic_feasible",
                             "interference_free")
CHORD_NOTICES: dict[str, str] = {
    "wrench_closure": (
        "catenary cables: wrench closure uses the chords. Closure asks for every wrench, so "
        "for tensions without bound, and a sagging cable's platform-end force leans from its "
        "chord by at most about w L / (2 T) rad (w its weight per length, L its length, T its "
        "tension), which vanishes as T grows: the sagging cables' closure is the chords'"),
    "interference_free": (
        "catenary cables: interference is checked on the chords; each cable hangs below its "
        "chord by its sag (cdpr kinematics --pose reports it at the static tensions), so a "
        "clearance smaller than the sag is not conclusive"),
}
"""What the ``wrench_closure`` and ``interference_free`` criteria tell the user on catenary
cables, which they treat as straight (see ``docs/analyses.md``, *Sagging cables*)."""
GRID_KINDS: tuple[str, ...] = ("cells", "nodes")
"""``cells``: cell centres (the default); ``nodes``: cell corners, bounds included."""

WRENCH_FAILS = 8
"""Bit of :attr:`WorkspaceMap.fails` set where the wrench criterion fails; bits 1, 2, 4 are
the interference codes of :mod:`cdpr_cli.model.interference`."""

MAX_POINTS = 50_000_000
"""Largest number of (orientation, position) pairs a map may have (memory: ~10 B each)."""

CHUNK = 1 << 16
"""Poses per kernel call (progress granularity)."""


@dataclass(frozen=True)
class Grid:
    """A regular grid of cell centres inside an axis-aligned box.

    Attributes
    ----------
    lower, upper : (3,) arrays
        Corners of the box, m, world frame.
    x, y, z : 1-D arrays
        Cell-centre coordinates along each axis, m.
    """

    lower: FloatArray
    upper: FloatArray
    x: FloatArray
    y: FloatArray
    z: FloatArray
    kind: str = "cells"

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(nx, ny, nz)``."""
        return (self.x.size, self.y.size, self.z.size)

    @property
    def cells(self) -> tuple[int, int, int]:
        """Cells per axis: the points per axis, less one per axis of a nodes grid."""
        if self.kind == "nodes":
            return (max(1, self.x.size - 1), max(1, self.y.size - 1), max(1, self.z.size - 1))
        return self.shape

    @property
    def n_points(self) -> int:
        """``nx * ny * nz``."""
        return self.x.size * self.y.size * self.z.size

    @property
    def spacing(self) -> FloatArray:
        """Cell sizes ``(hx, hy, hz)``, m."""
        return (self.upper - self.lower) / np.array(self.cells, dtype=np.float64)

    @property
    def cell_volume(self) -> float:
        """``hx * hy * hz``, m^3."""
        return float(np.prod(self.spacing))

    def positions(self, flat: NDArray[np.int64]) -> FloatArray:
        """Positions (n, 3), m, of flat indices into ``(nx, ny, nz)`` (C order)."""
        i, j, k = np.unravel_index(flat, self.shape)
        return np.column_stack([self.x[i], self.y[j], self.z[k]])


def grid_shape(lower: ArrayLike, upper: ArrayLike, resolution: ArrayLike) -> tuple[int, int, int]:
    """Number of cells per axis, ``ceil(length / resolution)`` (at least 1)."""
    lo = np.asarray(lower, dtype=np.float64).reshape(3)
    hi = np.asarray(upper, dtype=np.float64).reshape(3)
    res = np.broadcast_to(np.asarray(resolution, dtype=np.float64), (3,))
    # a small relative slack so that 2.0 / 0.05 gives 40 cells, not 41
    n = [max(1, math.ceil((h - lo_) / r * (1.0 - 1e-12))) for lo_, h, r in zip(lo, hi, res,
                                                                             strict=True)]
    return (n[0], n[1], n[2])


def build_grid(lower: ArrayLike, upper: ArrayLike, resolution: ArrayLike,
               kind: str = "cells") -> Grid:
    """Grid of the box ``[lower, upper]`` with spacing at most ``resolution``.

    Parameters
    ----------
    lower, upper : (3,) arrays
        Box corners, m, ``lower < upper``.
    resolution : float or (3,) array
        Largest allowed spacing per axis, m, > 0.
    kind : {"cells", "nodes"}
        Cell centres (``n`` per axis), or cell corners including the bounds
        (``n + 1`` per axis), ``n = ceil(length / resolution)``.

    Returns
    -------
    Grid
    """
    if kind not in GRID_KINDS:
        raise ValueError(f"unknown grid kind {kind!r}; expected one of {GRID_KINDS}")
    lo = np.asarray(lower, dtype=np.float64).reshape(3).copy()
    hi = np.asarray(upper, dtype=np.float64).reshape(3).copy()
    if not np.all(lo < hi):
        raise ValueError(f"grid box lower {lo} must be below upper {hi}")
    shape = grid_shape(lo, hi, resolution)
    if kind == "nodes":
        # lo + i (hi - lo) / n, with the last node exactly hi
        axes = [np.append(lo[a] + np.arange(n) * (hi[a] - lo[a]) / n, hi[a])
                for a, n in enumerate(shape)]
    else:
        axes = [lo[a] + (np.arange(n) + 0.5) * (hi[a] - lo[a]) / n
                for a, n in enumerate(shape)]
    return Grid(lo, hi, axes[0], axes[1], axes[2], kind)


@contextmanager
def numba_threads(jobs: int) -> Iterator[int]:
    """Run the block with numba's thread pool set to ``jobs`` threads (restored afterwards).

    ``jobs`` is clamped to ``[1, numba.config.NUMBA_NUM_THREADS]``; the number
    actually used is yielded.
    """
    import numba

    n = max(1, min(int(jobs), int(numba.config.NUMBA_NUM_THREADS)))  # type: ignore[attr-defined]
    before = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        yield n
    finally:
        numba.set_num_threads(before)


@dataclass(frozen=True)
class WorkspaceMap:
    """A computed workspace map.

    Attributes
    ----------
    grid : Grid
        Positions.
    orientations : (K, 3) array
        Orientation set, rad.
    criterion : str
        What ``feasible`` means: a criterion of :data:`CRITERIA`, or a wrench criterion
        and ``interference_free`` joined by ``+``.
    centre : (6,) array
        Centre of the required wrench set (the static wrench ``-P``), N and N m.
    half_widths : (6,) array
        Half-widths of the required wrench box, N and N m.
    margin : (K, nx, ny, nz) array
        The margin of :attr:`margin_criterion`: capacity margin (N, moments divided by
        ``moment_length``) for ``wrench_feasible`` and ``dynamic_feasible`` (the worst
        over the velocity and acceleration corners); closure margin (dimensionless) for
        ``wrench_closure``; the clearance ``distance - cable diameter`` (m) for
        ``interference_free`` alone.
    rank_deficient : (K, nx, ny, nz) bool array
        Poses where W had rank < 6.
    moment_length : float
        L, m.
    tolerance : float
        Boundary band of ``margin`` (same units).
    elapsed : float
        Wall time of the evaluation, s.
    jobs : int
        Threads used.
    clearance : (K, nx, ny, nz) array or None
        With ``interference_free``: smallest cable-cable centre-line distance minus the
        cable diameter, m.
    interference : (K, nx, ny, nz) int8 array or None
        With ``interference_free``: the failing interference checks (bits of
        :mod:`cdpr_cli.model.interference`).
    velocity_box, acceleration_box : (6,) arrays or None
        With ``dynamic_feasible``: the half-widths of the boxes (m/s, rad/s; m/s^2,
        rad/s^2).
    sag_aware : bool
        ``wrench_feasible`` or ``dynamic_feasible`` of catenary cables: the force
        directions of the sagging cables at the tensions of the required wrench(es)
        (:mod:`cdpr_cli.workspace.sag`).
    sags : bool
        The robot's cables are catenaries (``wrench_closure`` and ``interference_free``
        still use the chords: see :data:`CHORD_NOTICES`).
    sag_unconverged : int
        Poses where the tension-direction fixed point did not converge (infeasible).
    """

    grid: Grid
    orientations: FloatArray
    criterion: str
    centre: FloatArray
    half_widths: FloatArray
    margin: FloatArray
    rank_deficient: BoolArray
    moment_length: float
    tolerance: float
    elapsed: float = 0.0
    jobs: int = 1
    clearance: FloatArray | None = None
    interference: NDArray[np.int8] | None = None
    velocity_box: FloatArray | None = None
    acceleration_box: FloatArray | None = None
    sag_aware: bool = False
    sag_unconverged: int = 0
    sags: bool = False

    @property
    def parts(self) -> tuple[str, ...]:
        """The criteria joined by ``+`` in :attr:`criterion`."""
        return tuple(self.criterion.split("+"))

    @property
    def margin_criterion(self) -> str:
        """The criterion whose margin :attr:`margin` holds (the wrench one, if any)."""
        for p in self.parts:
            if p != "interference_free":
                return p
        return "interference_free"

    @property
    def wrench_ok(self) -> BoolArray:
        """(K, nx, ny, nz): the wrench criterion holds (all True without one)."""
        c = self.margin_criterion
        if c == "interference_free":
            return np.ones(self.margin.shape, dtype=np.bool_)
        if c == "wrench_closure":
            return np.asarray(self.margin > self.tolerance)
        return np.asarray(self.margin >= 0.0)

    @property
    def fails(self) -> NDArray[np.int8]:
        """(K, nx, ny, nz) int8: which constraint fails where; :data:`WRENCH_FAILS` for the
        wrench criterion, the interference bits (cable-cable 1, cable-platform 2,
        cable-obstacle 4) for ``interference_free``; 0 where the pose is feasible."""
        out = np.where(self.wrench_ok, 0, WRENCH_FAILS).astype(np.int8)
        if self.interference is not None:
            out |= self.interference
        return out

    @property
    def feasible(self) -> BoolArray:
        """(K, nx, ny, nz): every part of the criterion holds (``margin >= 0``, ``margin >
        tolerance`` for wrench closure, no interference)."""
        ok = self.wrench_ok
        if self.interference is not None:
            ok = ok & (self.interference == 0)
        return np.asarray(ok)

    @property
    def feasible_all(self) -> BoolArray:
        """(nx, ny, nz): feasible for every orientation."""
        return np.asarray(np.all(self.feasible, axis=0))

    @property
    def margin_all(self) -> FloatArray:
        """(nx, ny, nz): the smallest margin over the orientations."""
        return np.asarray(np.min(self.margin, axis=0))

    def corners(self) -> FloatArray:
        """The distinct corners (C, 6) of the required wrench set, N and N m."""
        from cdpr_cli.workspace.oracle import box_corners

        if self.margin_criterion in ("wrench_closure", "interference_free"):
            return np.zeros((1, 6))
        return box_corners(self.centre, self.half_widths)

    def summary(self) -> dict[str, float | int]:
        """Feasible volume (m^3) and fraction, margin statistics over positions.

        The margin statistics are over ``margin_all`` (worst orientation per position).
        """
        n = self.grid.n_points
        n_feasible = int(np.count_nonzero(self.feasible_all))
        worst = self.margin_all
        band = int(np.count_nonzero(np.abs(self.margin) <= self.tolerance))
        out: dict[str, float | int] = {
            "n_points": n,
            "n_orientations": int(self.orientations.shape[0]),
            "n_feasible": n_feasible,
            "feasible_fraction": n_feasible / n if n else 0.0,
            "feasible_volume": n_feasible * self.grid.cell_volume,
            "grid_volume": n * self.grid.cell_volume,
            "margin_min": float(np.min(worst)),
            "margin_median": float(np.median(worst)),
            "margin_max": float(np.max(worst)),
            "n_boundary": band,
            "n_rank_deficient": int(np.count_nonzero(self.rank_deficient)),
            "elapsed": float(self.elapsed),
            "poses_per_second": (self.margin.size / self.elapsed) if self.elapsed > 0 else 0.0,
            "jobs": int(self.jobs),
        }
        if self.interference is not None:
            fails = self.fails
            out["n_wrench_fails"] = int(np.count_nonzero(fails & WRENCH_FAILS))
            for bit, key in ((1, "n_cable_cable"), (2, "n_cable_platform"),
                             (4, "n_cable_obstacle")):
                out[key] = int(np.count_nonzero(fails & bit))
            if self.clearance is not None:
                finite = self.clearance[np.isfinite(self.clearance)]
                out["clearance_min"] = float(finite.min()) if finite.size else float("inf")
        return out


def compute_map(
    robot: WorkspaceRobot,
    grid: Grid,
    orientations: ArrayLike,
    *,
    criterion: str = "wrench_feasible",
    half_widths: ArrayLike | None = None,
    jobs: int = 1,
    chunk: int = CHUNK,
    progress: Callable[[int, int], None] | None = None,
    interference: Any = None,
    velocity_box: ArrayLike | None = None,
    acceleration_box: ArrayLike | None = None,
) -> WorkspaceMap:
    """Evaluate the criterion at every (orientation, position) of the grid.

    Parameters
    ----------
    robot : WorkspaceRobot
        The robot (its static wrench ``-P`` is the centre of the required set).
    grid : Grid
        Positions.
    orientations : (K, 3) array
        Orientations ``[phi_x, phi_y, phi_z]``, rad.
    criterion : str
        ``wrench_feasible`` (capacity margin of the required box; sag-aware when the
        robot's cables are catenaries, :mod:`cdpr_cli.workspace.sag`), ``wrench_closure``
        (closure margin, bounds ignored), ``dynamic_feasible`` (the inverse-dynamics
        wrench of every corner of the velocity and acceleration boxes),
        ``interference_free``, or one wrench criterion and ``interference_free`` joined
        by ``+``.
    half_widths : (6,) array, optional
        Half-widths of the required wrench box (N, N m); default zero.
    jobs : int
        Threads (clamped to the available ones).
    chunk : int
        Poses per kernel call.
    progress : callable, optional
        ``progress(done, total)`` after every chunk.
    interference : cdpr_cli.model.interference.InterferenceModel, optional
        Cable diameter and obstacles for ``interference_free``; default the robot's
        cables with diameter 0 and no obstacles.
    velocity_box, acceleration_box : (6,) arrays, optional
        Half-widths of the boxes of ``dynamic_feasible`` (m/s, rad/s; m/s^2, rad/s^2),
        centred on zero; default zero.

    Returns
    -------
    WorkspaceMap
    """
    from cdpr_cli.scenario.models import split_criterion
    from cdpr_cli.workspace.margin import capacity_margin, closure_margin, closure_tolerance

    try:
        parts = split_criterion(criterion)
    except ValueError as exc:
        raise ValueError(str(exc)) from None
    criterion = "+".join(parts)
    wrench = next((p for p in parts if p != "interference_free"), None)
    check_interference = "interference_free" in parts
    rot = np.ascontiguousarray(np.asarray(orientations, dtype=np.float64).reshape(-1, 3))
    K = rot.shape[0]
    N = grid.n_points
    total = K * N
    if total > MAX_POINTS:
        raise ValueError(f"{total} poses exceed the limit of {MAX_POINTS}")
    h = np.zeros(6) if half_widths is None else np.abs(np.asarray(half_widths, float).reshape(6))
    margin = np.empty(total)
    rank_def = np.zeros(total, dtype=np.bool_)
    clearance = np.empty(total) if check_interference else None
    codes = np.empty(total, dtype=np.int8) if check_interference else None
    centre = robot.static_wrench()
    imodel = interference
    dyn = None
    if check_interference:
        from cdpr_cli.model.interference import InterferenceModel, interference_of_poses

        if imodel is None:
            imodel = InterferenceModel(robot.base, robot.platform, robot.pulleys)
        interference_of_poses(np.array([[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]]), imodel)  # compile
    if wrench == "dynamic_feasible":
        from cdpr_cli.workspace.dynamic import DynamicBoxes

        dyn = DynamicBoxes(None if velocity_box is None else np.asarray(velocity_box, float),
                           None if acceleration_box is None
                           else np.asarray(acceleration_box, float))
    if wrench is not None:
        # load (or compile) the kernel before the clock starts
        capacity_margin(np.zeros((1, 6)), robot, centre, h, settle=False)
    unconverged = 0
    start = time.perf_counter()
    with numba_threads(jobs) as used:
        for lo in range(0, total, max(1, int(chunk))):
            hi = min(total, lo + int(chunk))
            flat = np.arange(lo, hi, dtype=np.int64)
            k, rest = np.divmod(flat, N)
            poses = np.empty((hi - lo, 6))
            poses[:, :3] = grid.positions(rest)
            poses[:, 3:] = rot[k]
            if wrench is not None:
                if wrench == "wrench_closure":
                    res = closure_margin(poses, robot)
                elif dyn is not None:
                    res = dyn.margin(poses, robot, h)
                    if robot.sags:  # a SagMargin: every corner's fixed point
                        unconverged += int(np.count_nonzero(~res.converged))  # type: ignore[attr-defined]
                elif robot.sags:  # catenary cables: directions of the sagging cables
                    from cdpr_cli.workspace.sag import sag_capacity_margin

                    res = sag_capacity_margin(poses, robot,
                                              robot.static_wrench(poses) if robot.com_offset
                                              else centre, h)
                    unconverged += int(np.count_nonzero(~res.converged))
                else:  # gravity's moment depends on the orientation when the COM is off
                    res = capacity_margin(poses, robot,
                                          robot.static_wrench(poses) if robot.com_offset
                                          else centre, h)
                margin[lo:hi] = res.margin
                rank_def[lo:hi] = res.rank_deficient
            if check_interference and clearance is not None and codes is not None:
                ires = interference_of_poses(poses, imodel)
                clearance[lo:hi] = ires.clearance
                codes[lo:hi] = ires.code
                if wrench is None:
                    margin[lo:hi] = ires.clearance
            if progress is not None:
                progress(hi, total)
    elapsed = time.perf_counter() - start
    shape = (K, *grid.shape)
    if wrench == "wrench_closure":
        tol = closure_tolerance(robot)
    elif wrench is None:
        tol = 0.0
    else:
        tol = robot.tolerance()
    return WorkspaceMap(
        grid=grid,
        orientations=rot,
        criterion=criterion,
        centre=centre,
        half_widths=h,
        margin=margin.reshape(shape),
        rank_deficient=rank_def.reshape(shape),
        moment_length=robot.moment_length,
        tolerance=tol,
        elapsed=elapsed,
        jobs=used,
        clearance=None if clearance is None else clearance.reshape(shape),
        interference=None if codes is None else codes.reshape(shape),
        velocity_box=None if dyn is None else dyn.plan_inputs()[0],
        acceleration_box=None if dyn is None else dyn.plan_inputs()[1],
        sag_aware=wrench in ("wrench_feasible", "dynamic_feasible") and robot.sags,
        sags=robot.sags,
        sag_unconverged=unconverged,
    )
