"""The sag-aware wrench-feasible criterion against independent oracles.

- The fixed point's cables are real catenaries: each platform-end force (tension times
  direction), integrated along the cable in 3-D from first principles (``dF/ds = w e_z``,
  ``dr/ds = (1 + |F|/EA) F/|F|``, SciPy's DOP853) over its unstrained length, lands on
  its anchor; and the forces balance gravity (statics).
- The verdict equals a HiGHS LP (``scipy.optimize.linprog``) on the fixed point's wrench
  matrix, with the anchor tensions checked against the bound.
- With ``mass_per_length: 0`` the map is today's straight-cable map.
- ``cdpr workspace`` on a catenary scenario reports the sag-aware criterion.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from typer.testing import CliRunner

from cdpr_cli.cli.app import app
from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.workspace.oracle import lp_feasible
from cdpr_cli.workspace.robot import WorkspaceRobot
from cdpr_cli.workspace.sag import sag_capacity_margin

ROOT = Path(__file__).resolve().parents[1]
COGIRO = ROOT / "scenarios" / "cogiro.yaml"
STEEL = "robot.cable_model={type: catenary, mass_per_length: 0.222, EA: 5.65e6}"
"""6 mm steel, bounded above by a solid rod: 7850 kg/m^3 and 200 GPa times pi 0.003^2."""


def _robot(cable_model: str) -> WorkspaceRobot:
    return WorkspaceRobot.from_scenario(load_scenario(COGIRO, [cable_model]).model)


def _poses(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    P = np.zeros((n, 6))
    P[:, 0] = rng.uniform(-6.5, 6.5, n)
    P[:, 1] = rng.uniform(-4.5, 4.5, n)
    P[:, 2] = rng.uniform(0.3, 4.5, n)
    P[:, 3:] = rng.uniform(-0.1, 0.1, (n, 3))
    return P


def test_fixed_point_cables_reach_their_anchors_and_balance_gravity() -> None:
    from cdpr_cli.model.catenary import platform_points
    from cdpr_cli.plant.catenary import static_state

    r = _robot(STEEL)
    poses = np.array([[0.0, 0.0, 2.0, 0.0, 0.0, 0.0], [2.5, -1.5, 1.2, 0.05, -0.03, 0.1],
                      [-3.0, 2.0, 3.0, 0.0, 0.04, -0.05]])
    U = r.static_wrench()
    fp = static_state(poses, r.base, r.platform, U, 0.222, 5.65e6, r.tension_min,
                      r.tension_max, gravity=r.gravity)
    assert sag_capacity_margin(poses, r, U, np.zeros(6)).feasible.all()  # inside the map
    w = 0.222 * 9.8
    for k in np.flatnonzero(fp.converged):
        st = fp.statics[k]
        D = platform_points(poses[k], r.platform)
        f = st.tension[:, None] * st.direction
        rarm = D - poses[k, :3]
        np.testing.assert_allclose(np.concatenate([f.sum(0), np.cross(rarm, f).sum(0)]), U,
                                   atol=1e-6 * np.abs(U).max())
        for i in range(r.n_cables):
            def rhs(s, y):
                F = y[3:]
                t = np.linalg.norm(F)
                return np.concatenate([(1.0 + t / 5.65e6) * F / t, [0.0, 0.0, w]])

            sol = solve_ivp(rhs, (0.0, st.rest_length[i]), np.concatenate([D[i], f[i]]),
                            method="DOP853", rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(sol.y[:3, -1], r.base[i],
                                       atol=1e-8 * st.rest_length[i])
    assert fp.converged.all()


def test_verdict_equals_an_lp_on_the_fixed_point() -> None:
    from cdpr_cli.plant.catenary import static_state

    r = _robot(STEEL)
    poses = _poses(60, 2)
    U = r.static_wrench()
    res = sag_capacity_margin(poses, r, U, np.zeros(6))
    fp = static_state(poses, r.base, r.platform, U, 0.222, 5.65e6, r.tension_min,
                      r.tension_max, gravity=r.gravity)
    band = r.tolerance()
    checked = 0
    for k in range(poses.shape[0]):
        if abs(res.margin[k]) <= 1e3 * band or not fp.converged[k]:
            continue
        anchors_ok = bool(np.all(fp.statics[k].anchor_tension <= r.tension_max))
        lp = lp_feasible(fp.W[k], U, r.tension_min, r.tension_max) and anchors_ok
        assert lp == (res.margin[k] >= 0.0), k
        checked += 1
    assert checked >= 50 and 5 < np.count_nonzero(res.margin >= 0) < 55
    assert np.all(res.sag_max[res.converged] > 0.0)


def test_weightless_cables_give_the_straight_map() -> None:
    from cdpr_cli.workspace.margin import capacity_margin

    r0 = _robot("robot.cable_model={type: catenary, mass_per_length: 0.0}")
    straight = _robot("robot.cable_model={type: ideal}")
    poses = _poses(200, 3)
    a = sag_capacity_margin(poses, r0, r0.static_wrench(), np.zeros(6)).margin
    b = capacity_margin(poses, straight, straight.static_wrench(), np.zeros(6)).margin
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-6)


@pytest.mark.parametrize("mass", ["0.0276", "0.222"])
def test_cli_reports_the_sag_aware_map(tmp_path: Path, mass: str) -> None:
    res = CliRunner().invoke(app, [
        "workspace", str(COGIRO), "--resolution", "1.0", "-o", str(tmp_path / "ws.h5"),
        "--set", f"robot.cable_model={{type: catenary, mass_per_length: {mass}}}"])
    assert res.exit_code == 0, res.stderr
    assert "catenary cables: the force directions are those of the sagging cables" in res.stdout
    import h5py

    with h5py.File(tmp_path / "ws.h5") as f:
        assert f.attrs["cables"] == "catenary"


# --- the other analyses on catenary cables ----------------------------------------------

VEL_BOX = np.array([0.0, 0.0, 0.0, 0.4, 0.4, 0.4])  # rad/s: gyroscopic corners differ
ACC_BOX = np.array([0.3, 0.3, 0.3, 0.0, 0.0, 0.0])  # m/s^2: folded into the wrench box


def test_dynamic_feasible_is_sag_aware_per_corner() -> None:
    """Each velocity corner's wrench gets its own tension-direction fixed point; the verdict
    equals a HiGHS LP on that fixed point's wrench matrix at every corner of the folded
    box (m a), with the anchor tensions under the bound."""
    from itertools import product

    from cdpr_cli.plant.catenary import static_state
    from cdpr_cli.workspace.dynamic import DynamicBoxes
    from cdpr_cli.workspace.path import required_wrenches

    r = _robot(STEEL)
    poses = _poses(25, 5)
    dyn = DynamicBoxes(VEL_BOX, ACC_BOX)
    res = dyn.margin(poses, r)
    v_corners, a_corners, box = dyn.plan(r)
    assert v_corners.shape[0] == 8 and a_corners.shape[0] == 1
    signs = np.array(list(product((-1.0, 1.0), repeat=3)))
    checked = 0
    for k in range(poses.shape[0]):
        if abs(res.margin[k]) <= 1e3 * r.tolerance():
            continue
        ok = True
        for v in v_corners:
            U = required_wrenches(r, v[None], a_corners[:1], pose=poses[k:k + 1])[0]
            fp = static_state(poses[k:k + 1], r.base, r.platform, U, 0.222, 5.65e6,
                              r.tension_min, r.tension_max, gravity=r.gravity)
            ok &= bool(fp.converged[0])
            ok &= bool(np.all(fp.statics[0].anchor_tension <= r.tension_max))
            for s in signs:
                corner = U.copy()
                corner[:3] += s * box[:3]
                ok &= lp_feasible(fp.W[0], corner, r.tension_min, r.tension_max)
        assert ok == (res.margin[k] >= 0.0), k
        checked += 1
    assert checked >= 20 and 0 < np.count_nonzero(res.margin >= 0) < 25


def test_dynamic_feasible_limits() -> None:
    """Zero boxes: the sag-aware wrench-feasible margin; weightless cables: today's
    straight-cable dynamic map."""
    from cdpr_cli.workspace.dynamic import DynamicBoxes

    r = _robot(STEEL)
    poses = _poses(40, 6)
    zero = DynamicBoxes(np.zeros(6), np.zeros(6)).margin(poses, r).margin
    static = sag_capacity_margin(poses, r, r.static_wrench(), np.zeros(6)).margin
    np.testing.assert_array_equal(zero, static)
    r0 = _robot("robot.cable_model={type: catenary, mass_per_length: 0.0}")
    straight = _robot("robot.cable_model={type: ideal}")
    dyn = DynamicBoxes(VEL_BOX, ACC_BOX)
    np.testing.assert_allclose(dyn.margin(poses, r0).margin, dyn.margin(poses, straight).margin,
                               rtol=0, atol=1e-6)


def test_path_check_is_sag_aware() -> None:
    """``check_poses`` (the preflight's and ``workspace --path``'s test) on catenary cables:
    each sample's margin is the sag-aware one of its own wrench, not the chords'."""
    from cdpr_cli.workspace.margin import capacity_margin
    from cdpr_cli.workspace.path import check_poses

    r = _robot(STEEL)
    poses = _poses(30, 7)
    rng = np.random.default_rng(8)
    U = r.static_wrench() + np.column_stack([rng.normal(0, 50, (30, 3)), np.zeros((30, 3))])
    got = check_poses(r, np.arange(30.0), poses, U).margin
    for k in range(0, 30, 6):  # one sample at a time: its own fixed point
        want = sag_capacity_margin(poses[k:k + 1], r, U[k], np.zeros(6)).margin[0]
        assert got[k] == pytest.approx(want, abs=1e-9)
    chords = capacity_margin(poses, _robot("robot.cable_model={type: ideal}"), U,
                             np.zeros(6)).margin
    assert np.abs(got - chords).max() > 1.0  # N: steel's sag shows


def test_closure_of_sagging_cables_is_the_chords() -> None:
    """Why wrench closure uses the chords: the angle between a sagging cable's platform-end
    force and its chord falls as L0 / T (to 1 % per decade of T; L0 the unstrained length,
    which the stretch T / EA shortens) and stays below w L0 / (2 T)."""
    from cdpr_cli.model.catenary import platform_points, statics_given_tension

    r = _robot(STEEL)
    X = np.array([2.0, -1.0, 1.5, 0.0, 0.0, 0.0])
    D = platform_points(X, r.platform)
    L = np.linalg.norm(r.base - D, axis=1)
    w = 0.222 * 9.8
    lean = []
    for T in (1e4, 1e5, 1e6):
        st = statics_given_tension(r.base, D, T, 0.222, 5.65e6, r.gravity)
        chord = (r.base - D) / L[:, None]
        angle = np.arccos(np.clip(np.sum(st.direction * chord, axis=1), -1.0, 1.0))
        assert np.all(angle <= 1.01 * w * st.rest_length / (2 * T))
        lean.append(angle * T / st.rest_length)
    np.testing.assert_allclose(lean[0], lean[1], rtol=0.01)
    np.testing.assert_allclose(lean[1], lean[2], rtol=0.01)


def test_cli_says_which_criteria_use_the_chords(tmp_path: Path) -> None:
    """``wrench_closure`` and ``interference_free`` on catenary cables say they use the
    chords; ``dynamic_feasible`` says it is sag-aware; ``validate``'s interference check of
    the path says so too."""
    cat = "robot.cable_model={type: catenary, mass_per_length: 0.222, EA: 5.65e6}"
    runner = CliRunner()
    for criterion, expect in (
            ("wrench_closure", "wrench closure uses the chords"),
            ("interference_free", "interference is checked on the chords"),
            ("dynamic_feasible", "the (bvls) tensions of each corner's wrench")):
        extra = ["--acceleration-box", "0.3,0.3,0.3,0,0,0"] if "dynamic" in criterion else []
        res = runner.invoke(app, [
            "workspace", str(COGIRO), "--resolution", "2.0", "--criterion", criterion,
            *extra, "-o", str(tmp_path / f"{criterion}.h5"), "--set", cat])
        assert res.exit_code == 0, res.stderr
        assert expect in res.stdout, res.stdout
    res = runner.invoke(app, ["workspace", str(COGIRO), "--resolution", "2.0", "--criterion",
                              "wrench_closure", "-o", str(tmp_path / "ideal.h5")])
    assert res.exit_code == 0 and "chords" not in res.stdout
    res = runner.invoke(app, ["validate", str(COGIRO), "--set", cat, "--set",
                              "robot.cable_diameter=0.006"])
    assert res.exit_code == 0, res.stderr
    assert "interference is checked on the chords" in res.stderr + res.stdout
    assert "robot.cable_model" in res.stderr + res.stdout
