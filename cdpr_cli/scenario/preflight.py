"""What is cheap to know about a scenario before running it (``cdpr validate``, ``cdpr run``).

Each finding is a warning, an :class:`~cdpr_cli.errors.Issue` at the place in the file it
concerns, not an error: a user may study an infeasible path on purpose.

- an angle above 2 pi in ``initial.pose`` or a segment's target (probably degrees);
- the reference path leaving the frame box;
- the initial pose or the reference path not wrench-feasible: the wrench the cables must
  produce for zero tracking error (eq. 2, with the deterministic disturbances) lies
  outside what tensions within [min, max] can make (the exact capacity-margin test of
  ``cdpr workspace --path``, on every sample up to :data:`MAX_SAMPLES`, evenly thinned
  beyond);
- the reference path making cables collide (with each other closer than
  ``robot.cable_diameter``, with the platform, with ``environment.obstacles``), on the
  same samples, when the scenario sets a diameter or obstacles: :func:`check_interference`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from cdpr_cli.errors import Issue

if TYPE_CHECKING:
    from cdpr_cli.scenario.loader import LoadedScenario

MAX_SAMPLES = 20_000
"""Samples of the path checked at most (about 0.25 s with the kernels cached)."""


def check_angles(loaded: LoadedScenario) -> list[Issue]:
    """Angles above 2 pi rad in the initial pose and in 6-value segment targets."""
    sc = loaded.model
    found = []
    for a in range(3, 6):
        v = float(sc.initial.pose[a])
        if abs(v) > 2 * math.pi:
            found.append(loaded.issue(("initial", "pose", a), f"angle {v:g} rad is larger than "
                                      "2 pi: degrees? (angles are in radians)"))
    for k, seg in enumerate(sc.trajectory):
        to = getattr(seg, "to", None)
        if to is not None and len(to) == 6:
            for a in range(3, 6):
                v = float(to[a])
                if abs(v) > 2 * math.pi:
                    found.append(loaded.issue(("trajectory", k, "to", a),
                                              f"angle {v:g} rad is larger than 2 pi: degrees? "
                                              "(angles are in radians)"))
    return found


def _segment_at(scenario: Any, t: float) -> int:
    """Index of the trajectory segment running at time ``t`` (s)."""
    start = 0.0
    for k, seg in enumerate(scenario.trajectory):
        start += float(seg.duration)
        if t < start:
            return k
    return max(len(scenario.trajectory) - 1, 0)


def check_path(loaded: LoadedScenario) -> list[Issue]:
    """The reference path inside the frame box, the initial pose and the path feasible."""
    import numpy as np

    from cdpr_cli.sim.disturbance import deterministic_wrench
    from cdpr_cli.sim.runner import frame_box
    from cdpr_cli.trajectory import Trajectory
    from cdpr_cli.workspace.path import (
        check_poses,
        required_wrenches,
        sample_times,
    )
    from cdpr_cli.workspace.robot import WorkspaceRobot

    sc = loaded.model
    t = sample_times(float(sc.duration), float(sc.simulation.dt))
    if t.size > MAX_SAMPLES:
        t = t[np.unique(np.linspace(0, t.size - 1, MAX_SAMPLES).round().astype(int))]
    pose, vel, acc = Trajectory.from_scenario(sc).evaluate(t)
    found = []
    lo, hi = frame_box(sc)
    outside = np.any((pose[:, :3] < lo) | (pose[:, :3] > hi), axis=1)
    if np.any(outside):
        i = int(np.argmax(outside))
        k = _segment_at(sc, float(t[i]))
        found.append(loaded.issue(("trajectory", k), (
            f"the reference path leaves the frame box at t = {t[i]:.4g} s (position "
            f"{np.array2string(pose[i, :3], precision=3)} m, box {lo.tolist()} .. {hi.tolist()}); "
            "the run will stop there as diverged")))
    robot = WorkspaceRobot.from_scenario(sc)
    U = required_wrenches(robot, vel, acc, deterministic_wrench(sc, t), pose=pose)
    check = check_poses(robot, t, pose, U)
    bad = ~check.feasible | ~np.isfinite(check.margin)
    if bad[0]:
        found.append(loaded.issue(("initial", "pose"), (
            f"the initial pose is not wrench-feasible: tensions within the bounds cannot hold "
            f"the platform there (capacity margin {check.margin[0]:.3g} N)")))
    if np.any(bad[1:]):
        i = 1 + int(np.argmax(bad[1:]))
        k = _segment_at(sc, float(t[i]))
        found.append(loaded.issue(("trajectory", k), (
            f"the reference path is not wrench-feasible at {int(np.sum(bad))} of {t.size} "
            f"checked samples, first at t = {t[i]:.4g} s (smallest capacity margin "
            f"{np.nanmin(check.margin):.3g} N): the cables cannot produce the wrench it needs "
            "and tracking will fail there")))
    return found


def check_interference(loaded: LoadedScenario) -> list[Issue]:
    """The reference path's first collision: the time, the kind and the cables involved
    (:mod:`cdpr_cli.model.interference`), and how many checked samples collide.

    Runs only when the scenario asks for it, with ``robot.cable_diameter > 0`` or
    ``environment.obstacles``: with the default diameter 0, cables that cross exactly
    would be reported, and the paper's case 1 layout has two cables crossing whenever
    the platform is at x = 1 m, as it is on most of its path.
    """
    import numpy as np

    from cdpr_cli.model.interference import (
        InterferenceModel,
        collisions_at,
        interference_of_poses,
    )
    from cdpr_cli.trajectory import Trajectory
    from cdpr_cli.workspace.path import sample_times

    sc = loaded.model
    env = sc.environment
    if not (sc.robot.cable_diameter > 0 or (env is not None and env.obstacles)):
        return []
    t = sample_times(float(sc.duration), float(sc.simulation.dt))
    if t.size > MAX_SAMPLES:
        t = t[np.unique(np.linspace(0, t.size - 1, MAX_SAMPLES).round().astype(int))]
    pose, _, _ = Trajectory.from_scenario(sc).evaluate(t)
    model = InterferenceModel.from_scenario(sc)
    res = interference_of_poses(pose, model)
    if res.n_colliding == 0:
        return []
    i = int(np.argmax(res.code != 0))
    what = []
    for kind, a, b in collisions_at(pose[i], model)[:3]:
        if kind == "cable-cable":
            what.append(f"cables {a} and {b} closer than the cable diameter "
                        f"{model.diameter:g} m")
        elif kind == "cable-platform":
            what.append(f"cable {a} through the platform")
        else:
            what.append(f"cable {a} on obstacle {b}")
    where = ("initial", "pose") if i == 0 else ("trajectory", _segment_at(sc, float(t[i])))
    return [loaded.issue(where, (
        f"the reference path makes cables collide at {res.n_colliding} of {t.size} checked "
        f"samples, first at t = {t[i]:.4g} s: {'; '.join(what)} (cables counted from 0)"))]


def preflight(loaded: LoadedScenario) -> list[Issue]:
    """All checks of this module, in file order."""
    found = check_angles(loaded) + check_path(loaded) + check_interference(loaded)
    return sorted(found, key=lambda i: (i.line, i.col, i.path))
