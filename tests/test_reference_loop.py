"""The compiled closed loop against the plain NumPy/SciPy baseline (issue 5).

:mod:`cdpr_cli.sim.reference_loop` is written independently of the numba kernels
and allocates with the outside oracles (SciPy's BVLS + a DAQP projection,
``np.linalg.pinv``), so agreement here checks geometry, dynamics, RK4, SMC,
trajectory, disturbances, noise streams and sample semantics all at once.

Run lengths: the baseline costs ~0.6 ms per step. Case 1 with ``bvls`` runs the
whole 20 s (~13 s of test time) because that is the claim of issue 5 and because
the end of the run (t ~ 18.8 s, where some cables go slack at ~1e-6 N) is where a
solver tolerance shows up first (see ``reference_loop.DAQP_PRIMAL_TOL``). The other
two checks are shortened to keep the suite fast: ``nullspace`` to 6 s (it shares
every part but the allocator with the full run), case 2 to 4 s: the noise, the
random term and the sine act from t = 0, and 4,001 samples over 5 runner chunks
are plenty to show that the seeded streams match.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cdpr_cli.model.geometry import wrench_matrix as kernel_wrench_matrix
from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.sim.reference_loop import rotation, simulate_reference, wrench_matrix
from cdpr_cli.sim.runner import simulate_in_memory

POSE_ATOL = 1e-9  # m and rad, issue 5
TENSION_ATOL = 1e-6  # N: the oracles stop at ~1e-10 relative; 1e-6 N leaves margin


def _compare(kernel: dict[str, Any], ref: dict[str, Any]) -> None:
    """Same samples, same states, same allocation outcome."""
    assert len(kernel["time"]) == len(ref["time"])
    np.testing.assert_array_equal(kernel["time"], ref["time"])
    for key in ("pose", "measured_pose"):
        np.testing.assert_allclose(kernel[key], ref[key], rtol=0, atol=POSE_ATOL, err_msg=key)
    np.testing.assert_allclose(kernel["velocity"], ref["velocity"], rtol=0, atol=1e-7)
    for key in ("reference_pose", "reference_velocity", "reference_acceleration"):
        np.testing.assert_allclose(kernel[key], ref[key], rtol=0, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(kernel["wrench"], ref["wrench"], rtol=0, atol=1e-6)
    np.testing.assert_allclose(kernel["disturbance"], ref["disturbance"], rtol=0, atol=1e-12)
    for key in ("tension_requested", "tension_applied"):
        np.testing.assert_allclose(kernel[key], ref[key], rtol=0, atol=TENSION_ATOL,
                                   err_msg=key)
    np.testing.assert_array_equal(kernel["feasible"], ref["feasible"])


def test_rotation_is_zyx_euler() -> None:
    """R = Rz(phi_z) Ry(phi_y) Rx(phi_x) is SciPy's intrinsic ZYX with angles reversed."""
    rng = np.random.default_rng(1)
    for phi in rng.uniform(-np.pi, np.pi, (50, 3)):
        expected = Rotation.from_euler("ZYX", phi[::-1]).as_matrix()
        np.testing.assert_allclose(rotation(phi), expected, atol=1e-14)


def test_wrench_matrix_matches_kernel(robot: dict[str, np.ndarray]) -> None:
    rng = np.random.default_rng(2)
    base, platform = robot["base_points"], robot["platform_points"]
    for _ in range(50):
        pose = np.concatenate([rng.uniform(0.4, 1.6, 2), rng.uniform(0.5, 3.5, 1),
                               rng.uniform(-0.3, 0.3, 3)])
        np.testing.assert_allclose(wrench_matrix(pose, base, platform),
                                   kernel_wrench_matrix(pose, base, platform), atol=1e-14)


def test_case1_bvls_whole_run_matches_baseline(case1_path: Path) -> None:
    """Issue 5, target 1: the same results to 1e-9 m over the whole 20 s run."""
    scenario = load_scenario(case1_path).model
    summary, kernel = simulate_in_memory(scenario)
    ref = simulate_reference(scenario)
    assert summary.status == "complete" and not ref["diverged"]
    assert len(ref["time"]) == 20001
    _compare(kernel, ref)
    assert np.all(ref["feasible"])


def test_case1_nullspace_matches_baseline(case1_path: Path) -> None:
    scenario = load_scenario(case1_path, ["simulation.duration=6"]).model
    _, kernel = simulate_in_memory(scenario, allocator="nullspace")
    ref = simulate_reference(scenario, allocator="nullspace")
    _compare(kernel, ref)
    np.testing.assert_array_equal(kernel["status"], ref["status"])


def test_case2_seeded_streams_match_baseline(case2_path: Path) -> None:
    """Noise and the random disturbance: the baseline draws the whole run at once,
    the runner chunk by chunk (an odd chunk size here); the numbers must be the same."""
    scenario = load_scenario(case2_path, ["simulation.duration=4"]).model
    _, kernel = simulate_in_memory(scenario, chunk_size=997)
    ref = simulate_reference(scenario)
    _compare(kernel, ref)
    np.testing.assert_array_equal(kernel["disturbance"], ref["disturbance"])
    # same draws; the two poses differ by ~1e-16 m, so the sums round apart by an ulp
    np.testing.assert_allclose(kernel["measured_pose"] - kernel["pose"],
                               ref["measured_pose"] - ref["pose"], rtol=0, atol=1e-14)
    np.testing.assert_allclose(kernel["measured_velocity"] - kernel["velocity"],
                               ref["measured_velocity"] - ref["velocity"], rtol=0, atol=1e-13)
    assert np.abs(ref["measured_pose"] - ref["pose"]).max() > 1e-6  # noise is on


@pytest.mark.parametrize("allocator", ["bvls", "pinv"])
def test_divergence_stops_at_the_same_sample(case1_path: Path, allocator: str) -> None:
    """5 N cables cannot hold the 98 N platform: both stop when it leaves the frame."""
    scenario = load_scenario(case1_path, ["robot.tension.max=5.0"]).model
    summary, kernel = simulate_in_memory(scenario, allocator=allocator)
    ref = simulate_reference(scenario, allocator=allocator)
    assert summary.status == "diverged" and ref["diverged"]
    assert summary.n_samples == len(ref["time"])
    _compare(kernel, ref)
