"""``cdpr export SCENARIO --format mjcf`` (``cdpr_cli.io.mjcf``) against MuJoCo itself.

The exported file is loaded by MuJoCo with no edits; a ``rigid_body`` run's applied
tensions, replayed through the file's tendon motors one control period at a time from
each recorded state, reproduce cdpr's next state. States are converted with SciPy's
``Rotation`` (not with cdpr's code): quaternion of ``R = Rz Ry Rx`` and the body-frame
angular velocity from the recorded world-frame one.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cdpr_cli.io.mjcf import scenario_mjcf
from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.sim.runner import simulate_in_memory

mujoco = pytest.importorskip("mujoco")

ROOT = Path(__file__).resolve().parents[1]

ROTATING = """\
schema_version: 1
name: rotating
robot:
  frame: [2.0, 2.0, 4.0]
  platform: {mass: 10.0, size: [0.2, 0.3, 0.1]}   # unequal sides: gyroscopic term matters
  cables:
    - {base: [0.0, 2.0, 0.0], platform: [ 0.1,  0.1, -0.1]}
    - {base: [2.0, 2.0, 0.0], platform: [-0.1, -0.1, -0.1]}
    - {base: [2.0, 0.0, 0.0], platform: [-0.1,  0.1, -0.1]}
    - {base: [0.0, 0.0, 0.0], platform: [ 0.1, -0.1, -0.1]}
    - {base: [0.0, 2.0, 4.0], platform: [ 0.1, -0.1,  0.1]}
    - {base: [2.0, 2.0, 4.0], platform: [-0.1,  0.1,  0.1]}
    - {base: [2.0, 0.0, 4.0], platform: [-0.1, -0.1,  0.1]}
    - {base: [0.0, 0.0, 4.0], platform: [ 0.1,  0.1,  0.1]}
  tension: {min: 0.0, max: 200.0}
initial: {pose: [1.0, 1.0, 2.0, 0.0, 0.0, 0.0]}
trajectory:
  - {type: line, to: [1.1, 0.9, 2.1, 0.4, -0.3, 0.5], duration: 1.0}
  - {type: line, to: [1.0, 1.0, 2.0, 0.0, 0.0, 0.0], duration: 1.0}
controller: {type: smc, C: [4, 4, 4, 3, 3, 3], alpha: [8, 8, 8, 5, 5, 5]}
allocator: {method: bvls, reference: 20.0}
simulation: {dt: 0.001, model: rigid_body}
environment:
  obstacles:
    - {type: box, min: [0.2, 0.2, 0.0], max: [0.5, 0.6, 0.3]}
    - {type: sphere, center: [1.5, 1.5, 0.4], radius: 0.2}
