"""The comparison figures (the paper's Figures 2-7 and the allocation diagnostics).

Built with matplotlib's object API only (``matplotlib.figure.Figure`` and the Agg
canvas; no pyplot and no global state), so they render headless and in threads.
Each builder takes the runs (already checked with
:func:`cdpr_cli.report.tables.check_compatible`) and returns a ``Figure``; every run
keeps one colour across all figures, the reference is a black dashed line, and
every axis label carries its unit.

Rendering uses a fixed style (matplotlib defaults plus the settings below, whatever
the user's matplotlibrc says) and fixed metadata, so the same runs give
byte-identical PNG and SVG files.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from cdpr_cli.io.reader import RunResults

PNG_DPI = 150
"""Resolution of the PNG files (dots per inch); figures are 7.5 in wide."""

MAX_POINTS = 4000
"""Samples per curve above which long series are decimated for drawing (min/max kept)."""

LOG_DECADES = 8
"""Decades below the peak shown by the log-scale error plot (smaller is round-off)."""

REFERENCE_STYLE: dict[str, Any] = {"color": "black", "linestyle": (0, (5, 3)), "linewidth": 1.0}
"""How the reference is drawn."""

RUN_COLOURS = (
    "#1f77b4",  # blue
    "#d62728",  # red
    "#2ca02c",  # green
    "#ff7f0e",  # orange
    "#9467bd",  # purple
    "#8c564b",  # brown
    "#e377c2",  # pink
    "#17becf",  # cyan
    "#bcbd22",  # olive
)
"""Colour of run k is ``RUN_COLOURS[k % len(RUN_COLOURS)]``, in every figure."""

_STYLE: dict[str, Any] = {
    "font.family": "DejaVu Sans",
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9.0,
    "legend.fontsize": 8.5,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "figure.titlesize": 11.0,
    "axes.grid": True,
    "grid.color": "#d9d9d9",
    "grid.linewidth": 0.6,
    "lines.linewidth": 1.3,
    "axes.formatter.use_mathtext": True,
    "axes.formatter.limits": (-3, 4),
    "legend.framealpha": 0.9,
    "figure.dpi": 100,
    "savefig.dpi": PNG_DPI,
    "svg.fonttype": "path",
    "svg.hashsalt": "cdpr",
    "path.simplify": True,
}

_DOF_LABELS = ("$x$", "$y$", "$z$", r"$\phi_x$", r"$\phi_y$", r"$\phi_z$")
_DOF_UNITS = ("m", "m", "m", "rad", "rad", "rad")
_ERR_LABELS = ("$|e_x|$", "$|e_y|$", "$|e_z|$", r"$|e_{\phi_x}|$", r"$|e_{\phi_y}|$",
               r"$|e_{\phi_z}|$")


@contextmanager
def figure_style() -> Iterator[None]:
    """Matplotlib defaults plus the report's style, for building and saving figures."""
    import matplotlib as mpl
    import matplotlib.style

    style: Any = _STYLE
    with matplotlib.style.context("default"), mpl.rc_context(style):
        yield


def run_colour(index: int) -> str:
    """Colour of the run at position ``index`` of the comparison."""
    return RUN_COLOURS[index % len(RUN_COLOURS)]


@dataclass(frozen=True)
class _Runs:
    runs: Sequence[RunResults]
    names: list[str]  # legend names
    title: str  # scenario name(s) for figure titles

    @property
    def items(self) -> list[tuple[RunResults, str, str]]:
        return [(r, n, run_colour(i)) for i, (r, n) in enumerate(zip(self.runs, self.names,
                                                                        strict=True))]

    @property
    def longest(self) -> RunResults:
        return max(self.runs, key=lambda r: r.n_samples)


def _prepare(runs: Sequence[RunResults], labels: Sequence[str] | None) -> _Runs:
    from cdpr_cli.report.tables import run_labels

    if not runs:
        raise ValueError("no runs to plot")
    names = list(labels) if labels is not None else run_labels(runs)
    scenarios = list(dict.fromkeys(r.name for r in runs))
    prefix = f"{scenarios[0]}/"
    if len(scenarios) == 1 and all(n.startswith(prefix) for n in names):
        names = [n[len(prefix):] for n in names]
    plain = list(names)
    for j, i in _identical_to_earlier(runs).items():  # its curves hide the earlier run's
        names[j] = f"{plain[j]} = {plain[i]}"
    for i, r in enumerate(runs):
        if not r.complete:
            names[i] += f" ({r.status} at {r.time[-1]:.2f} s)"
    return _Runs(runs, names, ", ".join(scenarios))


