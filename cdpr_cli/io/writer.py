"""Streaming writer of ``cdpr-results`` HDF5 files.

Samples are appended chunk by chunk to resizable datasets, so memory stays
bounded however long the run. The file is written under a temporary name in the
destination folder and renamed over the destination only when finished: a killed
run never leaves a truncated file at the output path, and an interrupted or
failed one is finished with what was computed and its status. A run that does not
complete never replaces a complete results file: it is saved beside it as
``<stem>.<status>.h5`` (see :func:`partial_path`).
"""

from __future__ import annotations

import datetime as _dt
import json
import os
from collections.abc import Iterable
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cdpr_cli import __version__
from cdpr_cli.io.output import check_output, replace_into, temp_name

FORMAT = "cdpr-results"
FORMAT_VERSION = 2  # 2: clipped/wrench-missed counts, divergence attributes (later metrics
# were added as optional datasets, which version-2 readers ignore or read as absent)

POSE_UNITS = "m, m, m, rad, rad, rad"
VEL_UNITS = "m/s, m/s, m/s, rad/s, rad/s, rad/s"
ACC_UNITS = "m/s^2, m/s^2, m/s^2, rad/s^2, rad/s^2, rad/s^2"
WRENCH_UNITS = "N, N, N, N m, N m, N m"

# Chunk field -> (dataset path, units)
SERIES: dict[str, tuple[str, str]] = {
    "time": ("time", "s"),
    "pose": ("state/pose", POSE_UNITS),
    "velocity": ("state/velocity", VEL_UNITS),
    "measured_pose": ("measured/pose", POSE_UNITS),
    "measured_velocity": ("measured/velocity", VEL_UNITS),
    "reference_pose": ("reference/pose", POSE_UNITS),
    "reference_velocity": ("reference/velocity", VEL_UNITS),
    "reference_acceleration": ("reference/acceleration", ACC_UNITS),
    "sliding_surface": ("control/sliding_surface", VEL_UNITS),
    "wrench": ("control/wrench", WRENCH_UNITS),
    "disturbance": ("disturbance/wrench", WRENCH_UNITS),
    "tension_requested": ("tension/requested", "N"),
    "tension_applied": ("tension/applied", "N"),
    "residual": ("allocation/residual", "N"),
    "status": ("allocation/status", "1 (bit flags, see cdpr_cli.allocation.status)"),
    "solve_time": ("allocation/solve_time", "s"),
    "angular_velocity": ("state/angular_velocity", "rad/s (world frame, omega = E(phi) phi_dot)"),
    "cable_length": ("cables/length", "m"),
    "cable_velocity": ("cables/velocity", "m/s"),
    "rest_length": ("cables/rest_length", "m"),
    "winch_angle": ("winch/angle", "rad (positive pays cable out)"),
    "winch_speed": ("winch/speed", "rad/s"),
    "winch_torque": ("winch/torque", "N m (at the drum, positive reels cable in)"),
}
CABLE_MODEL_SERIES = ("rest_length", "winch_angle", "winch_speed", "winch_torque")
"""Series written only when the run's cable model records them (its registry entry's
``series``, :mod:`cdpr_cli.plant.registry`)."""
FEASIBLE = ("allocation/feasible", "1 (bool)")
SENSING_SERIES: dict[str, tuple[str, str]] = {
    "sensed_lengths": ("sensing/lengths", "m"),
    "fk_status": ("sensing/fk_status", "1 (cdpr_cli.model.kinematics FK_* status)"),
}
"""Written only for runs with ``sensing: {type: encoders}`` (or ``ekf``)."""
INTERFERENCE_SERIES: dict[str, tuple[str, str]] = {
    "min_distance": ("interference/min_distance", "m"),
    "closest_pair": ("interference/closest_pair", "1 (cable indices, from 0)"),
    "interference_code": ("interference/code",
                          "1 (bit flags: 1 cable-cable, 2 cable-platform, 4 cable-obstacle)"),
}
"""Written only for runs whose scenario sets ``robot.cable_diameter > 0`` or
``environment.obstacles``: computed after the loop from ``state/pose``
(:mod:`cdpr_cli.model.interference`)."""
ESTIMATOR_SERIES: dict[str, tuple[str, str]] = {
    "estimate_covariance": ("sensing/covariance",
                            "m^2 x3, rad^2 x3, (m/s)^2 x3, (rad/s)^2 x3"),
}
"""Written only for runs whose estimator has a covariance (``sensing: {type: ekf}``)."""

