"""Centre of mass off the platform origin: statics, free motion, controller, workspace."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cdpr_cli.model.dynamics import com_required_wrenches, gravity_wrenches
from cdpr_cli.model.geometry import rotation_matrix, wrench_matrix
from cdpr_cli.model.robot import robot_arrays
from cdpr_cli.plant.base import Plant, make_rk4_work, rk4_step
from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.sim.runner import simulate_in_memory

CASE1 = Path(__file__).resolve().parents[1] / "scenarios" / "case1.yaml"
COM = (0.06, -0.03, 0.04)  # m, platform frame: inside case 1's 0.2 m platform


def test_shifted_com_tilts_the_static_tensions_as_statics_predicts() -> None:
    """Case 1's symmetric robot holding still with its COM moved off the centre."""
    over = ["simulation.duration=0.05", "trajectory=[{type: hold, duration: 0.05}]",
            "allocator.reference=50"]
    centred = load_scenario(CASE1, over).model
    shifted = load_scenario(CASE1, [*over, f"robot.platform.com=[{COM[0]},{COM[1]},{COM[2]}]"]
                            ).model
    _, a0 = simulate_in_memory(centred)
    s1, a1 = simulate_in_memory(shifted)
    assert s1.status == "complete" and s1.metrics["infeasible_steps"] == 0
    rob = robot_arrays(shifted)
    pose = np.array(shifted.initial.pose)
    tau = a1["tension_applied"][0]
    m, g, c = rob["mass"], rob["gravity"], np.array(COM)
    # Statics about the COM, with the ideal-cable code and the platform points taken about
    # the COM (the model without an offset): the tensions balance the weight and have no
    # moment about G.
    G_pose = pose.copy()
    G_pose[:3] += rotation_matrix(pose[3:]) @ c
    W_G = wrench_matrix(G_pose, rob["base_points"], rob["platform_points"] - c)
    np.testing.assert_allclose(W_G @ tau, np.concatenate([-m * g, np.zeros(3)]), atol=1e-8)
    # The allocator's choice (nearest the 50 N reference) is the statics' projection:
    W = wrench_matrix(pose, rob["base_points"], rob["platform_points"])
    w = -gravity_wrenches(m, g, c, pose[None])[0]
    ref = np.full(8, 50.0)
    predicted = ref + np.linalg.pinv(W) @ (w - W @ ref)
    assert np.all((predicted > 0) & (predicted < 200))  # bounds inactive: projection is exact
    np.testing.assert_allclose(tau, predicted, atol=1e-8)
    # ... and it differs from the centred robot's: cables on the +x side pull harder.
    t0 = a0["tension_applied"][0]
    plus_x = rob["platform_points"][:, 0] > 0
    assert np.sum(tau[plus_x]) - np.sum(t0[plus_x]) > 1.0
    assert np.sum(tau[~plus_x]) - np.sum(t0[~plus_x]) < -1.0
    # The platform stays put: the controller's model has the offset too.
    assert np.max(np.abs(a1["pose"] - pose)) < 1e-9


def test_free_spinning_fall_keeps_the_com_on_its_parabola() -> None:
    """No cables, a spin about z: the COM falls freely and the spin stays constant, while the
    origin circles round it (centripetal terms and gravity's moment about the origin)."""
    T = np.diag([0.5, 0.7, 0.9])
    g = np.array([0.0, 0.0, -9.8])
    c = np.array([0.2, -0.1, 0.05])
    plant = Plant(3.0, T, np.linalg.inv(T), g, np.zeros((0, 3)), np.zeros((0, 3)),
                  np.zeros((0, 7)), c)
    wz = 2.0
    vG = np.array([0.3, 0.1, 1.0])
    X = np.zeros(6)
    V = np.zeros(6)
    V[5] = wz
    V[:3] = vG - np.cross([0.0, 0.0, wz], c)  # v_O = v_G - omega x r
    wk = make_rk4_work(0)
    h = 1e-3
    for _ in range(1000):
        rk4_step(plant, X, V, np.zeros(0), np.zeros(6), h, wk)
    t = 1.0
    G = X[:3] + rotation_matrix(X[3:]) @ c
    np.testing.assert_allclose(G, c + vG * t + 0.5 * g * t * t, atol=1e-9)
    np.testing.assert_allclose(X[3:], [0.0, 0.0, wz * t], atol=1e-12)
    np.testing.assert_allclose(V[3:], [0.0, 0.0, wz], atol=1e-12)


