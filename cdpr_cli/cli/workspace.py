"""`cdpr workspace`: map the wrench-feasible (or wrench-closure) workspace of a scenario.

Parses flags, calls :mod:`cdpr_cli.workspace`, reports. The numeric stack
(numba, h5py, matplotlib) is imported inside the command body only.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import typer

from cdpr_cli.cli.common import (
    DEBUG_OPTION,
    EXIT_FAILED_RUN,
    EXIT_OK,
    SET_OPTION,
    CompileNotice,
    progress_bar,
    reported_errors,
)

PROGRESS_MIN_POSES = 250_000
"""Maps with at least this many poses show a progress bar on stderr."""

SCENARIO_ARGUMENT: Any = typer.Argument(..., help="Scenario YAML file.", show_default=False)
RESOLUTION_OPTION: Any = typer.Option(
    None, "--resolution", metavar="R",
    help="Largest grid step in m: R or rx,ry,rz [default: workspace.resolution, else 0.05].")
BOUNDS_OPTION: Any = typer.Option(
    None, "--bounds", metavar="X0,Y0,Z0,X1,Y1,Z1",
    help="Box to map, m [default: workspace.bounds, else the robot's frame].")
ORIENTATIONS_OPTION: Any = typer.Option(
    None, "--orientations", metavar="A,B,C;D,E,F",
    help="Orientation set, rad (phi_x,phi_y,phi_z each, ';' between them); a position counts "
         "as feasible if it is for all of them [default: 0,0,0].")
WRENCH_BOX_OPTION: Any = typer.Option(
    None, "--wrench-box", metavar="FX,FY,FZ,MX,MY,MZ",
    help="Half-widths (N, N m) of the required wrench box around gravity compensation "
         "[default: zero, the static workspace].")
CRITERION_OPTION: Any = typer.Option(
    None, "--criterion", metavar="CRITERION[+interference_free]",
    help="wrench_feasible (bounded tensions, capacity margin), wrench_closure (positive "
         "null vector, bounds ignored), dynamic_feasible (inverse dynamics over the "
         "--velocity-box and --acceleration-box corners) or interference_free (no cable "
         "collision); a wrench criterion and interference_free may be joined by '+' "
         "[default: wrench_feasible].")
GRID_OPTION: Any = typer.Option(
    None, "--grid", metavar="cells|nodes",
    help="Evaluate cell centres, or cell corners with the bounds included (CASPR's grids) "
         "[default: workspace.grid, else cells].")
VELOCITY_BOX_OPTION: Any = typer.Option(
    None, "--velocity-box", metavar="VX,VY,VZ,WX,WY,WZ",
    help="dynamic_feasible: half-widths of the velocity box, m/s and rad/s [default: "
         "workspace.velocity_box, else the reference path's largest |velocity|].")
ACCELERATION_BOX_OPTION: Any = typer.Option(
    None, "--acceleration-box", metavar="AX,AY,AZ,BX,BY,BZ",
    help="dynamic_feasible: half-widths of the acceleration box, m/s^2 and rad/s^2 "
         "[default: workspace.acceleration_box, else the reference path's largest "
         "|acceleration|].")
JOBS_OPTION: Any = typer.Option(
    1, "--jobs", "-j", help="Threads for the map; the result does not depend on it.")
OUTPUT_OPTION: Any = typer.Option(
    None, "--output", "-o", help="HDF5 output [default: results/ws-<scenario name>.h5].")
PLOTS_OPTION: Any = typer.Option(None, "--plots", metavar="DIR",
                                 help="Write the figures (PNG) into this folder.")
PATH_OPTION: Any = typer.Option(
    False, "--path", help="Also check the scenario's reference path sample by sample; exit 1 "
                          "if it is infeasible somewhere.")
ALLOW_LARGE_OPTION: Any = typer.Option(
    False, "--allow-large", help="Map even beyond the time and memory limits.")


def command(
    scenario: Path = SCENARIO_ARGUMENT,
    resolution: str | None = RESOLUTION_OPTION,
    bounds: str | None = BOUNDS_OPTION,
    orientations: str | None = ORIENTATIONS_OPTION,
    wrench_box: str | None = WRENCH_BOX_OPTION,
    criterion: str | None = CRITERION_OPTION,
    grid: str | None = GRID_OPTION,
    velocity_box: str | None = VELOCITY_BOX_OPTION,
    acceleration_box: str | None = ACCELERATION_BOX_OPTION,
    jobs: int = JOBS_OPTION,
    output: Path | None = OUTPUT_OPTION,
    plots: Path | None = PLOTS_OPTION,
    path: bool = PATH_OPTION,
    set_: list[str] | None = SET_OPTION,
    debug: bool = DEBUG_OPTION,
    allow_large: bool = ALLOW_LARGE_OPTION,
) -> None:
    """Map where the robot can hold its platform within the tension limits.

    Prints the feasible volume (m^3), the fraction of the grid and margin
    statistics on stdout; writes the map to an HDF5 file.

    Examples:

        cdpr workspace scenarios/case1.yaml --plots reports/ws-case1

        cdpr workspace scenarios/case2.yaml --path
    """
    with reported_errors(debug):
        code = _run(scenario, resolution=resolution, bounds=bounds, orientations=orientations,
                    wrench_box=wrench_box, criterion=criterion, grid=grid,
                    velocity_box=velocity_box, acceleration_box=acceleration_box, jobs=jobs,
                    output=output,
                    plots=plots, check_path=path, overrides=list(set_ or ()),
                    allow_large=allow_large)
    raise typer.Exit(code)


def _run(scenario: Path, *, resolution: str | None, bounds: str | None,
         orientations: str | None, wrench_box: str | None, criterion: str | None,
         grid: str | None = None, velocity_box: str | None = None,
         acceleration_box: str | None = None, jobs: int = 1,
         output: Path | None = None, plots: Path | None = None, check_path: bool = False,
         overrides: list[str] | None = None, allow_large: bool = False) -> int:
    from cdpr_cli import api
    from cdpr_cli.errors import Issue, ScenarioError
    from cdpr_cli.workspace.settings import resolve_settings

    if jobs < 1:
        raise ScenarioError([Issue("--jobs", 0, 0, "jobs", f"must be >= 1, got {jobs}")])
    loaded = api.load(scenario, overrides=overrides or [])._loaded
    settings = resolve_settings(loaded, bounds=bounds, resolution=resolution,
                                orientations=orientations, wrench_box=wrench_box,
                                criterion=criterion, grid=grid, velocity_box=velocity_box,
                                acceleration_box=acceleration_box)
    from cdpr_cli.budget import WARN_MAP_SECONDS
    from cdpr_cli.workspace.job import check_reference_path, compute, plan_map

    if not loaded.model.robot.motion.pattern().is_spatial:
        return _run_reduced(loaded, settings, output, plots, check_path)

    job = plan_map(loaded, settings, allow_large=allow_large,
                   resolution_given=resolution is not None)
    n_poses = job.n_poses
    if job.seconds > WARN_MAP_SECONDS:
        print(f"note: {n_poses:,} poses x {job.facets:,} facets: about "
              f"{job.seconds:.3g} s single-threaded", file=sys.stderr)
    if job.corners > 1 and job.corner_seconds > WARN_MAP_SECONDS:
        print(f"note: {n_poses:,} poses x {job.corners} corners: about "
              f"{job.corner_seconds:.3g} s single-threaded", file=sys.stderr)
    model = loaded.model
    from cdpr_cli.io.output import check_output

    out = check_output(output if output is not None else Path("results") / f"ws-{model.name}.h5",
                       [scenario])
    robot, extra = job.robot, job.extra
    from cdpr_cli.workspace.grid import numba_threads

    with numba_threads(jobs) as used:
        if used < jobs:
            print(f"note: --jobs {jobs} reduced to {used} (threads available)", file=sys.stderr)
        wmap = _compute_with_progress(compute, job, used, n_poses)
        path_check = check_reference_path(job) if check_path else None

    from cdpr_cli.workspace.io import write_workspace

    written = write_workspace(out, wmap, scenario_text=loaded.text, scenario_name=model.name,
                              path_check=path_check, inputs=[loaded.path])
    figures: list[Path] = []
    if plots is not None:
        from cdpr_cli.workspace.plots import write_plots

        frame = model.robot.frame
        box = None if frame is None else (frame.min, frame.max)
        figures = write_plots(plots, wmap, robot, frame=box, path_check=path_check,
                              title=model.name)
    _report(model.name, wmap, settings, written, figures, path_check, extra, job.boxes_from)
    if path_check is not None and not path_check.all_feasible:
        return EXIT_FAILED_RUN
    return EXIT_OK


def _run_reduced(loaded: Any, settings: Any, output: Path | None, plots: Path | None,
                 check_path: bool) -> int:
    """The map of a motion pattern with n < 6 DOF: area (m^2) or volume (m^3)."""
    from cdpr_cli.errors import Issue, ScenarioError

    model = loaded.model
    p = model.robot.motion.pattern()
    why = ""
    if len(p.free_translations) < 2:
        why = f"motion {p.label} frees fewer than two translations: there is no area to map"
    elif settings.criterion != "wrench_feasible":
        why = (f"motion {p.label}: only the wrench_feasible criterion is mapped for now, "
               f"got {settings.criterion}")
    elif check_path or plots is not None:
        why = (f"motion {p.label}: --check-path and --plots are not implemented for "
               "motion patterns yet (cdpr validate checks the path)")
    if why:
        raise ScenarioError([Issue(loaded.path, 0, 0, "robot.motion", why)])
    import h5py
    import numpy as np

    from cdpr_cli.io.output import check_output
    from cdpr_cli.workspace.reduced import reduced_map

    out = check_output(output if output is not None else Path("results") / f"ws-{model.name}.h5",
                       [Path(loaded.path)])
    wmap = reduced_map(model, settings.lower, settings.upper, settings.resolution,
                       settings.orientations, settings.wrench_box, settings.grid)
    unit = "m^2" if wmap.dims == 2 else "m^3"
    word = "area" if wmap.dims == 2 else "volume"
    out.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(out, "w") as f:
        f.attrs.update({"motion": p.label, "dof_names": ",".join(p.names),
                        "criterion": settings.criterion, "measure": wmap.measure,
                        "measure_units": unit, "cell": wmap.cell,
                        "n_orientations": wmap.n_orientations, "scenario": loaded.text})
        f["poses"] = wmap.poses
        f["poses"].attrs["units"] = "m, rad"
        f["margin"] = wmap.margin
        f["margin"].attrs["units"] = "N"
        f["feasible"] = wmap.feasible
    n = wmap.feasible.size
    k = int(np.count_nonzero(wmap.feasible))
    print(f"{model.name}: motion {p.label}, wrench-feasible {word} {wmap.measure:.6g} {unit} "
          f"({k} of {n} positions x {wmap.n_orientations} orientation(s), cell "
          f"{wmap.cell:.4g} {unit}) -> {out}")
    return 0


WORKSPACE_KERNELS = ("margin.margin_one",)
"""Kernels whose absence from the cache means the map starts by compiling."""


def _compute_with_progress(compute: Any, job: Any, jobs: int, n_poses: int) -> Any:
    notice = CompileNotice(WORKSPACE_KERNELS, "the workspace kernels", "the workspace")
    bar = progress_bar(n_poses, "workspace",
                       enabled=n_poses >= PROGRESS_MIN_POSES and sys.stderr.isatty())
    notice.start()
    try:
        if bar is None:
            return compute(job, jobs, progress=lambda done, total: notice.done())
        with bar:
            task = bar.add_task("workspace map", total=n_poses)

            def progress(done: int, total: int) -> None:
                notice.done()
                bar.update(task, completed=done)

            return compute(job, jobs, progress=progress)
    finally:
        notice.done()


def _report(name: str, wmap: Any, settings: Any, written: Path, figures: list[Path],
            path_check: Any, extra: dict[str, Any] | None = None,
            boxes_from: str = "") -> None:
    s = wmap.summary()
    nx, ny, nz = wmap.grid.shape
    hx, hy, hz = wmap.grid.spacing
    unit = {"wrench_closure": "[-]", "interference_free": "[m]"}.get(wmap.margin_criterion,
                                                                      "[N]")
    kind = "nodes" if wmap.grid.kind == "nodes" else "points"
    lines = [
        f"workspace of {name}: {wmap.criterion}, grid {nx} x {ny} x {nz} = {s['n_points']:,} "
        f"{kind} (spacing {hx:.4g} x {hy:.4g} x {hz:.4g} m, bounds from "
        f"{settings.bounds_from}), {s['n_orientations']} orientation(s)",
        f"feasible volume: {s['feasible_volume']:.6g} m^3 ({100 * s['feasible_fraction']:.2f} % "
        f"of the grid, {s['n_feasible']:,} points)",
        f"{wmap.margin_criterion} margin {unit}"
        + (f" (moments divided by L = {wmap.moment_length:.4g} m)" if unit != "[m]" else "")
        + f", worst orientation per point: min {s['margin_min']:.6g}, median "
        f"{s['margin_median']:.6g}, max {s['margin_max']:.6g}",
        f"computed {wmap.margin.size:,} poses in {s['elapsed']:.3g} s "
        f"({s['poses_per_second']:,.0f} poses/s, {s['jobs']} job(s)); "
        f"{s['n_rank_deficient']} rank-deficient, {s['n_boundary']} within the boundary band "
        f"+-{wmap.tolerance:.3g}",
    ]
    if wmap.sag_aware:
        at = ("their static (bvls) tensions" if wmap.margin_criterion == "wrench_feasible"
              else "the (bvls) tensions of each corner's wrench")
        lines.append(f"catenary cables: the force directions are those of the sagging cables at "
                     f"{at}, iterated to a fixed point; anchor tensions "
                     f"<= max; {wmap.sag_unconverged:,} poses did not converge (infeasible)")
    if wmap.sags:
        from cdpr_cli.workspace.grid import CHORD_NOTICES

        lines += [CHORD_NOTICES[p] for p in wmap.parts if p in CHORD_NOTICES]
    if extra and "velocity_box" in extra:
        def fmt(v: Any) -> str:
            return "0" if v is None else ", ".join(f"{x:.4g}" for x in v)

        lines.append(f"dynamic boxes (from {boxes_from}): velocity ({fmt(extra['velocity_box'])}) "
                     f"m/s, rad/s; acceleration ({fmt(extra['acceleration_box'])}) m/s^2, "
                     "rad/s^2; every corner checked")
    if wmap.interference is not None:
        lines.append(
            f"fails (poses): wrench criterion {s['n_wrench_fails']:,}, cable-cable "
            f"{s['n_cable_cable']:,}, cable-platform {s['n_cable_platform']:,}, "
            f"cable-obstacle {s['n_cable_obstacle']:,}; smallest cable-cable clearance "
            f"{s['clearance_min']:.6g} m")
    if path_check is not None:
        p = path_check.summary()
        pose = ", ".join(f"{v:.4g}" for v in p["min_margin_pose"])
        first = p["first_infeasible_time"]
        lines.append(
            f"path: {p['n_samples']:,} samples, "
            + ("feasible at every sample" if first is None else
               f"INFEASIBLE at {p['n_infeasible']:,} samples, first at t = {first:.6g} s")
            + f"; min margin {p['min_margin']:.6g} N at t = {p['min_margin_time']:.6g} s, "
            f"pose ({pose})")
    lines.append(f"wrote {written}")
    if figures:
        lines.append(f"figures: {', '.join(str(f) for f in figures)}")
    print("\n".join(lines), flush=True)
