"""Run one case of a sweep (in whatever process the engine chose) and return its row.

The worker gets the base scenario's *text* (read once by the parent) and the case's
overrides, never a path to re-read: editing the scenario mid-sweep cannot mix cases.
Kernels are compiled or loaded once per process, by its first case.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

DOFS = ("x", "y", "z", "phi_x", "phi_y", "phi_z")



def metric_columns(dofs: tuple[str, ...] = DOFS) -> tuple[str, ...]:
    """Result columns of the summary, after the case's parameters, status and message;
    ``dofs``: the pose coordinates of the base's motion pattern
    (:mod:`cdpr_cli.model.motion`; all six by default)."""
    return ("samples", *(f"me_{d}" for d in dofs), *(f"rmse_{d}" for d in dofs),
            "wrench_missed_steps", "clipped_steps", "infeasible_steps", "bound_violations",
            "max_tension_step")


METRIC_COLUMNS = metric_columns()
"""Result columns of a 6-DOF sweep's summary (:func:`metric_columns`)."""

COMPLETE, DIVERGED, ERROR = "complete", "diverged", "error"
"""Row statuses: ran to the end; diverged (see :mod:`cdpr_cli.sim.divergence`); raised."""


@dataclass(frozen=True)
class Context:
    """What every case of a sweep shares (shipped once per worker).

    Attributes
    ----------
    base_text : str
        The base scenario YAML, as read by the parent.
    base_file : str
        Its name, for messages and results files.
    out_dir : str
        The sweep folder; case files go to ``cases/``.
    store : {"metrics", "decimated", "full"}
    stride : int
        Decimation stride of ``decimated``.
    base_data : Any
        The base YAML parsed into plain data (by the parent, once).
    """

    base_text: str
    base_file: str
    out_dir: str
    store: str
    stride: int
    base_data: Any = None


@dataclass(frozen=True)
class Task:
    """One case to run: its index and the overrides of the base scenario."""

    index: int
    overrides: tuple[str, ...]


def case_file(index: int) -> str:
    """Results file of a case, relative to the sweep folder."""
    return f"cases/case-{index:06d}.h5"


class _NullSink:
    """Keeps nothing: ``store: metrics`` (the metrics are accumulated by the runner)."""

    def append(self, chunk: Any, n: int, feasible: Any) -> None:
        """Discard the samples."""


class _Decimator:
    """Passes every ``stride``-th sample (by global sample index) on to a writer."""

    def __init__(self, writer: Any, stride: int) -> None:
        self.writer = writer
        self.stride = stride
        self.k = 0  # global index of the next sample

    def append(self, chunk: Any, n: int, feasible: Any) -> None:
        """Forward samples ``k`` with ``k % stride == 0``."""
        first = (-self.k) % self.stride
        self.k += n
        if first >= n:
            return
        sel = slice(first, n, self.stride)
        sub = type(chunk)(*(getattr(chunk, f)[sel] for f in chunk._fields))
        self.writer.append(sub, len(range(first, n, self.stride)), feasible[sel])


def run_case(ctx: Context, task: Task) -> dict[str, Any]:
    """Run one case; a failure is a row (status ``error`` and the message), not an exception.

    A KeyboardInterrupt propagates (the case is then missing, to be run by ``--resume``).
    """
    t0 = time.perf_counter()
    row: dict[str, Any] = {"index": task.index}
    try:
        row.update(_simulate(ctx, task))
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # the case failed: record why and go on
        row.update(status=ERROR, message=_one_line(exc))
    row["wall_s"] = time.perf_counter() - t0
    return row


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    text = f"{type(exc).__name__}: {text}" if text else type(exc).__name__
    return text if len(text) <= 300 else text[:297] + "..."


def _simulate(ctx: Context, task: Task) -> dict[str, Any]:
    from cdpr_cli.model.robot import robot_arrays
    from cdpr_cli.sim.plan import build_plan
    from cdpr_cli.sim.runner import DIVERGED as RUN_DIVERGED
    from cdpr_cli.sim.runner import (
        INTERRUPTED,
        n_samples,
        simulate,
    )
    from cdpr_cli.study.cases import build_scenario

    loaded = build_scenario(ctx.base_text, ctx.base_file, ctx.base_data, task.overrides)
    scenario = loaded.model
    file = ""
    if ctx.store == "metrics":
        summary = simulate(scenario, _NullSink())
    else:
        from cdpr_cli.io.writer import ResultsWriter

        file = case_file(task.index)
        total = n_samples(scenario)
        stride = ctx.stride if ctx.store == "decimated" else 1
        plan = build_plan(scenario)
        attrs = {**plan.attrs(), "dt": float(scenario.simulation.dt) * stride,
                 "decimation_stride": stride, "sweep_case": task.index}
        planned = math.ceil(total / stride)
        with ResultsWriter(Path(ctx.out_dir) / file, planned, len(scenario.robot.cables),
                           attrs, loaded.text, loaded.resolved_json(),
                           robot_arrays(scenario),
                           cable_series=plan.cable_model.series) as writer:
            sink = writer if stride == 1 else _Decimator(writer, stride)
            summary = simulate(scenario, sink)
            writer.finish(summary.status, summary.metrics,
                          {"reason": summary.reason} if summary.reason else {})
    if summary.error is not None:
        raise summary.error
    if summary.status == INTERRUPTED:
        raise KeyboardInterrupt
    m = summary.metrics
    row: dict[str, Any] = {
        "status": DIVERGED if summary.status == RUN_DIVERGED else COMPLETE,
        "message": "" if summary.status != RUN_DIVERGED else (
            f"diverged after {summary.n_samples} of {summary.n_planned} samples: "
            f"{summary.reason}"),
        "samples": summary.n_samples,
    }
    for i, dof in enumerate(DOFS):
        row[f"me_{dof}"] = float(m["me"][i])
    for i, dof in enumerate(DOFS):
        row[f"rmse_{dof}"] = float(m["rmse"][i])
    for key in ("wrench_missed_steps", "clipped_steps", "infeasible_steps", "bound_violations"):
        row[key] = int(m[key])
    row["max_tension_step"] = float(m["max_tension_step"])
    row["file"] = file
    row["loop_s"] = summary.elapsed
    return row
