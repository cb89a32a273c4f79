"""Encoder sensing through forward kinematics, sensor delay and the velocity estimates, in the
closed loop; checked against the true state the loop records, SciPy's IIR filter and the
geometry's cable lengths."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.signal import lfilter

from cdpr_cli.errors import ScenarioError
from cdpr_cli.model.geometry import cable_lengths
from cdpr_cli.model.kinematics import FK_CONVERGED, FK_INCONSISTENT
from cdpr_cli.model.robot import robot_arrays
from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.sim.runner import run_scenario, simulate_in_memory

SHORT = "simulation.duration=2.0"  # case 1's ascent: the platform moves on every axis but phi


def _run(path: Path, *overrides: str) -> tuple[object, dict[str, np.ndarray]]:
    summary, arr = simulate_in_memory(load_scenario(path, [SHORT, *overrides]).model)
    assert summary.status == "complete"
    return summary, arr


def _true_lengths(path: Path, poses: np.ndarray) -> np.ndarray:
    r = robot_arrays(load_scenario(path).model)
    return np.array([cable_lengths(p, r["base_points"], r["platform_points"]) for p in poses])


def test_ideal_encoders_give_the_true_pose_and_the_backward_difference(case1_path: Path) -> None:
    """No quantisation, noise, offset or delay: FK returns the true pose every period, and the
    unfiltered velocity is the backward difference of the true poses."""
    _, arr = _run(case1_path, "sensing={type: encoders, resolution: 0, velocity_cutoff: null}")
    np.testing.assert_allclose(arr["measured_pose"], arr["pose"], rtol=0, atol=1e-10)
    diff = np.diff(arr["pose"], axis=0) / 1e-3
    np.testing.assert_allclose(arr["measured_velocity"][1:], diff, rtol=0, atol=1e-7)
    assert np.all(arr["measured_velocity"][0] == 0.0)
    assert np.all(arr["fk_status"] == FK_CONVERGED)
    np.testing.assert_allclose(arr["sensed_lengths"], _true_lengths(case1_path, arr["pose"]),
                               rtol=0, atol=1e-14)


def test_velocity_filter_is_a_first_order_low_pass(case1_path: Path) -> None:
    """With a 20 Hz cut-off the velocity is SciPy's lfilter of the backward difference with
    y_k = y_(k-1) + a (x_k - y_(k-1)), a = 1 - exp(-2 pi f_c dt)."""
    _, arr = _run(case1_path, "sensing={type: encoders, resolution: 0, velocity_cutoff: 20}")
    a = 1.0 - np.exp(-2 * np.pi * 20 * 1e-3)
    x = np.vstack([np.zeros(6), np.diff(arr["measured_pose"], axis=0) / 1e-3])
    y = lfilter([a], [1.0, -(1.0 - a)], x[1:], axis=0)
    np.testing.assert_allclose(arr["measured_velocity"][1:], y, rtol=0, atol=1e-9)


def test_jacobian_velocity_tracks_the_true_velocity(case1_path: Path) -> None:
    """The Jacobian route on exact lengths: Xd from J Xd = (L_k - L_(k-1))/dt is within
    1 % of the largest true speed (the backward difference lags by dt/2)."""
    _, arr = _run(case1_path, "sensing={type: encoders, resolution: 0, velocity: jacobian, "
                              "velocity_cutoff: null}")
    err = np.abs(arr["measured_velocity"][1:] - arr["velocity"][1:]).max(axis=0)
    assert np.all(err[:3] <= 0.01 * np.abs(arr["velocity"][:, :3]).max())
    assert np.all(err[3:] <= 1e-5)


def test_quantised_lengths_and_fk_status(case1_path: Path) -> None:
    """1e-5 m per count: every raw length is a whole number of counts within half a count of
    the true length; FK never fails (converged or the expected least-squares residual)."""
    res = 1e-5
    _, arr = _run(case1_path, f"sensing={{type: encoders, resolution: {res}}}")
    L = arr["sensed_lengths"]
    counts = L / res
    assert np.abs(counts - np.round(counts)).max() < 1e-6
    truth = _true_lengths(case1_path, arr["pose"])
    assert np.abs(L - truth).max() <= res / 2 + 1e-12
    assert np.all(np.isin(arr["fk_status"], [FK_CONVERGED, FK_INCONSISTENT]))
    # the estimate is within a few counts of the truth (8 cables, 6 DOF: least squares)
    assert np.abs(arr["measured_pose"][:, :3] - arr["pose"][:, :3]).max() < 10 * res


def test_delay_shifts_the_measurement(case1_path: Path) -> None:
    """With d periods of delay the controller sees period k - d (period 0 while k < d), for
    state sensing and, with ideal encoders, through FK."""
    for d in (1, 2):
        _, arr = _run(case1_path, f"sensing={{type: state, delay: {d}}}")
        np.testing.assert_array_equal(arr["measured_pose"][d:], arr["pose"][:-d])
        np.testing.assert_array_equal(arr["measured_velocity"][d:], arr["velocity"][:-d])
        assert np.all(arr["measured_pose"][:d] == arr["pose"][0])
        _, enc = _run(case1_path, f"sensing={{type: encoders, resolution: 0, delay: {d}}}")
        np.testing.assert_allclose(enc["measured_pose"][d:], enc["pose"][:-d], atol=1e-10)
        np.testing.assert_allclose(enc["sensed_lengths"],
                                   _true_lengths(case1_path, enc["pose"]), atol=1e-14)


def test_delay_keeps_the_noise_block(case2_path: Path) -> None:
    """State sensing with delay uses the noise block's measurement of period k - d."""
    short = [SHORT]
    _, arr = simulate_in_memory(load_scenario(case2_path, [*short, "sensing={type: state, "
                                                                    "delay: 1}"]).model)
    noise = arr["measured_pose"][1:] - arr["pose"][:-1]
    assert 0.5e-5 < noise.std() < 1.5e-5  # case 2's pose_std is 1e-5


