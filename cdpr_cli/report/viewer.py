"""The interactive 3-D viewer of ``report.html``: rotate, zoom, scrub and play the runs together.

One 3-D scene per run, side by side, with the same content as ``cdpr animate``
(frame box, base points, reference and travelled path, cables coloured by tension,
slack cables dashed grey, saturated cables marked, the platform's outline, time and
the largest tracking error so far). A time slider and a play button drive every scene
at once; rotating one scene turns the others with it.

It is drawn by plotly.js, the minified ``gl3d`` partial bundle (scatter3d and the
other 3-D traces only, MIT licence) shipped in ``cdpr_cli/report/vendor/`` and inlined
into the page, so the page opens offline and fetches nothing. The runs are decimated to
at most :data:`MAX_FRAMES` frames; coordinates are rounded to 10 µm and tensions to
0.01 N, which is far below what the view can show.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from cdpr_cli.report.animation import (
    RunFrames,
    Timing,
    box_edges,
    cable_states,
    load_frames,
    platform_edges,
    run_span,
)

MAX_FRAMES = 200
"""Largest number of frames per run in the page."""

PLOTLY_FILE = "plotly-gl3d.min.js"
"""The vendored plotly.js bundle (plotly.js-gl3d-dist-min 4.1.1 from npm)."""

PLOTLY_VERSION = "4.1.1"

DEFAULT_CAMERA: dict[str, Any] = {"eye": {"x": 1.6, "y": -1.6, "z": 0.7}}
"""The scene's camera: from the front right, a little above."""
_ORTHO = {"type": "orthographic"}
PLANE_CAMERAS: dict[str, dict[str, Any]] = {
    "xy": {"eye": {"x": 0.0, "y": 0.0, "z": 2.2}, "up": {"x": 0.0, "y": 1.0, "z": 0.0},
           "projection": _ORTHO},
    "xz": {"eye": {"x": 0.0, "y": -2.2, "z": 0.0}, "up": {"x": 0.0, "y": 0.0, "z": 1.0},
           "projection": _ORTHO},
    "yz": {"eye": {"x": 2.2, "y": 0.0, "z": 0.0}, "up": {"x": 0.0, "y": 0.0, "z": 1.0},
           "projection": _ORTHO},
}
"""A planar run's camera (by its motion pattern's plane): along the plane's normal, the
plane's first axis to the right and its second up (xy seen from above, x right, y up;
xz from the front, x right, z up; yz from +x, y right, z up), as ``cdpr animate``, with
an orthographic projection so that the plane is drawn to scale (the reader can still
rotate it)."""

COORD_DECIMALS = 5  # 10 µm: the view cannot show less
TENSION_DECIMALS = 2  # 0.01 N


def plotly_js() -> str:
    """The plotly.js bundle's source text (about 1.75 MB)."""
    return (resources.files("cdpr_cli.report") / "vendor" / PLOTLY_FILE).read_text(
        encoding="utf-8")


def _segments(a: np.ndarray, b: np.ndarray) -> tuple[list[Any], list[Any], list[Any]]:
    """Line segments a_i -> b_i as plotly x, y, z lists with ``None`` gaps between them."""
    xs: list[Any] = []
    ys: list[Any] = []
    zs: list[Any] = []
    for p, q in zip(a, b, strict=True):
        xs += [float(p[0]), float(q[0]), None]
        ys += [float(p[1]), float(q[1]), None]
        zs += [float(p[2]), float(q[2]), None]
    return xs, ys, zs


def _round(values: list[Any], decimals: int) -> list[Any]:
    return [None if v is None else round(v, decimals) for v in values]


def _xyz(a: np.ndarray, b: np.ndarray) -> dict[str, list[Any]]:
    xs, ys, zs = _segments(a, b)
    return {"x": _round(xs, COORD_DECIMALS), "y": _round(ys, COORD_DECIMALS),
            "z": _round(zs, COORD_DECIMALS)}


def _si(value: float, unit: str) -> str:
    from cdpr_cli.report.animation import _si as si

    return si(value, unit)


@dataclass(frozen=True)
class ViewerData:
    """The figure of the viewer, ready for ``Plotly.newPlot``.

    Attributes
    ----------
    data : list of dict
        Traces at frame 0.
    layout : dict
        Scenes, slider, play button.
    frames : list of dict
        One plotly frame per time, updating the moving traces of every scene.
    n_frames : int
        Frames per run.
    """

    data: list[dict[str, Any]]
    layout: dict[str, Any]
    frames: list[dict[str, Any]]
    n_frames: int

    def to_json(self) -> str:
        """The figure as compact JSON (``</`` escaped so it can sit inside a script tag)."""
        text = json.dumps({"data": self.data, "layout": self.layout, "frames": self.frames},
                          separators=(",", ":"), allow_nan=False)
        return text.replace("</", "<\\/")


