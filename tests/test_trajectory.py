"""Reference paths: exact derivatives against finite differences, C^2 joints, hold."""

from __future__ import annotations

import numpy as np

from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.trajectory import Trajectory


def _case1(path) -> Trajectory:
    return Trajectory.from_scenario(load_scenario(path).model)


def test_derivatives_match_finite_differences(case1_path) -> None:
    traj = _case1(case1_path)
    t = np.linspace(0.01, traj.duration - 0.01, 997)
    h = 1e-5
    _, vel, acc = traj.evaluate(t)
    p_plus, v_plus, _ = traj.evaluate(t + h)
    p_minus, v_minus, _ = traj.evaluate(t - h)
    np.testing.assert_allclose(vel, (p_plus - p_minus) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(acc, (v_plus - v_minus) / (2 * h), atol=1e-6)


def test_path_is_c2_at_segment_joints(case1_path) -> None:
    traj = _case1(case1_path)
    joints = np.cumsum(traj.table[:, 2])[:-1]
    eps = 1e-9
    for tj in joints:
        before = traj.evaluate([tj - eps])
        after = traj.evaluate([tj + eps])
        for b, a in zip(before, after, strict=True):
            np.testing.assert_allclose(b, a, atol=1e-6)
        # rest-to-rest segments: velocity and acceleration vanish at the joints
        np.testing.assert_allclose(traj.evaluate([tj])[1], 0.0, atol=1e-12)
        np.testing.assert_allclose(traj.evaluate([tj])[2], 0.0, atol=1e-12)


def test_case1_waypoints_circle_and_final_hold(case1_path) -> None:
    traj = _case1(case1_path)
    assert traj.duration == 20.0
    pose, _, _ = traj.evaluate([0.0, 4.0, 6.0, 11.0, 16.0, 18.0, 25.0])
    np.testing.assert_allclose(pose[0, :3], [1.0, 1.0, 0.5])
    np.testing.assert_allclose(pose[1, :3], [1.0, 1.0, 2.0])
    np.testing.assert_allclose(pose[2, :3], [1.5, 1.0, 2.0])
    np.testing.assert_allclose(pose[4, :3], [1.5, 1.0, 2.0], atol=1e-12)  # one full turn
    np.testing.assert_allclose(pose[5:, :3], [[1.0, 1.0, 2.0]] * 2)
    # on the circle: radius 0.5 about (1, 1) at z = 2 throughout the segment
    circ, vel, _ = traj.evaluate(np.linspace(6.0, 16.0, 101))
    np.testing.assert_allclose(np.hypot(circ[:, 0] - 1.0, circ[:, 1] - 1.0), 0.5, atol=1e-12)
    np.testing.assert_allclose(circ[:, 2], 2.0)
    # counter-clockwise for positive turns: angular momentum about z positive mid-circle
    mid = 50
    assert (circ[mid, 0] - 1.0) * vel[mid, 1] - (circ[mid, 1] - 1.0) * vel[mid, 0] > 0


def test_negative_turns_go_clockwise_and_six_value_lines_move_orientation() -> None:
    traj = Trajectory.from_segments(
        [1.5, 1.0, 2.0, 0, 0, 0],
        [{"type": "circle", "center": [1.0, 1.0, 2.0], "radius": 0.5, "turns": -0.25,
          "duration": 2.0},
         {"type": "line", "to": [1.0, 1.0, 2.0, 0.1, 0.0, -0.2], "duration": 1.0}],
    )
    pose, _, _ = traj.evaluate([2.0, 3.0])
    np.testing.assert_allclose(pose[0, :2], [1.0, 0.5], atol=1e-12)  # quarter turn clockwise
    np.testing.assert_allclose(pose[1], [1.0, 1.0, 2.0, 0.1, 0.0, -0.2], atol=1e-12)
