"""Figures and the HTML page of a sweep folder (``cdpr sweep report DIR``).

Per grid group (one grid point with all its draws and seeds): box plots of RMSE and
of ME per DOF over the complete cases; each metric against each random parameter;
the failure rate by status. ``DIR/report/report.html`` embeds every figure (base64
PNG) and the group table, so it opens offline; the PNGs are beside it.
"""

from __future__ import annotations

import base64
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cdpr_cli.model.motion import COORDINATES
from cdpr_cli.study.worker import COMPLETE

if TYPE_CHECKING:
    from matplotlib.figure import Figure

_DOF_LABELS = ("x", "y", "z", "φx", "φy", "φz")
_UNITS = ("m", "m", "m", "rad", "rad", "rad")


def dofs_of(man: dict[str, Any]) -> tuple[str, ...]:
    """The pose coordinates of a sweep's summary columns (``rmse_<name>``): all six, or a
    motion pattern's free ones."""
    cols = man.get("columns", [])
    found = tuple(c[5:] for c in cols if c.startswith("rmse_") and c[5:] in COORDINATES)
    return found or COORDINATES


def _grid(n: int) -> tuple[int, int]:
    """Rows and columns of a figure with one panel per DOF."""
    return (2, 3) if n > 3 else (1, n)


def _label(d: str) -> str:
    return _DOF_LABELS[COORDINATES.index(d)]


def _unit(d: str) -> str:
    return _UNITS[COORDINATES.index(d)]


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


def groups(man: dict[str, Any], rows: Sequence[dict[str, str]]
           ) -> list[tuple[str, list[dict[str, str]]]]:
    """Rows by grid group, in group order, each with its label (``key=value, ...``)."""
    out: dict[int, list[dict[str, str]]] = {}
    for r in rows:
        out.setdefault(int(r["group"]), []).append(r)
    keys = man.get("grid", [])
    labelled = []
    for g in sorted(out):
        first = out[g][0]
        label = "\n".join(f"{k.rsplit('.', 1)[-1]}={first[k]}" for k in keys) or "all cases"
        labelled.append((label, out[g]))
    return labelled


def group_table(man: dict[str, Any], rows: Sequence[dict[str, str]]) -> str:
    """Markdown table: per group, cases, failed, and the median (and p95) RMSE per DOF."""
    import numpy as np

    dofs = dofs_of(man)
    head = ["group", "cases", "failed", *(f"median rmse_{d}" for d in dofs),
            f"p95 rmse_{dofs[0]}"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for label, rs in groups(man, rows):
        ok = [r for r in rs if r["status"] == COMPLETE]
        cells = [label.replace("\n", ", "), str(len(rs)), str(len(rs) - len(ok))]
        for d in dofs:
            v = [_float(r[f"rmse_{d}"]) for r in ok]
            cells.append(f"{np.median(v):.4g}" if v else "-")
        vx = [_float(r[f"rmse_{dofs[0]}"]) for r in ok]
        cells.append(f"{np.percentile(vx, 95):.4g}" if vx else "-")
        lines.append("| " + " | ".join(cells) + " |")
    total = f"{len(rows)} of {man['n_cases']} cases in the summary"
    return "\n".join([*lines, "", total])


def _ticks(ax: Any, labels: Sequence[str]) -> None:
    """Group labels under the boxes: in full for a few groups, numbered beyond."""
    if sum(max(len(x) for x in lab.split("\n")) for lab in labels) <= 48:
        ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=7)
    else:
        ax.set_xticks(range(1, len(labels) + 1), [str(i) for i in range(1, len(labels) + 1)],
                      fontsize=7)


def _spread_scale(ax: Any, values: Sequence[float]) -> None:
    """Log scale when the values span more than two decades (groups far apart)."""
    v = [x for x in values if x > 0 and math.isfinite(x)]
    if v and max(v) / min(v) > 100:
        ax.set_yscale("log")
    else:
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))


def _figure(rows: int, cols: int, width: float = 10.0, height: float = 5.5) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    fig.subplots(rows, cols)
    return fig