def build_viewer(runs: Sequence[RunFrames], labels: Sequence[str] | None = None) -> ViewerData:
    """Plotly traces, layout and frames of ``runs`` (loaded at the same frame times).

    Parameters
    ----------
    runs : sequence of RunFrames
        The runs, e.g. from :func:`cdpr_cli.report.animation.load_frames`.
    labels : sequence of str, optional
        Scene titles (default the runs' labels).
    """
    n = len(runs)
    labels = list(labels) if labels is not None else [r.label for r in runs]
    t_lo = min(float(np.min(r.tension_min)) for r in runs)
    t_hi = max(float(np.max(r.tension_max)) for r in runs)
    data: list[dict[str, Any]] = []
    moving: list[list[int]] = []  # trace indices per run: cables, slack, saturated, platform
    layout: dict[str, Any] = {
        "margin": {"l": 0, "r": 0, "t": 30, "b": 0},
        "showlegend": False,
        "paper_bgcolor": "white",
        "annotations": [],
        "uirevision": "keep",  # frames never reset the camera the reader chose
    }
    gap = 0.02
    width = (1.0 - gap * (n - 1)) / n
    for k, r in enumerate(runs):
        scene = "scene" if k == 0 else f"scene{k + 1}"
        lo, hi = r.box_min, r.box_max
        extent = hi - lo
        big = float(np.max(extent))
        layout[scene] = {
            "domain": {"x": [k * (width + gap), k * (width + gap) + width], "y": [0.08, 1.0]},
            "xaxis": {"range": [float(lo[0]), float(hi[0])], "title": {"text": "x (m)"}},
            "yaxis": {"range": [float(lo[1]), float(hi[1])], "title": {"text": "y (m)"}},
            "zaxis": {"range": [float(lo[2]), float(hi[2])], "title": {"text": "z (m)"}},
            "aspectmode": "manual",
            "aspectratio": {a: float(e / big) for a, e in zip("xyz", extent, strict=True)},
            "camera": PLANE_CAMERAS.get(r.plane, DEFAULT_CAMERA),
        }
        edges = box_edges(lo, hi)
        data.append({"type": "scatter3d", "mode": "lines", "scene": scene, "hoverinfo": "skip",
                     **_xyz(edges[:, 0], edges[:, 1]),
                     "line": {"color": "#999999", "width": 2}, "name": "frame"})
        data.append({"type": "scatter3d", "mode": "markers", "scene": scene, "name": "base points",
                     "x": r.base_points[:, 0].tolist(), "y": r.base_points[:, 1].tolist(),
                     "z": r.base_points[:, 2].tolist(),
                     "marker": {"color": "black", "size": 3}})
        data.append({"type": "scatter3d", "mode": "lines", "scene": scene, "name": "reference",
                     "x": _round(r.path[:, 0].tolist(), COORD_DECIMALS),
                     "y": _round(r.path[:, 1].tolist(), COORD_DECIMALS),
                     "z": _round(r.path[:, 2].tolist(), COORD_DECIMALS),
                     "line": {"color": "#ff7f0e", "width": 2, "dash": "dash"}})
        data.append({"type": "scatter3d", "mode": "lines", "scene": scene, "name": "travelled",
                     "x": _round(r.pose[:, 0].tolist(), COORD_DECIMALS),
                     "y": _round(r.pose[:, 1].tolist(), COORD_DECIMALS),
                     "z": _round(r.pose[:, 2].tolist(), COORD_DECIMALS),
                     "line": {"color": "#d62728", "width": 3}})
        base_index = len(data)
        taut, slack, sat, body = _moving_traces(r, 0, platform_edges(r.platform_points),
                                                r.points[0])
        taut["line"].update({"colorscale": "Viridis", "cmin": t_lo, "cmax": t_hi,
                             "showscale": k == n - 1,
                             "colorbar": {"title": {"text": "tension (N)"}, "len": 0.8}})
        for trace in (taut, slack, sat, body):
            trace["scene"] = scene
            data.append(trace)
        moving.append(list(range(base_index, base_index + 4)))
        layout["annotations"].append({
            "text": labels[k] + ("" if r.status == "complete" else f" ({r.status})"),
            "x": k * (width + gap) + width / 2, "y": 1.0, "xref": "paper", "yref": "paper",
            "xanchor": "center", "yanchor": "bottom", "showarrow": False,
            "font": {"size": 14}})
    n_frames = len(runs[0].times)
    edge_sets = [platform_edges(r.platform_points) for r in runs]
    points = [r.points for r in runs]  # (F, m, 3) each, computed once
    err_p = [np.maximum.accumulate(r.position_error) for r in runs]
    err_r = [np.maximum.accumulate(r.rotation_error) for r in runs]
    frames: list[dict[str, Any]] = []
    for f in range(n_frames):
        fdata: list[dict[str, Any]] = []
        traces: list[int] = []
        notes = []
        for k, r in enumerate(runs):
            fdata += list(_moving_traces(r, f, edge_sets[k], points[k][f], style=False))
            traces += moving[k]
            notes.append(_status_note(r, f, float(err_p[k][f]), float(err_r[k][f]),
                                      k, n, width, gap))
        frames.append({"name": f"{runs[0].times[f]:.3f}", "data": fdata, "traces": traces,
                       "layout": {"annotations": layout["annotations"][:n] + notes}})
    layout["annotations"] = layout["annotations"] + frames[0]["layout"]["annotations"][n:]
    step_ms = 1000.0 * (float(runs[0].times[1] - runs[0].times[0]) if n_frames > 1 else 0.1)
    play_ms = max(40.0, step_ms)  # about real time, at most 25 redraws per second
    anim = {"mode": "immediate", "transition": {"duration": 0}}
    layout["sliders"] = [{
        "active": 0, "x": 0.08, "len": 0.9, "y": 0.0, "yanchor": "bottom",
        "currentvalue": {"visible": False}, "pad": {"t": 10, "b": 0},
        "steps": [{"label": fr["name"] if i % max(1, len(frames) // 10) == 0 else "",
                   "method": "animate",
                   "args": [[fr["name"]], {**anim, "frame": {"duration": 0, "redraw": True}}]}
                  for i, fr in enumerate(frames)],
    }]
    layout["updatemenus"] = [{
        "type": "buttons", "showactive": False, "x": 0.0, "y": 0.0, "xanchor": "left",
        "yanchor": "bottom", "direction": "left", "pad": {"t": 10, "r": 10},
        "buttons": [
            {"label": "▶ play", "method": "animate",
             "args": [None, {**anim, "fromcurrent": True,
                             "frame": {"duration": play_ms, "redraw": True}}]},
            {"label": "❚❚", "method": "animate",
             "args": [[None], {**anim, "frame": {"duration": 0, "redraw": False}}]},
        ],
    }]
    return ViewerData(data=data, layout=layout, frames=frames, n_frames=n_frames)


def _status_note(r: RunFrames, f: int, ep: float, er: float, k: int, n: int, width: float,
                 gap: float) -> dict[str, Any]:
    ended = r.sample_time[f] < r.times[f] - 1e-9 * max(1.0, float(r.times[f]))
    text = (f"t = {r.times[f]:.3f} s<br>max |e_pos| = {_si(ep, 'm')}<br>"
            f"max |e_rot| = {_si(er, 'rad')}" + (f"<br>run ended at {r.end_time:.3f} s"
                                                  if ended else ""))
    return {"text": text, "x": k * (width + gap) + 0.01, "y": 0.97, "xref": "paper",
            "yref": "paper", "xanchor": "left", "yanchor": "top", "showarrow": False,
            "align": "left", "font": {"family": "monospace", "size": 11},
            "bgcolor": "rgba(255,255,255,0.8)"}


def _moving_traces(r: RunFrames, f: int, edges: list[tuple[int, int]], pts: np.ndarray,
                   style: bool = True
                   ) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any], dict[str, Any]]:
    """Taut cables (coloured by tension), slack cables, saturation markers, platform outline.

    ``pts`` are the world attachment points of frame ``f``, (m, 3) in m. With
    ``style=False`` only the data that changes is given (for frames).
    """
    tau = r.tension[f]
    slack, sat = (s[0] for s in cable_states(tau[None, :], r.tension_max))
    taut_idx = np.flatnonzero(~slack)
    slack_idx = np.flatnonzero(slack)
    taut = _xyz(r.base_points[taut_idx], pts[taut_idx])
    colour = [round(float(tau[i]), TENSION_DECIMALS) for i in taut_idx for _ in range(3)]
    taut_t: dict[str, Any] = {**taut, "line": {"color": colour}}
    slack_t: dict[str, Any] = _xyz(r.base_points[slack_idx], pts[slack_idx])
    mids = 0.5 * (r.base_points[sat] + pts[sat])
    sat_t: dict[str, Any] = {"x": mids[:, 0].round(COORD_DECIMALS).tolist(),
                             "y": mids[:, 1].round(COORD_DECIMALS).tolist(),
                             "z": mids[:, 2].round(COORD_DECIMALS).tolist()}
    ii = [i for i, _ in edges]
    jj = [j for _, j in edges]
    body_t: dict[str, Any] = _xyz(pts[ii], pts[jj])
    for t in (slack_t, sat_t, body_t, taut_t):
        if not t["x"]:  # plotly keeps the previous points when a frame gives an empty list
            t.update({"x": [None], "y": [None], "z": [None]})
    if style:
        taut_t.update({"type": "scatter3d", "mode": "lines", "name": "cables",
                       "hoverinfo": "skip"})
        taut_t["line"]["width"] = 5
        slack_t.update({"type": "scatter3d", "mode": "lines", "name": "slack cables",
                        "line": {"color": "#8c8c8c", "width": 3, "dash": "dash"},
                        "hoverinfo": "skip"})
        sat_t.update({"type": "scatter3d", "mode": "markers", "name": "saturated",
                      "marker": {"color": "crimson", "size": 5, "symbol": "diamond"},
                      "hoverinfo": "skip"})
        body_t.update({"type": "scatter3d", "mode": "lines", "name": "platform",
                       "line": {"color": "#262626", "width": 4}, "hoverinfo": "skip"})
    return taut_t, slack_t, sat_t, body_t