def _identical_to_earlier(runs: Sequence[RunResults]) -> dict[int, int]:
    """``{j: i}`` for each run j whose time, pose and applied tensions equal those of an
    earlier run i bit for bit (BVLS and QP on a feasible path): drawn over it, it hides
    it, so its legend says so."""
    out: dict[int, int] = {}
    keys = ("state/pose", "tension/applied")
    for j in range(1, len(runs)):
        for i in range(j):
            if i in out:
                continue
            a, b = runs[i], runs[j]
            try:
                same = (a.n_samples == b.n_samples and np.array_equal(a.time, b.time)
                        and all(np.array_equal(a[k], b[k]) for k in keys))
            except (KeyError, ValueError):  # series not loaded, or shapes differ
                same = False
            if same:
                out[j] = i
                break
    return out


def _new_figure(height: float, width: float = 7.5) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def decimate(t: NDArray[Any], y: NDArray[Any], max_points: int = MAX_POINTS,
             mode: str = "minmax") -> tuple[NDArray[Any], NDArray[Any]]:
    """Thin a long curve for drawing without losing its extremes.

    Parameters
    ----------
    t, y : ndarray, shape (N,)
        Abscissa and values.
    max_points : int
        Keep the curve as is up to this many samples.
    mode : {"minmax", "max"}
        ``"minmax"`` keeps the minimum and maximum of each bin (the envelope, in time
        order); ``"max"`` keeps only each bin's maximum (upper envelope, for
        magnitudes on a log axis).

    Returns
    -------
    t, y : ndarray
        The kept samples (first and last always kept).
    """
    n = y.shape[0]
    if n <= max_points:
        return t, y
    bins = max_points // 2 if mode == "minmax" else max_points
    width = math.ceil(n / bins)
    nb = n // width
    blocks = np.nan_to_num(y[: nb * width], nan=np.inf).reshape(nb, width)
    offsets = np.arange(nb) * width
    keep = [offsets + blocks.argmax(axis=1), np.array([0, n - 1]), np.arange(nb * width, n)]
    if mode == "minmax":
        keep.append(offsets + np.nan_to_num(y[: nb * width], nan=-np.inf)
                    .reshape(nb, width).argmin(axis=1))
    idx = np.unique(np.concatenate(keep))
    return t[idx], y[idx]


def _plot(ax: Axes, t: NDArray[Any], y: NDArray[Any], mode: str = "minmax",
          **kwargs: Any) -> None:
    tt, yy = decimate(t, y, mode=mode)
    ax.plot(tt, yy, **kwargs)


def _figure_legend(fig: Figure, handles: list[Any], labels: list[str]) -> None:
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 4),
               frameon=False)


# -- tracking with a zoomed inset ------------------------------------------------------
_DEV_LABELS = ("$x - x_d$", "$y - y_d$", "$z - z_d$", r"$\phi_x - \phi_{x,d}$",
               r"$\phi_y - \phi_{y,d}$", r"$\phi_z - \phi_{z,d}$")


def deviation_window(runs: Sequence[RunResults], j: int) -> tuple[float, float, float] | None:
    """Time window around the largest deviation |X_j - X_d,j| over all runs.

    The window covers the contiguous stretch where the largest deviation of any run
    stays above 30 % of its peak, widened by a quarter on each side; it spans at
    least 50 samples (or 2 % of the run) and at most a quarter of the run.

    Returns
    -------
    (t0, t1, t_peak) : tuple of float, or None
        In s; ``None`` when every deviation is zero or non-finite.
    """
    longest = max(runs, key=lambda r: r.n_samples)
    n = longest.n_samples
    env = np.zeros(n)
    for r in runs:
        e = np.abs(r.error[:, j])
        env[: e.shape[0]] = np.fmax(env[: e.shape[0]], np.nan_to_num(e, nan=0.0, posinf=0.0))
    k = int(np.argmax(env))
    peak = float(env[k])
    if not peak > 0.0:
        return None
    above = env >= 0.3 * peak
    lo = k
    while lo > 0 and above[lo - 1]:
        lo -= 1
    hi = k
    while hi < n - 1 and above[hi + 1]:
        hi += 1
    t = longest.time
    span = float(t[-1] - t[0])
    t0, t1 = float(t[lo]), float(t[hi])
    pad = 0.25 * (t1 - t0)
    t0, t1 = t0 - pad, t1 + pad
    min_half = max(25 * longest.dt, 0.01 * span)
    max_half = 0.125 * span
    half = min(max(0.5 * (t1 - t0), min_half), max_half)
    tk = float(t[k])
    centre = min(max(0.5 * (t0 + t1), tk - 0.8 * half), tk + 0.8 * half)  # keep the peak in
    t0, t1 = max(centre - half, float(t[0])), min(centre + half, float(t[-1]))
    return t0, t1, tk


