"""The report directory of ``cdpr compare -o DIR``.

:func:`write_report` writes ``metrics.csv``, ``metrics.json``, every figure of
:data:`cdpr_cli.report.figures.FIGURES` as PNG and SVG, ``report.md`` (the table and
links to the PNGs) and ``report.html``: one self-contained page with the tables and
every figure embedded as a base64 PNG and the interactive 3-D viewer of
:mod:`cdpr_cli.report.viewer` (plotly.js inlined), no external resource, so it opens
offline. The page carries no timestamp: the same runs give the same bytes.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cdpr_cli import __version__
from cdpr_cli.io.output import atomic_file

if TYPE_CHECKING:
    from cdpr_cli.io.reader import RunResults
    from cdpr_cli.report.tables import ComparisonTable

REPORT_FILES = ("report.md", "report.html", "metrics.csv", "metrics.json")
"""Files of a report directory besides the figures."""

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 2em auto;
       max-width: 1180px; padding: 0 1.5em; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ddd; padding-bottom: 0.2em; }
p.sub { color: #555; margin-top: 0; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
th, td { padding: 0.3em 0.8em; border-bottom: 1px solid #e3e3e3; text-align: left; }
thead th { border-bottom: 2px solid #999; }
td.num { text-align: right; font-variant-numeric: tabular-nums;
         font-family: ui-monospace, "DejaVu Sans Mono", monospace; }
td.best { font-weight: bold; background: #eef6ee; }
tr.block > * { border-top: 2px solid #bbb; }
th[scope=rowgroup] { vertical-align: top; }
.flag { color: #b00020; font-weight: bold; }
.swatch { display: inline-block; width: 1.6em; height: 0.3em; vertical-align: middle;
          margin-right: 0.4em; border-radius: 1px; }
figure { margin: 2em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { color: #444; font-size: 0.92em; margin-top: 0.4em; }
code { font-size: 0.92em; }
footer { margin-top: 3em; color: #777; font-size: 0.85em; }
"""


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _rel(path: Path, base: Path) -> str:
    try:
        return str(path.resolve().relative_to(base.resolve()))
    except ValueError:
        return str(path)


def _title(runs: Sequence[RunResults]) -> str:
    return ", ".join(dict.fromkeys(r.name for r in runs))


def _description(runs: Sequence[RunResults]) -> str:
    texts = [str(r.scenario_resolved.get("description", "")) for r in runs]
    return " / ".join(t for t in dict.fromkeys(texts) if t)


def _fields(d: Mapping[str, Any] | None, skip: tuple[str, ...] = ()) -> str:
    """``k = v, ...`` of a scenario block's set fields."""
    if not d:
        return ""
    return ", ".join(f"{k} = {v}" for k, v in d.items() if v is not None and k not in skip)


def _cables_row(run: RunResults) -> str:
    """The cable model and, for elastic cables, its parameters and the winches'."""
    from cdpr_cli.plant.registry import CABLE_MODELS

    robot = run.scenario_resolved.get("robot", {})
    model = robot.get("cable_model") or {}
    kind = str(run.attrs.get("cable_model", model.get("type", "ideal")))
    spec = CABLE_MODELS.find(kind)
    if spec is None:
        return kind
    if spec.sags:
        return (f"{kind}: mass per length = {model.get('mass_per_length')} kg/m, "
                f"EA = {model.get('EA')} N ({spec.summary})")
    if not spec.has_winches:
        return f"{kind} ({spec.summary})"
    text = f"elastic: EA = {model.get('EA')} N, damping = {model.get('damping')} N s"
    overrides = sum(1 for c in robot.get("cables", [])
                    if c.get("EA") is not None or c.get("damping") is not None)
    if overrides:
        text += f" ({overrides} cables override EA or damping)"
    w = robot.get("winches") or {}
    if w.get("locked"):
        return text + "; winches locked (brakes on)"
    kd = w.get("tension_kd")
    return (text + f"; winches: drum radius {w.get('drum_radius')} m, inertia "
            f"{w.get('inertia')} kg m², viscous friction {w.get('viscous_friction')} N m s/rad, "
            f"Coulomb friction {w.get('coulomb_friction')} N m (smoothing "
            f"{w.get('coulomb_smoothing')} rad/s), torque max {w.get('torque_max')} N m, "
            f"speed max {w.get('speed_max')} m/s, tension loop k_p = {w.get('tension_kp')}, "
            "k_d = " + ("automatic (damping ratio 0.7)" if kd is None else f"{kd} s"))