def box_figure(man: dict[str, Any], rows: Sequence[dict[str, str]], metric: str) -> Figure:
    """Box plots of ``metric`` (``rmse`` or ``me``) per DOF, one box per grid group."""
    gs = groups(man, rows)
    dofs = dofs_of(man)
    fig = _figure(*_grid(len(dofs)))
    name = "RMSE" if metric == "rmse" else "ME = max |e|"
    for j, ax in enumerate(fig.axes):
        data = [[_float(r[f"{metric}_{dofs[j]}"]) for r in rs if r["status"] == COMPLETE]
                for _, rs in gs]
        labels = [lab for lab, _ in gs]
        keep = [i for i, d in enumerate(data) if d]
        if keep:
            ax.boxplot([data[i] for i in keep], showfliers=True, widths=0.6)
            _ticks(ax, [labels[i] for i in keep])
        ax.set_title(f"{name} {_label(dofs[j])} ({_unit(dofs[j])})", fontsize=10)
        _spread_scale(ax, [x for d in data for x in d])
        ax.grid(True, axis="y", alpha=0.3)
    if sum(max(len(x) for x in lab.split("\n")) for lab, _ in gs) > 48:
        engine: Any = fig.get_layout_engine()  # constrained layout: leave room for the key
        engine.set(rect=(0, 0.05, 1, 0.95))
        fig.text(0.01, 0.0, "groups: " + "; ".join(f"{i}: {lab.replace(chr(10), ', ')}"
                                                   for i, (lab, _) in enumerate(gs, 1)),
                 fontsize=6, wrap=True)
    fig.suptitle(f"{man['name']}: {name} per DOF per grid group "
                 f"({sum(r['status'] == COMPLETE for r in rows)} complete cases)", fontsize=11)
    return fig


_KEY_UNITS = {
    "mass": "kg", "dt": "s", "duration": "s", "start": "s", "end": "s", "period": "s",
    "frequency": "Hz", "phase": "rad", "EA": "N", "damping": "N s", "drum_radius": "m",
    "inertia": "kg m^2", "min": "N", "max": "N", "torque_max": "N m", "speed_max": "m/s",
    "tension_kd": "s", "C": "1/s", "alpha": "m/s^2", "boundary_layer": "m/s",
    "natural_frequency": "rad/s", "noise_std": "m", "resolution": "m", "offset_std": "m",
    "anchor_std": "m", "delay": "periods", "velocity_cutoff": "Hz", "radius": "m",
}
"""Units of the scenario fields a sweep may vary, by the last name of the key."""

_SIX_UNITS = {"amplitude": ("N", "N m"), "wrench": ("N", "N m"), "std": ("N", "N m"),
              "pose_std": ("m", "rad"), "velocity_std": ("m/s", "rad/s"),
              "pose": ("m", "rad"), "to": ("m", "rad")}
"""Six-value fields: the unit of components 0-2 and of 3-5."""


def key_unit(key: str) -> str:
    """The unit of a swept scenario key (``robot.platform.mass`` -> ``kg``,
    ``disturbances.0.amplitude.4`` -> ``N m``), or ``""`` when it has none or is unknown."""
    parts = key.split(".")
    if len(parts) >= 2 and parts[-1].isdigit() and parts[-2] in _SIX_UNITS:
        low, high = _SIX_UNITS[parts[-2]]
        return low if int(parts[-1]) < 3 else high
    return _KEY_UNITS.get(parts[-1], "")


def figure_name(key: str) -> str:
    """A file-name-safe stem for a swept key: ``robot.platform.mass`` -> ``robot-platform-mass``."""
    import re

    return re.sub(r"[^A-Za-z0-9_-]+", "-", key).strip("-") or "key"


def scatter_figure(man: dict[str, Any], rows: Sequence[dict[str, str]], key: str,
                   metric: str = "rmse") -> Figure:
    """``metric`` per DOF against the random parameter ``key``, coloured by grid group."""
    dofs = dofs_of(man)
    fig = _figure(*_grid(len(dofs)))
    gs = groups(man, rows)
    for j, ax in enumerate(fig.axes):
        for g, (label, rs) in enumerate(gs):
            ok = [r for r in rs if r["status"] == COMPLETE]
            x = [_float(r[key]) for r in ok]
            y = [_float(r[f"{metric}_{dofs[j]}"]) for r in ok]
            # hollow markers of different shapes: groups that coincide stay visible
            ax.scatter(x, y, s=14, marker="os^Dv<>p"[g % 8], facecolors="none",
                       edgecolors=f"C{g % 10}", label=label.replace("\n", ", "),
                       linewidths=0.8)
        ax.set_title(f"{metric.upper()} {_label(dofs[j])} ({_unit(dofs[j])})", fontsize=10)
        unit = key_unit(key)
        ax.set_xlabel(f"{key} [{unit}]" if unit else key, fontsize=8)
        _spread_scale(ax, [_float(r[f"{metric}_{dofs[j]}"]) for r in rows
                           if r["status"] == COMPLETE])
        ax.grid(True, alpha=0.3)
    if len(gs) > 1:
        fig.axes[0].legend(fontsize=7, markerscale=2)
    fig.suptitle(f"{man['name']}: {metric.upper()} against {key}", fontsize=11)
    return fig