_INSET_W, _INSET_H = 0.34, 0.40


def _inset_corner(ax: Axes, curves: Sequence[tuple[NDArray[Any], NDArray[Any]]],
                  window: tuple[float, float]) -> tuple[float, tuple[float, float, float, float]]:
    """Inset bounds (axes fraction) in the corner that hides the fewest curve points.

    Returns the fraction of points hidden (plus 0.5 if the inset would cover the
    zoomed stretch) and the bounds.
    """
    trans = ax.transData + ax.transAxes.inverted()
    pts = np.concatenate([np.column_stack(decimate(t, y, 1500)) for t, y in curves])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    xy = trans.transform(pts) if pts.size else np.zeros((0, 2))
    w0, w1 = (trans.transform([[window[0], 0.0], [window[1], 0.0]])[:, 0]).tolist()
    best: tuple[float, tuple[float, float, float, float]] | None = None
    for x0 in (0.09, 1 - 0.015 - _INSET_W):  # room on the left for the inset's labels
        for y0 in (1 - 0.04 - _INSET_H, 0.06):
            inside = ((xy[:, 0] > x0 - 0.02) & (xy[:, 0] < x0 + _INSET_W + 0.02)
                      & (xy[:, 1] > y0 - 0.05) & (xy[:, 1] < y0 + _INSET_H + 0.05))
            score = float(np.mean(inside)) if xy.size else 0.0
            if x0 < w1 and w0 < x0 + _INSET_W:
                score += 0.5  # the inset would hide the zoomed stretch itself
            if best is None or score < best[0] - 1e-12:
                best = (score, (x0, y0, _INSET_W, _INSET_H))
    assert best is not None
    return best


def _add_inset(ax: Axes, data: _Runs, j: int, reference: NDArray[Any],
               t_ref: NDArray[Any]) -> Axes | None:
    """Inset of the deviation X_j - X_d,j of every run around the largest one.

    The zoomed stretch is shaded on the main axes. Showing the deviation rather
    than the curves themselves keeps errors visible however small they are next
    to the motion (case 1's are micrometres on a 1.5 m path).
    """
    window = deviation_window(data.runs, j)
    if window is None:
        return None
    t0, t1, _ = window
    ax.get_ylim()  # settle the autoscaled limits before measuring
    curves = [(r.time, r.pose[:, j]) for r in data.runs] + [(t_ref, reference)]
    hidden, bounds = _inset_corner(ax, curves, (t0, t1))
    if hidden > 0.01:
        # no free corner: raise the top of the axes so the curves leave a band for
        # the inset, on the side away from the zoomed stretch
        y0, y1 = ax.get_ylim()
        ax.set_ylim(y0, y0 + (y1 - y0) / (1.0 - _INSET_H - 0.10))
        xl0, xl1 = ax.get_xlim()
        right = 0.5 * (t0 + t1) < 0.5 * (xl0 + xl1)
        bounds = (1 - 0.015 - _INSET_W if right else 0.09, 1 - 0.04 - _INSET_H,
                  _INSET_W, _INSET_H)
    ax.axvspan(t0, t1, color="0.55", alpha=0.18, linewidth=0, zorder=0,
               label=INSET_BAND_LABEL)
    ins = ax.inset_axes(bounds)
    ins.axhline(0.0, zorder=3, **REFERENCE_STYLE)
    for r, _, colour in data.items:
        s = (r.time >= t0) & (r.time <= t1)
        if s.any():
            tt, yy = decimate(r.time[s], r.error[s, j])
            ins.plot(tt, yy, color=colour, linewidth=1.1)
    ins.set_xlim(t0, t1)
    ins.set_ylabel(f"{_DEV_LABELS[j]} [{_DOF_UNITS[j]}]", fontsize=7, labelpad=1)
    ins.tick_params(labelsize=6.5, length=2, pad=1.5)
    ins.yaxis.get_offset_text().set_fontsize(6.5)
    ins.xaxis.get_offset_text().set_fontsize(6.5)
    ins.grid(True, linewidth=0.4)
    ins.set_facecolor("white")
    ins.set_zorder(5)
    for spine in ins.spines.values():
        spine.set_edgecolor("0.35")
    return ins


