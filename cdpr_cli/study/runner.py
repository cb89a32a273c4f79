"""Plan and run a sweep: read once, validate every case, estimate, run, summarise.

:func:`plan` reads the base scenario once, expands and validates every case and
estimates the disk; :func:`execute` prepares the folder (or resumes it), runs the
missing cases on the chosen engine and writes the summary as rows arrive.
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cdpr_cli.model.motion import COORDINATES
from cdpr_cli.study.cases import (
    MAX_CASES,
    Case,
    SweepTooLargeError,
    cases_digest,
    check_runnable,
    check_size,
    disk_estimate,
    expand,
    parse_base,
    validate_cases,
)
from cdpr_cli.study.engine import run_tasks
from cdpr_cli.study.spec import SweepSpec, read_text
from cdpr_cli.study.summary import (
    SummaryWriter,
    case_row,
    columns,
    manifest,
    prepare_folder,
)
from cdpr_cli.study.worker import COMPLETE, Context, Task


@dataclass(frozen=True)
class Plan:
    """A validated sweep, ready to run.

    Attributes
    ----------
    spec : SweepSpec
    base_text : str
        The base scenario as read (once).
    base_seed : int
        The base scenario's seed (cases keep it unless ``seeds:`` or a swept ``seed``).
    cases : list of Case
    digest : str
        SHA-256 of the base text and every case's overrides.
    disk_bytes : int
        Estimated bytes written.
    columns : list of str
    """

    spec: SweepSpec
    base_text: str
    base_seed: int
    cases: list[Case]
    digest: str
    disk_bytes: int
    columns: list[str]


def plan(spec: SweepSpec, max_cases: int = MAX_CASES) -> Plan:
    """Read the base once, expand, validate every case and estimate the disk use.

    Raises
    ------
    ScenarioError
        A case's scenario is invalid (every problem, at its place in the sweep file).
    SweepTooLargeError
        More than ``max_cases`` cases.
    """
    check_size(spec, max_cases)
    base_text = read_text(spec.base)
    cases = expand(spec)
    models = validate_cases(spec, base_text, cases)
    check_runnable(cases, models)
    base_seed = int(models[0].seed) if cases and spec.seeds is None else 0
    # the pose coordinates of the cases' motion pattern (all six when they differ)
    names = {m.robot.motion.pattern().names for m in models}
    dofs = names.pop() if len(names) == 1 else COORDINATES
    return Plan(spec, base_text, base_seed, cases, cases_digest(base_text, cases),
                disk_estimate(spec, models), columns(spec, dofs))


@dataclass
class Progress:
    """Counts for progress reports: done and failed in total, and this session's pace."""

    total: int
    done: int = 0
    failed: int = 0
    resumed: int = 0
    started: float = 0.0

    def eta(self) -> float | None:
        """Seconds left at this session's rate, or None before the first case."""
        ran = self.done - self.resumed
        if ran <= 0:
            return None
        rate = ran / max(time.monotonic() - self.started, 1e-9)
        return (self.total - self.done) / rate


@dataclass(frozen=True)
class Outcome:
    """How a sweep ended: counts, the folder, and whether it was interrupted."""

    out_dir: Path
    total: int
    done: int
    failed: int
    resumed: int
    interrupted: bool
    wall_s: float


def check_disk(out_dir: Path, need: int) -> None:
    """Refuse to start when the estimate exceeds the free space where the folder goes."""
    probe = out_dir
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    free = shutil.disk_usage(probe).free
    if need > free:
        raise SweepTooLargeError(f"the sweep needs about {need / 1e9:.3g} GB but {probe} has "
                                 f"{free / 1e9:.3g} GB free; use store: metrics or decimated, "
                                 "or another folder")


def execute(p: Plan, out_dir: Path, *, jobs: int = 1, dask: str | None = None,
            resume: bool = False, overwrite: bool = False,
            on_progress: Callable[[Progress], None] | None = None) -> Outcome:
    """Run the plan's missing cases into ``out_dir``; Ctrl-C ends it cleanly.

    Returns
    -------
    Outcome
        ``interrupted`` is True after a KeyboardInterrupt (the finished rows are saved;
        ``--resume`` runs the rest).
    """
    man = manifest(p.spec, p.base_text, p.digest, p.columns, len(p.cases))
    done_rows = prepare_folder(out_dir, man, resume=resume, overwrite=overwrite)
    if not resume:
        check_disk(out_dir, p.disk_bytes)
    writer = SummaryWriter(out_dir, p.columns, done_rows)
    prog = Progress(len(p.cases), done=len(done_rows), resumed=len(done_rows),
                    failed=sum(r["status"] != COMPLETE for r in done_rows.values()),
                    started=time.monotonic())
    todo = [c for c in p.cases if c.index not in done_rows]
    ctx = Context(p.base_text, str(p.spec.base), str(out_dir), p.spec.store, p.spec.stride,
                  parse_base(p.base_text, str(p.spec.base)))
    tasks = [Task(c.index, c.overrides) for c in todo]
    by_index = {c.index: c for c in todo}
    interrupted = False
    t0 = time.monotonic()
    if on_progress is not None:
        on_progress(prog)
    try:
        with closing(run_tasks(ctx, tasks, jobs=jobs, dask=dask)) as rows:  # stops workers
            for result in rows:
                case = by_index[int(result["index"])]
                row = case_row(case, result, p.base_seed, p.columns)
                writer.add(row, float(result.get("wall_s", 0.0)),
                           float(result.get("loop_s", 0.0)))
                prog.done += 1
                prog.failed += row["status"] != COMPLETE
                if on_progress is not None:
                    on_progress(prog)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        writer.close()
    return Outcome(out_dir, prog.total, prog.done, prog.failed, prog.resumed, interrupted,
                   time.monotonic() - t0)


def first_cases(p: Plan, n: int = 5) -> list[dict[str, Any]]:
    """The first ``n`` cases as ``{index, group, draw, rep, seed, key: value...}`` (dry run)."""
    out = []
    for c in p.cases[:n]:
        d: dict[str, Any] = {"index": c.index, "group": c.group, "draw": c.draw, "rep": c.rep,
                             "seed": c.seed if c.seed is not None
                             else dict(c.values).get("seed", p.base_seed)}
        d.update(dict(c.values))
        out.append(d)
    return out
