"""The comparison table of several runs (the paper's Tables 1-2, plus allocation figures).

One block per run with a row per pose variable (x, y, z in m; phi_x, phi_y, phi_z in
rad) giving ME and RMSE, and per run its allocator, status, bound-violation and
infeasible-step counts, largest tension step and allocation time. Every number is
the one stored in the results file (``metrics/*``); times are converted from s to
µs. The best value of each row (lowest, among the runs that completed) is marked.

Renderers: markdown (terminal / report.md), csv, json, latex, html. The csv and json
renderings write floats in Python's shortest round-trip form, so parsing them back
gives exactly the table's numbers.

:func:`check_compatible` refuses runs that do not share a time base and reference
path, with one sentence per difference.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from cdpr_cli.errors import IncompatibleRunsError, UnknownNameError

if TYPE_CHECKING:
    from cdpr_cli.io.reader import RunResults

VARIABLES: tuple[tuple[str, str], ...] = (
    ("x", "m"),
    ("y", "m"),
    ("z", "m"),
    ("phi_x", "rad"),
    ("phi_y", "rad"),
    ("phi_z", "rad"),
)
"""The pose variables of the table and their units."""

def dof_of(runs: Sequence[RunResults]) -> tuple[int, ...]:
    """The pose variables (indices) the runs free together: all six unless every run is of
    a motion pattern with fewer (its file's ``dof_names`` attribute)."""
    used: set[int] = set()
    names = [v for v, _ in VARIABLES]
    for r in runs:
        dof = str(r.attrs.get("dof_names", ""))
        used |= ({names.index(v) for v in dof.split(",")} if dof else set(range(6)))
    return tuple(sorted(used)) if used else tuple(range(6))


TABLE_FORMATS = ("markdown", "csv", "json", "latex")
"""Formats :meth:`ComparisonTable.render` writes (html is for the report page)."""


@dataclass(frozen=True)
class Stat:
    """One per-run figure of the allocation table.

    Attributes
    ----------
    key : str
        Attribute of :class:`RunBlock` and name in csv/json.
    title : str
        Column title for humans.
    unit : str
        Unit (``""`` for counts).
    integer : bool
        Whether it is a count.
    """

    key: str
    title: str
    unit: str
    integer: bool


STATS: tuple[Stat, ...] = (
    Stat("wrench_missed_steps", "Wrench missed", "", True),
    Stat("clipped_steps", "Clipped", "", True),
    Stat("infeasible_steps", "Infeasible", "", True),
    Stat("bound_violations", "Bound violations", "", True),
    Stat("max_tension_step", "max |Δτ|", "N", False),
    Stat("solve_time_median_us", "Alloc. time median", "µs", False),
    Stat("solve_time_p99_us", "Alloc. time p99", "µs", False),
)
"""The per-run allocation statistics, in table order; lower is better for each."""

ELASTIC_STATS: tuple[Stat, ...] = (
    Stat("applied_bound_violations", "Applied out of bounds", "", True),
    Stat("applied_bound_excess_max", "Applied excess max", "N", False),
    Stat("tension_tracking_max", "Tracking error max", "N", False),
    Stat("tension_tracking_rms", "Tracking error RMS", "N", False),
)
"""Statistics added when a run of the table has cables on simulated winches (elastic;
the cable model's ``has_winches``). With ideal cables the
applied tension is the request clipped to [0, max], so the tracking error is 0 and an
applied tension can leave [min, max] only where the request did (already counted as a
bound violation): the columns would repeat what the table says."""
COLLIDING = Stat("colliding_steps", "Colliding", "", True)
"""Samples whose pose fails an interference check: a column only when a run of the table
recorded interference (its scenario sets a cable diameter or obstacles)."""


@dataclass(frozen=True)
class RunBlock:
    """The table's numbers for one run.

    Attributes
    ----------
    label : str
        Unique name of the run in this table, e.g. ``"case2-disturbed/bvls"``.
    path : str
        Its results file.
    scenario : str
        Scenario name.
    allocator : str
        Allocation method.
    status : str
        ``"complete"``, ``"diverged"`` or ``"interrupted"``.
    n_samples, n_planned : int
        Samples stored / samples the complete run would have.
    dt : float
        Control period (s).
    t_end : float
        Time of the last stored sample (s).
    me, rmse : tuple of float
        Maximum absolute error and RMS error per variable (m, rad), from the file.
    wrench_missed_steps, clipped_steps, infeasible_steps, bound_violations : int or None
        Counts from the file (``None`` when the file lacks them; see
        :data:`cdpr_cli.io.writer.METRIC_DOCS`).
    cable_model : str
        The cable model's name (root attribute ``cable_model``).
    applied_bound_violations : int or None
        Steps with an applied tension outside [min, max].
    applied_bound_excess_max, tension_tracking_max, tension_tracking_rms : float or None
        Largest distance of an applied tension outside [min, max]; largest and RMS
        ``|τ_applied − τ_d|``, ``τ_d`` the request clipped to [0, max] (N).
    max_tension_step : float or None
        max over samples and cables of |τ_applied[k+1] - τ_applied[k]| (N).
    solve_time_median_us, solve_time_p99_us : float or None
        Allocation time per control step, median and 99th percentile (µs).
    colliding_steps : int or None
        Samples failing an interference check (``None`` when the run recorded none).
    """

    label: str
    path: str
    scenario: str
    allocator: str
    status: str
    n_samples: int
    n_planned: int
    dt: float
    t_end: float
    me: tuple[float, ...]
    rmse: tuple[float, ...]
    wrench_missed_steps: int | None
    clipped_steps: int | None
    infeasible_steps: int | None
    bound_violations: int | None
    max_tension_step: float | None
    solve_time_median_us: float | None
    solve_time_p99_us: float | None
    cable_model: str = "ideal"
    applied_bound_violations: int | None = None
    applied_bound_excess_max: float | None = None
    tension_tracking_max: float | None = None
    tension_tracking_rms: float | None = None
    colliding_steps: int | None = None

    @property
    def complete(self) -> bool:
        """Whether the run reached its planned end."""
        return self.status == "complete"

    @property
    def note(self) -> str:
        """What to say of a run that did not complete (``""`` if it did)."""
        if self.complete:
            return ""
        return (
            f"{self.status} at t = {self.t_end:.3f} s: compared over its "
            f"{self.n_samples} of {self.n_planned} samples"
        )

    def stat(self, key: str) -> float | int | None:
        """The value of statistic ``key`` (see :data:`STATS`)."""
        value: float | int | None = getattr(self, key)
        return value

    @classmethod
    def from_run(cls, run: RunResults, label: str | None = None) -> RunBlock:
        """Take the numbers of ``run`` from its file's metrics."""
        m = run.metrics

        def count(key: str) -> int | None:
            v = m.get(key)
            return None if v is None else int(v)

        def real(key: str, scale: float = 1.0) -> float | None:
            v = m.get(key)
            if v is None:
                return None
            # 12 significant digits drop the float noise of the unit change (2.11e-6 s
            # * 1e6 = 2.1100000000000003 µs) and keep far more than any clock resolves
            return float(f"{float(v) * scale:.12g}") if scale != 1.0 else float(v)

        return cls(
            label=run.label if label is None else label,
            path=str(run.path),
            scenario=run.name,
            allocator=run.allocator,
            status=run.status,
            n_samples=run.n_samples,
            n_planned=run.n_planned,
            dt=run.dt,
            t_end=float(run.time[-1]),
            me=tuple(float(v) for v in m["me"]),
            rmse=tuple(float(v) for v in m["rmse"]),
            wrench_missed_steps=count("wrench_missed_steps"),
            clipped_steps=count("clipped_steps"),
            infeasible_steps=count("infeasible_steps"),
            bound_violations=count("bound_violations"),
            max_tension_step=real("max_tension_step"),
            solve_time_median_us=real("solve_time_median", 1e6),
            solve_time_p99_us=real("solve_time_p99", 1e6),
            cable_model=str(run.attrs.get("cable_model", "ideal")),
            applied_bound_violations=count("applied_bound_violations"),
            applied_bound_excess_max=real("applied_bound_excess_max"),
            tension_tracking_max=real("tension_tracking_max"),
            tension_tracking_rms=real("tension_tracking_rms"),
            colliding_steps=count("colliding_steps"),
        )


def run_labels(runs: Sequence[RunResults]) -> list[str]:
    """Unique labels of ``runs``, in order: ``run.label``, made unique by the file name.

    Two runs with the same scenario and allocator (say, two seeds) get the file
    stem appended, ``"case1-nominal/bvls (seed1)"``; if that still collides, ``#k``.
    When the runs' controllers differ, every label names its controller,
    ``"case2-disturbed/ctc-bvls"``.
    """
    base = [r.label for r in runs]
    if len({r.controller for r in runs}) > 1:  # e.g. SMC against CTC: say which is which
        base = [f"{r.name}/{r.controller}-{r.allocator}" for r in runs]
    labels = [
        f"{b} ({r.path.stem})" if base.count(b) > 1 else b for b, r in zip(base, runs, strict=True)
    ]
    out: list[str] = []
    for lab in labels:
        candidate, k = lab, 2
        while candidate in out:
            candidate, k = f"{lab} #{k}", k + 1
        out.append(candidate)
    return out


def _significant(value: float, digits: int = 4) -> float:
    """``value`` rounded to ``digits`` significant digits."""
    return float(f"{value:.{digits - 1}e}")


COUNTS_NOTE = (
    "Wrench missed: steps with ||W τ_applied − U|| > 1e-6 (1 + ||U||), whatever the reason "
    "(read this one). Clipped: the request left [0, max] and was clipped to it. "
    "Infeasible: the allocator itself said it could not meet U. Bound violations: the "
    "request left [min, max]."
)
"""The one-line meaning of each count column, printed under the table."""

ELASTIC_NOTE = (
    "Elastic cables: the applied tension is the cable's own, so nearly every step misses "
    "the wrench by the winch loop's tracking error. Applied out of bounds: steps with an "
    "applied tension outside [min, max], by at most the applied excess. Tracking error: "
    "|τ_applied − τ_d| over samples and cables, τ_d the request clipped to [0, max]."
)
"""Printed under a table that has elastic runs (the columns of :data:`ELASTIC_STATS`)."""

BEST_RTOL = 0.01
"""A value is marked best only when every value it beats is more than 1 % larger: a 0.05 %
difference is noise of the setup, not a better method."""


def _best(values: Sequence[float | int | None], eligible: Sequence[bool]) -> frozenset[int]:
    """Indices holding the lowest finite value among eligible entries.

    Values within :data:`BEST_RTOL` of the lowest tie with it (compared at the 4
    significant digits the tables show). Nothing is marked when fewer than two entries
    compete or when they all tie.
    """
    pool = [
        (i, _significant(float(v)))
        for i, (v, ok) in enumerate(zip(values, eligible, strict=True))
        if ok and v is not None and math.isfinite(float(v))
    ]
    if len(pool) < 2:
        return frozenset()
    low = min(v for _, v in pool)
    winners = frozenset(i for i, v in pool if v <= low + BEST_RTOL * abs(low))
    return frozenset() if len(winners) == len(pool) else winners


def _sci(value: float | None, digits: int = 4) -> str:
    """``8.739e-04``: ``digits`` significant digits, scientific."""
    if value is None:
        return "n/a"
    if not math.isfinite(value):
        return str(value)
    return f"{value:.{digits - 1}e}"


def _fixed(value: float | int | None, integer: bool) -> str:
    if value is None:
        return "n/a"
    if integer:
        return str(int(value))
    v = float(value)
    if not math.isfinite(v):
        return str(v)
    return f"{v:.4g}" if abs(v) < 1e4 else f"{v:.0f}"


def _num(value: float | int | None) -> str:
    """Exact text of a number for csv (round-trip repr; empty when missing)."""
    if value is None:
        return ""
    return str(value) if isinstance(value, int) else repr(float(value))


def _json_num(value: float | int | None) -> float | int | None:
    if value is None:
        return None
    if isinstance(value, int):
        return value
    return float(value) if math.isfinite(value) else None


_LATEX_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
}