def scenario_summary(run: RunResults) -> list[tuple[str, str]]:
    """``(what, value)`` rows describing what a run simulated: robot, cable model, plant
    model, controller, sensing, disturbances, noise, simulation, seed (from its root
    attributes ``model``, ``cable_model``, ``controller``, ``sensing`` and its
    ``scenario_resolved``)."""
    sc = run.scenario_resolved
    robot = sc.get("robot", {})
    platform = robot.get("platform", {})
    tension = robot.get("tension", {})
    ctrl = {k: v for k, v in sc.get("controller", {}).items() if v is not None}
    dist = sc.get("disturbances", []) or []
    noise = sc.get("noise")
    sim = sc.get("simulation", {})
    model = str(run.attrs.get("model", sim.get("model", "paper")))
    belief = ctrl.get("model") or model
    sensing_type = str(run.attrs.get("sensing", (sc.get("sensing") or {}).get("type", "state")))
    sensing = _fields(sc.get("sensing"), ("type",))
    rows = [
        ("robot", f"{len(robot.get('cables', []))} cables, platform {platform.get('mass')} kg, "
                  f"tension [{tension.get('min')}, {tension.get('max')}] N"),
        ("cables", _cables_row(run)),
        ("plant model", f"{model} (the controller's model: {belief})"),
        ("controller", f"{run.controller}: " + _fields(ctrl, ("type",))),
        ("sensing", sensing_type + (f": {sensing}" if sensing else
                                    " (the true state, with the noise below)"
                                    if sensing_type == "state" else "")),
        ("disturbances", "; ".join(", ".join(f"{k} = {v}" for k, v in d.items() if v is not None)
                                   for d in dist) or "none"),
        ("noise", ", ".join(f"{k} = {v}" for k, v in noise.items()) if noise else "none"),
        ("simulation", ", ".join(f"{k} = {v}" for k, v in sim.items())),
        ("seed", str(sc.get("seed"))),
    ]
    return rows


def scenario_rows(runs: Sequence[RunResults], labels: Sequence[str]) -> list[tuple[str, str]]:
    """:func:`scenario_summary` of several runs: a row the runs share once, a row where
    they differ as ``label: value`` per run."""
    per_run = [scenario_summary(r) for r in runs]
    rows = []
    for k, (what, _) in enumerate(per_run[0]):
        values = [rows_of[k][1] for rows_of in per_run]
        if len(set(values)) == 1:
            rows.append((what, values[0]))
        else:
            rows.append((what, "; ".join(f"{lab}: {v}"
                                         for lab, v in zip(labels, values, strict=True))))
    return rows


def _scenario_html(runs: Sequence[RunResults], labels: Sequence[str],
                   command: str) -> list[str]:
    out = ["<h2>Scenario</h2>"]
    if command:
        out.append(f"<p>Made with <code>{_e(command)}</code></p>")
    out.append('<table class="scenario"><tbody>')
    for what, value in scenario_rows(runs, labels):
        out.append(f"<tr><th>{_e(what)}</th><td>{_e(value)}</td></tr>")
    out.append("</tbody></table>")
    texts = list(dict.fromkeys(r.scenario_text for r in runs if r.scenario_text))
    for k, text in enumerate(texts, start=1):
        which = "" if len(texts) == 1 else f" {k} of {len(texts)}"
        out.append(f"<details><summary>Scenario file{which} (YAML)</summary>"
                   f"<pre>{_e(text)}</pre></details>")
    return out