SERIES_DOCS: dict[str, str] = {
    "time": "time of each sample, from 0 in steps of dt",
    "pose": "platform pose X = [x, y, z, phi_x, phi_y, phi_z] (Euler angles, R = Rz Ry Rx)",
    "velocity": "platform velocity X_dot (position and Euler-angle rates)",
    "measured_pose": "the pose the controller used (noise, delay, or encoders + forward "
                     "kinematics; equal to state/pose without sensing effects)",
    "measured_velocity": "the velocity the controller used",
    "reference_pose": "reference pose X_d",
    "reference_velocity": "reference velocity",
    "reference_acceleration": "reference acceleration",
    "sliding_surface": "SMC sliding variable s (zero for other controllers)",
    "wrench": "the wrench U the controller asked of the cables",
    "disturbance": "external disturbance wrench acting on the platform",
    "tension_requested": "tensions the allocator returned (one column per cable)",
    "tension_applied": "tensions acting on the platform (ideal cables: the request clipped "
                       "to [0, max]; elastic and catenary cables: the cables' own tension, "
                       "at the platform end)",
    "residual": "||W tau_applied - U|| of the step",
    "status": "allocator status flags of the step",
    "solve_time": "wall time of the allocation of the step",
    "angular_velocity": "platform angular velocity in the world frame",
    "cable_length": "geometric cable lengths (with pulley wrap)",
    "cable_velocity": "cable length rates",
    "rest_length": "unstretched cable lengths L0 (elastic and catenary cables only)",
    "winch_angle": "drum angles (elastic cables only)",
    "winch_speed": "drum speeds (elastic cables only)",
    "winch_torque": "motor torques at the drum (elastic cables only)",
    "sensed_lengths": "encoder lengths the controller read (encoder sensing only; catenary "
                      "cables: the unstrained lengths paid out, 0 at sample 0)",
    "min_distance": "smallest distance between the centre lines of two cables at the "
                    "recorded pose (pairs sharing an end point skipped; inf if none)",
    "closest_pair": "the two cables at that distance (N, 2)",
    "interference_code": "the interference checks that fail at the recorded pose (0: "
                         "none): cables closer than robot.cable_diameter, a cable through "
                         "the platform's hull, a cable on an obstacle",
    "fk_status": "forward-kinematics status of each period (encoder sensing only; with the "
                 "EKF the update's: 0 done, 3 skipped as singular, 4 skipped as non-finite)",
    "estimate_covariance": "diagonal of the EKF's covariance of the pose and velocity it "
                           "gave the controller (measured/pose, measured/velocity)",
}
"""One line per per-sample dataset (keys of :data:`SERIES`, :data:`SENSING_SERIES` and
:data:`INTERFERENCE_SERIES`)."""

FEASIBLE_DOC = "whether the step's allocation met U within the bounds"

ROBOT_UNITS: dict[str, str] = {"base_points": "m", "platform_points": "m", "mass": "kg",
                               "inertia": "kg m^2", "tension_min": "N", "tension_max": "N",
                               "gravity": "m/s^2"}
ROBOT_DOCS: dict[str, str] = {
    "base_points": "exit points C_i of the cables on the frame, world frame (m, 3)",
    "platform_points": "attachment points D_i on the platform, platform frame (m, 3)",
    "mass": "platform mass",
    "inertia": "platform inertia about its centre of mass, platform frame (3, 3)",
    "tension_min": "lower tension bound per cable (or one for all)",
    "tension_max": "upper tension bound per cable (or one for all)",
    "gravity": "gravity vector, world frame",
}
"""The ``robot/*`` datasets: the robot the run simulated, as arrays."""