def _latex_escape(text: str) -> str:
    return "".join(_LATEX_SPECIAL.get(c, c) for c in text)


def _latex_sci(value: float | None) -> str:
    if value is None:
        return "n/a"
    if not math.isfinite(value):
        return str(value)
    if value == 0:
        return "$0$"
    mant, exp = f"{value:.3e}".split("e")
    e = int(exp)
    return f"${mant}$" if e == 0 else f"${mant} \\cdot 10^{{{e}}}$"


def _html_escape(text: str) -> str:
    import html

    return html.escape(text, quote=True)


_LATEX_VAR = {
    "x": "$x$",
    "y": "$y$",
    "z": "$z$",
    "phi_x": r"$\phi_x$",
    "phi_y": r"$\phi_y$",
    "phi_z": r"$\phi_z$",
}
_HTML_VAR = {"phi_x": "φ<sub>x</sub>", "phi_y": "φ<sub>y</sub>", "phi_z": "φ<sub>z</sub>"}


@dataclass(frozen=True)
class ComparisonTable:
    """ME/RMSE per variable and allocation statistics, one block per run.

    Build it with :meth:`from_runs`. ``best_me[j]`` / ``best_rmse[j]`` are the
    indices of the blocks holding the best value of variable ``j``;
    ``best_stats[key]`` likewise for each statistic of :data:`STATS`. Only
    complete runs compete; nothing is marked for a row where all tie.

    Attributes
    ----------
    blocks : tuple of RunBlock
        The runs, in the order given.
    """

    blocks: tuple[RunBlock, ...]
    dof: tuple[int, ...] = (0, 1, 2, 3, 4, 5)

    @classmethod
    def from_runs(cls, runs: Sequence[RunResults]) -> ComparisonTable:
        """The table of ``runs`` (labels made unique with :func:`run_labels`); its rows are
        the pose variables the runs' motion patterns free (all six for 6-DOF runs)."""
        labels = run_labels(runs)
        return cls(tuple(RunBlock.from_run(r, lab) for r, lab in zip(runs, labels, strict=True)),
                   dof_of(runs))

    @property
    def variables(self) -> tuple[tuple[int, str, str], ...]:
        """``(index, name, unit)`` of the table's pose variables."""
        return tuple((j, *VARIABLES[j]) for j in self.dof)

    @property
    def stats(self) -> tuple[Stat, ...]:
        """The statistics shown: :data:`STATS`, :data:`ELASTIC_STATS` when a run has elastic
        cables, and :data:`COLLIDING` when a run recorded interference."""
        stats = STATS
        from cdpr_cli.plant.registry import CABLE_MODELS

        specs = [CABLE_MODELS.find(b.cable_model) for b in self.blocks]
        if any(spec is not None and spec.has_winches for spec in specs):
            stats = stats + ELASTIC_STATS
        if any(b.colliding_steps is not None for b in self.blocks):
            stats = (*stats, COLLIDING)
        return stats

    # -- best values ------------------------------------------------------------
    @property
    def _eligible(self) -> list[bool]:
        eligible = [b.complete for b in self.blocks]
        return eligible if any(eligible) else [True] * len(self.blocks)

    @property
    def best_me(self) -> tuple[frozenset[int], ...]:
        """Per variable, the blocks with the lowest ME."""
        return tuple(
            _best([b.me[j] for b in self.blocks], self._eligible) for j in range(len(VARIABLES))
        )

    @property
    def best_rmse(self) -> tuple[frozenset[int], ...]:
        """Per variable, the blocks with the lowest RMSE."""
        return tuple(
            _best([b.rmse[j] for b in self.blocks], self._eligible) for j in range(len(VARIABLES))
        )

    @property
    def best_stats(self) -> dict[str, frozenset[int]]:
        """Per statistic of :data:`STATS`, the blocks with the lowest value."""
        return {
            s.key: _best([b.stat(s.key) for b in self.blocks], self._eligible) for s in self.stats
        }

    @property
    def notes(self) -> list[tuple[str, str]]:
        """``(label, note)`` of every run that did not complete."""
        return [(b.label, b.note) for b in self.blocks if not b.complete]

    # -- renderers --------------------------------------------------------------
    def render(self, fmt: str) -> str:
        """The table in format ``fmt``, one of :data:`TABLE_FORMATS` or ``"html"``.

        Raises
        ------
        UnknownNameError
            For an unknown format.
        """
        renderers: dict[str, Callable[[], str]] = {
            "markdown": self.to_markdown,
            "csv": self.to_csv,
            "json": self.to_json,
            "latex": self.to_latex,
            "html": self.to_html,
        }
        if fmt not in renderers:
            raise UnknownNameError("table format", fmt, TABLE_FORMATS)
        return renderers[fmt]()

    def _flag(self, block: RunBlock) -> str:
        return "" if block.complete else " †"

    def to_markdown(self) -> str:
        """Two GitHub-flavoured markdown tables (errors, then allocation) and notes."""
        best_me, best_rmse, best_stats = self.best_me, self.best_rmse, self.best_stats

        def mark(text: str, on: bool) -> str:
            return f"**{text}**" if on else text

        lines = ["| Run | Variable | ME | RMSE |", "| --- | --- | ---: | ---: |"]
        for i, b in enumerate(self.blocks):
            for k, (j, var, unit) in enumerate(self.variables):
                run = f"**{b.label}**{self._flag(b)}" if k == 0 else ""
                lines.append(
                    f"| {run} | {var} ({unit}) | {mark(_sci(b.me[j]), i in best_me[j])} "
                    f"| {mark(_sci(b.rmse[j]), i in best_rmse[j])} |"
                )
        lines.append("")
        head = ["Run", "Allocator", "Status", "Samples"] + [
            f"{s.title} ({s.unit})" if s.unit else s.title for s in self.stats
        ]
        lines.append("| " + " | ".join(h.replace("|", "\\|") for h in head) + " |")
        lines.append("| --- | --- | --- | ---: | " + " | ".join("---:" for _ in self.stats) + " |")
        for i, b in enumerate(self.blocks):
            cells = [f"{b.label}{self._flag(b)}", b.allocator, b.status, str(b.n_samples)]
            cells += [
                mark(_fixed(b.stat(s.key), s.integer), i in best_stats[s.key]) for s in self.stats
            ]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
        lines.append(
            "Bold: best value of the row among the complete runs, where it beats the others "
            "by more than 1 %. ME = max |e|, "
            "RMSE = RMS of e = X - X_d over all samples."
        )
        lines.append(COUNTS_NOTE)
        if self.stats != STATS:
            lines.append(ELASTIC_NOTE)
        for label, note in self.notes:
            lines.append(f"† {label}: {note}.")
        return "\n".join(lines) + "\n"

    def csv_header(self) -> list[str]:
        """Column names of :meth:`to_csv`, units in brackets."""
        head = ["run", "scenario", "allocator", "status", "n_samples", "n_planned", "dt [s]"]
        head += [f"me_{v} [{u}]" for _, v, u in self.variables]
        head += [f"rmse_{v} [{u}]" for _, v, u in self.variables]
        for s in self.stats:
            key = s.key.removesuffix("_us")
            head.append(f"{key} [{'us' if s.unit == 'µs' else s.unit}]" if s.unit else key)
        head.append("path")
        return head

    def to_csv(self) -> str:
        """One row per run: identity, ME and RMSE per variable, statistics, file."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(self.csv_header())
        for b in self.blocks:
            row = [b.label, b.scenario, b.allocator, b.status, str(b.n_samples), str(b.n_planned)]
            row.append(_num(b.dt))
            row += [_num(b.me[j]) for j in self.dof]
            row += [_num(b.rmse[j]) for j in self.dof]
            row += [_num(b.stat(s.key)) for s in self.stats]
            row.append(b.path)
            writer.writerow(row)
        return buf.getvalue()

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of :meth:`to_json` as a dictionary."""
        best_me, best_rmse, best_stats = self.best_me, self.best_rmse, self.best_stats
        names = [b.label for b in self.blocks]
        runs = []
        for b in self.blocks:
            runs.append(
                {
                    "label": b.label,
                    "path": b.path,
                    "scenario": b.scenario,
                    "allocator": b.allocator,
                    "status": b.status,
                    "note": b.note,
                    "n_samples": b.n_samples,
                    "n_planned": b.n_planned,
                    "dt": b.dt,
                    "me": {v: _json_num(b.me[j]) for j, v, _ in self.variables},
                    "rmse": {v: _json_num(b.rmse[j]) for j, v, _ in self.variables},
                    **{s.key: _json_num(b.stat(s.key)) for s in self.stats},
                }
            )
        return {
            "format": "cdpr-comparison",
            "format_version": 1,
            "variables": [{"name": v, "unit": u} for _, v, u in self.variables],
            "statistics": [{"name": s.key, "title": s.title, "unit": s.unit} for s in self.stats],
            "runs": runs,
            "best": {
                "me": {v: [names[i] for i in sorted(best_me[j])] for j, v, _ in
                       self.variables},
                "rmse": {v: [names[i] for i in sorted(best_rmse[j])] for j, v, _ in
                         self.variables},
                **{k: [names[i] for i in sorted(idx)] for k, idx in best_stats.items()},
            },
        }

    def to_json(self) -> str:
        """JSON: ``variables``, ``statistics``, ``runs`` (one object each), ``best``."""
        return json.dumps(self.to_dict(), indent=2, ensure_ascii=False, allow_nan=False) + "\n"

    def to_latex(self) -> str:
        r"""A booktabs ``tabular`` like the paper's Table 1, then the allocation table.

        Needs ``\usepackage{booktabs}`` in the preamble; best values are ``\textbf``.
        """
        best_me, best_rmse, best_stats = self.best_me, self.best_rmse, self.best_stats

        def mark(text: str, on: bool) -> str:
            if not on:
                return text
            return f"{{\\boldmath {text}}}" if text.startswith("$") else f"\\textbf{{{text}}}"

        out = [
            r"\begin{tabular}{llrr}",
            r"\toprule",
            r"Run & Variable & ME & RMSE \\",
            r"\midrule",
        ]
        for i, b in enumerate(self.blocks):
            if i:
                out.append(r"\midrule")
            for k, (j, var, unit) in enumerate(self.variables):
                run = _latex_escape(b.label) + ("$^\\dagger$" if not b.complete else "")
                out.append(
                    f"{run if k == 0 else ''} & {_LATEX_VAR[var]} ({unit}) & "
                    f"{mark(_latex_sci(b.me[j]), i in best_me[j])} & "
                    f"{mark(_latex_sci(b.rmse[j]), i in best_rmse[j])} \\\\"
                )
        out += [r"\bottomrule", r"\end{tabular}", ""]
        head = ["Run", "Allocator", "Status"] + [
            (r"max $|\Delta\tau|$" if s.key == "max_tension_step" else _latex_escape(s.title))
            + (f" ({s.unit})" if s.unit else "")
            for s in self.stats
        ]
        out += [
            r"\begin{tabular}{lll" + "r" * len(self.stats) + "}",
            r"\toprule",
            " & ".join(head) + r" \\",
            r"\midrule",
        ]
        for i, b in enumerate(self.blocks):
            cells = [_latex_escape(b.label), _latex_escape(b.allocator), _latex_escape(b.status)]
            cells += [
                mark(_fixed(b.stat(s.key), s.integer), i in best_stats[s.key]) for s in self.stats
            ]
            out.append(" & ".join(cells) + r" \\")
        out += [r"\bottomrule", r"\end{tabular}"]
        for label, note in self.notes:
            out.append(f"% $^\\dagger$ {label}: {note}.")
        return "\n".join(out).replace("µs", r"$\mu$s") + "\n"

    def to_html(self) -> str:
        """Two HTML ``<table>`` elements (class ``cdpr``); best cells have class ``best``."""
        best_me, best_rmse, best_stats = self.best_me, self.best_rmse, self.best_stats

        def cell(text: str, on: bool) -> str:
            return f'<td class="num best">{text}</td>' if on else f'<td class="num">{text}</td>'

        out = [
            '<table class="cdpr errors">',
            "<thead><tr><th>Run</th><th>Variable</th><th>ME</th><th>RMSE</th></tr></thead>",
            "<tbody>",
        ]
        for i, b in enumerate(self.blocks):
            for k, (j, var, unit) in enumerate(self.variables):
                row = ["<tr>"] if k else ['<tr class="block">']
                if k == 0:
                    flag = ' <span class="flag">†</span>' if not b.complete else ""
                    row.append(
                        f'<th rowspan="{len(self.dof)}" scope="rowgroup">'
                        f"{_html_escape(b.label)}{flag}</th>"
                    )
                row.append(f"<td>{_HTML_VAR.get(var, var)} ({unit})</td>")
                row.append(cell(_sci(b.me[j]), i in best_me[j]))
                row.append(cell(_sci(b.rmse[j]), i in best_rmse[j]))
                row.append("</tr>")
                out.append("".join(row))
        out += ["</tbody>", "</table>", '<table class="cdpr stats">', "<thead><tr>"]
        out.append(
            "<th>Run</th><th>Allocator</th><th>Status</th><th>Samples</th>"
            + "".join(
                f"<th>{_html_escape(s.title)}" + (f" ({s.unit})" if s.unit else "") + "</th>"
                for s in self.stats
            )
        )
        out += ["</tr></thead>", "<tbody>"]
        for i, b in enumerate(self.blocks):
            status = _html_escape(b.status)
            if not b.complete:
                status = f'<span class="flag">{status} †</span>'
            row = [
                f"<tr><th>{_html_escape(b.label)}</th><td>{_html_escape(b.allocator)}</td>"
                f"<td>{status}</td><td class=\"num\">{b.n_samples}</td>"
            ]
            row += [cell(_fixed(b.stat(s.key), s.integer), i in best_stats[s.key])
                    for s in self.stats]
            row.append("</tr>")
            out.append("".join(row))
        out += ["</tbody>", "</table>"]
        return "\n".join(out) + "\n"


