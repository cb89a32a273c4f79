"""The robot of a scenario as arrays: base and platform points, mass, inertia, bounds,
gravity, the swivel-pulley table and the box the platform centre must stay in.

Read from the validated scenario (duck-typed; :mod:`cdpr_cli.scenario.models`), used by the
simulation's setup, the workspace and the preflight alike.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from cdpr_cli.scenario.models import Scenario

FloatArray = NDArray[np.float64]


def frame_box(scenario: Scenario) -> tuple[FloatArray, FloatArray]:
    """Box (m) the platform centre must stay in: the frame, else the base points' bounding
    box enlarged on every side by its own diagonal (suspended robots hang below theirs)."""
    frame = scenario.robot.frame
    if frame is not None:
        return np.array(frame.min, dtype=float), np.array(frame.max, dtype=float)
    base = np.array([c.base for c in scenario.robot.cables], dtype=float)
    lo, hi = base.min(axis=0), base.max(axis=0)
    diag = float(np.linalg.norm(hi - lo))
    return lo - diag, hi + diag


def robot_arrays(scenario: Scenario) -> dict[str, Any]:
    """The robot as arrays: base/platform points (m), mass (kg), inertia, bounds (N), gravity."""
    robot = scenario.robot
    m = len(robot.cables)
    lo, hi = robot.tension.bounds(m)
    return {
        "base_points": np.array([c.base for c in robot.cables], dtype=float),
        "platform_points": np.array([c.platform for c in robot.cables], dtype=float),
        "mass": float(robot.platform.mass),
        "inertia": np.array(robot.platform.inertia_matrix(), dtype=float),
        "tension_min": np.array(lo, dtype=float),
        "tension_max": np.array(hi, dtype=float),
        "gravity": np.array(scenario.gravity, dtype=float),
    }


def pulley_array(scenario: Scenario) -> FloatArray:
    """The swivel pulley table (m, 7) of the robot, or (0, 7) when every cable is ideal
    (then the kernels run the ideal-cable code, bit for bit)."""
    from cdpr_cli.model.geometry import no_pulleys, pulley_table

    cables = scenario.robot.cables
    if all(c.pulley is None for c in cables):
        return no_pulleys()
    radius = [0.0 if c.pulley is None else c.pulley.radius for c in cables]
    axis = [(0.0, 0.0, 1.0) if c.pulley is None else c.pulley.axis for c in cables]
    point = [c.base if c.pulley is None or c.pulley.point is None else c.pulley.point
             for c in cables]
    return pulley_table(radius, axis, point)