def paired_differences(man: dict[str, Any], rows: Sequence[dict[str, str]], metric: str = "rmse"
                       ) -> list[tuple[str, list[list[float]]]]:
    """Relative difference of each grid group to the first, case by paired case.

    Every grid group runs the same draws and seeds, so case ``(draw, rep)`` of group g and
    of group 0 differ only in the grid values: ``(m_g - m_0) / m_0`` per DOF, over the
    pairs where both completed. Returns ``(label, [values per DOF])`` per group g >= 1.
    """
    gs = groups(man, rows)
    if len(gs) < 2:
        return []
    ref = {(r["draw"], r["rep"]): r for r in gs[0][1] if r["status"] == COMPLETE}
    out = []
    dofs = dofs_of(man)
    for label, rs in gs[1:]:
        per_dof: list[list[float]] = [[] for _ in dofs]
        for r in rs:
            a = ref.get((r["draw"], r["rep"]))
            if a is None or r["status"] != COMPLETE:
                continue
            for j, d in enumerate(dofs):
                base = _float(a[f"{metric}_{d}"])
                if base > 0:
                    per_dof[j].append((_float(r[f"{metric}_{d}"]) - base) / base)
        out.append((label, per_dof))
    return out


def paired_figure(man: dict[str, Any], rows: Sequence[dict[str, str]]) -> Figure:
    """Box plots of the paired relative RMSE difference of each group to the first."""
    gs = groups(man, rows)
    diffs = paired_differences(man, rows)
    dofs = dofs_of(man)
    fig = _figure(1, 1, width=9.0, height=4.0)
    ax = fig.axes[0]
    width = 0.8 / max(len(diffs), 1)
    drawn = False
    for k, (label, per_dof) in enumerate(diffs):
        pos = [j + 1 + (k - (len(diffs) - 1) / 2) * width for j in range(len(dofs))]
        data = [[100 * v for v in d] for d in per_dof]
        keep = [j for j, d in enumerate(data) if d]
        if not keep:
            continue
        bp = ax.boxplot([data[j] for j in keep], positions=[pos[j] for j in keep],
                        widths=width * 0.8, patch_artist=True, showfliers=True)
        for box in bp["boxes"]:
            box.set_facecolor(f"C{(k + 1) % 10}")
            box.set_alpha(0.5)
        bp["boxes"][0].set_label(label.replace("\n", ", "))
        drawn = True
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(range(1, len(dofs) + 1), [f"RMSE {_label(d)}" for d in dofs])
    ax.set_ylabel("relative difference (%)")
    ax.grid(True, axis="y", alpha=0.3)
    if drawn:
        ax.legend(fontsize=8, title=f"minus {gs[0][0].replace(chr(10), ', ')}",
                  title_fontsize=8)
    if not drawn:
        ax.text(0.5, 0.5, "no pair of complete cases", ha="center", transform=ax.transAxes)
    ax.set_title(f"{man['name']}: paired RMSE difference to the first grid group "
                 "(same draws and seeds)", fontsize=11)
    return fig