def render_html(
    runs: Sequence[RunResults],
    table: ComparisonTable,
    pngs: Mapping[str, bytes],
    out_dir: Path,
    command: str = "",
    viewer: str | None = None,
) -> str:
    """The self-contained HTML page.

    Parameters
    ----------
    runs : sequence of RunResults
        The compared runs, in table order.
    table : ComparisonTable
        Their table.
    pngs : mapping of str to bytes
        PNG bytes of each figure, keyed by figure name (:data:`FIGURES` order).
    out_dir : Path
        Where the page is written (for relative links to files).
    command : str
        The command line that made the report, shown on the page.
    viewer : str, optional
        HTML of the 3-D viewer (:func:`cdpr_cli.report.viewer.viewer_section`), shown
        before the figures.
    """
    from cdpr_cli.report.figures import FIGURES, run_colour

    captions = {spec.name: spec.caption for spec in FIGURES}
    title = _title(runs)
    out = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>cdpr comparison — {_e(title)}</title>",
        f"<style>{_CSS}</style>",
        "</head>",
        "<body>",
        f"<h1>Comparison — {_e(title)}</h1>",
    ]
    desc = _description(runs)
    if desc:
        out.append(f'<p class="sub">{_e(desc)}</p>')
    out += [
        "<h2>Runs</h2>",
        '<table class="runs"><thead><tr><th>Run</th><th>File</th><th>Allocator</th>'
        "<th>Status</th><th>Samples</th><th>dt (s)</th><th>Seed</th><th>cdpr</th>"
        "</tr></thead><tbody>",
    ]
    for i, (r, b) in enumerate(zip(runs, table.blocks, strict=True)):
        status = _e(r.status) if r.complete else f'<span class="flag">{_e(b.note)}</span>'
        out.append(
            f'<tr><th><span class="swatch" style="background:{run_colour(i)}"></span>'
            f"{_e(b.label)}</th><td><code>{_e(_rel(r.path, out_dir))}</code></td>"
            f"<td>{_e(r.allocator)}</td><td>{status}</td>"
            f'<td class="num">{r.n_samples} / {r.n_planned}</td><td class="num">{r.dt:g}</td>'
            f'<td class="num">{r.seed}</td><td>{_e(r.attrs.get("cdpr_version", "?"))}</td></tr>'
        )
    out.append("</tbody></table>")
    out += _scenario_html(runs, [b.label for b in table.blocks], command)
    out.append("<h2>Tracking errors and allocation</h2>")
    out.append(
        "<p>ME = max |e| and RMSE = RMS of e = X − X<sub>d</sub> over all samples of a run, "
        "as stored in its results file (the paper's Tables 1–2). Allocation time is per "
        "control step. Highlighted: best value of the row among the complete runs.</p>"
    )
    out.append(table.to_html())
    for label, note in table.notes:
        out.append(f'<p><span class="flag">†</span> {_e(label)}: {_e(note)}.</p>')
    if viewer is not None:
        out += ["<h2>The robot in 3-D</h2>", viewer]
    out.append("<h2>Figures</h2>")
    for k, (name, data) in enumerate(pngs.items(), start=1):
        encoded = base64.b64encode(data).decode("ascii")
        caption = captions.get(name, name)
        out.append(
            f'<figure id="{_e(name)}"><img alt="Figure {k}: {_e(caption)}" '
            f'src="data:image/png;base64,{encoded}">'
            f"<figcaption><b>Figure {k}.</b> {_e(caption)} "
            f'(<a href="{_e(name)}.svg">SVG</a>, <a href="{_e(name)}.png">PNG</a>)'
            "</figcaption></figure>"
        )
    out += [
        f"<footer>Made by cdpr {_e(__version__)} with <code>cdpr compare</code> from "
        f"{len(runs)} results file(s); metrics in <a href=\"metrics.csv\">metrics.csv</a> and "
        '<a href="metrics.json">metrics.json</a>.</footer>',
        "</body>",
        "</html>",
    ]
    return "\n".join(out) + "\n"