def test_relative_offsets_noise_and_seeds(case1_path: Path) -> None:
    """Relative encoders: a constant offset per cable of the stated spread; length noise of
    the stated std; the same seed gives the same run, another seed another one."""
    spec = "sensing={type: encoders, resolution: 0, offset: relative, offset_std: 1.0e-3}"
    _, a = _run(case1_path, spec)
    off = a["sensed_lengths"] - _true_lengths(case1_path, a["pose"])
    np.testing.assert_allclose(off, np.tile(off[0], (off.shape[0], 1)), atol=1e-13)
    assert 1e-5 < np.abs(off[0]).max() < 5e-3
    _, b = _run(case1_path, spec)
    np.testing.assert_array_equal(a["pose"], b["pose"])
    _, c = _run(case1_path, spec, "seed=7")
    assert not np.allclose(c["sensed_lengths"][0] - a["sensed_lengths"][0], 0.0, atol=1e-6)
    _, n = _run(case1_path, "sensing={type: encoders, resolution: 0, noise_std: 2.0e-5}")
    noise = n["sensed_lengths"] - _true_lengths(case1_path, n["pose"])
    assert abs(noise.std() / 2e-5 - 1.0) < 0.05 and abs(noise.mean()) < 1e-6


@pytest.mark.slow
def test_results_file_has_the_sensing_datasets(case1_path: Path, tmp_path: Path) -> None:
    loaded = load_scenario(case1_path, ["simulation.duration=0.2",
                                        "sensing={type: encoders, delay: 1}",
                                        "controller={type: ctc, natural_frequency: 24.5}"])
    path = run_scenario(loaded, tmp_path / "enc.h5").path
    with h5py.File(path) as f:
        assert f["sensing/lengths"].shape == (201, 8) and f["sensing/lengths"].attrs["units"] == "m"
        assert f["sensing/fk_status"].shape == (201,)
        assert f.attrs["controller"] == "ctc" and f.attrs["sensing"] == "encoders"
    plain = run_scenario(load_scenario(case1_path, ["simulation.duration=0.2"]),
                         tmp_path / "state.h5").path
    with h5py.File(plain) as f:
        assert "sensing" not in f and f.attrs["sensing"] == "state"


@pytest.mark.parametrize("override,where", [
    ("sensing={type: encoders, offset_std: 1.0e-3}", "sensing"),
    ("sensing={type: state, noise_std: 1.0e-6}", "sensing"),
    ("sensing={type: encoders, delay: -1}", "sensing.delay"),
    ("sensing={type: gps}", "sensing.type"),
    ("sensing={type: encoders, resolution: -1.0e-6}", "sensing.resolution"),
])
def test_bad_sensing_blocks_are_located(case1_path: Path, override: str, where: str) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(case1_path, [override])
    assert any(i.path == where for i in info.value.issues), info.value.issues


def test_fk_uses_the_controllers_geometry(case1_path: Path) -> None:
    """With believed anchors 1 mm off (controller.model_error.anchor_std), the encoders
    measure the true robot but FK solves with the believed base points: the estimate is
    off by about the anchor error, and equals an offline FK of the recorded lengths with
    the believed geometry."""
    from cdpr_cli.model.kinematics import forward_kinematics
    from cdpr_cli.sim.runner import build_setup_of

    over = [SHORT, "sensing={type: encoders, resolution: 0, velocity_cutoff: null}",
            "controller.model_error={anchor_std: 1.0e-3}"]
    model = load_scenario(case1_path, over).model
    _, arr = simulate_in_memory(model)
    belief = build_setup_of(model).controller_plant
    off = np.abs(arr["measured_pose"][:, :3] - arr["pose"][:, :3]).max()
    assert 1e-5 < off < 1e-2
    for k in (0, 700, 1500, 2000):
        guess = arr["measured_pose"][k - 1] if k else arr["measured_pose"][0]
        res = forward_kinematics(arr["sensed_lengths"][k], belief.base, belief.platform, guess)
        np.testing.assert_allclose(res.pose, arr["measured_pose"][k], atol=1e-9)


def test_encoders_with_swivel_pulleys(case1_path: Path) -> None:
    """Case 1 with 5 cm swivel pulleys on every cable (axes vertical, pointing from the base
    towards the frame's middle height): ideal encoders measure the pulley lengths (straight
    part + arc, the geometry's) and FK with the pulley model returns the true pose."""
    from cdpr_cli.model.geometry import cable_lengths_pulley
    from cdpr_cli.model.robot import pulley_array

    over = [SHORT, "sensing={type: encoders, resolution: 0, velocity_cutoff: null}"]
    for i in range(8):
        up = "1.0" if i < 4 else "-1.0"  # floor pulleys feed upwards, ceiling ones downwards
        over.append(f"robot.cables.{i}.pulley={{radius: 0.05, axis: [0.0, 0.0, {up}]}}")
    model = load_scenario(case1_path, over).model
    _, arr = simulate_in_memory(model)
    r = robot_arrays(model)
    table = pulley_array(model)
    truth = np.array([cable_lengths_pulley(p, r["base_points"], r["platform_points"], table)
                      for p in arr["pose"]])
    np.testing.assert_allclose(arr["sensed_lengths"], truth, atol=1e-13)
    assert np.abs(truth - _true_lengths(case1_path, arr["pose"])).max() > 1e-3
    np.testing.assert_allclose(arr["measured_pose"], arr["pose"], atol=1e-10)
    assert np.all(arr["fk_status"] == FK_CONVERGED)
