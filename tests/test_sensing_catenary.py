"""Encoders on sagging cables: they count the unstrained length the winches paid out, and
forward kinematics inverts the catenary's length model at the reported tensions.

Oracles: SciPy's integration of the extensible-catenary equations (the tensions of a cable
of given unstrained length between two points, by shooting), finite differences of the
length model, Hooke's law for the weightless limit, and the true pose the loop records.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import root

from cdpr_cli.model import catenary as cat
from cdpr_cli.model.geometry import rotation_matrix
from cdpr_cli.model.kinematics import FK_CONVERGED, forward_kinematics
from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.sim.runner import simulate_in_memory

ROOT = Path(__file__).resolve().parents[1]
COGIRO = ROOT / "scenarios" / "cogiro.yaml"
DYNEEMA = "robot.cable_model={type: catenary, mass_per_length: 0.0276}"
"""6 mm Dyneema: DSM's fibre density 975 kg/m^3 times the solid 6 mm section."""
G = (0.0, 0.0, -9.8)  # CoGiRo's scenario
EA = 3.11e6  # N, the scenario default


def _robot() -> tuple[np.ndarray, np.ndarray]:
    sc = load_scenario(COGIRO).model
    return (np.array([c.base for c in sc.robot.cables]),
            np.array([c.platform for c in sc.robot.cables]))


def _shot_tension(span: float, h: float, L0: float, w: float, ea: float,
                  guess: tuple[float, float]) -> float:
    """Platform-end tension of the cable of unstrained length L0 reaching (span, h): SciPy's
    DOP853 on dx/ds = (1 + T/EA) H/T, dz/ds = (1 + T/EA) V(s)/T, dV/ds = w, with hybr on
    the two end conditions."""
    def end(p: np.ndarray) -> list[float]:
        def rhs(s: float, y: np.ndarray) -> list[float]:
            t = np.hypot(y[2], y[3])
            k = (1.0 + t / ea) / t
            return [k * y[2], k * y[3], 0.0, w]

        sol = solve_ivp(rhs, (0.0, L0), [0.0, 0.0, p[0], p[1]], method="DOP853",
                        rtol=1e-13, atol=1e-13)
        return [sol.y[0, -1] - span, sol.y[1, -1] - h]

    out = root(end, guess, method="hybr", tol=1e-14)
    assert np.max(np.abs(end(out.x))) < 1e-10 * L0, out.message
    return float(np.hypot(*out.x))


def test_fk_recovers_the_pose_from_shot_tensions() -> None:
    """Unstrained lengths of CoGiRo's cables at a pose; their tensions there by shooting
    (SciPy, not our Newton); FK from a start 5 cm and 0.02 rad off returns the pose."""
    base, platform = _robot()
    X = np.array([1.5, -1.0, 2.0, 0.05, -0.03, 0.1])
    D = platform @ rotation_matrix(X[3:]).T + X[:3]
    mu = 0.0276
    chord = np.linalg.norm(base - D, axis=1)
    L0 = chord * (1.0 - 3e-4)  # shorter than the chords: ~930 N, sags of 2-5 mm
    up = np.array([0.0, 0.0, 1.0])
    T = np.empty(8)
    for i in range(8):
        d = base[i] - D[i]
        h = float(d @ up)
        span = float(np.linalg.norm(d - h * up))
        T[i] = _shot_tension(span, h, L0[i], mu * 9.8, EA, (800.0 * span / chord[i], 800.0 * h
                                                             / chord[i]))
    assert T.min() > 100.0  # every cable taut
    guess = X + np.array([0.05, -0.03, 0.04, 0.02, 0.01, -0.02])
    pose, status, res = cat.forward_kinematics_catenary(L0, T, base, platform, mu, EA, guess,
                                                        gravity=G)
    assert status == FK_CONVERGED and res < 1e-9
    # shooting's tensions are good to ~1e-10 relative; the stiff cables (EA / L ~ 3e5 N/m)
    # turn that into ~1e-10 m of pose
    np.testing.assert_allclose(pose, X, rtol=0, atol=1e-8)


