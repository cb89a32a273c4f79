"""Motion patterns in scenario files, through ``cdpr validate``: n-entry vectors, located
errors for wrong counts, and what a pattern refuses (exit 2, file:line, no traceback)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from cdpr_cli.model.motion import pattern

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
PLANAR = (SCENARIOS / "planar4.yaml").read_text()


def _validate(text: str, tmp_path: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    path = tmp_path / "s.yaml"
    path.write_text(text)
    return subprocess.run([sys.executable, "-m", "cdpr_cli", "validate", str(path), *extra],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)


def _line(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def test_patterns_free_the_documented_coordinates() -> None:
    # WireX / CASPR: PLANAR_XY frees x, y and the rotation about z; P_XZ frees x and z
    assert pattern("1R2T", "xy").names == ("x", "y", "phi_z")
    assert pattern("1R2T", "xz").names == ("x", "z", "phi_y")
    assert pattern("1R2T", "yz").names == ("y", "z", "phi_x")
    assert pattern("2T", "xz").names == ("x", "z")
    assert pattern("3T").names == ("x", "y", "z")
    assert pattern("3R", center=(1.0, 2.0, 3.0)).locked[:3] == (1.0, 2.0, 3.0)
    assert pattern("1R2T", "xy", offset=0.5).locked[2] == 0.5
    with pytest.raises(ValueError, match="give plane"):
        pattern("2T")
    with pytest.raises(ValueError, match="no plane"):
        pattern("3T", "xy")


def test_shipped_planar_scenario_validates_with_preflight(tmp_path: Path) -> None:
    r = _validate(PLANAR, tmp_path)
    assert r.returncode == 0, r.stderr
    assert "ok (planar4, 4 cables" in r.stdout
    assert "warning" not in r.stderr  # its path is inside its workspace


def test_wrong_counts_are_located(tmp_path: Path) -> None:
    text = (PLANAR.replace("pose: [0.5, 0.5, 0.0]", "pose: [0.5, 0.5, 0.0, 0.0]")
            .replace("C: [4, 4, 3]", "C: [4, 4]")
            .replace("to: [0.65, 0.65, 0.0]", "to: [0.65, 0.65]"))
    r = _validate(text, tmp_path, "--no-preflight")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    msgs = r.stderr.splitlines()
    want = {"initial.pose": ("pose: [0.5", 4), "controller.C": ("C: [4, 4]", 2),
            "trajectory.1.to": ("to: [0.65, 0.65]", 2)}
    for field, (needle, got) in want.items():
        hit = [m for m in msgs if f": {field}: " in m]
        assert hit, r.stderr
        assert f"s.yaml:{_line(text, needle)}:" in hit[0]
        assert f"must have 3 values for motion 1R2T (xy): [x, y, phi_z], got {got}" in hit[0]


def test_gravity_out_of_the_plane_is_refused(tmp_path: Path) -> None:
    text = PLANAR.replace("gravity: [0.0, 0.0, 0.0]", "gravity: [0.0, 0.0, -9.81]")
    r = _validate(text, tmp_path, "--no-preflight")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert f"s.yaml:{_line(text, 'gravity: [0.0, 0.0, -9.81]')}:" in r.stderr
    assert "gravity: motion 1R2T (xy) holds z fixed" in r.stderr
    # in the plane it is accepted
    r = _validate(PLANAR.replace("gravity: [0.0, 0.0, 0.0]", "gravity: [0.0, -9.81, 0.0]"),
                  tmp_path, "--no-preflight")
    assert r.returncode == 0, r.stderr


def test_fewer_cables_than_dof_is_refused_with_the_reason(tmp_path: Path) -> None:
    lines = PLANAR.splitlines(keepends=True)
    first = _line(PLANAR, "- {base: [1.0, 0.0, 0.0]")
    text = "".join(lines[:first - 1] + lines[first + 1:])  # keep 2 of 4 cables
    r = _validate(text, tmp_path, "--no-preflight")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "robot.cables: motion 1R2T (xy) (3 DOF: x, y, phi_z) needs at least 3 cables, " \
           "got 2" in r.stderr
    assert "under-constrained" in r.stderr


def test_polygon_needs_redundancy_two(tmp_path: Path) -> None:
    text = PLANAR.replace("method: bvls", "method: polygon")
    r = _validate(text, tmp_path, "--no-preflight")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert f"s.yaml:{_line(text, 'method: polygon')}:" in r.stderr
    assert "polygon works only with m - n = 2" in r.stderr and "needs 5 cables" in r.stderr
    # a 2T point mass with 4 cables has m - n = 2: accepted
    xz = (SCENARIOS / "point_xz.yaml").read_text().replace("method: bvls", "method: polygon")
    assert _validate(xz, tmp_path, "--no-preflight").returncode == 0


@pytest.mark.parametrize(("motion", "message"), [
    ("{type: 1R2T}", "robot.motion: 1R2T moves in a plane: give plane: one of xy, xz, yz"),
    ("{type: 3T, plane: xy}", "robot.motion: 3T has no plane"),
    ("{type: 2R2T}", "robot.motion.type:"),
])
def test_bad_motion_is_the_only_error(tmp_path: Path, motion: str, message: str) -> None:
    text = PLANAR.replace("{type: 1R2T, plane: xy}", motion)
    r = _validate(text, tmp_path, "--no-preflight")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert message in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1  # no noise about the vectors' lengths


def test_features_not_modelled_on_n_dof_are_refused(tmp_path: Path) -> None:
    cat = (SCENARIOS / "point_xz.yaml").read_text().replace(
        "  tension: {min: 5.0", "  cable_model: {type: catenary, mass_per_length: 0.01}\n"
        "  tension: {min: 5.0")
    r = _validate(cat, tmp_path, "--no-preflight")
    assert r.returncode == 2 and "robot.cable_model.type: motion 2T (xz) is simulated with " \
        "ideal or elastic cables only" in r.stderr, r.stderr
    # rigid_body on 3R, elastic cables, encoders and an offset centre of mass are modelled
    # on n DOF
    sph = (SCENARIOS / "spherical.yaml").read_text().replace(
        "seed: 0", "simulation: {model: rigid_body}\nsensing: {type: ekf}\nseed: 0")
    r = _validate(sph, tmp_path, "--no-preflight")
    assert r.returncode == 0, r.stderr
    com = PLANAR.replace("    mass: 10.0 ", "    com: [0.0, 0.01, 0.0]\n    mass: 10.0 ")
    r = _validate(com, tmp_path, "--no-preflight")
    assert r.returncode == 0, r.stderr


def test_default_motion_keeps_six_entries(tmp_path: Path) -> None:
    case1 = (SCENARIOS / "case1.yaml").read_text()
    assert _validate(case1, tmp_path, "--no-preflight").returncode == 0
    r = _validate(case1.replace("pose: [1.0, 1.0, 0.5, 0.0, 0.0, 0.0]", "pose: [1.0, 1.0, 0.5]"),
                  tmp_path, "--no-preflight")
    assert r.returncode == 2 and "initial.pose: must have 6 values, got 3" in r.stderr


def test_as_many_cables_as_dof_is_said_to_be_unique(tmp_path: Path) -> None:
    # a point mass in the vertical xz plane hung from two cables (m = n = 2)
    text = (SCENARIOS / "point_xz.yaml").read_text()
    lines = text.splitlines(keepends=True)
    first = _line(text, "- {base: [-0.5, 0.0, -0.5]")
    text = "".join(lines[:first - 1] + lines[first + 1:])  # drop the two lower cables
    text = text.replace("tension: {min: 5.0, max: 50.0}", "tension: {min: 0.0, max: 100.0}")
    r = _validate(text, tmp_path, "--no-preflight")
    assert r.returncode == 0, r.stderr
    assert "note: m = n = 2 (motion 2T (xz)): W is square, so the tension is unique" \
        in r.stderr
    assert "m = n" not in _validate(PLANAR, tmp_path, "--no-preflight").stderr