def _tracking(data: _Runs, dofs: Sequence[int], title: str, inset: bool) -> Figure:
    fig = _new_figure(2.2 * len(dofs) + 0.6)
    axes = fig.subplots(len(dofs), 1, sharex=True, squeeze=False)[:, 0]
    ref_run = data.longest
    handles: list[Any] = []
    labels: list[str] = []
    for ax, j in zip(axes, dofs, strict=True):
        reference = ref_run.reference_pose[:, j]
        for r, name, colour in data.items:
            _plot(ax, r.time, r.pose[:, j], color=colour, label=name)
        _plot(ax, ref_run.time, reference, label="reference", zorder=3, **REFERENCE_STYLE)
        ax.set_ylabel(f"{_DOF_LABELS[j]} [{_DOF_UNITS[j]}]")
        ax.set_xlim(float(ref_run.time[0]), float(ref_run.time[-1]))
        if not handles:
            handles, labels = ax.get_legend_handles_labels()
        if inset:
            _add_inset(ax, data, j, reference, ref_run.time)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{title} — {data.title}")
    order = [len(labels) - 1, *range(len(labels) - 1)]  # reference first
    handles, labels = [handles[i] for i in order], [labels[i] for i in order]
    if inset and any(p.get_label() == INSET_BAND_LABEL for ax in axes for p in ax.patches):
        from matplotlib.patches import Patch

        handles.append(Patch(color="0.55", alpha=0.18, linewidth=0))
        labels.append(INSET_BAND_LABEL)
    _figure_legend(fig, handles, labels)
    return fig


INSET_BAND_LABEL = "shaded: the stretch the inset magnifies"


def translational_tracking(runs: Sequence[RunResults],
                           labels: Sequence[str] | None = None) -> Figure:
    """x, y, z against time with the reference, and a zoomed inset at the largest deviation.

    The paper's Figures 2 and 5. One axis per coordinate (m), time in s.
    """
    with figure_style():
        return _tracking(_prepare(runs, labels), (0, 1, 2), "Translational motion", True)


def rotational_tracking(runs: Sequence[RunResults],
                        labels: Sequence[str] | None = None) -> Figure:
    """phi_x, phi_y, phi_z against time with the reference, zoomed inset at the largest deviation.

    The paper's Figures 3 and 6. One axis per angle (rad), time in s.
    """
    with figure_style():
        return _tracking(_prepare(runs, labels), (3, 4, 5), "Rotational motion", True)


def deviation_gain(runs: Sequence[RunResults], share: float = 0.05) -> float:
    """Magnification of the path deviation for :func:`path_3d`.

    The deviations ``p - p_ref`` (m) of every run are scaled so that the largest one is
    ``share`` of the reference path's extent: at true scale a deviation of 1e-5 m on a
    1 m path is invisible and the curves coincide. Never below 1 (a deviation already
    visible is drawn as it is); 1 when there is no deviation.
    """
    extent, peak = 0.0, 0.0
    for r in runs:
        ref = r.reference_pose[:, :3]
        dev = r.pose[:, :3] - ref
        finite = np.all(np.isfinite(dev), axis=1)
        if not np.any(finite):
            continue
        extent = max(extent, float(np.max(np.ptp(ref[finite], axis=0))))
        peak = max(peak, float(np.max(np.linalg.norm(dev[finite], axis=1))))
    if peak == 0.0 or extent == 0.0:
        return 1.0
    return max(1.0, share * extent / peak)


def _round_gain(gain: float) -> float:
    """``gain`` rounded down to 1, 2 or 5 times a power of ten (a readable factor)."""
    if gain <= 1.0:
        return 1.0
    e = math.floor(math.log10(gain))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**e <= gain:
            return m * 10.0**e
    return 10.0**e


