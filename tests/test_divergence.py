"""Runs that fail physically end ``diverged`` with exit 1 and say what and when (issue 8).

Each scenario is the paper's robot (case 1) changed in one way a user might get wrong;
``cdpr run`` must stop it, keep its samples and name the reason on stderr.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from cdpr_cli.io.reader import read_results

ROOT = Path(__file__).resolve().parents[1]
CASE1 = (ROOT / "scenarios" / "case1.yaml").read_text()
LAST_CABLE = "    - {base: [0.0, 0.0, 4.0], platform: [ 0.1,  0.1,  0.1]}\n"


def _cdpr(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


VARIANTS = {
    # 7 cables cannot hold a 6-DOF platform: it tumbles
    "seven_cables": (CASE1.replace(LAST_CABLE, ""), "orientation error"),
    # 1.2 rad of pitch is outside the wrench-feasible workspace
    "unreachable": (CASE1.replace("to: [1.0, 1.0, 2.0], duration: 4.0}",
                                  "to: [1.0, 1.0, 2.0, 0.0, 1.2, 0.0], duration: 4.0}"),
                    "error"),
    # the circle is pushed out of the 2 m frame
    "leaves_frame": (CASE1.replace("to: [1.5, 1.0, 2.0], duration: 2.0",
                                   "to: [2.5, 1.0, 2.0], duration: 2.0")
                     .replace("center: [1.0, 1.0, 2.0], radius: 0.5",
                              "center: [1.5, 1.0, 2.0], radius: 1.0"),
                     "left the frame box"),
    # 1.5 m in 0.2 s needs ~900 N the cables do not have
    "too_fast": (CASE1.replace("to: [1.0, 1.0, 2.0], duration: 4.0}",
                               "to: [1.0, 1.0, 2.0], duration: 0.2}"), "position error"),
    # an initial yaw of 30 typed in degrees
    "degrees": (CASE1.replace("pose: [1.0, 1.0, 0.5, 0.0, 0.0, 0.0]",
                              "pose: [1.0, 1.0, 0.5, 0.0, 0.0, 30.0]"), "error"),
}


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_failed_runs_exit_1_and_say_why(name: str, tmp_path: Path) -> None:
    text, reason = VARIANTS[name]
    scenario = tmp_path / f"{name}.yaml"
    scenario.write_text(text)
    r = _cdpr("run", str(scenario), "-o", "out.h5", "-q", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines()
             if ln.startswith("diverged: ") and "samples up to there are saved" in ln]
    assert len(lines) == 1 and reason in lines[0] and " at t = " in lines[0], r.stderr
    # the preflight warned before the run, with the file's position
    assert f"warning: {scenario}:" in r.stderr
    run = read_results(tmp_path / "out.h5")
    assert run.status == "diverged" and 0 < run.n_samples < run.n_planned
    assert reason in run.attrs["reason"]
    # no tumbling result survives: the errors stay within the limits (plus one step)
    assert np.max(np.abs(run.error[:, 3:])) < 0.6
    assert np.max(np.linalg.norm(run.error[:, :3], axis=1)) < 0.3


def test_limits_are_configurable(tmp_path: Path) -> None:
    scenario = tmp_path / "s.yaml"
    scenario.write_text(CASE1)
    r = _cdpr("run", str(scenario), "-o", "out.h5", "-q", "--set",
              "simulation.limits.position_error=1e-7", cwd=tmp_path)
    assert r.returncode == 1
    assert "limit simulation.limits.position_error = 1e-07 m" in r.stderr


def test_euler_singularity_stops_the_run(tmp_path: Path) -> None:
    """A reference that pitches to 1.55 rad (88.8 degrees) reaches the singularity margin."""
    from cdpr_cli.scenario.loader import load_scenario_text
    from cdpr_cli.sim.divergence import PHI_Y_LIMIT
    from cdpr_cli.sim.runner import simulate_in_memory

    text = CASE1.replace("to: [1.0, 1.0, 2.0], duration: 4.0}",
                         "to: [1.0, 1.0, 2.0, 0.0, 1.55, 0.0], duration: 4.0}")
    # wide tension bounds and a loose limit so that only the singularity can stop it
    loaded = load_scenario_text(text, overrides=["robot.tension.max=1e6",
                                                 "simulation.limits.orientation_error=10"])
    summary, arrays = simulate_in_memory(loaded.model)
    assert summary.status == "diverged"
    assert "singularity" in summary.reason
    assert abs(arrays["pose"][-1, 4]) <= PHI_Y_LIMIT + 1e-3


def test_sane_runs_stay_far_from_the_limits(case2_path: Path) -> None:
    """The defaults leave a factor > 100 to the disturbed paper case."""
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.sim.runner import simulate_in_memory

    loaded = load_scenario(case2_path)
    summary, _ = simulate_in_memory(loaded.model, allocator="nullspace")
    lim = loaded.model.simulation.limits
    assert summary.status == "complete"
    assert np.max(summary.metrics["me"][:3]) * 100 < lim.position_error
    assert np.max(summary.metrics["me"][3:]) * 100 < lim.orientation_error


def test_counts_are_exact_on_a_constructed_run(tmp_path: Path) -> None:
    """Null-space tensions (mid-range 50 N reference) with max = 52 N: the requests hold
    the 98 N weight with some cables near 54 N at every step, so every step is clipped
    and misses the wrench, while the allocator itself never reports infeasible."""
    from cdpr_cli.scenario.loader import load_scenario_text
    from cdpr_cli.sim.runner import simulate_in_memory

    head, tail = CASE1.split("trajectory:")
    hold = head + "trajectory:\n  - {type: hold, duration: 0.2}\ncontroller:" + (
        tail.split("controller:")[1])
    loaded = load_scenario_text(hold, overrides=["robot.tension.max=52",
                                                 "allocator={method: nullspace, reference: 50}",
                                                 "simulation.limits.position_error=10",
                                                 "simulation.limits.orientation_error=10"])
    summary, arrays = simulate_in_memory(loaded.model)
    m = summary.metrics
    n = summary.n_samples
    assert n == 201
    req = arrays["tension_requested"]
    assert np.all(np.any(req > 52.0, axis=1))  # the construction holds
    assert m["clipped_steps"] == n and m["wrench_missed_steps"] == n
    assert m["bound_violations"] == n and m["infeasible_steps"] == 0
    assert m["wrench_miss_first_time"] == 0.0
    assert m["wrench_miss_max"] == pytest.approx(float(arrays["residual"].max()))


def test_run_warns_when_steps_missed_the_wrench(tmp_path: Path) -> None:
    scenario = tmp_path / "s.yaml"
    scenario.write_text(CASE1)
    r = _cdpr("run", str(scenario), "-o", "out.h5", "-q", "--set",
              "allocator={method: nullspace, reference: 50}", "--set", "robot.tension.max=52",
              "--set", "simulation.duration=2", cwd=tmp_path)
    with h5py.File(tmp_path / "out.h5") as f:
        missed = int(f["metrics/wrench_missed_steps"][()])
        clipped = int(f["metrics/clipped_steps"][()])
        assert f["metrics/wrench_missed_steps"].attrs["description"].startswith("steps with")
    assert missed > 0 and clipped > 0
    assert f"warning: {missed} of " in r.stderr and "missed the wrench (first at t = " in r.stderr


def test_overflowing_wanted_wrench_is_a_divergence_not_a_success(tmp_path: Path) -> None:
    """CTC gains of 1e308 overflow U: ||U|| = inf makes the wrench check compare inf with
    inf. The run must end diverged (exit 1), never complete with no missed wrench."""
    huge = "[1e308, 1e308, 1e308, 1e308, 1e308, 1e308]"
    r = _cdpr("run", str(ROOT / "scenarios" / "case1.yaml"), "--set",
              f"controller={{type: ctc, Kp: {huge}, Kd: {huge}}}", "--set",
              "simulation.duration=0.05", "-o", "r.h5", "-q", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    assert "diverged: the wanted wrench U or the residual" in r.stderr
    assert "RuntimeWarning" not in r.stderr and "Traceback" not in r.stderr
    saved = next(tmp_path.glob("r*.h5"))
    with h5py.File(saved) as f:
        assert f.attrs["status"] == "diverged"
        assert int(f["metrics/wrench_missed_steps"][()]) > 0
        assert np.max(np.abs(f["control/wrench"][:])) > 1e300  # ||U|| overflows
