"""Figures of a workspace map (matplotlib object API, Agg canvas, reproducible bytes).

- ``slices_z``, ``slices_y``, ``slices_x``: heat maps of the margin (worst over the
  orientation set) on planes of constant z, y, x, with the feasible boundary
  (margin = 0) drawn and the base points marked;
- ``feasible_3d``: the feasible region (its boundary cells) with the frame box;
- ``path`` (with a path check): the reference path coloured by its margin, and
  the margin against time.

PNG files carry no software/date metadata and SVG files use a fixed hash salt,
so the same map gives byte-identical files.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cdpr_cli.workspace.grid import WorkspaceMap
from cdpr_cli.workspace.path import PathCheck
from cdpr_cli.workspace.robot import WorkspaceRobot

FloatArray = NDArray[np.float64]
Box = tuple[Sequence[float], Sequence[float]]

DPI = 110
AXES = ("x", "y", "z")


def _margin_label(criterion: str, length: float) -> str:
    if criterion == "interference_free":
        return "clearance [m]  (cable-cable distance - diameter)"
    if criterion == "wrench_closure":
        return f"closure margin [-]  (moments / L, L = {length:.3g} m)"
    return f"capacity margin [N]  (moments / L, L = {length:.3g} m)"


def _banded(values: FloatArray, tolerance: float) -> FloatArray:
    """Values within the boundary band set to 0, so rounding noise is not coloured."""
    return np.where(np.abs(values) <= tolerance, 0.0, values)


def _norm(values: FloatArray) -> Any:
    from matplotlib.colors import Normalize, TwoSlopeNorm

    finite = values[np.isfinite(values)]
    lo = float(finite.min()) if finite.size else -1.0
    hi = float(finite.max()) if finite.size else 1.0
    if lo < 0.0 < hi:
        return TwoSlopeNorm(vmin=lo, vcenter=0.0, vmax=hi)
    # one sign only: symmetric limits, so that red still means < 0 and blue > 0
    a = max(abs(lo), abs(hi)) or 1.0
    return Normalize(vmin=-a, vmax=a)


def _few_ticks(ax: Any, three_d: bool = False) -> None:
    from matplotlib.ticker import MaxNLocator

    axes = [ax.xaxis, ax.yaxis] + ([ax.zaxis] if three_d else [])
    for axis in axes:
        axis.set_major_locator(MaxNLocator(5))


def _pick(n: int, count: int) -> list[int]:
    """Up to ``count`` indices spread evenly over ``range(n)``, ends excluded when possible."""
    if n <= count:
        return list(range(n))
    return sorted({round(float(v)) for v in np.linspace(0, n - 1, count + 2)[1:-1]})


def slices_figure(wmap: WorkspaceMap, robot: WorkspaceRobot, axis: str = "z",
                  count: int = 6, title: str = "") -> Any:
    """Heat maps of the worst-orientation margin on ``count`` planes normal to ``axis``.

    Parameters
    ----------
    wmap : WorkspaceMap
        The map.
    robot : WorkspaceRobot
        For the base points (world frame, m).
    axis : {"x", "y", "z"}
        Normal of the slicing planes.
    count : int
        Number of planes (evenly spaced grid indices).
    title : str
        Prefix of the figure title (e.g. the scenario name).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    a = AXES.index(axis)
    u, v = [i for i in range(3) if i != a]
    g = wmap.grid
    coords = (g.x, g.y, g.z)
    values = _banded(wmap.margin_all, wmap.tolerance)
    idx = _pick(values.shape[a], count)
    ncols = min(3, len(idx))
    nrows = (len(idx) + ncols - 1) // ncols
    span_u = g.upper[u] - g.lower[u]
    span_v = g.upper[v] - g.lower[v]
    panel_w = 3.6
    panel_h = max(1.6, min(6.0, panel_w * span_v / span_u))
    fig = Figure(figsize=(panel_w * ncols + 1.4, panel_h * nrows + 1.0), dpi=DPI,
                 layout="constrained")
    norm = _norm(values)
    axs = fig.subplots(nrows, ncols, squeeze=False)
    image = None
    for n, ax in enumerate(axs.flat):
        if n >= len(idx):
            ax.set_axis_off()
            continue
        k = idx[n]
        plane = np.take(values, k, axis=a)  # 2-D over (u, v)
        image = ax.imshow(plane.T, origin="lower", cmap="RdBu", norm=norm, aspect="equal",
                          extent=(g.lower[u], g.upper[u], g.lower[v], g.upper[v]),
                          interpolation="nearest")
        if wmap.margin_criterion == "wrench_closure":
            level = wmap.tolerance
        else:
            level = 0.0
        if np.nanmin(plane) < level < np.nanmax(plane):
            ax.contour(coords[u], coords[v], plane.T, levels=[level], colors="k",
                       linewidths=1.0)
        ax.scatter(robot.base[:, u], robot.base[:, v], marker="^", s=36, c="k",
                   edgecolors="w", linewidths=0.6, zorder=5, clip_on=False,
                   label="base points (projected)")
        ax.set_xlim(g.lower[u] - 0.03 * span_u, g.upper[u] + 0.03 * span_u)
        ax.set_ylim(g.lower[v] - 0.03 * span_v, g.upper[v] + 0.03 * span_v)
        ax.set_title(f"{axis} = {coords[a][k]:.3g} m", fontsize=10)
        ax.set_xlabel(f"{AXES[u]} [m]")
        ax.set_ylabel(f"{AXES[v]} [m]")
        ax.tick_params(labelsize=8)
    if image is not None:
        cbar = fig.colorbar(image, ax=axs, shrink=0.9)
        cbar.set_label(_margin_label(wmap.margin_criterion, wmap.moment_length))
    K = wmap.orientations.shape[0]
    if K > 1:
        worst = f"worst of {K} orientations"
    else:
        worst = "orientation (" + ", ".join(f"{v:.3g}" for v in wmap.orientations[0]) + ") rad"
    required = ""
    if wmap.margin_criterion == "dynamic_feasible" and wmap.velocity_box is not None \
            and wmap.acceleration_box is not None:
        def fmt(v: Any) -> str:
            return ", ".join(f"{x:.3g}" for x in v)

        required = (f"\nrequired wrench: inverse dynamics at every corner of the velocity box "
                    f"({fmt(wmap.velocity_box)}) and the acceleration box "
                    f"({fmt(wmap.acceleration_box)})")
    elif wmap.margin_criterion == "wrench_feasible":
        h = wmap.half_widths
        required = ("\nrequired wrench: gravity compensation" if not np.any(h) else
                    "\nrequired wrench: gravity compensation + box of half-widths "
                    f"({h[0]:.3g}, {h[1]:.3g}, {h[2]:.3g}) N, ({h[3]:.3g}, {h[4]:.3g}, "
                    f"{h[5]:.3g}) N m")
    fig.suptitle(f"{title + ': ' if title else ''}"
                 f"{wmap.margin_criterion.replace('_', '-')} margin, "
                 f"{worst}; black line: feasible boundary; triangles: base points{required}",
                 fontsize=10)
    return fig


