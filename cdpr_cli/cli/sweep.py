"""``cdpr sweep``: parameter studies from a sweep file or ``-p`` options; ``sweep report``.

``cdpr sweep FILE`` runs a sweep file (or a scenario with ``-p KEY=V1,V2``);
``cdpr sweep report DIR`` draws a finished (or partial) sweep folder.
"""

from __future__ import annotations

import signal
import sys
import time
from pathlib import Path
from types import FrameType
from typing import Any

import typer
from typer.core import TyperGroup

from cdpr_cli.cli.common import (
    DEBUG_OPTION,
    EXIT_FAILED_RUN,
    EXIT_INTERRUPTED,
    SET_OPTION,
    CompileNotice,
    err,
    fail,
    reported_errors,
)
from cdpr_cli.errors import printable_lines


class _DefaultRun(TyperGroup):
    """``cdpr sweep X ...`` means ``cdpr sweep run X ...`` unless X is a subcommand."""

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        if args and args[0] not in self.commands and args[0] not in ("--help", "-h"):
            args = ["run", *args]
        return super().parse_args(ctx, args)


app = typer.Typer(cls=_DefaultRun, no_args_is_help=True, add_completion=False,
                  help="Parameter studies: `cdpr sweep FILE` runs a sweep file (or a scenario "
                       "with -p KEY=V1,V2), `cdpr sweep report DIR` draws one.\n\n"
                       "Examples:\n\n"
                       "    cdpr sweep scenarios/sweeps/case2-robustness.yaml --dry-run\n\n"
                       "    cdpr sweep case2 -p allocator.method=bvls,nullspace -p seed=0,1\n\n"
                       "    cdpr sweep report results/sweep-case2-robustness")

TARGET_ARGUMENT = typer.Argument(
    ..., help="A sweep file (schema_version, base, grid, random, seeds, store), or a "
              "scenario with -p.")
PARAM_OPTION = typer.Option(
    [], "--param", "-p",
    help="A swept field and its values, e.g. allocator.method=bvls,nullspace (repeatable).")
OUTPUT_OPTION = typer.Option(
    None, "-o", "--output", help="Folder of the sweep (default results/sweep-NAME).")
JOBS_OPTION = typer.Option(
    None, "--jobs", "-j", min=1,
    help="Worker processes (default: every core; clamped to the cores). 1 runs in this "
         "process. With --dask local, the LocalCluster's workers.")
DASK_OPTION = typer.Option(
    None, "--dask",
    help="Run on Dask: 'local' starts a LocalCluster of --jobs workers, else a scheduler "
         "address such as tcp://127.0.0.1:8786.")
RESUME_OPTION = typer.Option(False, "--resume", help="Run only the cases missing from the "
                                                     "folder's summary.")
OVERWRITE_OPTION = typer.Option(False, "--overwrite", help="Start again in a non-empty folder "
                                                           "(removes the previous sweep).")
DRY_RUN_OPTION = typer.Option(False, "--dry-run", help="Validate every case, print the count, "
                                                       "disk estimate and first cases; run "
                                                       "nothing.")
STORE_OPTION = typer.Option(None, "--store", help="metrics | decimated | full (default: the "
                                                  "sweep file's, full with -p).")
MAX_CASES_OPTION = typer.Option(None, "--max-cases", min=1,
                                help="Allow more cases than the default limit of 100,000.")
NO_REPORT_OPTION = typer.Option(False, "--no-report", help="Do not draw the report at the end.")
FOLDER_ARGUMENT = typer.Argument(..., help="A sweep folder (with sweep.json, summary.csv).")
QUIET_OPTION = typer.Option(False, "--quiet", "-q", help="No progress on stderr.")