def load_viewer(paths: Sequence[str | Path], labels: Sequence[str] | None = None,
                max_frames: int = MAX_FRAMES) -> ViewerData:
    """Read the frames of several results files and build the viewer.

    Parameters
    ----------
    paths : sequence of str or Path
        Results files, played together (the same frame times for all).
    labels : sequence of str, optional
        Scene titles.
    max_frames : int
        Largest number of frames (the step is a whole number of samples).
    """
    t0, t1, dt = run_span(paths)
    # a whole number of samples per frame, at most max_frames frames, and the last sample
    step = max(1, math.ceil((t1 - t0) / (max(1, max_frames - 2) * dt) - 1e-9))
    times = t0 + step * dt * np.arange(math.floor((t1 - t0) / (step * dt) + 1e-9) + 1)
    if times[-1] < t1 - 1e-9 * max(1.0, abs(t1)):
        times = np.append(times, t1)
    timing = Timing(times=times.astype(np.float64), fps=1.0, speed=step * dt)
    runs = [load_frames(p, timing.times) for p in paths]
    return build_viewer(runs, labels)


_VIEWER_JS = """
(function () {
  var fig = JSON.parse(document.getElementById("cdpr-viewer-data").textContent);
  var div = document.getElementById("cdpr-viewer");
  var status = document.getElementById("cdpr-viewer-status");
  Plotly.newPlot(div, fig.data, fig.layout, {responsive: true, displaylogo: false,
                 modeBarButtonsToRemove: ["toImage"]}).then(function () {
    return Plotly.addFrames(div, fig.frames);
  }).then(function () {
    // rotating one scene turns the others with it
    var syncing = false;
    div.on("plotly_relayout", function (ev) {
      if (syncing) { return; }
      var camera = null;
      Object.keys(ev).forEach(function (key) {
        var m = /^(scene\\d*)\\.camera$/.exec(key);
        if (m) { camera = ev[key]; }
      });
      if (!camera) { return; }
      var update = {};
      Object.keys(div.layout).forEach(function (key) {
        if (/^scene\\d*$/.test(key)) { update[key + ".camera"] = camera; }
      });
      syncing = true;
      Plotly.relayout(div, update).then(function () { syncing = false; });
    });
    status.textContent = "ready";
    document.body.setAttribute("data-viewer", "ready");
  }).catch(function (err) {
    status.textContent = "the viewer failed: " + err;
    document.body.setAttribute("data-viewer", "failed");
    console.error(err);
  });
})();
"""