TEXT_DATASETS_DOCS: dict[str, tuple[str, str]] = {
    "scenario": ("YAML", "the scenario file as given (before --set overrides)"),
    "scenario_resolved": ("JSON", "the validated scenario, overrides applied, every default "
                                  "filled in"),
}

ROOT_ATTRS: dict[str, str] = {
    "format": f'always "{FORMAT}"',
    "format_version": f"layout version ({FORMAT_VERSION}); readers refuse newer ones",
    "cdpr_version": "version of cdpr that wrote the file",
    "created": "UTC time the run started (ISO 8601)",
    "versions": "JSON of the numeric stack's versions (as `cdpr env --json`)",
    "status": '"complete", "diverged" or "interrupted" ("running" while being written)',
    "n_planned": "samples the run would have if it completed",
    "n_samples": "samples stored",
    "seed": "seed of the run's random generators",
    "name": "scenario name",
    "allocator": "tension allocator used",
    "dt": "control period, s",
    "model": "plant dynamics (simulation.model)",
    "cable_model": '"ideal", "elastic" or "catenary" (robot.cable_model.type)',
    "controller": "controller type (controller.type)",
    "sensing": '"state", "encoders" or "ekf" (sensing.type)',
    "reason": "for a run that did not complete: what ended it and when",
    "motion": "robot.motion other than 3R3T, e.g. \"1R2T (xy)\" (absent for 6-DOF runs)",
    "dof_names": "the motion pattern's free coordinates, comma-separated, e.g. "
                 "\"x,y,phi_z\" (absent for 6-DOF runs)",
}
"""Every root attribute a run may write (``reason`` only when it did not complete;
``motion`` and ``dof_names`` only for a motion pattern other than ``3R3T``)."""

METRIC_UNITS: dict[str, str] = {
    "rmse": POSE_UNITS,
    "me": POSE_UNITS,
    "clipped_steps": "1 (samples)",
    "wrench_missed_steps": "1 (samples)",
    "infeasible_steps": "1 (samples)",
    "bound_violations": "1 (samples)",
    "applied_bound_violations": "1 (samples)",
    "applied_bound_excess_max": "N",
    "tension_tracking_max": "N",
    "tension_tracking_rms": "N",
    "wrench_miss_max": "N",
    "wrench_miss_first_time": "s",
    "max_tension_step": "N",
    "solve_time_median": "s",
    "solve_time_p99": "s",
    "colliding_steps": "1 (samples)",
}

METRIC_DOCS: dict[str, str] = {
    "rmse": "root-mean-square tracking error per DOF over all samples (m, rad)",
    "me": "largest absolute tracking error per DOF (m, rad)",
    "clipped_steps": "steps whose request left [0, max], so the tension asked of the plant "
                     "was clipped to it (ideal cables apply the clipped request; elastic "
                     "cables' winch loop takes it as its desired tension tau_d)",
    "wrench_missed_steps": "steps with ||W tau_applied - U|| > 1e-6 (1 + ||U||), whatever the "
                           "reason",
    "infeasible_steps": "steps the allocator itself reported it could not meet U within bounds",
    "bound_violations": "steps whose request left [min, max]",
    "applied_bound_violations": "steps with an applied tension (tension/applied) outside "
                                "[min, max]; for ideal cables only requests below min can do "
                                "this, elastic cables can also overshoot max",
    "applied_bound_excess_max": "largest distance of an applied tension outside [min, max] "
                                "(N); 0 when none left them",
    "tension_tracking_max": "largest |tau_applied - tau_d| over samples and cables, tau_d the "
                            "request clipped to [0, max] (N): 0 for ideal cables, the winch "
                            "loop's tension-tracking error for elastic ones",
    "tension_tracking_rms": "root mean square of tau_applied - tau_d over all samples and "
                            "cables (N)",
    "wrench_miss_max": "largest ||W tau_applied - U|| over the run (N, mixed N and N m)",
    "wrench_miss_first_time": "time of the first missed wrench (s); -1 when none",
    "max_tension_step": "largest |tau_applied(k+1) - tau_applied(k)| (N)",
    "solve_time_median": "median allocator time per step (s)",
    "solve_time_p99": "99th percentile of the allocator time per step (s)",
    "colliding_steps": "samples whose recorded pose fails an interference check (cables "
                       "closer than robot.cable_diameter, a cable through the platform, a "
                       "cable on an obstacle); written only when the scenario sets a "
                       "diameter or obstacles",
}
"""One line per ``metrics/*`` entry of a results file."""