def test_length_model_jacobian_is_its_derivative() -> None:
    """dL0/dX of the FK's length model against central differences (h = 1e-6 m, rad)."""
    base, platform = _robot()
    X = np.array([-2.0, 1.0, 3.0, -0.1, 0.05, 0.2])
    T = np.array([300.0, 2500, 900, 150, 700, 1100, 4000, 1000])  # 150 N: a deep sag
    w, ea = np.full(8, 0.0276 * 9.8), np.full(8, EA)

    def model(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        L, J = np.empty(8), np.empty((8, 6))
        ok = cat.rest_lengths_into((base, platform, T, w, ea, np.array([0.0, 0.0, 1.0]),
                                    np.zeros((3, 8)), np.empty(9)), x, L, J, np.empty((3, 3)),
                                   True)
        assert ok
        return L, J

    _, J = model(X)
    num = np.empty((8, 6))
    for a in range(6):
        e = np.zeros(6)
        e[a] = 1e-6
        num[:, a] = (model(X + e)[0] - model(X - e)[0]) / 2e-6
    np.testing.assert_allclose(J, num, rtol=0, atol=1e-8)


def test_weightless_fk_is_todays_fk_on_the_stretched_lengths() -> None:
    """mass_per_length = 0: the unstrained length L0 and tension T are a straight elastic
    cable of chord L0 (1 + T / EA) (Hooke), so the pose is today's FK of those chords."""
    base, platform = _robot()
    X = np.array([0.7, 0.4, 2.6, 0.02, 0.04, -0.05])
    D = platform @ rotation_matrix(X[3:]).T + X[:3]
    chord = np.linalg.norm(base - D, axis=1)
    T = np.linspace(200.0, 3000.0, 8)
    guess = np.array([0.6, 0.5, 2.5, 0.0, 0.0, 0.0])
    pose, status, _ = cat.forward_kinematics_catenary(chord / (1.0 + T / EA), T, base,
                                                      platform, 0.0, EA, guess, gravity=G)
    straight = forward_kinematics(chord, base, platform, guess)
    assert status == FK_CONVERGED and straight.status == FK_CONVERGED
    np.testing.assert_allclose(pose, straight.pose, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pose, X, rtol=0, atol=1e-12)


@pytest.mark.parametrize("mu", ["0.0276", "0.0"])
def test_ideal_encoders_on_catenary_cables_give_the_true_pose(mu: str) -> None:
    """No quantisation, noise or delay: the encoders count the winches' unstrained lengths
    (those the plant set at the previous sample) and FK returns the true pose every period
    to 1e-9 m / rad (the catenary solves stop at 1e-13 of the cable's size; measured
    ~3e-12). mass_per_length = 0 is today's straight-cable encoders: the same."""
    model = load_scenario(COGIRO, [f"robot.cable_model={{type: catenary, mass_per_length: "
                                   f"{mu}}}", "sensing={type: encoders, resolution: 0}",
                                   "simulation.duration=0.5"]).model
    summary, arr = simulate_in_memory(model)
    assert summary.status == "complete"
    assert np.abs(arr["pose"] - arr["pose"][0]).max() > 1e-3  # it moved (the lift)
    np.testing.assert_allclose(arr["measured_pose"], arr["pose"], rtol=0, atol=1e-9)
    assert np.all(arr["fk_status"] == FK_CONVERGED)
    # what they count: the rest lengths the winches set at the sample before
    np.testing.assert_array_equal(arr["sensed_lengths"][1:], arr["rest_length"][:-1])
    assert np.all(arr["sensed_lengths"][0] == 0.0)  # sample 0: homed, nothing paid out yet


def test_delayed_catenary_encoders_give_the_pose_of_their_period() -> None:
    """delay: 2: the lengths and tensions of period k - 2 go through FK together, so the
    estimate is the true pose of that period (the first periods: homed, the home pose)."""
    model = load_scenario(COGIRO, [DYNEEMA, "sensing={type: encoders, resolution: 0, "
                                   "delay: 2}", "simulation.duration=0.3"]).model
    summary, arr = simulate_in_memory(model)
    assert summary.status == "complete"
    np.testing.assert_allclose(arr["measured_pose"][3:], arr["pose"][1:-2], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(arr["measured_pose"][:3],
                                  np.broadcast_to(model.initial.pose, (3, 6)))


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], capture_output=True,
                          text=True, cwd=cwd, check=False)


def test_catenary_encoders_through_the_cli(tmp_path: Path) -> None:
    """validate and run with encoders on catenary cables; the EKF and the Jacobian velocity
    (straight-cable length models) are refused at their fields, exit 2."""
    enc = "sensing={type: encoders, resolution: 1.0e-6}"
    out = _cli("validate", str(COGIRO), "--set", DYNEEMA, "--set", enc, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    h5 = tmp_path / "enc.h5"
    out = _cli("run", str(COGIRO), "-q", "--set", DYNEEMA, "--set", enc, "--set",
               "simulation.duration=0.5", "-o", str(h5), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    with h5py.File(h5) as f:
        err = np.abs(f["measured/pose"][:] - f["state/pose"][:]).max()
        rest = f["cables/rest_length"][:]
        counted = f["sensing/lengths"][:]
    # 1 um counts: the pose is off by a few um (the FK's gain on 8 cables is about 1)
    assert 0.0 < err < 1e-5
    np.testing.assert_allclose(counted[1:], rest[:-1], rtol=0, atol=0.5e-6 + 1e-12)
    for sensing, field in (("sensing={type: ekf}", "sensing.type"),
                           ("sensing={type: encoders, velocity: jacobian}", "sensing.velocity")):
        out = _cli("validate", str(COGIRO), "--no-preflight", "--set", DYNEEMA, "--set",
                   sensing, cwd=tmp_path)
        assert out.returncode == 2 and field in out.stderr, out.stderr
        assert "Traceback" not in out.stderr