"""


def quat_wxyz(phi: np.ndarray) -> np.ndarray:
    x, y, z, w = Rotation.from_euler("ZYX", phi[::-1]).as_quat()
    return np.array([w, x, y, z])


@pytest.fixture(scope="module")
def rotating(tmp_path_factory: pytest.TempPathFactory):
    folder = Path(tmp_path_factory.mktemp("mjcf"))
    path = folder / "rotating.yaml"
    path.write_text(ROTATING)
    out = folder / "rotating.xml"
    done = subprocess.run([sys.executable, "-m", "cdpr_cli", "export", str(path), "--format",
                           "mjcf", "-o", str(out)], capture_output=True, text=True, cwd=folder)
    assert done.returncode == 0, done.stderr
    sc = load_scenario(path).model
    summary, arrays = simulate_in_memory(sc)
    assert summary.status == "complete"
    return sc, arrays, out


def test_model_loads_with_the_robot(rotating) -> None:
    sc, _, out = rotating
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nu == 8 and model.ntendon == 8 and model.njnt == 1
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "platform")
    assert model.body_mass[b] == pytest.approx(10.0)
    # box of sides 0.2, 0.3, 0.1 m: m/12 (q^2 + r^2), ... (principal axes = platform axes)
    np.testing.assert_allclose(sorted(model.body_inertia[b]),
                               sorted([10 / 12 * (0.09 + 0.01), 10 / 12 * (0.04 + 0.01),
                                       10 / 12 * (0.04 + 0.09)]), rtol=1e-12)
    np.testing.assert_allclose(model.opt.gravity, [0, 0, -9.8])
    assert model.opt.timestep == 1e-3
    np.testing.assert_array_equal(model.actuator_ctrlrange, [[0.0, 200.0]] * 8)
    np.testing.assert_array_equal(model.actuator_forcerange, [[0.0, 200.0]] * 8)
    np.testing.assert_array_equal(model.actuator_gear[:, 0], -1.0)
    assert model.nsite == 16
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(model.ngeom)]
    assert sum(n.startswith("frame_edge") for n in names) == 12
    assert "obstacle_0" in names and "obstacle_1" in names
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.qpos[:3], [1, 1, 2])
    # tendon lengths at the initial pose: |C_i - D_i| (NumPy, not cdpr)
    C = np.array([c.base for c in sc.robot.cables])
    D = np.array([c.platform for c in sc.robot.cables]) + np.array([1.0, 1.0, 2.0])
    np.testing.assert_allclose(data.ten_length, np.linalg.norm(C - D, axis=1), rtol=1e-14)


def test_positive_control_pulls(rotating) -> None:
    """A positive control on one motor accelerates the platform towards that anchor."""
    sc, _, out = rotating
    model = mujoco.MjModel.from_xml_path(str(out))
    data = mujoco.MjData(model)
    model.opt.gravity[:] = 0.0
    data.ctrl[:] = 0.0
    data.ctrl[4] = 50.0
    mujoco.mj_forward(model, data)
    direction = np.array(sc.robot.cables[4].base) - data.site_xpos[
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "platform_4")]
    assert data.qacc[:3] @ direction > 0
    data.ctrl[4] = -50.0  # below ctrlrange: clamped to 0 N
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.qacc, 0.0, atol=1e-12)


def test_replayed_tensions_reproduce_cdpr_per_control_period(rotating) -> None:
    """From every recorded state (angles up to 0.5 rad), one MuJoCo control period with the
    recorded applied tensions gives cdpr's next state to 1e-8 (m, rad; m/s, rad/s).
    (Both are RK4 at the same step.)"""
    _, a, out = rotating
    model = mujoco.MjModel.from_xml_path(str(out))
    data = mujoco.MjData(model)
    X, V, tau = a["pose"], a["velocity"], a["tension_applied"]
    omega = a["angular_velocity"]
    assert np.abs(X[:, 3:]).max() > 0.45
    worst_x = worst_v = 0.0
    for k in range(len(X) - 1):
        R = Rotation.from_euler("ZYX", X[k, 5:2:-1])
        data.qpos[:3] = X[k, :3]
        data.qpos[3:7] = quat_wxyz(X[k, 3:])
        data.qvel[:3] = V[k, :3]
        data.qvel[3:6] = R.inv().apply(omega[k])  # body frame
        data.ctrl[:] = tau[k]
        mujoco.mj_step(model, data)
        x, y, z, w = data.qpos[4], data.qpos[5], data.qpos[6], data.qpos[3]
        R1 = Rotation.from_quat([x, y, z, w])
        phi = R1.as_euler("ZYX")[::-1]
        worst_x = max(worst_x, np.abs(data.qpos[:3] - X[k + 1, :3]).max(),
                      np.abs(phi - X[k + 1, 3:]).max())
        worst_v = max(worst_v, np.abs(data.qvel[:3] - V[k + 1, :3]).max(),
                      np.abs(R1.apply(data.qvel[3:6]) - omega[k + 1]).max())
    print(f"worst per-period difference: pose {worst_x:.3g}, velocity {worst_v:.3g}")
    assert worst_x < 1e-8 and worst_v < 1e-8, (worst_x, worst_v)


def test_elastic_cables_get_tendon_springs(tmp_path: Path) -> None:
    loaded = load_scenario(ROOT / "scenarios" / "case1.yaml",
                           overrides=["robot.cable_model.type=elastic", "robot.winches={}"])
    model = mujoco.MjModel.from_xml_string(scenario_mjcf(loaded.model))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    L0 = np.array(data.ten_length)
    EA, c = loaded.model.robot.cable_model.EA, loaded.model.robot.cable_model.damping
    np.testing.assert_allclose(model.tendon_stiffness, EA / L0, rtol=1e-12)
    np.testing.assert_allclose(model.tendon_damping, c / L0, rtol=1e-12)
    np.testing.assert_allclose(model.tendon_lengthspring[:, 1], L0, rtol=1e-12)


def test_bad_format_and_bad_scenario_are_errors(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(ROTATING.replace("radius: 0.2", "radius: -0.2"))
    done = subprocess.run([sys.executable, "-m", "cdpr_cli", "export", str(path), "--format",
                           "mjcf", "-o", str(tmp_path / "x.xml")], capture_output=True,
                          text=True)
    assert done.returncode == 2
    assert re.search(r"bad\.yaml:\d+:\d+: environment\.obstacles\.1\.radius", done.stderr)
    assert not (tmp_path / "x.xml").exists()
    good = tmp_path / "good.yaml"
    good.write_text(ROTATING)
    done = subprocess.run([sys.executable, "-m", "cdpr_cli", "export", str(good), "--format",
                           "json"], capture_output=True, text=True)
    assert done.returncode == 2 and "mjcf" in done.stderr


def _snippet(name: str) -> str:
    text = (ROOT / "docs" / "analyses.md").read_text(encoding="utf-8")
    m = re.search(r"<!-- snippet: " + name + r" -->\s*```python\n(.*?)```", text, re.S)
    assert m, f"snippet {name} not found in docs/analyses.md"
    return m.group(1)


def test_docs_snippet_runs_the_exported_model_with_the_allocator(tmp_path: Path,
                                                                 monkeypatch) -> None:
    """The snippet of docs/analyses.md runs as printed, from a folder holding a copy of
    the scenario, and holds the platform near the reference (it prints the error)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "scenarios" / "case1.yaml").write_text(
        (ROOT / "scenarios" / "case1.yaml").read_text())
    scope: dict[str, object] = {}
    exec(compile(_snippet("mujoco-allocator"), "docs/analyses.md", "exec"), scope)
    assert (tmp_path / "case1.xml").exists()
    assert float(scope["worst"]) < 0.01  # type: ignore[arg-type]