class ResultsWriter:
    """Write one run to ``path``, streaming samples.

    Parameters
    ----------
    path : Path
        Final destination (``.h5``); its folder is created if missing.
    n_planned : int
        Samples the run will have if it completes (dataset capacity).
    n_cables : int
        m.
    attrs : dict
        Root attributes (``seed``, ``name``, ``allocator``, ``dt``, ...).
    scenario_text, scenario_resolved : str
        The YAML as given and the JSON of the validated scenario.
    robot : dict of arrays
        ``base_points``, ``platform_points``, ``mass``, ``inertia``, ``tension_min``,
        ``tension_max``, ``gravity``.
    inputs : iterable of paths
        Files the run reads (the scenario): the output may not be one of them.

    Raises
    ------
    OutputError
        ``path`` cannot be written safely (see :func:`cdpr_cli.io.output.check_output`).
    """

    def __init__(self, path: Path, n_planned: int, n_cables: int, attrs: dict[str, Any],
                 scenario_text: str, scenario_resolved: str,
                 robot: dict[str, NDArray[np.float64] | float],
                 inputs: Iterable[str | os.PathLike[str]] = (), sensing: bool = False,
                 covariance: bool = False, cable_series: Iterable[str] = ()) -> None:
        import h5py

        self.path = check_output(path, inputs)
        self.tmp = temp_name(self.path)
        self.n = 0
        # no chunk cache: chunks are written whole and never reread, and the cache
        # grows with the number of chunks (memory would grow with run length)
        self.f = h5py.File(self.tmp, "w", rdcc_nbytes=0)
        try:
            self._layout(n_planned, n_cables, attrs, scenario_text, scenario_resolved, robot,
                         sensing, covariance, frozenset(cable_series))
        except BaseException:
            self.abort()
            raise

    def _layout(self, n_planned: int, n_cables: int, attrs: dict[str, Any],
                scenario_text: str, scenario_resolved: str,
                robot: dict[str, NDArray[np.float64] | float], sensing: bool = False,
                covariance: bool = False, cable_series: frozenset[str] = frozenset()) -> None:
        import h5py

        f = self.f
        f.attrs.update({
            "format": FORMAT, "format_version": FORMAT_VERSION, "cdpr_version": __version__,
            "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "status": "running", "n_planned": n_planned, "n_samples": 0, **attrs,
        })
        from cdpr_cli.versions import stack_versions  # for bug reports: what computed this

        f.attrs["versions"] = json.dumps(stack_versions())
        str_dt = h5py.string_dtype()
        f.create_dataset("scenario", data=scenario_text, dtype=str_dt).attrs["units"] = "YAML"
        f.create_dataset("scenario_resolved", data=scenario_resolved,
                         dtype=str_dt).attrs["units"] = "JSON"
        for key, value in robot.items():
            f.create_dataset(f"robot/{key}", data=value).attrs["units"] = ROBOT_UNITS[key]
        rows = max(1, min(n_planned, 8192))
        widths = {"tension_requested": n_cables, "tension_applied": n_cables,
                  "angular_velocity": 3, "sensed_lengths": n_cables, "estimate_covariance": 12,
                  **{k: n_cables for k in ("cable_length", "cable_velocity", *CABLE_MODEL_SERIES)}}
        self.datasets = {}
        series = {**SERIES, **SENSING_SERIES} if sensing else dict(SERIES)
        if covariance:
            series.update(ESTIMATOR_SERIES)
        for field, (name, units) in series.items():
            if field in CABLE_MODEL_SERIES and field not in cable_series:
                continue
            width = widths.get(field, 6)
            scalar = field in ("time", "residual", "status", "solve_time", "fk_status")
            shape = (0,) if scalar else (0, width)
            maxshape = (n_planned,) if scalar else (n_planned, width)
            dtype = np.int64 if field in ("status", "fk_status") else np.float64
            ds = f.create_dataset(name, shape=shape, maxshape=maxshape, dtype=dtype,
                                  chunks=(rows,) if scalar else (rows, width))
            ds.attrs["units"] = units
            self.datasets[field] = ds
        ds = f.create_dataset(FEASIBLE[0], shape=(0,), maxshape=(n_planned,), dtype=bool,
                              chunks=(rows,))
        ds.attrs["units"] = FEASIBLE[1]
        self.feasible = ds

    def append(self, chunk: Any, n: int, feasible: NDArray[np.bool_]) -> None:
        """Append the first ``n`` samples of a :class:`~cdpr_cli.sim.loop.Chunk`."""
        if n == 0:
            return
        start, stop = self.n, self.n + n
        for field, ds in self.datasets.items():
            ds.resize(stop, axis=0)
            ds[start:stop] = getattr(chunk, field)[:n]
        self.feasible.resize(stop, axis=0)
        self.feasible[start:stop] = feasible[:n]
        self.n = stop  # only now are these samples part of the file (see finish)

    def read(self, field: str, start: int, stop: int) -> NDArray[Any]:
        """Samples ``start:stop`` of a written series (a :data:`SERIES` key, e.g. ``pose``)."""
        return np.asarray(self.datasets[field][start:stop])

    def write_series(self, field: str, data: NDArray[Any]) -> None:
        """Write a series computed after the loop (an :data:`INTERFERENCE_SERIES` key), one
        row per sample written so far."""
        name, units = INTERFERENCE_SERIES[field]
        if data.shape[:1] != (self.n,):
            raise ValueError(f"{name}: {data.shape[0]} rows for {self.n} samples")
        ds = self.f.create_dataset(name, data=data,
                                   chunks=(max(1, min(self.n, 8192)), *data.shape[1:]))
        ds.attrs["units"] = units

    def finish(self, status: str, metrics: dict[str, Any],
               attrs: dict[str, Any] | None = None) -> Path:
        """Write metrics, status and ``attrs``, close and move the file into place.

        Every dataset is cut to the samples whose append completed, so a chunk cut short
        by an exception never leaves datasets of different lengths. A run that is not
        ``complete`` does not replace a complete results file at the destination: it goes
        to :func:`partial_path` instead. Returns the path written.
        """
        for ds in (*self.datasets.values(), self.feasible):
            ds.resize(self.n, axis=0)
        for key, value in metrics.items():
            ds = self.f.create_dataset(f"metrics/{key}", data=value)
            ds.attrs["units"] = METRIC_UNITS[key]
            ds.attrs["description"] = METRIC_DOCS[key]
        self.f.attrs.update(attrs or {})
        self.f.attrs["status"] = status
        self.f.attrs["n_samples"] = self.n
        self.f.close()
        target = self.path
        if status != "complete" and _is_complete_results(self.path):
            target = partial_path(self.path, status)
        replace_into(self.tmp, target)
        return target

    def abort(self) -> None:
        """Close and delete the temporary file (nothing worth keeping was written).

        Errors while closing are ignored: the file is deleted anyway, and the error that
        made the caller abort (a full disk, say) is the one worth reporting.
        """
        try:
            self.f.close()
        except Exception:
            pass
        finally:
            self.tmp.unlink(missing_ok=True)

    def __enter__(self) -> ResultsWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self.f.id.valid:  # not finished: an error escaped the run
            self.abort()


def partial_path(path: Path, status: str) -> Path:
    """Where a run that ended ``status`` is saved when ``path`` holds a complete run:
    ``<stem>.<status><suffix>`` beside it (e.g. ``case1.interrupted.h5``)."""
    return path.with_name(f"{path.stem}.{status}{path.suffix}")


def _is_complete_results(path: Path) -> bool:
    """``path`` is a readable results file with status ``complete``."""
    import h5py

    if not path.is_file():
        return False
    try:
        with h5py.File(path, "r") as f:
            return bool(f.attrs.get("format") == FORMAT and f.attrs.get("status") == "complete")
    except (OSError, ValueError):
        return False
