"""``cdpr kinematics`` through the command line: IK with gravity compensation, FK, errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import lsq_linear
from typer.testing import CliRunner

from cdpr_cli.cli.app import app


def _cdpr(*args: str, cwd: Path) -> Any:
    """In-process (the kernels load once for the module); ``cwd`` is unused but documents
    that nothing is written."""
    return CliRunner().invoke(app, ["kinematics", *args])


def test_pose_json_lengths_w_and_gravity_compensation(case1_path: Path, robot,
                                                      tmp_path: Path) -> None:
    """JSON output: W equals geometry's; bvls' tensions balance gravity within bounds and
    reach SciPy's bounded least-squares cost (zero: the static wrench is feasible)."""
    from cdpr_cli.model.geometry import cable_lengths, wrench_matrix

    pose = [1.1, 0.9, 2.2, 0.05, -0.02, 0.1]
    r = _cdpr(str(case1_path), "--pose", ",".join(map(str, pose)), "--format", "json",
              cwd=tmp_path)
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    W = wrench_matrix(np.array(pose), robot["base_points"], robot["platform_points"])
    np.testing.assert_allclose(data["W"], W, rtol=0, atol=1e-15)
    np.testing.assert_allclose(data["lengths"], cable_lengths(
        np.array(pose), robot["base_points"], robot["platform_points"]), atol=1e-15)
    U = np.array(data["gravity_wrench"])
    np.testing.assert_allclose(U, [0, 0, 98.0, 0, 0, 0])
    ref = lsq_linear(W, U, bounds=(0.0, 200.0), method="bvls")
    assert ref.cost < 1e-20
    tau = np.array(data["tensions"]["bvls"]["tension"])
    assert data["tensions"]["bvls"]["feasible"]
    assert tau.min() >= 0.0 and tau.max() <= 200.0
    np.testing.assert_allclose(W @ tau, U, atol=1e-9)
    assert set(data["tensions"]) >= {"bvls", "nullspace", "pinv"}


def test_pose_table_and_fk_round_trip(case1_path: Path, tmp_path: Path) -> None:
    r = _cdpr(str(case1_path), "--pose", "1.2,0.9,2.5,0.1,-0.1,0.2", "-f", "json", cwd=tmp_path)
    lengths = json.loads(r.stdout)["lengths"]
    table = _cdpr(str(case1_path), "--pose", "1.2,0.9,2.5,0.1,-0.1,0.2", cwd=tmp_path)
    assert table.exit_code == 0 and "gravity compensation" in table.stdout
    assert f"{lengths[0]:.6g}" in table.stdout
    fk = _cdpr(str(case1_path), "--lengths", ",".join(repr(v) for v in lengths), "-f", "json",
               cwd=tmp_path)
    assert fk.exit_code == 0, fk.stderr
    data = json.loads(fk.stdout)
    assert data["status"] == "converged"
    np.testing.assert_allclose(data["pose"], [1.2, 0.9, 2.5, 0.1, -0.1, 0.2], atol=1e-10)
    text = _cdpr(str(case1_path), "--lengths", ",".join(repr(v) for v in lengths),
                 "--guess", "1,1,2,0,0,0", cwd=tmp_path)
    assert text.exit_code == 0 and "converged" in text.stdout


def test_unreachable_lengths_exit_1_with_status(case1_path: Path, tmp_path: Path) -> None:
    r = _cdpr(str(case1_path), "--lengths", "1,1,1,1,1,1,1,1", "--guess", "1,1,2,0,0,0",
              cwd=tmp_path)
    assert r.exit_code == 1
    assert "inconsistent" in r.stdout and "Traceback" not in r.stderr


def test_bad_input_exits_2_without_traceback(case1_path: Path, tmp_path: Path) -> None:
    for args in (["--pose", "1,2,3"], ["--lengths", "1,2"], ["--pose", "1,a,3,4,5,6"],
                 ["--pose", "1,1,1,0,0,0", "--lengths", "1,1,1,1,1,1,1,1"], [],
                 ["--pose", "1,1,1,0,0,0", "--format", "yaml"],
                 ["--pose", "1,1,1,0,0,0", "--guess", "1,1,1,0,0,0"]):
        r = _cdpr(str(case1_path), *args, cwd=tmp_path)
        assert r.exit_code == 2, (args, r.stdout, r.stderr)
        assert "Traceback" not in r.stderr and "error" in r.stderr
    r = _cdpr(str(tmp_path / "missing.yaml"), "--pose", "1,1,1,0,0,0", cwd=tmp_path)
    assert r.exit_code == 2 and "Traceback" not in r.stderr