def viewer_section(viewer: ViewerData, n_runs: int) -> str:
    """The HTML of the viewer: a container, the figure as JSON, plotly.js and the glue.

    Every script is inline; nothing is fetched. The caption states the page size the
    viewer adds.
    """
    js = plotly_js()
    payload = viewer.to_json()
    height = 560
    size_note = (f"{viewer.n_frames} frames per run; {len(payload) / 1e3:,.0f} kB of data "
                 f"and {len(js) / 1e6:.2f} MB of plotly.js {PLOTLY_VERSION} (gl3d bundle), "
                 "inlined so that the page opens offline")
    return "\n".join([
        '<section id="viewer">',
        f'<div id="cdpr-viewer" style="width:100%;height:{height}px"></div>',
        '<p class="sub" id="cdpr-viewer-caption">Drag to rotate (every scene turns '
        "together), scroll to zoom, move the slider or press play. Cables are coloured "
        "by tension; slack cables (0 N) are dashed grey; "
        "saturated cables (at their upper bound) carry a red diamond. Orange dashed: reference "
        f"path; red: travelled path. {n_runs} run(s), {size_note}. "
        '<span id="cdpr-viewer-status">loading…</span></p>',
        f'<script type="application/json" id="cdpr-viewer-data">{payload}</script>',
        f"<script>{js}</script>",
        f"<script>{_VIEWER_JS}</script>",
        "</section>",
    ])
