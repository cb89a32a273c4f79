"""What is cheap to know about a scenario before running it (``cdpr validate``, ``cdpr run``).

Each finding is a warning, an :class:`~cdpr_cli.errors.Issue` at the place in the file it
concerns, not an error: a user may study an infeasible path on purpose.

- an angle above 2 pi in ``initial.pose`` or a segment's target (probably degrees);
- gravity pointing up (+z: probably a sign slip);
- the reference path leaving the frame box;
- the initial pose or the reference path not wrench-feasible: the wrench the cables must
  produce for zero tracking error (eq. 2, with the deterministic disturbances) lies
  outside what tensions within [min, max] can make (the exact capacity-margin test of
  ``cdpr workspace --path``, on every sample up to :data:`MAX_SAMPLES`, evenly thinned
  beyond);
- the reference path making cables collide (with each other closer than
  ``robot.cable_diameter``, with the platform, with ``environment.obstacles``), on the
  same samples, when the scenario sets a diameter or obstacles: :func:`check_interference`
  (on the chords: with catenary cables a notice says so).

With catenary cables the feasibility check is sag-aware
(:func:`cdpr_cli.workspace.path.check_poses`).

The wrench-feasibility check costs C(m, 5) facets per sample (m cables): 56 with 8
cables, 142,506 with 30, 8e12 with 1,000. Its cost is estimated first
(:func:`cdpr_cli.budget.estimate_map`); the samples are thinned to stay within
:data:`MAX_SECONDS`, and beyond that budget (or the memory limit) for a single pose the
check is skipped with a warning that says so. It runs in slices of at most
:data:`SLICE_SECONDS`, so Ctrl-C stops it.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any

from cdpr_cli.errors import Issue

if TYPE_CHECKING:
    from cdpr_cli.scenario.loader import LoadedScenario

MAX_SAMPLES = 20_000
"""Samples of the path checked at most (about 0.25 s with the kernels cached)."""

MAX_SECONDS = 10.0
"""Estimated time of the wrench-feasibility check at most, s."""

SLICE_SECONDS = 0.5
"""Estimated time of one call of the compiled margin kernel, s (Ctrl-C acts between)."""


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


def check_gravity(loaded: LoadedScenario) -> list[Issue]:
    """Gravity pointing up (+z): the world frame has z up, so probably a sign slip."""
    g = [float(v) for v in loaded.model.gravity]
    if g[2] > 0 and g[2] >= math.hypot(g[0], g[1]):
        return [loaded.issue(("gravity",), f"gravity {g[2]:g} m/s^2 points up (+z); z is up "
                             f"in the world frame, so Earth's gravity is [0, 0, {-g[2]:g}]")]
    return []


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

    from cdpr_cli.model.robot import frame_box
    from cdpr_cli.plant.disturbance import deterministic_wrench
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
    from cdpr_cli.budget import MAX_MEMORY_BYTES, estimate_map, human_bytes

    m = len(sc.robot.cables)
    if not sc.robot.motion.pattern().is_spatial:
        return found + _reduced_feasibility(loaded, t, pose, vel, acc)
    one = estimate_map(m, 1)
    if one.seconds > MAX_SECONDS / 2 or one.memory_bytes > MAX_MEMORY_BYTES:
        found.append(loaded.issue(("robot", "cables"), (
            f"wrench feasibility not checked: {m} cables make C({m}, 5) = {one.facets:,} "
            f"facets per pose (about {one.seconds:.3g} s and {human_bytes(one.memory_bytes)} "
            f"for one pose, more than this check's {MAX_SECONDS:g} s or "
            f"{human_bytes(MAX_MEMORY_BYTES)})")))
        return found
    robot = WorkspaceRobot.from_scenario(sc)
    U = required_wrenches(robot, vel, acc, deterministic_wrench(sc, t), pose=pose)
    per_pose = one.seconds  # estimated s per pose, replaced by the measured rate
    margins: list[Any] = []
    feasible: list[Any] = []
    # the first slice (the initial pose) also loads the kernels and builds the subset
    # tables: the rate is measured on the slices after it
    first = check_poses(robot, t[:1], pose[:1], U[:1])
    margins.append(first.margin)
    feasible.append(first.feasible)
    i, start, spent = 1, time.perf_counter(), 0.0
    while i < t.size:  # in slices: Ctrl-C is seen between them
        step = max(1, int(SLICE_SECONDS / per_pose))
        part = check_poses(robot, t[i:i + step], pose[i:i + step], U[i:i + step])
        margins.append(part.margin)
        feasible.append(part.feasible)
        done = i + part.margin.size
        spent = time.perf_counter() - start
        per_pose = max(per_pose, spent / (done - 1))
        left = t.size - done
        budget = int((MAX_SECONDS - spent) / per_pose)
        if left > max(budget, 1):  # thin the rest evenly, keep the last sample
            rest = done + np.unique(np.linspace(0, left - 1, max(budget, 1)).round().astype(int))
            t = np.concatenate([t[:done], t[rest]])
            pose, U = np.concatenate([pose[:done], pose[rest]]), np.concatenate([U[:done],
                                                                                  U[rest]])
        i = done
    margin = np.concatenate(margins)
    return found + _feasibility_issues(loaded, t, margin, ~np.concatenate(feasible))


def _reduced_feasibility(loaded: LoadedScenario, t: Any, pose: Any, vel: Any,
                         acc: Any) -> list[Issue]:
    """The path check of a motion pattern with n < 6 DOF: the n-dimensional capacity margin
    (:mod:`cdpr_cli.workspace.reduced`) of ``S U`` on every sample."""

    from cdpr_cli.model.geometry import cable_wrench_matrices
    from cdpr_cli.plant.disturbance import deterministic_wrench
    from cdpr_cli.workspace.path import required_wrenches
    from cdpr_cli.workspace.reduced import capacity_margin_n, reduced_rows
    from cdpr_cli.workspace.robot import WorkspaceRobot

    sc = loaded.model
    p = sc.robot.motion.pattern()
    robot = WorkspaceRobot.from_scenario(sc)
    free = list(p.free)
    U = required_wrenches(robot, vel, acc, deterministic_wrench(sc, t), pose=pose)[:, free]
    Ws = cable_wrench_matrices(pose, robot.base, robot.platform, robot.pulleys)[:, free, :]
    margin = capacity_margin_n(Ws, U, robot.tension_min, robot.tension_max,
                               reduced_rows(p.free, robot.moment_length)).margin
    return _feasibility_issues(loaded, t, margin)


def _feasibility_issues(loaded: LoadedScenario, t: Any, margin: Any,
                        infeasible: Any = None) -> list[Issue]:
    """The initial pose's and the path's verdicts from the capacity margins (N) of the
    samples at times ``t`` (s); a sample fails where its margin is negative or not finite,
    or where ``infeasible`` (a bool per sample, when given) says so."""
    import numpy as np

    sc = loaded.model
    found = []
    bad = ~np.isfinite(margin) | (margin < 0.0 if infeasible is None else infeasible)
    if bad[0]:
        found.append(loaded.issue(("initial", "pose"), (
            f"the initial pose is not wrench-feasible: tensions within the bounds cannot hold "
            f"the platform there (capacity margin {margin[0]:.3g} N)")))
    if np.any(bad[1:]):
        i = 1 + int(np.argmax(bad[1:]))
        k = _segment_at(sc, float(t[i]))
        found.append(loaded.issue(("trajectory", k), (
            f"the reference path is not wrench-feasible at {int(np.sum(bad))} of {t.size} "
            f"checked samples, first at t = {t[i]:.4g} s (smallest capacity margin "
            f"{np.nanmin(margin):.3g} N): the cables cannot produce the wrench it needs "
            "and tracking will fail there")))
    return found


def checks_interference(scenario: Any) -> bool:
    """Whether the preflight checks ``scenario``'s path for interference: only when it sets
    ``robot.cable_diameter > 0`` or ``environment.obstacles`` (see
    :func:`check_interference`)."""
    from cdpr_cli.model.interference import interference_requested

    return interference_requested(scenario)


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
    if not checks_interference(sc):
        return []
    from cdpr_cli.plant.registry import get_cable_model

    found = []
    if get_cable_model(sc.robot.cable_model.type).sags:
        from cdpr_cli.workspace.grid import CHORD_NOTICES

        found.append(loaded.issue(("robot", "cable_model"),
                                  "the path's " + CHORD_NOTICES["interference_free"]
                                  .removeprefix("catenary cables: ")))
    t = sample_times(float(sc.duration), float(sc.simulation.dt))
    if t.size > MAX_SAMPLES:
        t = t[np.unique(np.linspace(0, t.size - 1, MAX_SAMPLES).round().astype(int))]
    pose, _, _ = Trajectory.from_scenario(sc).evaluate(t)
    model = InterferenceModel.from_scenario(sc)
    res = interference_of_poses(pose, model)
    if res.n_colliding == 0:
        return found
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
    return [*found, loaded.issue(where, (
        f"the reference path makes cables collide at {res.n_colliding} of {t.size} checked "
        f"samples, first at t = {t[i]:.4g} s: {'; '.join(what)} (cables counted from 0)"))]


def preflight(loaded: LoadedScenario) -> list[Issue]:
    """All checks of this module, in file order."""
    found = (check_angles(loaded) + check_gravity(loaded) + check_path(loaded)
             + check_interference(loaded))
    return sorted(found, key=lambda i: (i.line, i.col, i.path))
