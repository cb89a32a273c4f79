"""The controller's belief: model error parameters, seeded anchors, centre-of-mass offset
(checked against MuJoCo's inverse of the forward dynamics)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cdpr_cli.plant.base import Plant
from cdpr_cli.plant.belief import ANCHOR_STREAM, anchor_errors
from cdpr_cli.plant.mujoco_oracle import MujocoRobot, euler_rate_matrix
from cdpr_cli.plant.registry import PAPER, RIGID_BODY
from cdpr_cli.plant.step import model_wrench_into
from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.sim.runner import build_setup_of, simulate_in_memory

mujoco = pytest.importorskip("mujoco")


def test_model_error_changes_only_the_belief(case1_path: Path) -> None:
    over = ["controller.model_error={mass_scale: 1.3, inertia_scale: 0.8, "
            "com_offset: [0.01, 0, -0.02], anchor_std: 0.005}", "seed=7"]
    setup = build_setup_of(load_scenario(case1_path, over).model)
    true, belief = setup.plant, setup.controller_plant
    assert true.mass == 10.0 and belief.mass == pytest.approx(13.0)
    np.testing.assert_allclose(belief.inertia, 0.8 * true.inertia)
    np.testing.assert_allclose(belief.inertia_inv @ belief.inertia, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(setup.controller_com, [0.01, 0.0, -0.02])
    d = belief.base - true.base
    np.testing.assert_allclose(d, anchor_errors(7, 8, 0.005), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(belief.platform, true.platform)
    # the anchor stream is SeedSequence(seed, spawn_key=(ANCHOR_STREAM,)), reproducible
    rng = np.random.default_rng(np.random.SeedSequence(7, spawn_key=(ANCHOR_STREAM,)))
    np.testing.assert_allclose(d, 0.005 * rng.standard_normal((8, 3)), rtol=0, atol=1e-15)
    assert not np.array_equal(anchor_errors(8, 8, 0.005), d)
    # and no model error at all gives the plant itself
    setup0 = build_setup_of(load_scenario(case1_path).model)
    assert setup0.controller_plant.mass == setup0.plant.mass
    np.testing.assert_array_equal(setup0.controller_plant.base, setup0.plant.base)
    np.testing.assert_array_equal(setup0.controller_com, np.zeros(3))


def test_bad_model_error_is_located(case1_path: Path) -> None:
    from cdpr_cli.errors import ScenarioError

    with pytest.raises(ScenarioError) as info:
        load_scenario(case1_path, ["controller.model_error={mass_scale: -1}"])
    assert info.value.issues[0].path == "controller.model_error.mass_scale"


@pytest.mark.parametrize("com", [(0.0, 0.0, 0.0), (0.03, -0.02, 0.05)])
def test_rigid_wrench_with_com_offset_against_mujoco(com: tuple[float, float, float]) -> None:
    """The controller's rigid-body wrench for a commanded pose acceleration ``a``, with the
    centre of mass at ``com``, applied to MuJoCo's body with that centre of mass, gives
    MuJoCo's forward-dynamics acceleration ``a`` (origin acceleration and
    ``alpha = E a_rot + E_dot phid``) to rounding."""
    rng = np.random.default_rng(3)
    T = np.array([[0.05, 0.004, 0.001], [0.004, 0.08, -0.002], [0.001, -0.002, 0.11]])
    g = np.array([0.0, 0.0, -9.8])
    empty = np.zeros((0, 3))
    belief = Plant(7.0, T, np.linalg.inv(T), g, empty, empty, np.zeros((0, 7)), np.zeros(3),
                   RIGID_BODY)
    robot = MujocoRobot(empty, empty, 7.0, T, g, 1e-3, np.array(com))
    for _ in range(50):
        pose = np.r_[rng.uniform(-1, 1, 3), rng.uniform(-1.2, 1.2, 3)]
        vel = rng.normal(0, 1.5, 6)
        a = rng.normal(0, 3, 6)
        U = np.zeros(6)
        model_wrench_into(belief, np.array(com), pose, vel, a, U, np.empty((3, 3)))
        robot.set_state(pose, vel)
        from cdpr_cli.model.geometry import rotation_matrix

        R = rotation_matrix(pose[3:])
        r = R @ np.array(com)
        d = robot.data
        d.xfrc_applied[1, :3] = U[:3]
        d.xfrc_applied[1, 3:] = U[3:] - np.cross(r, U[:3])  # xfrc acts at the centre of mass
        mujoco.mj_forward(robot.model, d)
        np.testing.assert_allclose(d.qacc[:3], a[:3], atol=1e-10)
        # alpha (world) = E a_rot + E_dot phid; E_dot by a central difference
        hstep = 1e-6
        Edot = (euler_rate_matrix(pose[3:] + hstep * vel[3:])
                - euler_rate_matrix(pose[3:] - hstep * vel[3:])) / (2 * hstep)
        alpha = euler_rate_matrix(pose[3:]) @ a[3:] + Edot @ vel[3:]
        np.testing.assert_allclose(R @ d.qacc[3:], alpha, atol=1e-7)


def test_paper_belief_without_offset_is_unchanged(case1_path: Path) -> None:
    """With the paper's model and no offset the wrench is smc_into's, bit for bit."""
    belief = Plant(10.0, np.eye(3), np.eye(3), np.zeros(3), np.zeros((0, 3)),
                   np.zeros((0, 3)), np.zeros((0, 7)), np.zeros(3), PAPER)
    U = np.arange(6.0)
    model_wrench_into(belief, np.zeros(3), np.ones(6), np.ones(6), np.ones(6), U,
                      np.empty((3, 3)))
    np.testing.assert_array_equal(U, np.arange(6.0))


def test_mass_error_gives_the_predicted_steady_state_offset(case1_path: Path) -> None:
    """A believed mass k times the true one: at rest SMC's saturation is in its linear
    band and the z force balance ``m_b (g - alpha s / Delta) = m_t g`` gives
    ``s = Delta g (1 - 1/k) / alpha_z`` and ``e_z = s / C_z`` (3.53e-3 m for k = 1.3,
    -6.56e-3 m for k = 0.7 on case 1). After case 1's final 2 s hold the recorded error
    must match within 1 %; k = 1 must equal the run without model error bit for bit."""
    _, exact = simulate_in_memory(load_scenario(case1_path).model)
    _, same = simulate_in_memory(load_scenario(
        case1_path, ["controller.model_error={mass_scale: 1.0}"]).model)
    np.testing.assert_array_equal(exact["pose"], same["pose"])
    for k in (0.7, 1.3):
        _, a = simulate_in_memory(load_scenario(
            case1_path, [f"controller.model_error={{mass_scale: {k}}}"]).model)
        e = a["pose"][-1] - a["reference_pose"][-1]
        predicted = 0.05 * 9.8 * (1 - 1 / k) / 8 / 4
        assert e[2] == pytest.approx(predicted, rel=1e-2)
        assert np.abs(e[:2]).max() < 1e-2 * abs(predicted)