# ---------------------------------------------------------------------------------
def check_compatible(runs: Sequence[RunResults], labels: Sequence[str] | None = None) -> None:
    """Refuse runs that cannot be compared sample by sample.

    Every run is checked against the first: same control period dt, same planned
    number of samples, same sample times and the same reference pose over the
    samples both hold (a diverged or interrupted run is compared over its samples).

    Parameters
    ----------
    runs : sequence of RunResults
        At least one run.
    labels : sequence of str, optional
        Names of the runs in the messages (default :func:`run_labels`).

    Raises
    ------
    IncompatibleRunsError
        With one sentence per difference, naming the runs and what differs.
    """
    import numpy as np

    if not runs:
        raise IncompatibleRunsError(["no runs to compare"])
    names = list(labels) if labels is not None else run_labels(runs)
    first, a = runs[0], names[0]
    differences: list[str] = []
    for run, b in zip(runs[1:], names[1:], strict=True):
        if not math.isclose(run.dt, first.dt, rel_tol=1e-9, abs_tol=0.0):
            differences.append(
                f"time step differs: {a} has dt = {first.dt:g} s, {b} has dt = {run.dt:g} s"
            )
            continue
        if run.n_planned != first.n_planned:
            differences.append(
                f"duration differs: {a} covers {first.planned_duration:.6g} s "
                f"({first.n_planned} samples), {b} covers {run.planned_duration:.6g} s "
                f"({run.n_planned} samples)"
            )
            continue
        n = min(run.n_samples, first.n_samples)
        t0, t1 = first.time[:n], run.time[:n]
        bad = np.flatnonzero(~np.isclose(t0, t1, rtol=1e-9, atol=1e-9 * first.dt))
        if bad.size:
            k = int(bad[0])
            differences.append(
                f"sample times differ: sample {k} is at t = {t0[k]:.9g} s in {a} "
                f"and t = {t1[k]:.9g} s in {b}"
            )
            continue
        r0, r1 = first.reference_pose[:n], run.reference_pose[:n]
        delta = np.abs(r0 - r1)
        tol = 1e-9 * (1.0 + np.abs(r0))
        if np.any(delta > tol):
            j = int(np.argmax(delta.max(axis=0)))
            k = int(np.argmax(delta[:, j]))
            var, unit = VARIABLES[j]
            which = ", ".join(VARIABLES[i][0] for i in range(6) if np.any(delta[:, i] > tol[:, i]))
            first_k = int(np.flatnonzero(np.any(delta > tol, axis=1))[0])
            differences.append(
                f"reference path differs between {a} and {b} (in {which}): from t = "
                f"{t0[first_k]:.6g} s on, up to |Δ{var}_ref| = {delta[k, j]:.4g} {unit} "
                f"at t = {t0[k]:.6g} s"
            )
    if differences:
        raise IncompatibleRunsError(differences)