def render_markdown(runs: Sequence[RunResults], table: ComparisonTable,
                    figure_names: Sequence[str], out_dir: Path, command: str = "") -> str:
    """``report.md``: runs, the scenario, the table, and the figures as linked PNGs."""
    from cdpr_cli.report.figures import FIGURES

    captions = {spec.name: spec.caption for spec in FIGURES}
    lines = [f"# Comparison — {_title(runs)}", ""]
    desc = _description(runs)
    if desc:
        lines += [desc, ""]
    lines += ["## Runs", "", "| Run | File | Allocator | Status | Samples | dt (s) | Seed |",
              "| --- | --- | --- | --- | ---: | ---: | ---: |"]
    for r, b in zip(runs, table.blocks, strict=True):
        status = r.status if r.complete else f"**{b.note}**"
        lines.append(
            f"| {b.label} | `{_rel(r.path, out_dir)}` | {r.allocator} | {status} | "
            f"{r.n_samples} / {r.n_planned} | {r.dt:g} | {r.seed} |"
        )
    lines += ["", "## Scenario", ""]
    if command:
        lines += [f"Made with `{command}`", ""]
    lines += ["| | |", "| --- | --- |"]
    lines += [f"| {what} | {value.replace('|', chr(92) + '|')} |"
              for what, value in scenario_rows(runs, [b.label for b in table.blocks])]
    lines += ["", "## Tracking errors and allocation", "", table.to_markdown(), "## Figures", ""]
    for k, name in enumerate(figure_names, start=1):
        caption = captions.get(name, name)
        lines += [f"![Figure {k}: {caption}]({name}.png)", "",
                  f"*Figure {k}.* {caption} ([SVG]({name}.svg))", ""]
    return "\n".join(lines)


def write_report(
    runs: Sequence[RunResults],
    out_dir: Path,
    *,
    table: ComparisonTable | None = None,
    progress: Callable[[str], None] | None = None,
    command: str = "",
    viewer: bool = True,
) -> list[Path]:
    """Write the report directory of ``runs`` into ``out_dir`` (created if needed).

    Parameters
    ----------
    runs : sequence of RunResults
        Compatible runs (see :func:`cdpr_cli.report.tables.check_compatible`).
    out_dir : Path
        The directory.
    table : ComparisonTable, optional
        The table of ``runs`` (built if not given).
    progress : callable, optional
        Called with the name of each file about to be written.
    command : str
        The command line that made the report, shown in report.html and report.md.
    viewer : bool
        Put the interactive 3-D viewer into ``report.html`` (read from the runs'
        files, decimated; adds about 2 MB).

    Returns
    -------
    list of Path
        Every file written: metrics.csv, metrics.json, ``<figure>.png`` and
        ``<figure>.svg`` for each figure, report.md, report.html.
    """
    from cdpr_cli.report.figures import FIGURES, render
    from cdpr_cli.report.tables import ComparisonTable

    out_dir.mkdir(parents=True, exist_ok=True)
    table = ComparisonTable.from_runs(runs) if table is None else table
    labels = [b.label for b in table.blocks]
    say = progress or (lambda _name: None)
    written: list[Path] = []

    inputs = [r.path for r in runs]

    def put(name: str, data: bytes | str) -> None:
        say(name)
        path = out_dir / name
        with atomic_file(path, inputs, binary=not isinstance(data, str)) as fh:
            fh.write(data)
        written.append(path)

    put("metrics.csv", table.to_csv())
    put("metrics.json", table.to_json())
    pngs: dict[str, bytes] = {}
    for spec in FIGURES:
        fig = spec.build(runs, labels)
        png = render(fig, "png")
        pngs[spec.name] = png
        put(f"{spec.name}.png", png)
        put(f"{spec.name}.svg", render(fig, "svg"))
    put("report.md", render_markdown(runs, table, list(pngs), out_dir, command))
    section = None
    if viewer:
        from cdpr_cli.report.viewer import load_viewer, viewer_section

        section = viewer_section(load_viewer([r.path for r in runs], labels), len(runs))
    put("report.html", render_html(runs, table, pngs, out_dir, command, viewer=section))
    return written