def test_as_a_subprocess(case1_path: Path, tmp_path: Path) -> None:
    """The command is registered in the real entry point."""
    r = subprocess.run([sys.executable, "-m", "cdpr_cli", "kinematics", str(case1_path),
                        "--lengths", "1,1,1,1,1,1,1,1", "-f", "json"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 1 and json.loads(r.stdout)["status"] != "converged"


def _subprocess(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", "kinematics", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def _strict_json(text: str) -> Any:
    def refuse(name: str) -> None:
        raise AssertionError(f"{name} is not JSON")
    return json.loads(text, parse_constant=refuse)


def test_gravity_compensation_includes_the_moment_of_an_offset_com(tmp_path: Path) -> None:
    """CoGiRo's centre of mass is 0.26 m off the platform origin: W tau = -P must hold with
    P = [m g; (R c) x m g], W and P built here from the YAML with SciPy's rotations."""
    import yaml
    from scipy.spatial.transform import Rotation

    preset = Path(__file__).resolve().parents[1] / "scenarios" / "robots" / "cogiro.yaml"
    doc = yaml.safe_load(preset.read_text())
    pose = np.array([0.3, -0.2, 2.1, 0.15, -0.1, 0.2])
    r = _subprocess("robots/cogiro", "--pose", ",".join(map(str, pose)), "-f", "json",
                    cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    data = _strict_json(r.stdout)
    R = Rotation.from_euler("ZYX", pose[[5, 4, 3]]).as_matrix()  # R = Rz Ry Rx
    a = np.array([c["base"] for c in doc["robot"]["cables"]])
    b = np.array([c["platform"] for c in doc["robot"]["cables"]]) @ R.T
    d = a - (pose[:3] + b)
    u = d / np.linalg.norm(d, axis=1, keepdims=True)
    W = np.vstack([u.T, np.cross(b, u).T])
    mg = doc["robot"]["platform"]["mass"] * np.array(doc["gravity"])
    P = np.concatenate([mg, np.cross(R @ np.array(doc["robot"]["platform"]["com"]), mg)])
    assert np.linalg.norm(P[3:]) > 20.0  # the moment is not negligible
    np.testing.assert_allclose(data["gravity_wrench"], -P, atol=1e-9)
    lo, hi = doc["robot"]["tension"]["min"], doc["robot"]["tension"]["max"]
    for name in ("bvls", "nullspace", "qp"):
        t = data["tensions"][name]
        tau = np.array(t["tension"])
        assert t["feasible"], name
        assert tau.min() >= lo - 1e-9 and tau.max() <= hi + 1e-9, name
        np.testing.assert_allclose(W @ tau, -P, atol=1e-6, err_msg=name)


def test_printed_lengths_round_trip_into_lengths(tmp_path: Path) -> None:
    pose = "1.2,0.9,2.5,0.1,-0.1,0.2"
    table = _subprocess("case1", "--pose", pose, cwd=tmp_path)
    assert table.returncode == 0, table.stderr
    rows = [ln.split() for ln in table.stdout.splitlines()]
    column = [row[1] for row in rows[3:11]]  # the length column of the cable table
    line = next(ln for ln in table.stdout.splitlines() if ln.startswith("lengths for"))
    assert line.split(": ")[1] == ",".join(column)
    fk = _subprocess("case1", "--lengths", ",".join(column), "-f", "json", cwd=tmp_path)
    assert fk.returncode == 0, fk.stdout + fk.stderr
    data = _strict_json(fk.stdout)
    assert data["status"] == "converged"
    np.testing.assert_allclose(data["pose"], [float(v) for v in pose.split(",")], atol=1e-9)
    # lengths rounded to 0.1 mm: inconsistent at the default 1e-9 m, accepted at 1e-3 m
    rounded = ",".join(f"{float(v):.4f}" for v in column)
    assert _subprocess("case1", "--lengths", rounded, cwd=tmp_path).returncode == 1
    ok = _subprocess("case1", "--lengths", rounded, "--tolerance", "1e-3", cwd=tmp_path)
    assert ok.returncode == 0 and "converged" in ok.stdout
    for bad in ("0", "-1", "nan"):
        r = _subprocess("case1", "--lengths", rounded, "--tolerance", bad, cwd=tmp_path)
        assert r.returncode == 2 and "--tolerance" in r.stderr and "Traceback" not in r.stderr
    r = _subprocess("case1", "--pose", pose, "--tolerance", "1e-3", cwd=tmp_path)
    assert r.returncode == 2 and "--tolerance" in r.stderr


def test_json_is_strict_where_values_are_not_finite(tmp_path: Path) -> None:
    """A pose 1e300 m away overflows the lengths: JSON says null, never Infinity or NaN."""
    r = _subprocess("case1", "--pose", "0,0,1e300,0,0,0", "-f", "json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    data = _strict_json(r.stdout)
    assert None in data["lengths"]


def test_allocator_table_stays_aligned(tmp_path: Path) -> None:
    r = _subprocess("case1", "--pose", "1,1,2,0,0,0", cwd=tmp_path)
    lines = r.stdout.splitlines()
    head = next(i for i, ln in enumerate(lines) if "feasible" in ln)
    rows = [ln for ln in lines[head + 1:] if ln.strip()]
    assert any("improved_closed_form" in ln for ln in rows)
    col = lines[head].index("feasible") + len("feasible")
    for ln in rows:  # every row's feasible value ends under the header's
        assert ln[:col].rstrip().endswith(("True", "False")), ln


def test_pose_reports_the_sag_and_both_end_tensions_of_catenary_cables(tmp_path: Path) -> None:
    """CoGiRo on 6 mm Dyneema (0.0276 kg/m): the reported platform-end forces balance
    gravity (statics, force and moment), each anchor tension exceeds the platform-end one
    by what the cable's weight w L0 adds to the vertical component, the sag is a few mm
    to cm, and the unstrained cable is shorter than its chord (it is stretched)."""
    root = Path(__file__).resolve().parents[1]
    pose = [1.5, -1.0, 2.0, 0.0, 0.0, 0.0]
    r = _cdpr(str(root / "scenarios" / "cogiro.yaml"), "--pose", ",".join(map(str, pose)),
              "--format", "json", "--set",
              "robot.cable_model={type: catenary, mass_per_length: 0.0276}", cwd=tmp_path)
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    cat = data["catenary"]
    assert cat["converged"]
    T = np.array(cat["tension_platform"])
    TA = np.array(cat["tension_anchor"])
    d = np.array(cat["direction"])
    L0 = np.array(cat["rest_length"])
    from cdpr_cli.model.robot import robot_arrays
    from cdpr_cli.scenario.loader import load_scenario

    arr = robot_arrays(load_scenario(root / "scenarios" / "cogiro.yaml").model)
    f = T[:, None] * d
    r_arm = arr["platform_points"]  # zero orientation: R = I
    np.testing.assert_allclose(f.sum(axis=0), [0.0, 0.0, 91.058 * 9.8], atol=1e-6)
    np.testing.assert_allclose(np.cross(r_arm, f).sum(axis=0), 0.0, atol=1e-6)
    # the anchor end: the same horizontal component, vertical grown by the weight w L0
    w = 0.0276 * 9.8
    H = T * np.hypot(d[:, 0], d[:, 1])
    Va = T * d[:, 2] + w * L0
    np.testing.assert_allclose(TA, np.hypot(H, Va), rtol=1e-9)
    sag = np.array(cat["sag"])
    assert np.all((sag > 1e-3) & (sag < 0.05))
    assert np.all(L0 < np.array(cat["chord"]))
    r = _cdpr(str(root / "scenarios" / "cogiro.yaml"), "--pose", ",".join(map(str, pose)),
              "--set", "robot.cable_model={type: catenary, mass_per_length: 0.0276}",
              cwd=tmp_path)
    assert r.exit_code == 0 and "T anchor (N)" in r.stdout and "sag (m)" in r.stdout


def _independent_w(pose6: np.ndarray, base: np.ndarray, platform: np.ndarray) -> np.ndarray:
    """W (6, m) written out here: u = (C - D)/|C - D|, moment (R D_s) x u, R = Rz Ry Rx."""
    ax, ay, az = pose6[3:]
    Rx = np.array([[1, 0, 0], [0, np.cos(ax), -np.sin(ax)], [0, np.sin(ax), np.cos(ax)]])
    Ry = np.array([[np.cos(ay), 0, np.sin(ay)], [0, 1, 0], [-np.sin(ay), 0, np.cos(ay)]])
    Rz = np.array([[np.cos(az), -np.sin(az), 0], [np.sin(az), np.cos(az), 0], [0, 0, 1]])
    r = platform @ (Rz @ Ry @ Rx).T
    d = base - (pose6[:3] + r)
    u = d / np.linalg.norm(d, axis=1, keepdims=True)
    return np.vstack([u.T, np.cross(r, u).T])


def test_motion_pattern_gravity_tensions_balance_gravity_in_the_free_rows(
        tmp_path: Path) -> None:
    """Statics on n DOF: every allocator's tensions that it calls feasible satisfy
    S W tau = -S P to 1e-9 (S W from the geometry written out above)."""
    from cdpr_cli.scenario.loader import load_scenario

    root = Path(__file__).resolve().parents[1] / "scenarios"
    cases = [("point_xz.yaml", [0.1, -0.05], ()),
             ("planar4.yaml", [0.45, 0.55, 0.2], ("gravity=[0.0, -9.81, 0.0]",))]
    for name, pose, sets in cases:
        args = [str(root / name), "--pose", ",".join(map(str, pose)), "--format", "json"]
        for s in sets:
            args += ["--set", s]
        r = _cdpr(*args, cwd=tmp_path)
        assert r.exit_code == 0, r.stderr
        data = json.loads(r.stdout)
        sc = load_scenario(root / name, list(sets)).model
        p = sc.robot.motion.pattern()
        base = np.array([c.base for c in sc.robot.cables])
        platform = np.array([c.platform for c in sc.robot.cables])
        W = _independent_w(np.array(p.expand(pose)), base, platform)[list(p.free)]
        P = np.concatenate([sc.robot.platform.mass * np.array(sc.gravity), np.zeros(3)])
        np.testing.assert_allclose(data["W"], W, rtol=0, atol=1e-12)
        assert data["dof_names"] == list(p.names)
        np.testing.assert_allclose(data["gravity_wrench"], -P[list(p.free)], atol=0)
        checked = 0
        for alloc, t in data["tensions"].items():
            if "error" in t or not t["feasible"]:
                continue
            tau = np.array(t["tension"])
            assert np.max(np.abs(W @ tau + P[list(p.free)])) < 1e-9, alloc
            checked += 1
        assert checked >= 5


def test_forward_kinematics_of_motion_patterns_solves_the_free_coordinates(
        tmp_path: Path) -> None:
    """``--lengths`` on planar4 (1R2T xy) and point_xz (2T xz): lengths written out here
    with NumPy, ``|C_i - p - R D_i|`` (R about the plane's normal), give back the pose."""
    import yaml

    root = Path(__file__).resolve().parents[1] / "scenarios"
    for name, pose, full in (("planar4.yaml", [0.6, 0.45, 0.2], lambda q: (q[0], q[1], 0.0, q[2])),
                             ("point_xz.yaml", [0.1, -0.15], lambda q: (q[0], 0.0, q[1], 0.0))):
        robot = yaml.safe_load((root / name).read_text())["robot"]
        x, y, z, th = full(pose)
        R = np.array([[np.cos(th), -np.sin(th), 0.0], [np.sin(th), np.cos(th), 0.0],
                      [0.0, 0.0, 1.0]])
        lengths = [float(np.linalg.norm(np.array(c["base"]) - np.array([x, y, z])
                                        - R @ np.array(c["platform"])))
                   for c in robot["cables"]]
        r = _subprocess(str(root / name), "--lengths", ",".join(repr(v) for v in lengths),
                        "-f", "json", cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        data = json.loads(r.stdout)
        assert data["status"] == "converged" and len(data["pose"]) == len(pose)
        np.testing.assert_allclose(data["pose"], pose, rtol=0, atol=1e-9)
