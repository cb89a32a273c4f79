"""Animations of runs: the robot in 3-D, cables coloured by tension (``cdpr animate``).

The numerics (which samples a frame shows, the platform in the world frame, slack and
saturated cables) are in plain functions that the report's interactive viewer
(:mod:`cdpr_cli.report.viewer`) shares; the drawing uses matplotlib's animation
machinery, pillow for GIF and the ffmpeg binary shipped by ``imageio-ffmpeg`` for MP4.

Only the rows a frame needs are read from a results file (``h5py`` index selections),
so a 2,000,000-step file animates as fast as a short one at the same frame count.

Frames and conventions: world frame as in the results file (m); pose
``X = [x, y, z, phi_x, phi_y, phi_z]`` with ``R = Rz(phi_z) Ry(phi_y) Rx(phi_x)`` (eq. 4),
attachment points ``D_i = R D_i,s + [x, y, z]`` (eq. 3).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cdpr_cli.errors import CdprError

FloatArray = NDArray[np.float64]

SLACK_FRACTION = 1e-6
"""A cable is slack when its applied tension is at most this fraction of its upper bound
(the plant clips requests at 0 N, so a slack cable carries exactly 0 N)."""

SATURATION_FRACTION = 1e-6
"""A cable is saturated when its applied tension is within this fraction of its upper bound."""

MAX_VIDEO_SECONDS = 20.0
"""Without ``--speed``, longer runs are played faster so that the video lasts at most this."""

MAX_PATH_POINTS = 2000
"""Points of the drawn reference path (decimated evenly over the shown time span)."""

FORMATS = (".mp4", ".gif")
"""Output suffixes ``cdpr animate`` writes."""


class AnimationError(CdprError):
    """Bad animation request (output type, time window, view)."""


MIN_FPS, MAX_FPS = 0.1, 120.0
"""Frames per second accepted by ``--fps``."""

MIN_DPI, MAX_DPI = 10.0, 600.0
"""``--dpi`` accepted: the video is 6 inches high, so 60 to 3,600 pixels."""

MAX_FRAMES = {".mp4": 30_000, ".gif": 3_000}
"""Most frames of a video: 20 min of MP4 at 25 fps; a GIF keeps every frame in memory
(and a 300-frame side-by-side GIF is already ~14 MB)."""


def check_options(fps: float, dpi: float) -> None:
    """Refuse ``--fps`` or ``--dpi`` outside their ranges (NaN and infinities included)."""
    if not (math.isfinite(fps) and MIN_FPS <= fps <= MAX_FPS):
        raise AnimationError(f"--fps must be between {MIN_FPS:g} and {MAX_FPS:g}, got {fps:g}")
    if not (math.isfinite(dpi) and MIN_DPI <= dpi <= MAX_DPI):
        raise AnimationError(f"--dpi must be between {MIN_DPI:g} and {MAX_DPI:g}, got {dpi:g}")


GIF_COLOURS = 64
"""Palette size of GIF frames."""

GIF_WARN_FRAMES = 200
"""Frames x runs beyond which ``cdpr animate`` notes that an MP4 would be much smaller."""


def check_frames(n: int, suffix: str, fps: float) -> None:
    """Refuse more than :data:`MAX_FRAMES` frames for the format, before rendering."""
    limit = MAX_FRAMES[suffix]
    if n > limit:
        raise AnimationError(
            f"{n:,} frames ({n / fps:.4g} s of video at {fps:g} fps), more than the "
            f"{limit:,} a {suffix} takes; raise --speed, lower --fps or shorten --from/--to")


# --- geometry ------------------------------------------------------------------------------


def rotation_matrices(angles: FloatArray) -> FloatArray:
    """``R = Rz(phi_z) Ry(phi_y) Rx(phi_x)`` for each row of ``angles``.

    Parameters
    ----------
    angles : ndarray, shape (F, 3)
        ``[phi_x, phi_y, phi_z]`` in rad.

    Returns
    -------
    ndarray, shape (F, 3, 3)
        Rotation from the platform frame to the world frame.
    """
    from cdpr_cli.model.rotation import rzyx_entries

    a = np.asarray(angles, dtype=np.float64)
    c, s = np.cos(a), np.sin(a)
    rows = rzyx_entries(c[:, 0], s[:, 0], c[:, 1], s[:, 1], c[:, 2], s[:, 2])
    R = np.empty((a.shape[0], 3, 3))
    for i in range(3):
        for j in range(3):
            R[:, i, j] = rows[i][j]
    return R


def attachment_points(pose: FloatArray, platform_points: FloatArray) -> FloatArray:
    """World positions of the platform's attachment points ``D_i = R D_i,s + lambda``.

    Parameters
    ----------
    pose : ndarray, shape (F, 6)
        Poses, m and rad.
    platform_points : ndarray, shape (m, 3)
        ``D_i,s`` in the platform frame, m.

    Returns
    -------
    ndarray, shape (F, m, 3)
        World frame, m.
    """
    R = rotation_matrices(pose[:, 3:6])
    return np.einsum("fij,mj->fmi", R, platform_points) + pose[:, None, 0:3]


def platform_edges(platform_points: FloatArray) -> list[tuple[int, int]]:
    """Edges of the convex hull of the attachment points, without the diagonals of flat faces.

    A box-shaped platform gives its 12 edges, a flat one its outline polygon. Points
    that do not span a plane give the path through them in order.

    Parameters
    ----------
    platform_points : ndarray, shape (m, 3)
        ``D_i,s`` in the platform frame, m.

    Returns
    -------
    list of (int, int)
        Index pairs into ``platform_points``.
    """
    from scipy.spatial import ConvexHull, QhullError

    pts = np.asarray(platform_points, dtype=np.float64)
    centred = pts - pts.mean(axis=0)
    scale = float(np.max(np.abs(centred))) or 1.0
    _, s, vt = np.linalg.svd(centred / scale)
    rank = int(np.sum(s > 1e-9 * max(s[0], 1e-300)))
    if rank >= 3:
        try:
            hull = ConvexHull(pts)
        except QhullError:
            rank = 2
        else:
            facets: dict[tuple[int, int], list[int]] = {}
            for k, simplex in enumerate(hull.simplices):
                for a, b in ((0, 1), (1, 2), (0, 2)):
                    i, j = sorted((int(simplex[a]), int(simplex[b])))
                    facets.setdefault((i, j), []).append(k)
            normals = hull.equations[:, :3]
            edges = []
            for (i, j), ks in facets.items():
                # an edge shared by two coplanar triangles is a diagonal of a flat face
                if len(ks) == 2 and float(normals[ks[0]] @ normals[ks[1]]) > 1 - 1e-9:
                    continue
                edges.append((i, j))
            return sorted(edges)
    if rank == 2:
        flat = centred @ vt[:2].T
        try:
            order = [int(v) for v in ConvexHull(flat).vertices]
        except QhullError:
            order = list(range(len(pts)))
        return [(order[k], order[(k + 1) % len(order)]) for k in range(len(order))]
    return [(k, k + 1) for k in range(len(pts) - 1)]


def frame_box(resolved: dict[str, Any], base_points: FloatArray,
              path: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
    """The drawn box ``(min, max)`` (m): the anchors' bounding box, grown to hold the
    reference ``path`` (N, 3); ``robot.frame`` joins it only when it is of the robot's
    size (at most 1.5 times the anchors' box on every axis), so a frame taken from joint
    limits (CASPR's, metres beyond the anchors or cutting through them) neither dwarfs
    the robot nor leaves anchors outside. An axis of zero extent gets 1 m."""
    lo, hi = base_points.min(axis=0).astype(float), base_points.max(axis=0).astype(float)
    if path is not None and len(path) and np.all(np.isfinite(path)):
        lo, hi = np.minimum(lo, path.min(axis=0)), np.maximum(hi, path.max(axis=0))
    frame = (resolved.get("robot") or {}).get("frame") if isinstance(resolved, dict) else None
    if isinstance(frame, dict) and "min" in frame and "max" in frame:
        f_lo, f_hi = np.asarray(frame["min"], float), np.asarray(frame["max"], float)
        if (f_lo.shape == (3,) and f_hi.shape == (3,) and np.all(np.isfinite(f_lo))
                and np.all(np.isfinite(f_hi))
                and np.all(f_hi - f_lo <= 1.5 * np.maximum(hi - lo, 1e-9) + 1e-9)):
            lo, hi = np.minimum(lo, f_lo), np.maximum(hi, f_hi)
    flat = hi - lo < 1e-6
    lo[flat] -= 0.5
    hi[flat] += 0.5
    return lo, hi


def box_edges(lo: FloatArray, hi: FloatArray) -> FloatArray:
    """The 12 edges of the axis-aligned box ``[lo, hi]``, shape (12, 2, 3), m."""
    corners = np.array([[hi[i] if (k >> i) & 1 else lo[i] for i in range(3)] for k in range(8)])
    pairs = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
    return np.array([[corners[a], corners[b]] for a, b in pairs])


def cable_states(tension: FloatArray, tension_max: FloatArray) -> tuple[NDArray[np.bool_],
                                                                         NDArray[np.bool_]]:
    """Which cables are slack (no tension) and which saturated (at the upper bound).

    Parameters
    ----------
    tension : ndarray, shape (F, m)
        Applied tensions, N.
    tension_max : ndarray, shape (m,)
        Upper bounds, N.

    Returns
    -------
    slack, saturated : ndarray of bool, shape (F, m)
    """
    tmax = np.broadcast_to(np.asarray(tension_max, float), tension.shape[-1:])
    scale = np.maximum(np.abs(tmax), 1e-300)
    slack = tension <= SLACK_FRACTION * scale
    saturated = tension >= tmax - SATURATION_FRACTION * scale
    return slack, saturated


# --- which samples ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Timing:
    """The frames of an animation.

    Attributes
    ----------
    times : ndarray, shape (F,)
        Simulated time of each frame, s.
    fps : float
        Video frame rate, frames per second of video.
    speed : float
        Simulated seconds per second of video (after rounding to whole samples).
    """

    times: FloatArray
    fps: float
    speed: float


def plan_frames(t0: float, t1: float, dt: float, fps: float, speed: float | None = None,
                start: float | None = None, stop: float | None = None) -> Timing:
    """Frame times: every ``speed / fps`` simulated seconds from ``start`` to ``stop``.

    The step is rounded to a whole number of control periods (at least one), so that
    every frame shows a stored sample and the sample spacing is uniform.

    Parameters
    ----------
    t0, t1 : float
        Time span of the (longest) run, s.
    dt : float
        Control period, s.
    fps : float
        Frames per second of video, > 0.
    speed : float, optional
        Simulated seconds per video second; default 1, or faster for long runs so the
        video lasts at most :data:`MAX_VIDEO_SECONDS`.
    start, stop : float, optional
        Time window, s (default the whole run).

    Raises
    ------
    AnimationError
        On a non-positive fps or speed, or an empty window.
    """
    if not (fps > 0 and math.isfinite(fps)):
        raise AnimationError(f"--fps must be a positive number, got {fps:g}")
    a = t0 if start is None else max(t0, float(start))
    b = t1 if stop is None else min(t1, float(stop))
    if start is not None and not t0 <= start <= t1:
        raise AnimationError(f"--from {start:g} s is outside the run ({t0:g} s to {t1:g} s)")
    if not b > a:
        raise AnimationError(f"empty time window: from {a:g} s to {b:g} s")
    if speed is None:
        speed = max(1.0, (b - a) / MAX_VIDEO_SECONDS)
    if not (speed > 0 and math.isfinite(speed)):
        raise AnimationError(f"--speed must be a positive number, got {speed:g}")
    step = max(1, round(speed / (fps * dt)))
    n = math.floor((b - a) / (step * dt) + 1e-9) + 1
    times = (a + step * dt * np.arange(n)).astype(np.float64)
    return Timing(times=times, fps=float(fps), speed=step * dt * fps)


def sample_indices(time: FloatArray, times: FloatArray) -> NDArray[np.int64]:
    """Index of the stored sample shown at each frame time: the last one at or before it.

    Frames after the run's last sample (a diverged or shorter run) show its last sample.
    """
    tol = 1e-9 * max(1.0, float(np.max(np.abs(time))))
    idx = np.searchsorted(time, times + tol, side="right") - 1
    return np.clip(idx, 0, len(time) - 1).astype(np.int64)


def read_rows(path: Path, names: Sequence[str], rows: NDArray[np.int64]) -> dict[str, FloatArray]:
    """Read only ``rows`` of the datasets ``names`` of an HDF5 file.

    A uniform stride is read as one strided selection, anything else as a point list
    (h5py needs increasing, unique indices: repeats are mapped back afterwards).
    """
    import h5py

    unique, inverse = np.unique(rows, return_inverse=True)
    out: dict[str, FloatArray] = {}
    with h5py.File(path, "r") as f:
        for name in names:
            ds = f[name]
            if len(unique) > 1 and np.all(np.diff(unique) == unique[1] - unique[0]):
                step = int(unique[1] - unique[0])
                data = ds[int(unique[0]):int(unique[-1]) + 1:step]
            else:
                data = ds[unique]
            out[name] = np.asarray(data, dtype=np.float64)[inverse]
    return out


@dataclass(frozen=True)
class RunFrames:
    """What the animation of one run shows, at the frame times.

    Attributes
    ----------
    label, status : str
        Run label (``scenario/allocator``) and its status.
    times : ndarray, shape (F,)
        Frame times, s.
    sample_time : ndarray, shape (F,)
        Time of the stored sample each frame shows (≤ the frame time), s.
    pose, reference : ndarray, shape (F, 6)
        True and reference pose, m and rad.
    tension : ndarray, shape (F, m)
        Applied tensions, N.
    path : ndarray, shape (P, 3)
        Reference positions over the window, decimated to at most :data:`MAX_PATH_POINTS`, m.
    base_points, platform_points : ndarray, shape (m, 3)
        ``C_i`` (world) and ``D_i,s`` (platform frame), m.
    tension_min, tension_max : ndarray, shape (m,)
        Bounds, N.
    box_min, box_max : ndarray, shape (3,)
        Drawn frame box, m.
    end_time : float
        Time of the run's last stored sample, s.
    plane : str
        ``xy``, ``xz`` or ``yz`` for a planar motion pattern (results attribute
        ``motion``, e.g. ``1R2T (xy)``), else ``""``.
    """

    label: str
    status: str
    times: FloatArray
    sample_time: FloatArray
    pose: FloatArray
    reference: FloatArray
    tension: FloatArray
    path: FloatArray
    base_points: FloatArray
    platform_points: FloatArray
    tension_min: FloatArray
    tension_max: FloatArray
    box_min: FloatArray
    box_max: FloatArray
    end_time: float
    plane: str = ""

    @property
    def points(self) -> FloatArray:
        """Attachment points in the world frame, (F, m, 3), m."""
        return attachment_points(self.pose, self.platform_points)

    @property
    def position_error(self) -> FloatArray:
        """``|p - p_d|`` per frame, m."""
        return np.linalg.norm(self.pose[:, :3] - self.reference[:, :3], axis=1)

    @property
    def rotation_error(self) -> FloatArray:
        """``max_j |phi_j - phi_d,j|`` per frame, rad."""
        return np.max(np.abs(self.pose[:, 3:] - self.reference[:, 3:]), axis=1)


def load_frames(path: str | Path, times: FloatArray, label: str | None = None) -> RunFrames:
    """Read the samples of one results file that the frames at ``times`` show.

    Parameters
    ----------
    path : str or Path
        A ``cdpr-results`` file (checked as by :func:`cdpr_cli.io.reader.read_results`).
    times : ndarray, shape (F,)
        Frame times, s.
    label : str, optional
        Shown above the run (default ``scenario/allocator``).

    Raises
    ------
    ResultsFileError
        If the file is not a complete-enough results file.
    """
    from cdpr_cli.io.reader import read_results

    run = read_results(path, series=False)  # validates; reads time, robot and metrics only
    idx = sample_indices(run.time, times)
    rows = read_rows(run.path, ("state/pose", "reference/pose", "tension/applied"), idx)
    t = run.time
    inside = (t >= times[0] - 1e-12) & (t <= times[-1] + 1e-12)
    window = np.flatnonzero(inside)
    if len(window) == 0:
        window = idx[:1]
    stride = max(1, math.ceil(len(window) / MAX_PATH_POINTS))
    path_rows = window[::stride]
    path_xyz = read_rows(run.path, ("reference/pose",), path_rows)["reference/pose"][:, :3]
    base = run.robot["robot/base_points"]
    lo, hi = frame_box(dict(run.scenario_resolved), base, path_xyz)
    m = base.shape[0]
    return RunFrames(
        label=label or run.label, status=run.status, times=np.asarray(times, float),
        sample_time=t[idx], pose=rows["state/pose"], reference=rows["reference/pose"],
        tension=rows["tension/applied"], path=path_xyz, base_points=base,
        platform_points=run.robot["robot/platform_points"],
        tension_min=np.broadcast_to(run.robot["robot/tension_min"], (m,)).astype(float),
        tension_max=np.broadcast_to(run.robot["robot/tension_max"], (m,)).astype(float),
        box_min=lo, box_max=hi, end_time=float(t[-1]),
        plane=motion_plane(str(run.attrs.get("motion", ""))),
    )


def motion_plane(motion: str) -> str:
    """The plane of a motion-pattern label (``1R2T (xy)`` -> ``xy``); ``""`` for a
    pattern without one (``3T``, ``3R``, the default)."""
    return motion[motion.find("(") + 1:motion.find(")")] if "(" in motion else ""


def run_span(paths: Sequence[str | Path]) -> tuple[float, float, float]:
    """``(t0, t1, dt)`` over several files: earliest start, latest end, smallest period."""
    from cdpr_cli.io.reader import read_results

    t0, t1, dt = math.inf, -math.inf, math.inf
    for p in paths:
        run = read_results(p, series=False)
        t0, t1 = min(t0, float(run.time[0])), max(t1, float(run.time[-1]))
        dt = min(dt, run.dt)
    return t0, t1, dt


# --- drawing ---------------------------------------------------------------------------------


def _si(value: float, unit: str) -> str:
    """``1.8e-6, "m"`` -> ``"1.80 µm"``."""
    if value == 0 or not math.isfinite(value):
        return f"{value:.3g} {unit}"
    for factor, prefix in ((1.0, ""), (1e-3, "m"), (1e-6, "µ"), (1e-9, "n")):
        if abs(value) >= factor:
            return f"{value / factor:.3g} {prefix}{unit}"
    return f"{value:.3g} {unit}"


PLANE_VIEWS = {"xy": (-90.0, 90.0), "xz": (-90.0, 0.0), "yz": (0.0, 0.0)}
"""Camera (azimuth, elevation) in degrees looking along each plane's normal."""


def plane_view(files: Sequence[Any]) -> tuple[float, float] | None:
    """The view along the plane of a planar run (results attribute ``motion``, e.g.
    ``1R2T (xy)``), when every file is planar in the same plane; else None."""
    import h5py

    planes = set()
    for path in files:
        with h5py.File(path, "r") as f:
            motion = str(f.attrs.get("motion", ""))
        planes.add(motion_plane(motion))
    plane = planes.pop() if len(planes) == 1 else ""
    return PLANE_VIEWS.get(plane)


def parse_view(text: str | None) -> tuple[float, float]:
    """``"az,el"`` in degrees -> ``(azimuth, elevation)``; default ``(-60, 20)``."""
    if text is None:
        return -60.0, 20.0
    try:
        az, el = (float(v) for v in text.split(","))
    except ValueError:
        raise AnimationError(
            f"--view must be 'azimuth,elevation' in degrees, got {text!r}") from None
    if not (math.isfinite(az) and math.isfinite(el)):
        raise AnimationError(f"--view must be finite degrees, got {text!r}")
    return az, el


class Scene:
    """A matplotlib figure with one 3-D view per run, updated frame by frame.

    Parameters
    ----------
    runs : sequence of RunFrames
        The runs, each with the same frame times.
    view : (float, float)
        Azimuth and elevation, degrees.
    size : (float, float)
        Figure size, inches (at ``dpi`` dots per inch).
    dpi : float
        Resolution.
    """

    def __init__(self, runs: Sequence[RunFrames], view: tuple[float, float] = (-60.0, 20.0),
                 size: tuple[float, float] | None = None, dpi: float = 100.0) -> None:
        from matplotlib import colormaps
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure
        from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

        if not runs:
            raise AnimationError("nothing to animate")
        self.runs = list(runs)
        n = len(self.runs)
        width, height = size or (min(6.4 * n, 19.2), 6.0)
        self.fig = Figure(figsize=(width, height), dpi=dpi)
        lo_t = min(float(np.min(r.tension_min)) for r in self.runs)
        hi_t = max(float(np.max(r.tension_max)) for r in self.runs)
        self.norm = Normalize(vmin=lo_t, vmax=hi_t)
        self.cmap = colormaps["viridis"]
        right = 0.86 if n > 1 else 0.78  # room for the z label, the colour bar and its label
        self.fig.subplots_adjust(left=0.04, right=right, bottom=0.07 if n > 1 else 0.1,
                                 top=0.94, wspace=0.02)
        self.artists: list[dict[str, Any]] = []
        for k, r in enumerate(self.runs):
            ax = self.fig.add_subplot(1, n, k + 1, projection="3d")
            ax.view_init(elev=view[1], azim=view[0])
            lo, hi = r.box_min, r.box_max
            extent = hi - lo
            ax.set_xlim(lo[0], hi[0])
            ax.set_ylim(lo[1], hi[1])
            ax.set_zlim(lo[2], hi[2])
            # zoom < 1 leaves the corners of the axes to the info box and the labels
            ax.set_box_aspect(tuple(float(e) for e in extent), zoom=0.85)
            ax.set_xlabel("x (m)", labelpad=-4)
            ax.set_ylabel("y (m)", labelpad=-4)
            # upright whatever the azimuth (matplotlib turns it, mirrored at some views),
            # clear of the top tick label
            ax.zaxis.set_rotate_label(False)
            ax.set_zlabel("z (m)", labelpad=10, rotation=90)
            ax.tick_params(labelsize=7, pad=0)
            ax.set_title(f"{r.label}" + ("" if r.status == "complete" else f" ({r.status})"),
                         fontsize=10)
            ax.add_collection3d(Line3DCollection(box_edges(lo, hi), colors="0.6",
                                                 linewidths=0.8))
            ax.scatter(*r.base_points.T, color="black", s=14, depthshade=False)
            ax.plot(*r.path.T, color="tab:orange", lw=0.9, ls="--", label="reference")
            (trail,) = ax.plot([], [], [], color="tab:red", lw=1.4, label="trail")
            cables = Line3DCollection(np.zeros((len(r.base_points), 2, 3)), linewidths=1.6)
            ax.add_collection3d(cables)
            (sat,) = ax.plot([], [], [], ls="none", marker="X", ms=8, color="crimson",
                             label="saturated (at max)")
            edges = platform_edges(r.platform_points)
            body = Line3DCollection(np.zeros((len(edges), 2, 3)), colors="0.15",
                                    linewidths=1.2)
            ax.add_collection3d(body)
            faces = Poly3DCollection([np.zeros((3, 3))], facecolors=(0.3, 0.3, 0.35, 0.25),
                                     edgecolors="none")
            ax.add_collection3d(faces)
            # legend proxies for the cable styles
            ax.plot([], [], [], color=self.cmap(0.7), lw=1.6, label="cable (colour: tension)")
            ax.plot([], [], [], color="0.55", lw=1.0, ls=(0, (3, 2)), label="slack (0 N)")
            if k == 0:
                self.fig.legend(loc="lower center", ncol=5 if n > 1 else 3, fontsize=8,
                                frameon=False)
            text = ax.text2D(0.02, 0.97, "", transform=ax.transAxes, fontsize=8,
                             va="top", family="monospace",
                             bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.8"})
            tri = _hull_triangles(r.platform_points)
            self.artists.append({"trail": trail, "cables": cables, "sat": sat, "body": body,
                                 "faces": faces, "text": text, "edges": edges, "tri": tri,
                                 "points": r.points,
                                 "err_p": np.maximum.accumulate(r.position_error),
                                 "err_r": np.maximum.accumulate(r.rotation_error)})
        cax = self.fig.add_axes((right + 0.07, 0.12, 0.015, 0.72))
        bar = self.fig.colorbar(ScalarMappable(norm=self.norm, cmap=self.cmap), cax=cax)
        bar.set_label("cable tension (N)")
        self.n_frames = len(self.runs[0].times)

    def update(self, f: int) -> list[Any]:
        """Draw frame ``f``; returns the changed artists."""
        changed: list[Any] = []
        for r, a in zip(self.runs, self.artists, strict=True):
            pts = a["points"][f]
            tau = r.tension[f]
            slack, sat = cable_states(tau[None, :], r.tension_max)
            segs = np.stack([r.base_points, pts], axis=1)
            colours = self.cmap(self.norm(tau))
            colours[slack[0]] = (0.55, 0.55, 0.55, 1.0)
            styles = [(0, (3, 2)) if s else "solid" for s in slack[0]]
            widths = [1.0 if s else (2.4 if m else 1.6) for s, m in zip(slack[0], sat[0],
                                                                         strict=True)]
            a["cables"].set_segments(segs)
            a["cables"].set_color(colours)
            a["cables"].set_linestyle(styles)
            a["cables"].set_linewidth(widths)
            mids = 0.5 * (segs[sat[0], 0] + segs[sat[0], 1])
            a["sat"].set_data_3d(mids[:, 0], mids[:, 1], mids[:, 2])
            a["body"].set_segments([pts[[i, j]] for i, j in a["edges"]])
            a["faces"].set_verts([pts[list(t)] for t in a["tri"]])
            pos = r.pose[: f + 1, :3]
            a["trail"].set_data_3d(pos[:, 0], pos[:, 1], pos[:, 2])
            note = "" if r.sample_time[f] >= r.times[f] - 1e-9 * max(1.0, r.times[f]) else (
                f"\nrun ended at {r.end_time:.3f} s")
            a["text"].set_text(
                f"t = {r.times[f]:8.3f} s\n"
                f"max |e_pos| = {_si(float(a['err_p'][f]), 'm')}\n"
                f"max |e_rot| = {_si(float(a['err_r'][f]), 'rad')}{note}")
            changed += [a["cables"], a["sat"], a["body"], a["faces"], a["trail"], a["text"]]
        return changed


def _hull_triangles(platform_points: FloatArray) -> list[tuple[int, ...]]:
    """Triangles of the platform's convex hull (for a translucent fill); [] if it is flat."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        return [tuple(int(v) for v in s) for s in ConvexHull(platform_points).simplices]
    except (QhullError, ValueError):
        return []


def iter_frames(scene: Scene) -> Iterator[NDArray[np.uint8]]:
    """RGBA images of every frame of ``scene``, shape (H, W, 4).

    The static part (axes, frame box, base points, reference path, colour bar) is drawn
    once; each frame restores it and draws only the moving artists (blitting), which is
    several times faster than the full redraw matplotlib's ``Animation.save`` does.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(scene.fig)
    moving = scene.update(0)
    for art in moving:
        art.set_animated(True)
    canvas.draw()
    background = canvas.copy_from_bbox(scene.fig.bbox)
    for f in range(scene.n_frames):
        canvas.restore_region(background)
        for art in scene.update(f):
            if hasattr(art, "do_3d_projection"):
                art.do_3d_projection()  # Axes3D.draw does this for a full redraw
            art.axes.draw_artist(art)
        yield np.asarray(canvas.buffer_rgba())


def write_animation(runs: Sequence[RunFrames], timing: Timing, out: Path,
                    view: tuple[float, float] = (-60.0, 20.0), dpi: float = 100.0,
                    progress: Callable[[int, int], None] | None = None) -> Path:
    """Render ``runs`` side by side into ``out`` (``.mp4`` or ``.gif``).

    Parameters
    ----------
    runs : sequence of RunFrames
        Loaded at ``timing.times``.
    timing : Timing
        Frame times and rate.
    out : Path
        Output file; its suffix chooses the encoder: pillow for GIF (looping, 256
        colours per frame), the ffmpeg binary of ``imageio-ffmpeg`` for MP4 (H.264,
        ``yuv420p`` so that common players open it).
    view : (float, float)
        Azimuth, elevation in degrees.
    dpi : float
        Resolution (the figure is 6 inches high).
    progress : callable, optional
        Called with ``(frames done, total)``.

    Returns
    -------
    Path
        ``out``, written under a temporary name and renamed when complete.
    """
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise AnimationError(f"{out}: the output must end in .mp4 or .gif, not {suffix!r}")
    scene = Scene(runs, view=view, dpi=dpi)
    # an even pixel size: H.264 with yuv420p needs it
    w, h = scene.fig.get_size_inches() * dpi
    scene.fig.set_size_inches((2 * round(w / 2)) / dpi, (2 * round(h / 2)) / dpi)
    from cdpr_cli.io.output import check_output, replace_into, temp_name

    out = check_output(out)  # the caller checked it against the inputs
    tmp = temp_name(out)  # unique per process: two animations never share it
    total = scene.n_frames
    try:
        if suffix == ".gif":
            from PIL import Image

            images = []
            for k, rgba in enumerate(iter_frames(scene), start=1):
                rgb = Image.fromarray(rgba[:, :, :3].copy())
                # 64 colours: the frames are flat colours and a few tension shades; 255
                # made a 12 s side-by-side GIF 10 times the size of the MP4
                images.append(rgb.quantize(colors=GIF_COLOURS, method=Image.Quantize.MEDIANCUT,
                                           dither=Image.Dither.NONE))
                if progress:
                    progress(k, total)
            images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                           duration=round(1000.0 / timing.fps), loop=0, optimize=False)
        else:
            import imageio_ffmpeg

            writer: Any = None
            try:
                for k, rgba in enumerate(iter_frames(scene), start=1):
                    if writer is None:  # the size of the rendered canvas, in pixels
                        writer = imageio_ffmpeg.write_frames(
                            str(tmp), (rgba.shape[1], rgba.shape[0]), fps=timing.fps,
                            codec="libx264", pix_fmt_in="rgba", pix_fmt_out="yuv420p",
                            macro_block_size=2,
                            output_params=["-preset", "veryfast", "-crf", "20", "-f", "mp4"])
                        writer.send(None)
                    writer.send(np.ascontiguousarray(rgba).tobytes())
                    if progress:
                        progress(k, total)
            finally:
                if writer is not None:
                    writer.close()
        replace_into(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
    return out


def render_frame(runs: Sequence[RunFrames], f: int, view: tuple[float, float] = (-60.0, 20.0),
                 dpi: float = 100.0) -> bytes:
    """Frame ``f`` as PNG bytes, drawn in full (for documentation pictures and tests)."""
    import io

    scene = Scene(runs, view=view, dpi=dpi)
    scene.update(f)
    buf = io.BytesIO()
    scene.fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()


def blitted_frame(runs: Sequence[RunFrames], f: int, view: tuple[float, float] = (-60.0, 20.0),
                  dpi: float = 100.0) -> NDArray[np.uint8]:
    """Frame ``f`` as the video shows it (RGBA, (H, W, 4)), through :func:`iter_frames`."""
    scene = Scene(runs, view=view, dpi=dpi)
    for k, rgba in enumerate(iter_frames(scene)):
        if k == f:
            return rgba.copy()
    raise AnimationError(f"frame {f} out of range (0 to {scene.n_frames - 1})")