def failure_figure(man: dict[str, Any], rows: Sequence[dict[str, str]]) -> Figure:
    """Fraction of each group's cases that diverged or raised (stacked bars, with counts)."""
    gs = groups(man, rows)
    fig = _figure(1, 1, width=8.0, height=3.5)
    ax = fig.axes[0]
    bottom = [0.0] * len(gs)
    for status, colour in (("diverged", "C1"), ("error", "C3")):
        frac = [sum(r["status"] == status for r in rs) / len(rs) for _, rs in gs]
        ax.bar(range(len(gs)), frac, bottom=bottom, color=colour, label=status, width=0.6)
        bottom = [b + f for b, f in zip(bottom, frac, strict=True)]
    for i, (_, rs) in enumerate(gs):
        bad = sum(r["status"] != COMPLETE for r in rs)
        ax.text(i, bottom[i], f"{bad}/{len(rs)}", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(range(len(gs)), [lab if len(gs) <= 6 else str(i + 1)
                                   for i, (lab, _) in enumerate(gs)], fontsize=7)
    ax.set_ylim(0, max(1.0, max(bottom, default=0) * 1.15))
    ax.set_ylabel("fraction of cases")
    ax.legend(fontsize=8)
    ax.set_title(f"{man['name']}: failure rate per grid group", fontsize=11)
    return fig


def figures(man: dict[str, Any], rows: Sequence[dict[str, str]]
            ) -> list[tuple[str, str, Figure]]:
    """``(name, caption, figure)`` of every figure of the report."""
    out = [
        ("rmse_box", "RMSE per DOF over each grid group's complete cases (box: quartiles, "
                     "whiskers 1.5 IQR, points beyond).", box_figure(man, rows, "rmse")),
        ("me_box", "ME = max |e| per DOF over each grid group's complete cases.",
         box_figure(man, rows, "me")),
    ]
    if len(groups(man, rows)) > 1:
        out.append(("paired", "Relative RMSE difference of each grid group to the first, "
                              "case by case on the same draw and seed (common random "
                              "numbers: the spread of the draws cancels).",
                    paired_figure(man, rows)))
    for key in man.get("random", []):
        out.append((f"rmse_vs_{figure_name(key)}",
                    f"RMSE per DOF against the random parameter {key}, one colour per grid "
                    "group.", scatter_figure(man, rows, key)))
    out.append(("failures", "Cases per grid group that diverged or raised (count over "
                            "cases in the summary).", failure_figure(man, rows)))
    return out


def write_report(out_dir: Path) -> Path:
    """Write ``out_dir/report/`` (PNG figures, ``report.html``); return the page's path."""
    import html

    from cdpr_cli import __version__
    from cdpr_cli.report.figures import render
    from cdpr_cli.report.html import _CSS
    from cdpr_cli.study.summary import read_summary

    man, rows = read_summary(out_dir)
    rep = out_dir / "report"
    rep.mkdir(parents=True, exist_ok=True)
    e = html.escape
    table = group_table(man, rows).splitlines()
    head = [c.strip() for c in table[0].strip("|").split("|")]
    body_rows = [[c.strip() for c in line.strip("|").split("|")] for line in table[2:-2]]
    out = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
           f"<title>cdpr sweep — {e(man['name'])}</title>", f"<style>{_CSS}</style>",
           "</head>", "<body>", f"<h1>Sweep — {e(man['name'])}</h1>",
           f'<p class="sub">{len(rows)} of {man["n_cases"]} cases; base scenario '
           f"<code>{e(man['base'])}</code>; store: {e(man['store'])}; grid: "
           f"{e(', '.join(man['grid']) or 'none')}; random: "
           f"{e(', '.join(man['random']) or 'none')}.</p>",
           "<h2>Groups</h2>", "<table><thead><tr>"
           + "".join(f"<th>{e(h)}</th>" for h in head) + "</tr></thead><tbody>"]
    for r in body_rows:
        out.append("<tr>" + f"<th>{e(r[0])}</th>" + "".join(f'<td class="num">{e(c)}</td>'
                                                          for c in r[1:]) + "</tr>")
    out += ["</tbody></table>", "<h2>Figures</h2>"]
    if not rows:
        out.append("<p>No finished case yet.</p>")
    else:
        for k, (name, caption, fig) in enumerate(figures(man, rows), start=1):
            png = render(fig, "png")
            (rep / f"{name}.png").write_bytes(png)
            out.append(f'<figure id="{e(name)}"><img alt="Figure {k}" src="data:image/png;'
                       f'base64,{base64.b64encode(png).decode()}"><figcaption><b>Figure {k}.'
                       f"</b> {e(caption)}</figcaption></figure>")
    out += [f"<footer>Made by cdpr {e(__version__)} with <code>cdpr sweep report</code> from "
            '<a href="../summary.csv">summary.csv</a>.</footer>', "</body>", "</html>"]
    page = rep / "report.html"
    page.write_text("\n".join(out) + "\n")
    return page