FAIL_CATEGORIES = (
    ("feasible", "#c7e9c0"),
    ("wrench criterion only", "#fdae6b"),
    ("cable-cable", "#de2d26"),
    ("cable-platform", "#756bb1"),
    ("cable-obstacle", "#636363"),
    ("several interferences", "#3182bd"),
    ("wrench and interference", "#8c2d04"),
)
"""Categories of :func:`fails_figure` and their colours."""


def fail_categories(fails: NDArray[np.int8]) -> NDArray[np.int64]:
    """Category index (into :data:`FAIL_CATEGORIES`) of each ``fails`` code (bits: 8 wrench,
    1 cable-cable, 2 cable-platform, 4 cable-obstacle)."""
    f = np.asarray(fails, dtype=np.int64)
    inter = f & 7
    several = (inter != 0) & ((inter & (inter - 1)) != 0)
    out = np.zeros(f.shape, dtype=np.int64)
    out[(f & 8) != 0] = 1
    out[inter == 1] = 2
    out[inter == 2] = 3
    out[inter == 4] = 4
    out[several] = 5
    out[((f & 8) != 0) & (inter != 0)] = 6
    return out


def fails_figure(wmap: WorkspaceMap, robot: WorkspaceRobot, axis: str = "z", count: int = 6,
                 title: str = "") -> Any:
    """Which constraint fails where, on ``count`` planes normal to ``axis`` (codes OR-ed
    over the orientations). Needs a map with ``interference_free``."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    a = AXES.index(axis)
    u, v = [i for i in range(3) if i != a]
    g = wmap.grid
    coords = (g.x, g.y, g.z)
    cats = fail_categories(np.bitwise_or.reduce(wmap.fails, axis=0))
    idx = _pick(cats.shape[a], count)
    ncols = min(3, len(idx))
    nrows = (len(idx) + ncols - 1) // ncols
    span_u = g.upper[u] - g.lower[u]
    span_v = g.upper[v] - g.lower[v]
    panel_w = 3.6
    panel_h = max(1.6, min(6.0, panel_w * span_v / span_u))
    fig = Figure(figsize=(panel_w * ncols + 2.6, panel_h * nrows + 1.0), dpi=DPI,
                 layout="constrained")
    cmap = ListedColormap([c for _, c in FAIL_CATEGORIES])
    norm = BoundaryNorm(np.arange(len(FAIL_CATEGORIES) + 1) - 0.5, cmap.N)
    axs = fig.subplots(nrows, ncols, squeeze=False)
    hu, hv = g.spacing[u], g.spacing[v]
    for n, ax in enumerate(axs.flat):
        if n >= len(idx):
            ax.set_axis_off()
            continue
        k = idx[n]
        plane = np.take(cats, k, axis=a)
        extent = (coords[u][0] - hu / 2, coords[u][-1] + hu / 2, coords[v][0] - hv / 2,
                  coords[v][-1] + hv / 2)
        ax.imshow(plane.T, origin="lower", cmap=cmap, norm=norm, aspect="equal",
                  extent=extent, interpolation="nearest")
        ax.scatter(robot.base[:, u], robot.base[:, v], marker="^", s=36, c="k",
                   edgecolors="w", linewidths=0.6, zorder=5, clip_on=False)
        ax.set_title(f"{axis} = {coords[a][k]:.3g} m", fontsize=10)
        ax.set_xlabel(f"{AXES[u]} [m]")
        ax.set_ylabel(f"{AXES[v]} [m]")
        ax.tick_params(labelsize=8)
    present = sorted(set(np.unique(cats).tolist()))
    fig.legend(handles=[Patch(color=FAIL_CATEGORIES[c][1], label=FAIL_CATEGORIES[c][0])
                        for c in present], loc="outside right upper", fontsize=8)
    K = wmap.orientations.shape[0]
    worst = (f"any of {K} orientations" if K > 1 else "orientation (" +
             ", ".join(f"{v:.3g}" for v in wmap.orientations[0]) + ") rad")
    fig.suptitle(f"{title + ': ' if title else ''}{wmap.criterion}: which constraint fails, "
                 f"{worst}; triangles: base points", fontsize=10)
    return fig


def _boundary_cells(feasible: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """Feasible cells with at least one infeasible (or outside) face neighbour."""
    padded = np.pad(feasible, 1, constant_values=False)
    inner = np.ones_like(feasible)
    for a in range(3):
        for s in (-1, 1):
            inner &= np.roll(padded, s, axis=a)[1:-1, 1:-1, 1:-1]
    return np.asarray(feasible & ~inner)


def _box_edges(ax: Any, lower: Sequence[float], upper: Sequence[float], **kw: Any) -> None:
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    corners = np.array([[lo[0] if i & 1 == 0 else hi[0], lo[1] if i & 2 == 0 else hi[1],
                         lo[2] if i & 4 == 0 else hi[2]] for i in range(8)])
    for i in range(8):
        for bit in (1, 2, 4):
            j = i | bit
            if j != i:
                seg = corners[[i, j]]
                ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], **kw)


def region_figure(wmap: WorkspaceMap, robot: WorkspaceRobot, frame: Box | None,
                  title: str = "", max_points: int = 30000) -> Any:
    """3-D view of the feasible region (boundary cells, coloured by z) with the frame box.

    Parameters
    ----------
    wmap : WorkspaceMap
        The map (``feasible_all`` is drawn).
    robot : WorkspaceRobot
        Base points.
    frame : (lower, upper) or None
        Frame box (m); the map bounds are drawn when None.
    title : str
        Prefix of the title.
    max_points : int
        At most this many cells are drawn (a deterministic stride).
    """
    from matplotlib.figure import Figure

    g = wmap.grid
    fig = Figure(figsize=(7.5, 6.5), dpi=DPI, layout="constrained")
    ax = fig.add_subplot(projection="3d")
    cells = _boundary_cells(wmap.feasible_all)
    i, j, k = np.nonzero(cells)
    stride = max(1, int(np.ceil(i.size / max_points)))
    i, j, k = i[::stride], j[::stride], k[::stride]
    if i.size:
        sc = ax.scatter(g.x[i], g.y[j], g.z[k], c=g.z[k], cmap="viridis", s=3, alpha=0.6,
                        depthshade=False, linewidths=0)
        cbar = fig.colorbar(sc, ax=ax, shrink=0.6, pad=0.08)
        cbar.set_label("z [m] of the region's boundary cells")
    lo: Sequence[float] = list(g.lower) if frame is None else frame[0]
    hi: Sequence[float] = list(g.upper) if frame is None else frame[1]
    _box_edges(ax, lo, hi, color="0.3", linewidth=0.8)
    ax.scatter(robot.base[:, 0], robot.base[:, 1], robot.base[:, 2], marker="^", s=40, c="r",
               depthshade=False, label="base points")
    allpts = np.vstack([np.asarray([lo, hi], float), robot.base])
    span = np.ptp(allpts, axis=0)
    ax.set_box_aspect(tuple(np.maximum(span, 1e-3 * span.max())))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    _few_ticks(ax, three_d=True)
    ax.legend(loc="upper left", fontsize=8)
    s = wmap.summary()
    ax.set_title(f"{title + ': ' if title else ''}feasible region ({wmap.criterion}), "
                 f"{s['feasible_volume']:.3g} m^3 = {100 * s['feasible_fraction']:.1f} % "
                 f"of the grid\n(boundary cells shown; grey: frame box)", fontsize=10)
    return fig


def path_figure(check: PathCheck, robot: WorkspaceRobot, frame: Box | None,
                title: str = "") -> Any:
    """The reference path coloured by its capacity margin, and the margin against time."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12.0, 5.2), dpi=DPI, layout="constrained")
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax = fig.add_subplot(1, 2, 2)
    shown = _banded(check.margin, check.tolerance)
    norm = _norm(shown)
    p = check.pose
    step = max(1, p.shape[0] // 4000)  # at most ~4000 markers in the 3-D view
    sc = ax3.scatter(p[::step, 0], p[::step, 1], p[::step, 2], c=shown[::step],
                     cmap="RdBu", norm=norm, s=4, depthshade=False, linewidths=0)
    i = check.argmin
    ax3.scatter([p[i, 0]], [p[i, 1]], [p[i, 2]], marker="x", s=80, c="m", depthshade=False,
                label=f"min margin (t = {check.time[i]:.3g} s)")
    lo_p, hi_p = p[:, :3].min(axis=0), p[:, :3].max(axis=0)
    context = np.vstack([robot.base] + ([np.asarray(frame, float)] if frame else []))
    big = np.linalg.norm(np.ptp(context, axis=0))
    if np.linalg.norm(hi_p - lo_p) >= 0.25 * big:
        if frame is not None:
            _box_edges(ax3, frame[0], frame[1], color="0.3", linewidth=0.8)
        ax3.scatter(robot.base[:, 0], robot.base[:, 1], robot.base[:, 2], marker="^", s=40,
                    c="k", depthshade=False, label="base points")
        pts = np.vstack([context, p[:, :3]])
        ax3.set_title("path in the frame", fontsize=9)
    else:  # a short path: zoom on it (frame and base points are far away)
        half = 0.6 * max(float(np.max(hi_p - lo_p)), 0.1)  # a cube around the path
        mid = 0.5 * (lo_p + hi_p)
        pts = np.vstack([mid - half, mid + half])
        ax3.set_xlim(pts[0, 0], pts[1, 0])
        ax3.set_ylim(pts[0, 1], pts[1, 1])
        ax3.set_zlim(pts[0, 2], pts[1, 2])
        ax3.set_title("path (zoomed; frame and base points not shown)", fontsize=9)
    span = np.ptp(pts, axis=0)
    ax3.set_box_aspect(tuple(np.maximum(span, 1e-3 * span.max())))
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    _few_ticks(ax3, three_d=True)
    ax3.legend(loc="upper left", fontsize=8)
    cbar = fig.colorbar(sc, ax=ax3, shrink=0.7, location="bottom", pad=0.02)
    label = _margin_label("wrench_feasible", check.moment_length)
    cbar.set_label(label)
    ax.plot(check.time, check.margin, color="C0", linewidth=1.2, label="margin")
    ax.axhline(0.0, color="k", linewidth=0.8)
    bad = ~check.feasible
    if np.any(bad):
        ax.scatter(check.time[bad], check.margin[bad], s=6, c="r", label="infeasible samples",
                   zorder=3)
    ax.scatter([check.time[i]], [check.margin[i]], marker="x", s=60, c="m", zorder=4,
               label=f"min {check.margin[i]:.4g} at t = {check.time[i]:.3g} s")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(label)
    ax.grid(True, linewidth=0.4, alpha=0.6)
    ax.legend(fontsize=8, loc="best")
    first = check.first_infeasible
    verdict = ("feasible at every sample" if first is None
               else f"first infeasible at t = {check.time[first]:.4g} s")
    fig.suptitle(f"{title + ': ' if title else ''}reference path, required wrench "
                 f"U = A Xdd + Q Xd - P - H; {verdict}", fontsize=10)
    return fig


def save_figure(fig: Any, path: Path, formats: Sequence[str] = ("png",)) -> list[Path]:
    """Save ``fig`` as ``path`` with each suffix in ``formats``, reproducibly."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    written = []
    for fmt in formats:
        out = path.with_suffix("." + fmt)
        if fmt == "png":
            fig.savefig(out, format="png", metadata={"Software": None})
        elif fmt == "svg":
            with matplotlib.rc_context({"svg.hashsalt": "cdpr-workspace"}):
                fig.savefig(out, format="svg", metadata={"Date": None})
        else:
            fig.savefig(out, format=fmt)
        written.append(out)
    return written


def write_plots(
    folder: str | Path,
    wmap: WorkspaceMap,
    robot: WorkspaceRobot,
    *,
    frame: Box | None = None,
    path_check: PathCheck | None = None,
    title: str = "",
    formats: Sequence[str] = ("png",),
) -> list[Path]:
    """Write every figure into ``folder`` (created); return the files written."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    for axis in ("z", "y", "x"):
        files += save_figure(slices_figure(wmap, robot, axis, title=title),
                             out / f"slices_{axis}", formats)
    files += save_figure(region_figure(wmap, robot, frame, title=title), out / "feasible_3d",
                         formats)
    if wmap.interference is not None:
        files += save_figure(fails_figure(wmap, robot, "z", title=title), out / "fails_z",
                             formats)
    if path_check is not None:
        files += save_figure(path_figure(path_check, robot, frame, title=title), out / "path",
                             formats)
    return files


__all__ = ["fails_figure", "path_figure", "region_figure", "save_figure", "slices_figure",
           "write_plots"]
