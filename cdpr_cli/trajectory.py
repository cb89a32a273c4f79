"""Reference trajectories with exact derivatives.

A path is a list of rest-to-rest segments started at the initial pose:

- ``line``: every pose component moves from the current pose to ``to`` (3 values
  move the position only, orientation held);
- ``circle``: the position moves on the horizontal circle of ``center`` and
  ``radius`` by ``2 pi turns`` rad (negative is clockwise), orientation held;
- ``hold``: the pose stays.

``line`` and ``circle`` use the quintic time scaling
``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5``, ``tau = (t - t0) / T``, whose first and
second derivatives vanish at both ends, so the whole path is C^2; velocities and
accelerations come from the formulas, not from finite differences. After the
last segment the final pose is held. Units: m, rad, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdpr_cli.jit import NO_REFCOUNTS

if TYPE_CHECKING:
    from cdpr_cli.scenario.models import Scenario

FloatArray = NDArray[np.float64]

LINE, CIRCLE, HOLD = 0, 1, 2
# columns of the segment table
_KIND, _T0, _T = 0, 1, 2
_X0, _X1 = 3, 9  # start pose (6), end pose (6)
_CX, _CY, _RADIUS, _THETA0, _DTHETA = 15, 16, 17, 18, 19
N_COLUMNS = 20


@numba.njit(cache=True, **NO_REFCOUNTS)
def evaluate_into(table: FloatArray, t: float, pose: FloatArray, vel: FloatArray,
                  acc: FloatArray) -> None:
    """Reference pose (m, rad), velocity and acceleration at time ``t`` (s) into the outputs."""
    n = table.shape[0]
    k = 0
    while k < n - 1 and t >= table[k, _T0] + table[k, _T]:
        k += 1
    row = table[k]
    T = row[_T]
    tau = (t - row[_T0]) / T
    if tau >= 1.0:  # past the end of the path: hold the final pose
        for i in range(6):
            pose[i] = row[_X1 + i]
            vel[i] = 0.0
            acc[i] = 0.0
        return
    tau = max(tau, 0.0)
    s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
    sd = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / T
    sdd = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (T * T)
    kind = int(row[_KIND])
    if kind == CIRCLE:
        for i in range(6):
            pose[i] = row[_X0 + i]
            vel[i] = 0.0
            acc[i] = 0.0
        r = row[_RADIUS]
        dth = row[_DTHETA]
        th = row[_THETA0] + dth * s
        thd = dth * sd
        thdd = dth * sdd
        c, sn = np.cos(th), np.sin(th)
        pose[0] = row[_CX] + r * c
        pose[1] = row[_CY] + r * sn
        vel[0] = -r * sn * thd
        vel[1] = r * c * thd
        acc[0] = -r * (sn * thdd + c * thd * thd)
        acc[1] = r * (c * thdd - sn * thd * thd)
    else:
        for i in range(6):
            d = row[_X1 + i] - row[_X0 + i]
            pose[i] = row[_X0 + i] + d * s
            vel[i] = d * sd
            acc[i] = d * sdd


@numba.njit(cache=True)
def _evaluate_many(table: FloatArray, times: FloatArray) -> tuple[FloatArray, FloatArray,
                                                                   FloatArray]:
    n = times.shape[0]
    pose = np.empty((n, 6))
    vel = np.empty((n, 6))
    acc = np.empty((n, 6))
    for k in range(n):
        evaluate_into(table, times[k], pose[k], vel[k], acc[k])
    return pose, vel, acc


@dataclass(frozen=True)
class Trajectory:
    """A piecewise reference path.

    Attributes
    ----------
    table : (S, 20) array
        One row per segment (kind, start time, duration, start and end pose,
        circle centre, radius, start angle, swept angle), the form the compiled
        kernels read.
    """

    table: FloatArray

    @property
    def duration(self) -> float:
        """Length of the path in s."""
        return float(self.table[-1, _T0] + self.table[-1, _T])

    @property
    def final_pose(self) -> FloatArray:
        """Pose held after the last segment (m, rad)."""
        return self.table[-1, _X1:_X1 + 6].copy()

    def evaluate(self, times: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Reference at ``times`` (s): pose, velocity, acceleration, each (N, 6)."""
        t = np.ascontiguousarray(np.atleast_1d(np.asarray(times, dtype=np.float64)))
        return _evaluate_many(self.table, t)

    @classmethod
    def from_segments(cls, initial_pose: ArrayLike, segments: list[dict[str, object]]
                      ) -> Trajectory:
        """Build from the initial pose and segment dicts as in the scenario's ``trajectory``."""
        rows = []
        current = np.asarray(initial_pose, dtype=np.float64).copy()
        t0 = 0.0
        for seg in segments:
            row = np.zeros(N_COLUMNS)
            T = float(seg["duration"])  # type: ignore[arg-type]
            row[_T0], row[_T] = t0, T
            row[_X0:_X0 + 6] = current
            end = current.copy()
            kind = seg["type"]
            if kind == "line":
                to = np.asarray(seg["to"], dtype=np.float64)
                end[: to.shape[0]] = to
                row[_KIND] = LINE
            elif kind == "circle":
                cx, cy, _cz = (float(v) for v in seg["center"])  # type: ignore[attr-defined]
                radius = float(seg["radius"])  # type: ignore[arg-type]
                theta0 = math.atan2(current[1] - cy, current[0] - cx)
                dtheta = 2.0 * math.pi * float(seg["turns"])  # type: ignore[arg-type]
                row[_KIND] = CIRCLE
                row[_CX], row[_CY], row[_RADIUS] = cx, cy, radius
                row[_THETA0], row[_DTHETA] = theta0, dtheta
                end[0] = cx + radius * math.cos(theta0 + dtheta)
                end[1] = cy + radius * math.sin(theta0 + dtheta)
            elif kind == "hold":
                row[_KIND] = HOLD
            else:
                raise ValueError(f"unknown segment type {kind!r}")
            row[_X1:_X1 + 6] = end
            rows.append(row)
            current = end
            t0 += T
        return cls(np.ascontiguousarray(np.array(rows)))

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> Trajectory:
        """Build the reference path of a validated scenario."""
        return cls.from_segments(
            scenario.initial.pose, [seg.model_dump() for seg in scenario.trajectory]
        )