def test_required_wrench_is_the_inverse_of_the_plant() -> None:
    """com_wrench_into (controller, path check) inverts acceleration_com_into (plant)."""
    from cdpr_cli.model.dynamics import acceleration_com_into

    rng = np.random.default_rng(4)
    T = np.array([[2.0, 0.1, 0.0], [0.1, 1.5, -0.2], [0.0, -0.2, 1.0]])
    g = np.array([0.0, 0.0, -9.81])
    c = np.array([0.1, 0.2, -0.3])
    for _ in range(10):
        pose = np.concatenate([rng.normal(size=3), rng.uniform(-0.5, 0.5, 3)])
        vel, acc = rng.normal(size=6), rng.normal(size=6)
        U = com_required_wrenches(5.0, T, g, c, pose[None], vel[None], acc[None])[0]
        out = np.empty(6)
        acceleration_com_into(5.0, T, np.linalg.inv(T), g, c, rotation_matrix(pose[3:]),
                              np.eye(6), U, np.zeros(6), vel, np.empty(6), out)
        np.testing.assert_allclose(out, acc, atol=1e-12)
    # At rest the wrench is minus gravity's, with its moment about the origin.
    pose = np.array([0.0, 0.0, 1.0, 0.2, -0.1, 0.3])
    U = com_required_wrenches(5.0, T, g, c, pose[None], np.zeros((1, 6)), np.zeros((1, 6)))
    np.testing.assert_allclose(U[0], -gravity_wrenches(5.0, g, c, pose[None])[0], atol=1e-12)


def test_workspace_verdicts_equal_the_model_about_the_com() -> None:
    """Feasibility is physics: the offset robot at O is feasible iff the same robot with its
    points taken about the COM is at G = O + R c (margins differ by the moment reference)."""
    from cdpr_cli.workspace.margin import capacity_margin
    from cdpr_cli.workspace.robot import WorkspaceRobot

    sc = load_scenario(CASE1).model
    rob = robot_arrays(sc)
    c = np.array(COM) * 2
    off = WorkspaceRobot(rob["base_points"], rob["platform_points"], 0.0, 200.0, mass=10.0,
                         com=c)
    about_com = WorkspaceRobot(rob["base_points"], rob["platform_points"] - c, 0.0, 200.0,
                               mass=10.0)
    rng = np.random.default_rng(8)
    P = np.column_stack([rng.uniform(0, 4, 3000), rng.uniform(0, 4, 3000),
                         rng.uniform(0, 8, 3000), rng.uniform(-0.1, 0.1, (3000, 3))])
    G = P.copy()
    G[:, :3] += np.einsum("kij,j->ki", np.array([rotation_matrix(p[3:]) for p in P]), c)
    m_off = capacity_margin(P, off).margin
    m_com = capacity_margin(G, about_com).margin
    band = 1e-6
    clear = (np.abs(m_off) > band) & (np.abs(m_com) > band)
    assert np.array_equal(m_off[clear] >= 0, m_com[clear] >= 0)
    assert 0.05 < np.mean(m_off >= 0) < 0.95  # both verdicts occur
    # Ignoring the offset (the old assumption) changes verdicts.
    m_wrong = capacity_margin(P, WorkspaceRobot(rob["base_points"], rob["platform_points"],
                                                0.0, 200.0, mass=10.0)).margin
    assert np.sum((m_wrong >= 0) != (m_off >= 0)) > 10


@pytest.mark.parametrize("bad", ["[0, 0]", "abc"])
def test_com_is_validated(bad: str) -> None:
    from cdpr_cli.errors import ScenarioError

    with pytest.raises(ScenarioError) as exc:
        load_scenario(CASE1, [f"robot.platform.com={bad}"])
    assert exc.value.issues[0].path.startswith("robot.platform.com")
