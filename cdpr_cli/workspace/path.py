"""Feasibility of a scenario's reference path, sample by sample (``cdpr workspace --path``).

At each sample ``t_k = k dt`` (``k = 0 .. N-1``, ``N = round(duration / dt) + 1``)
the wrench the cables must produce for zero tracking error is, from eq. (2)::

    U = A Xdd_d + Q(Xd_d) Xd_d - P - H(t)

with ``X_d, Xd_d, Xdd_d`` the reference and its exact derivatives and ``H`` the
scenario's deterministic disturbances (sine, step and constant terms; random
terms have no value to check). ``U`` plus the box of half-widths
``wrench_box`` must lie in the available wrench set at the reference pose; the
capacity margin (N, moments divided by L) measures by how much.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdpr_cli.workspace.robot import WorkspaceRobot

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def required_wrenches(
    robot: WorkspaceRobot,
    velocity: ArrayLike,
    acceleration: ArrayLike,
    disturbance: ArrayLike | None = None,
    pose: ArrayLike | None = None,
) -> FloatArray:
    """``U = A Xdd + Q(Xd) Xd - P - H`` (N, 6) in N and N m, world frame.

    With the robot's centre of mass off the origin, A, Q and P depend on the pose
    (see :mod:`cdpr_cli.model.dynamics`), which must then be given.

    Parameters
    ----------
    robot : WorkspaceRobot
        Mass (kg), inertia (kg m^2) and gravity (m/s^2).
    velocity, acceleration : (N, 6) arrays
        Reference velocity (m/s, rad/s) and acceleration (m/s^2, rad/s^2).
    disturbance : (N, 6) array, optional
        External wrench H (N, N m); default zero.
    pose : (N, 6) array, optional
        Reference poses (m, rad); needed when the centre of mass is off the origin.
    """
    from cdpr_cli.model.dynamics import coriolis_wrench, gravity_wrench, mass_matrix

    v = np.asarray(velocity, dtype=np.float64).reshape(-1, 6)
    a = np.asarray(acceleration, dtype=np.float64).reshape(-1, 6)
    A = mass_matrix(robot.mass, robot.inertia)
    U = a @ A.T + coriolis_wrench(robot.inertia, v) - gravity_wrench(robot.mass, robot.gravity)
    if robot.com_offset:
        from cdpr_cli.model.dynamics import com_required_wrenches

        if pose is None:
            raise ValueError("a robot whose centre of mass is off the origin needs the poses")
        U = com_required_wrenches(robot.mass, robot.inertia, robot.gravity, robot.com, pose, v,
                                  a)
    if disturbance is not None:
        U = U - np.asarray(disturbance, dtype=np.float64).reshape(-1, 6)
    return np.asarray(U)


@dataclass(frozen=True)
class PathCheck:
    """Result of a path check.

    Attributes
    ----------
    time : (N,) array
        Sample times, s.
    pose : (N, 6) array
        Reference poses, m and rad.
    wrench : (N, 6) array
        Required wrench U, N and N m.
    margin : (N,) array
        Capacity margin, N (moments divided by ``moment_length``).
    rank_deficient : (N,) bool array
        Samples where W had rank < 6.
    half_widths : (6,) array
        Wrench box around U, N and N m.
    moment_length : float
        L, m.
    tolerance : float
        Boundary band of the margin, N.
    """

    time: FloatArray
    pose: FloatArray
    wrench: FloatArray
    margin: FloatArray
    rank_deficient: BoolArray
    half_widths: FloatArray
    moment_length: float
    tolerance: float

    @property
    def feasible(self) -> BoolArray:
        """(N,): ``margin >= 0``."""
        return np.asarray(self.margin >= 0.0)

    @property
    def all_feasible(self) -> bool:
        """Every sample feasible."""
        return bool(np.all(self.feasible))

    @property
    def first_infeasible(self) -> int | None:
        """Index of the first infeasible sample, or None."""
        bad = np.flatnonzero(~self.feasible)
        return int(bad[0]) if bad.size else None

    @property
    def argmin(self) -> int:
        """Index of the sample with the smallest margin (the first one on ties)."""
        return int(np.argmin(self.margin))

    def summary(self) -> dict[str, Any]:
        """Numbers of the report: first infeasible time, minimum margin, where."""
        i = self.argmin
        first = self.first_infeasible
        return {
            "n_samples": int(self.time.size),
            "n_infeasible": int(np.count_nonzero(~self.feasible)),
            "feasible": self.all_feasible,
            "first_infeasible_time": None if first is None else float(self.time[first]),
            "min_margin": float(self.margin[i]),
            "min_margin_time": float(self.time[i]),
            "min_margin_pose": [float(v) for v in self.pose[i]],
        }


def sample_times(duration: float, dt: float) -> FloatArray:
    """``t_k = k dt`` for ``k = 0 .. round(duration / dt)``, s."""
    n = round(duration / dt) + 1
    return np.arange(n, dtype=np.float64) * dt


def check_poses(
    robot: WorkspaceRobot,
    times: ArrayLike,
    poses: ArrayLike,
    wrenches: ArrayLike,
    half_widths: ArrayLike | None = None,
) -> PathCheck:
    """Capacity margin of required wrenches at given poses (sag-aware on catenary cables:
    :func:`cdpr_cli.workspace.sag.sag_capacity_margin`, each sample's directions those of
    the sagging cables at the tensions that produce its wrench).

    Parameters
    ----------
    robot : WorkspaceRobot
        The robot.
    times : (N,) array
        Sample times, s.
    poses : (N, 6) array
        Poses, m and rad.
    wrenches : (N, 6) array
        Required wrenches, N and N m.
    half_widths : (6,) array, optional
        Box around each wrench, N and N m.
    """
    from cdpr_cli.workspace.margin import MarginResult, capacity_margin

    h = np.zeros(6) if half_widths is None else np.abs(np.asarray(half_widths, float).reshape(6))
    P = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 6))
    U = np.ascontiguousarray(np.asarray(wrenches, dtype=np.float64).reshape(-1, 6))
    if robot.sags:  # catenary cables: the sagging cables' directions at their tensions
        from cdpr_cli.workspace.sag import sag_capacity_margin

        finite = np.all(np.isfinite(P), axis=1) & np.all(np.isfinite(U), axis=1)
        m_all = np.full(P.shape[0], np.nan)
        rank = np.zeros(P.shape[0], dtype=np.bool_)
        if np.any(finite):
            sres = sag_capacity_margin(P[finite], robot, U[finite], h)
            m_all[finite] = sres.margin
            rank[finite] = sres.rank_deficient
        res = MarginResult(m_all, rank, robot.moment_length)
    else:
        res = capacity_margin(P, robot, U, h, parallel=False)
    # NaN/inf never compares below a facet offset, so the kernel could call it feasible:
    # a pose or wrench that is not finite is never feasible (margin NaN -> margin >= 0 False)
    margin = np.where(np.all(np.isfinite(P), axis=1) & np.all(np.isfinite(U), axis=1),
                      res.margin, np.nan)
    return PathCheck(
        time=np.asarray(times, dtype=np.float64).reshape(-1),
        pose=P,
        wrench=U,
        margin=margin,
        rank_deficient=res.rank_deficient,
        half_widths=h,
        moment_length=robot.moment_length,
        tolerance=robot.tolerance(),
    )


def check_path(
    scenario: Any, robot: WorkspaceRobot | None = None, half_widths: ArrayLike | None = None
) -> PathCheck:
    """Check the reference path of a validated scenario.

    Parameters
    ----------
    scenario : cdpr_cli.scenario.models.Scenario
        Its trajectory, disturbances, ``simulation.dt`` and ``duration`` are used.
    robot : WorkspaceRobot, optional
        Default: built from the scenario.
    half_widths : (6,) array, optional
        Wrench box around U (N, N m).

    Returns
    -------
    PathCheck
    """
    from cdpr_cli.plant.disturbance import deterministic_wrench
    from cdpr_cli.trajectory import Trajectory

    rob = WorkspaceRobot.from_scenario(scenario) if robot is None else robot
    t = sample_times(float(scenario.duration), float(scenario.simulation.dt))
    pose, vel, acc = Trajectory.from_scenario(scenario).evaluate(t)
    H = deterministic_wrench(scenario, t)
    U = required_wrenches(rob, vel, acc, H, pose)
    return check_poses(rob, t, pose, U, half_widths)