SAME_SCENARIO_IGNORES = ("allocator", "name", "description", "workspace")
"""Top-level scenario fields a comparison of allocators may differ in."""


def _flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(value, dict):
        out: dict[str, Any] = {}
        for k, v in value.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: value}


def scenario_differences(runs: Sequence[RunResults],
                         labels: Sequence[str] | None = None) -> list[str]:
    """Fields in which the runs' scenarios differ from the first run's, besides the allocator.

    Runs that share a time base and reference path can still come from scenarios that
    differ in the robot, the disturbances, the noise, the controller or the seed; a
    difference in their errors is then not the allocator's doing. Lists and nested
    lists compare whole (``robot.cables``, ``disturbances``).

    Returns
    -------
    list of str
        One sentence per run that differs, naming the fields, e.g. ``"case2/nullspace
        differs from case2/bvls in: seed, noise.pose_std"``; empty when none does.
    """
    names = list(labels) if labels is not None else run_labels(runs)
    if not runs:
        return []

    def fields(run: RunResults) -> dict[str, Any]:
        data = {k: v for k, v in run.scenario_resolved.items() if k not in SAME_SCENARIO_IGNORES}
        return _flatten(data)

    base = fields(runs[0])
    out = []
    for run, name in zip(runs[1:], names[1:], strict=True):
        other = fields(run)
        keys = sorted(k for k in set(base) | set(other) if base.get(k) != other.get(k))
        if keys:
            shown = ", ".join(keys[:8]) + (f" and {len(keys) - 8} more" if len(keys) > 8 else "")
            out.append(f"{name} differs from {names[0]} in: {shown}")
    return out