def path_3d(runs: Sequence[RunResults], labels: Sequence[str] | None = None) -> Figure:
    """The platform centre's 3-D path against the reference path (paper Figures 4 and 7),
    with the deviation from the reference magnified so that it shows.

    Each run is drawn at ``p_ref + k (p - p_ref)``, ``k`` from :func:`deviation_gain`
    rounded down to 1, 2 or 5 times a power of ten and written in the legend. Axes x,
    y, z in m, equal scale; start and end of the reference marked.
    """
    with figure_style():
        data = _prepare(runs, labels)
        gain = _round_gain(deviation_gain(data.runs))
        fig = _new_figure(6.2, 7.0)
        ax: Any = fig.add_subplot(projection="3d")
        ref = data.longest.reference_pose
        drawn = []
        for r, name, colour in data.items:
            p = r.reference_pose[:, :3] + gain * (r.pose[:, :3] - r.reference_pose[:, :3])
            drawn.append(p)
            step = max(1, p.shape[0] // MAX_POINTS)
            ax.plot(p[::step, 0], p[::step, 1], p[::step, 2], color=colour, label=name)
        step = max(1, ref.shape[0] // MAX_POINTS)
        ax.plot(ref[::step, 0], ref[::step, 1], ref[::step, 2], label="reference",
                **REFERENCE_STYLE)
        ax.scatter([ref[0, 0]], [ref[0, 1]], [ref[0, 2]], color="black", marker="o", s=18,
                   label="start", depthshade=False)
        ax.scatter([ref[-1, 0]], [ref[-1, 1]], [ref[-1, 2]], color="black", marker="x", s=28,
                   label="end", depthshade=False)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        pts = np.concatenate([*drawn, ref[:, :3]])
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        centre = 0.5 * (lo + hi)
        ranges = np.maximum(hi - lo, 0.25 * float(np.max(hi - lo))) * 1.05 + 1e-9
        for set_lim, c, h in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, ranges / 2,
                                 strict=True):
            set_lim(c - h, c + h)
        ax.set_box_aspect(tuple(float(v) for v in ranges))
        ax.view_init(elev=22, azim=-58)
        ax.legend(loc="upper left", frameon=True)
        scale = "true scale" if gain == 1.0 else f"deviation from the reference ×{gain:g}"
        fig.suptitle(f"3-D path ({scale}) — {data.title}")
        return fig


def largest_difference(runs: Sequence[RunResults]) -> tuple[float, float] | None:
    """Largest ``|X_r - X_0|`` over the samples both hold and the later runs: over x, y, z
    (m) and over the three angles (rad); ``None`` for a single run."""
    if len(runs) < 2:
        return None
    first = runs[0].pose
    pos, ang = 0.0, 0.0
    for r in runs[1:]:
        n = min(r.n_samples, runs[0].n_samples)
        if n == 0:
            continue
        d = np.abs(r.pose[:n] - first[:n])
        pos = max(pos, float(np.nanmax(d[:, :3])))
        ang = max(ang, float(np.nanmax(d[:, 3:])))
    return pos, ang


def difference(runs: Sequence[RunResults], labels: Sequence[str] | None = None) -> Figure:
    """Each run's pose minus the first run's, per coordinate, against time (m, rad).

    Where runs overlap in the tracking figures this shows by how much they differ; the
    title gives the largest difference (:func:`largest_difference`). A single run gives a figure
    saying there is nothing to difference.
    """
    with figure_style():
        data = _prepare(runs, labels)
        fig = _new_figure(7.0)
        grid = fig.subplots(3, 2, sharex=True)
        first, first_name = data.runs[0], data.names[0]
        for j in range(6):
            ax = grid[j % 3, j // 3]
            for idx, (r, name, colour) in enumerate(data.items):
                if idx == 0:
                    continue
                n = min(r.n_samples, first.n_samples)
                _plot(ax, r.time[:n], r.pose[:n, j] - first.pose[:n, j], mode="minmax",
                      color=colour, label=f"{name} − {first_name}", linewidth=0.9)
            ax.axhline(0.0, color="0.6", linewidth=0.6)
            ax.set_ylabel(f"Δ{_DOF_LABELS[j]} [{_DOF_UNITS[j]}]")
            ax.set_xlim(float(data.longest.time[0]), float(data.longest.time[-1]))
        for ax in grid[-1]:
            ax.set_xlabel("t [s]")
        diff = largest_difference(data.runs)
        if diff is None:
            note = "a single run: nothing to difference"
        elif diff == (0.0, 0.0):
            note = "the runs are identical"
        else:
            note = f"largest {diff[0]:.2g} m, {diff[1]:.2g} rad"
        handles, names = grid[0, 0].get_legend_handles_labels()
        if handles:
            _figure_legend(fig, handles, names)
        fig.suptitle(f"Difference from {first_name} ({note}) — {data.title}")
        return fig


def tracking_error(runs: Sequence[RunResults], labels: Sequence[str] | None = None) -> Figure:
    """|e| = |X - X_d| per coordinate against time, log scale (m, rad).

    Long series are drawn as their upper envelope (the maximum of each bin); each
    axis spans :data:`LOG_DECADES` decades below the largest error. A coordinate whose
    error is exactly zero in every run stays linear and says so.
    """
    with figure_style():
        data = _prepare(runs, labels)
        fig = _new_figure(7.0)
        grid = fig.subplots(3, 2, sharex=True)
        for j in range(6):
            ax = grid[j % 3, j // 3]
            peak = 0.0
            for r, name, colour in data.items:
                magnitude = np.abs(r.error[:, j])
                finite = magnitude[np.isfinite(magnitude)]
                peak = max(peak, float(finite.max()) if finite.size else 0.0)
                _plot(ax, r.time, magnitude, mode="max", color=colour, label=name,
                      linewidth=0.9)
            if peak > 0.0:
                ax.set_yscale("log", nonpositive="mask")
                low, high = ax.get_ylim()
                # show LOG_DECADES decades below the peak, not round-off noise
                ax.set_ylim(max(low, peak * 10.0**-LOG_DECADES), high)
            else:
                ax.text(0.5, 0.5, "zero for every run", transform=ax.transAxes, ha="center",
                        va="center", color="0.4")
            ax.set_ylabel(f"{_ERR_LABELS[j]} [{_DOF_UNITS[j]}]")
            ax.set_xlim(float(data.longest.time[0]), float(data.longest.time[-1]))
        for ax in grid[-1]:
            ax.set_xlabel("t [s]")
        handles, names = grid[0, 0].get_legend_handles_labels()
        _figure_legend(fig, handles, names)
        fig.suptitle(f"Tracking error $|X - X_d|$ — {data.title}")
        return fig


MAX_CABLE_AXES = 24
"""Beyond this many cables the tension figure aggregates them (one axis per run)."""


def _cable_tensions_aggregated(data: _Runs, m: int) -> Figure:
    """Tensions of many cables: per run, the band from the smallest to the largest
    applied tension over the cables at each sample, the median, and the bounds (N)."""
    fig = _new_figure(2.0 * len(data.runs) + 1.0)
    axes = np.atleast_1d(fig.subplots(len(data.runs), 1, sharex=True, squeeze=False)[:, 0])
    for ax, (r, name, colour) in zip(axes, data.items, strict=True):
        tau = r["tension/applied"]
        with np.errstate(invalid="ignore"):
            low, mid, high = (np.nanmin(tau, axis=1), np.nanmedian(tau, axis=1),
                              np.nanmax(tau, axis=1))
        tt, lo_ = decimate(r.time, low)
        th, hi_ = decimate(r.time, high)
        ax.plot(tt, lo_, color=colour, linewidth=0.8)
        ax.plot(th, hi_, color=colour, linewidth=0.8)
        _plot(ax, r.time, mid, color=colour, linewidth=1.2, linestyle="--")
        for b in (float(np.min(r.tension_min)), float(np.max(r.tension_max))):
            ax.axhline(b, color="0.25", linestyle="-.", linewidth=0.9, zorder=1)
        ax.set_title(f"{name}: {r.n_cables} cables, smallest and largest (solid), median "
                     "(dashed), bounds (dash-dot)", loc="left", pad=2, fontsize=8)
        ax.set_ylabel("τ [N]")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"Cable tensions of {m} cables, aggregated — {data.title}")
    return fig


def cable_tensions(runs: Sequence[RunResults], labels: Sequence[str] | None = None) -> Figure:
    """Applied tension of every cable against time (N), with the bounds drawn.

    One axis per cable; the requested tension is drawn dotted where it differs from
    the applied one (an allocator that does not enforce the bounds). Beyond
    :data:`MAX_CABLE_AXES` cables, one axis per run shows the spread over the cables.
    """
    with figure_style():
        data = _prepare(runs, labels)
        m = max(r.n_cables for r in data.runs)
        if m > MAX_CABLE_AXES:
            return _cable_tensions_aggregated(data, m)
        rows = math.ceil(m / 2)
        fig = _new_figure(1.55 * rows + 0.9)
        grid = np.atleast_2d(fig.subplots(rows, 2, sharex=True, sharey=True))
        lows = [float(np.min(r.tension_min)) for r in data.runs]
        highs = [float(np.max(r.tension_max)) for r in data.runs]
        tau_all = np.concatenate([
            np.concatenate([r["tension/applied"].ravel(), r["tension/requested"].ravel()])
            for r in data.runs
        ])
        tau_all = tau_all[np.isfinite(tau_all)]
        lo = min([*lows, float(tau_all.min()) if tau_all.size else 0.0])
        hi = max([*highs, float(tau_all.max()) if tau_all.size else 1.0])
        pad = 0.06 * (hi - lo)
        extra_handles: dict[str, Any] = {}
        for i in range(rows * 2):
            ax = grid[i // 2, i % 2]
            if i >= m:
                ax.set_visible(False)
                continue
            for k, (r, name, colour) in enumerate(data.items):
                if i >= r.n_cables:
                    continue
                applied = r["tension/applied"][:, i]
                requested = r["tension/requested"][:, i]
                _plot(ax, r.time, applied, color=colour, label=name, linewidth=1.0)
                if np.nanmax(np.abs(requested - applied), initial=0.0) > 1e-9:
                    _plot(ax, r.time, requested, color=colour, linestyle=":", linewidth=1.0,
                          label=f"{name} requested")
                    extra_handles.setdefault("requested (outside bounds)", ax.lines[-1])
                bmin, bmax = float(r.tension_min[i]), float(r.tension_max[i])
                if k == 0 or bmin != float(data.runs[0].tension_min[i]) or bmax != float(
                        data.runs[0].tension_max[i]):
                    bound_colour = "0.25" if k == 0 else colour
                    for b in (bmin, bmax):
                        line = ax.axhline(b, color=bound_colour, linestyle="-.", linewidth=0.9,
                                          zorder=1)
                    extra_handles.setdefault("tension bounds", line)
            ax.set_ylim(lo - pad, hi + pad)
            ax.set_title(f"cable {i + 1}", loc="left", pad=2)
            if i % 2 == 0:
                ax.set_ylabel("τ [N]")
        for c in range(2):
            last = max(i for i in range(m) if i % 2 == c) if m > c else None
            if last is not None:
                grid[last // 2, c].set_xlabel("t [s]")
                grid[last // 2, c].xaxis.set_tick_params(labelbottom=True)
        from matplotlib.lines import Line2D

        handles: list[Any] = []
        names: list[str] = []
        for _, name, colour in data.items:
            handles.append(Line2D([], [], color=colour, linewidth=1.3))
            names.append(f"{name} (applied)")
        for key, artist in extra_handles.items():
            handles.append(Line2D([], [], color="0.25" if key == "tension bounds" else "0.4",
                                  linestyle=artist.get_linestyle(), linewidth=1.0))
            names.append(key)
        _figure_legend(fig, handles, names)
        fig.suptitle(f"Cable tensions — {data.title}")
        return fig


def allocation_residual(runs: Sequence[RunResults],
                        labels: Sequence[str] | None = None) -> Figure:
    """Wrench residual ||W τ_applied - U|| of the allocation against time, log scale.

    The dotted line is the feasibility tolerance 1e-6 (1 + ||U||) of the results
    format, for the first run's wrench U.
    """
    with figure_style():
        data = _prepare(runs, labels)
        fig = _new_figure(3.6)
        ax = fig.subplots()
        positive = False
        unit = data.runs[0].units.get("allocation/residual", "N")
        for r, name, colour in data.items:
            res = r["allocation/residual"]
            positive = positive or bool(np.any(res > 0))
            _plot(ax, r.time, res, mode="max", color=colour, label=name, linewidth=1.0)
        first = data.runs[0]
        tol = 1e-6 * (1.0 + np.linalg.norm(first["control/wrench"], axis=1))
        _plot(ax, first.time, tol, color="0.2", linestyle=":", linewidth=1.1,
              label="tolerance 10⁻⁶(1 + ‖U‖)")
        if positive:
            ax.set_yscale("log", nonpositive="mask")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"‖W τ − U‖ [{unit}]")
        ax.set_xlim(float(data.longest.time[0]), float(data.longest.time[-1]))
        ax.legend(loc="best", fontsize=7.5)
        fig.suptitle(f"Allocation residual — {data.title}")
        return fig


def allocation_time(runs: Sequence[RunResults], labels: Sequence[str] | None = None) -> Figure:
    """Allocation time per control step (µs): against time, and its distribution.

    Left: median of each 1 % of the run, with the band from the bin's 10th to 90th
    percentile. Right: histogram on log-log axes, with the median (solid) and p99
    (dashed) stored in the file's metrics.
    """
    with figure_style():
        data = _prepare(runs, labels)
        fig = _new_figure(3.8)
        left, right = fig.subplots(1, 2, width_ratios=(1.6, 1.0))
        all_us = np.concatenate([r["allocation/solve_time"] * 1e6 for r in data.runs])
        all_us = all_us[np.isfinite(all_us) & (all_us > 0)]
        lo = float(np.percentile(all_us, 0.5)) if all_us.size else 0.1
        hi = float(all_us.max()) if all_us.size else 10.0
        edges = np.geomspace(lo * 0.9, hi * 1.1 if hi > lo else lo * 2, 60)
        for r, name, colour in data.items:
            us = r["allocation/solve_time"] * 1e6
            n = us.shape[0]
            nbins = min(100, n)
            width = max(1, n // nbins)
            nb = n // width
            blocks = us[: nb * width].reshape(nb, width)
            tb = r.time[: nb * width].reshape(nb, width).mean(axis=1)
            p10, p50, p90 = np.percentile(blocks, (10, 50, 90), axis=1)
            left.fill_between(tb, p10, p90, color=colour, alpha=0.2, linewidth=0)
            left.plot(tb, p50, color=colour, label=name)
            right.hist(us[np.isfinite(us) & (us > 0)], bins=edges, histtype="step", color=colour,
                       linewidth=1.2, label=name)
            med = r.metrics.get("solve_time_median")
            p99 = r.metrics.get("solve_time_p99")
            if med is not None:
                right.axvline(float(med) * 1e6, color=colour, linewidth=1.0)
            if p99 is not None:
                right.axvline(float(p99) * 1e6, color=colour, linewidth=1.0, linestyle="--")
        left.set_ylim(bottom=0.0)
        left.set_xlabel("t [s]")
        left.set_ylabel("allocation time per step [µs]")
        left.set_xlim(float(data.longest.time[0]), float(data.longest.time[-1]))
        left.legend(loc="best")
        right.set_xscale("log")
        right.set_yscale("log")
        right.set_xlabel("allocation time per step [µs]")
        right.set_ylabel("steps")
        right.set_title("solid: median, dashed: p99", fontsize=8)
        fig.suptitle(f"Allocation time — {data.title}")
        return fig


@dataclass(frozen=True)
class FigureSpec:
    """One report figure.

    Attributes
    ----------
    name : str
        File stem, e.g. ``"translational_tracking"``.
    build : callable
        ``build(runs, labels) -> Figure``.
    caption : str
        Caption for the report.
    """

    name: str
    build: Callable[[Sequence[RunResults], Sequence[str] | None], Figure]
    caption: str


FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec("translational_tracking", translational_tracking,
               "Translational motion x, y, z against the reference (paper Fig. 2 / 5). Each "
               "inset magnifies the deviation from the reference around the largest one (the "
               "shaded stretch)."),
    FigureSpec("rotational_tracking", rotational_tracking,
               "Rotational motion φx, φy, φz against the reference (paper Fig. 3 / 6). Each "
               "inset magnifies the deviation from the reference around the largest one (the "
               "shaded stretch)."),
    FigureSpec("path_3d", path_3d,
               "Path of the platform centre against the reference path (paper Fig. 4 / 7), "
               "the deviation from the reference magnified by the factor in the title (at "
               "true scale the curves coincide)."),
    FigureSpec("difference", difference,
               "Pose of each run minus the first run's, per coordinate: where the tracking "
               "curves overlap this shows their difference; the title gives the largest one."),
    FigureSpec("tracking_error", tracking_error,
               "Tracking error |X − X_d| per coordinate, log scale (upper envelope of long "
               "series)."),
    FigureSpec("cable_tensions", cable_tensions,
               "Applied cable tensions with the tension bounds; dotted: requested tension where "
               "the allocator asked for more than the cable can give."),
    FigureSpec("allocation_residual", allocation_residual,
               "Wrench residual of the applied tensions, with the feasibility tolerance."),
    FigureSpec("allocation_time", allocation_time,
               "Allocation time per control step: over the run (median per 1 % of the run, "
               "10-90 % band) "
               "and its distribution."),
)
"""Every report figure, in report order."""


def make_figures(runs: Sequence[RunResults],
                 labels: Sequence[str] | None = None) -> dict[str, Figure]:
    """Build every figure of :data:`FIGURES`, keyed by name."""
    return {spec.name: spec.build(runs, labels) for spec in FIGURES}


def render(fig: Figure, fmt: str) -> bytes:
    """The figure as PNG or SVG bytes, byte-identical for identical input.

    Parameters
    ----------
    fig : Figure
        A figure of this module.
    fmt : {"png", "svg"}
        Output format.
    """
    import io

    metadata: dict[str, Any]
    if fmt == "png":
        metadata = {"Software": None}
    elif fmt == "svg":
        metadata = {"Date": None, "Creator": None}
    else:
        raise ValueError(f"unsupported figure format {fmt!r}")
    buf = io.BytesIO()
    with figure_style():
        fig.savefig(buf, format=fmt, dpi=PNG_DPI, metadata=metadata, facecolor="white")
    return buf.getvalue()


def save_figure(fig: Figure, stem: Path, formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Write ``fig`` as ``stem.png`` and ``stem.svg``; returns the paths written."""
    out = []
    for fmt in formats:
        path = stem.with_suffix(f".{fmt}")
        path.write_bytes(render(fig, fmt))
        out.append(path)
    return out