def _sigterm(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt  # a terminated sweep keeps its finished rows, like Ctrl-C


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


class _Progress:
    """One line on stderr: done, failed, estimated time left (redrawn on a terminal,
    printed every 10 s otherwise)."""

    def __init__(self, enabled: bool, notice: CompileNotice | None = None) -> None:
        self.enabled = enabled
        self.notice = notice
        self.tty = sys.stderr.isatty()
        self.last = 0.0
        self.width = 0

    def __call__(self, p: Any) -> None:
        if self.notice is not None and p.done:
            self.notice.done()  # the first case is back: the workers have their kernels
            self.notice = None
        if not self.enabled:
            return
        now = time.monotonic()
        final = p.done == p.total
        if not final and now - self.last < (0.2 if self.tty else 10.0):
            return
        self.last = now
        eta = p.eta()
        text = (f"sweep: {p.done}/{p.total} done, {p.failed} failed"
                + (f", {_duration(eta)} left" if eta is not None and not final else ""))
        if self.tty:
            sys.stderr.write("\r" + text.ljust(self.width))
            self.width = len(text)
            if final:
                sys.stderr.write("\n")
            sys.stderr.flush()
        else:
            err(text)

    def close(self) -> None:
        if self.enabled and self.tty and self.width:
            sys.stderr.write("\n")
            sys.stderr.flush()
            self.width = 0


@app.command("run")
def run_command(
    target: Path = TARGET_ARGUMENT,
    params: list[str] = PARAM_OPTION,
    overrides: list[str] | None = SET_OPTION,
    output: Path | None = OUTPUT_OPTION,
    jobs: int | None = JOBS_OPTION,
    dask: str | None = DASK_OPTION,
    resume: bool = RESUME_OPTION,
    overwrite: bool = OVERWRITE_OPTION,
    dry_run: bool = DRY_RUN_OPTION,
    store: str | None = STORE_OPTION,
    max_cases: int | None = MAX_CASES_OPTION,
    no_report: bool = NO_REPORT_OPTION,
    quiet: bool = QUIET_OPTION,
    debug: bool = DEBUG_OPTION,
) -> None:
    """Run every case of a sweep; the summary is written as cases finish.

    Examples:

        cdpr sweep scenarios/sweeps/case2-robustness.yaml --dry-run

        cdpr sweep scenarios/case2.yaml -p allocator.method=bvls,nullspace -p seed=0,1

        cdpr sweep scenarios/case2.yaml -p seed=0,1,2,3 --dask local -j 2
    """
    with reported_errors(debug):
        from dataclasses import replace

        from cdpr_cli.study.cases import MAX_CASES
        from cdpr_cli.study.engine import available_cores
        from cdpr_cli.study.runner import execute, plan
        from cdpr_cli.study.spec import (
            STORES,
            is_sweep_text,
            load_sweep_text,
            params_spec,
            parse_params,
            read_text,
        )

        if resume and overwrite:
            fail("error: --resume and --overwrite exclude each other")
        if store is not None and store not in STORES:
            fail(f"error: --store: must be one of {', '.join(STORES)}, got {store!r}")
        text = read_text(target)
        if is_sweep_text(text):
            spec = load_sweep_text(text, str(target), overrides or [])
            if params:
                extra = params_spec(spec.base, spec.name, params)
                clash = set(extra.keys) & set(spec.keys)
                if clash:
                    fail(f"error: --param {', '.join(sorted(clash))}: already swept in {target}")
                spec = replace(spec, grid=[*spec.grid, *extra.grid])
        else:
            if not params:
                parse_params([])  # nothing to sweep: say how to give it
                fail(f"error: {target} is a scenario: give -p KEY=V1,V2 (or write a sweep "
                     "file, see docs/sweeps.md)")
            from cdpr_cli.scenario.loader import load_scenario_text

            base = load_scenario_text(text, str(target), overrides or [])
            spec = params_spec(target, base.model.name, params, overrides or [])
        if store is not None:
            spec = replace(spec, store=store)
        p = plan(spec, max_cases or MAX_CASES)
        out_dir = output or Path("results") / f"sweep-{spec.name}"
        cores = available_cores()
        n_jobs = jobs or cores
        if dask is None or dask == "local":
            if n_jobs > cores:
                err(f"-j {n_jobs}: only {cores} core(s) here; using {cores} workers")
                n_jobs = cores
            n_jobs = min(n_jobs, max(len(p.cases), 1))
        if dry_run:
            _print_dry_run(p, out_dir)
            return
        where = (f"Dask ({dask})" if dask else "this process" if n_jobs == 1
                 else f"{n_jobs} local processes")
        err(f"sweep {printable_lines(spec.name)}: {len(p.cases)} cases on {where} -> "
            f"{out_dir} (store: {spec.store}, about {p.disk_bytes / 1e6:.3g} MB)")
        # the workers compile or load their configurations' loops; the progress lines
        # (at least every 10 s) say the sweep is alive meanwhile
        progress = _Progress(not quiet, None)
        previous = signal.signal(signal.SIGTERM, _sigterm)
        try:
            outcome = execute(p, out_dir, jobs=n_jobs, dask=dask, resume=resume,
                              overwrite=overwrite, on_progress=progress)
        finally:
            signal.signal(signal.SIGTERM, previous)
            progress.close()
        err(f"{outcome.done}/{outcome.total} cases done ({outcome.resumed} from before), "
            f"{outcome.failed} failed, in {_duration(outcome.wall_s)}; summary: "
            f"{out_dir / 'summary.csv'}, {out_dir / 'summary.h5'}")
        if outcome.interrupted:
            err(f"interrupted; the finished cases are saved: finish with "
                f"cdpr sweep {target} --resume -o {out_dir}")
            raise typer.Exit(EXIT_INTERRUPTED)
        from cdpr_cli.study.report import group_table, write_report
        from cdpr_cli.study.summary import read_summary

        man, rows = read_summary(out_dir)
        print(printable_lines(group_table(man, rows)))
        if not no_report:
            page = write_report(out_dir)
            err(f"report: {page}")
        if outcome.failed:
            err(f"{outcome.failed} of {outcome.total} cases failed (status and message in the "
                "summary)")
            raise typer.Exit(EXIT_FAILED_RUN)


def _print_dry_run(p: Any, out_dir: Path) -> None:
    from cdpr_cli.study.runner import first_cases

    spec = p.spec
    print(f"sweep {printable_lines(spec.name)}: {len(p.cases)} cases = {spec.n_grid} grid "
          f"point(s) x {spec.n_draws} draw(s) x {spec.seeds or 1} seed(s); every case is valid")
    print(f"base: {spec.base}; store: {spec.store}"
          + (f" (every {spec.stride}th sample)" if spec.store == "decimated" else ""))
    print(f"disk: about {p.disk_bytes / 1e6:.3g} MB in {out_dir}")
    shown = first_cases(p)
    if shown:
        print(f"first {len(shown)} case(s):")
        for c in shown:
            print(printable_lines("  " + ", ".join(f"{k}={v}" for k, v in c.items())))


@app.command("report")
def report_command(
    folder: Path = FOLDER_ARGUMENT,
    debug: bool = DEBUG_OPTION,
) -> None:
    """Draw a sweep folder: box plots per grid group, metric vs random parameters, failures.

    Examples:

        cdpr sweep report results/sweep-case2-robustness
    """
    with reported_errors(debug):
        from cdpr_cli.study.report import group_table, write_report
        from cdpr_cli.study.summary import read_summary

        man, rows = read_summary(folder)
        print(printable_lines(group_table(man, rows)))
        err(f"report: {write_report(folder)}")
