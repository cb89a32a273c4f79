"""Motion patterns against physics: a pendulum, and a free rigid body turning about a
fixed point, through ``cdpr run``.

Oracles:

- a point mass hanging on one stiff cable (``2T`` in xz, elastic cable on a locked winch)
  swings with the exact period of the simple pendulum,
  ``T = 4 sqrt(L / g) K(sin^2(theta0 / 2))`` (complete elliptic integral of the first kind,
  SciPy), which is ``2 pi sqrt(L / g)`` for small amplitude;
- a ``3R`` platform with ``rigid_body`` dynamics and no cable force keeps its kinetic
  energy and its world-frame angular momentum ``R T R^T omega`` (Euler's equations of a
  torque-free body).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.special import ellipk

G = 9.81  # m/s^2, the scenario's gravity

PENDULUM = """
schema_version: 1
name: pendulum
robot:
  motion: {type: 2T, plane: xz}
  frame: {min: [-2, -1, -2], max: [2, 1, 1]}
  # 1 kg point mass; rotations are locked, so the inertia is unused (any positive value)
  platform: {mass: 1.0, inertia: [1, 1, 1]}
  # one cable made of two strands from the same anchor to the same point (m >= n = 2);
  # EA = 1e7 N per strand: the stretch under 1 kg is 5e-7 of the length, the period
  # changes by a quarter of that, far below the test's bound
  cable_model: {type: elastic, EA: 1.0e7, damping: 0.0}
  winches: {locked: true}           # brakes on: the rest length is constant
  cables:
    - {base: [0.0, 0.0, 0.0], platform: [0.0, 0.0, 0.0]}
    - {base: [0.0, 0.0, 0.0], platform: [0.0, 0.0, 0.0]}
  tension: {min: 0.0, max: 100.0}
gravity: [0.0, 0.0, -9.81]
initial:
  pose: POSE                         # released at rest, theta0 from the vertical
trajectory:
  - {type: hold, duration: 4.5}
controller: {type: none}
allocator: {method: bvls}
simulation:
  dt: 0.002
  substeps: 20                       # h w = 1e-4 s * 4.5e3 rad/s < 0.5 (substep rule)
  limits: {position_error: 100.0, orientation_error: 1.0}
"""


def _cdpr(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=900)


def _run(text: str, tmp_path: Path, name: str) -> h5py.File:
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    r = _cdpr("run", str(path), "-o", str(tmp_path / f"{name}.h5"), "-q", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    return h5py.File(tmp_path / f"{name}.h5")


def _downward_crossings(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Times (s) where ``x`` crosses zero downwards, linearly interpolated (the swing is
    straight there: ``x'' = 0`` at ``x = 0``)."""
    i = np.where((x[:-1] > 0.0) & (x[1:] <= 0.0))[0]
    return t[i] + x[i] / (x[i] - x[i + 1]) * (t[i + 1] - t[i])


@pytest.mark.slow
@pytest.mark.parametrize("theta0", [0.05, 0.5])
def test_point_mass_on_a_cable_swings_with_the_pendulum_period(theta0: float,
                                                               tmp_path: Path) -> None:
    L = 1.0  # m
    pose = f"[{float(L * np.sin(theta0))!r}, {float(-L * np.cos(theta0))!r}]"
    with _run(PENDULUM.replace("POSE", pose), tmp_path, "pendulum") as f:
        t, p = f["time"][:], f["state/pose"][:]
    periods = np.diff(_downward_crossings(t, p[:, 0]))
    assert periods.size >= 1
    exact = 4.0 * np.sqrt(L / G) * ellipk(np.sin(theta0 / 2.0) ** 2)
    assert np.max(np.abs(periods / exact - 1.0)) < 1e-6
    small = 2.0 * np.pi * np.sqrt(L / G)
    # the small-amplitude period, to its first correction theta0^2 / 16
    assert np.max(np.abs(periods / small - 1.0)) < 1.1 * theta0 ** 2 / 16.0
    if theta0 > 0.1:  # and the large amplitude is told from it
        assert np.min(periods / small - 1.0) > 0.9 * theta0 ** 2 / 16.0
    # the cable keeps its length (to the stretch) and the locked coordinates are held
    r = np.hypot(p[:, 0], p[:, 2])
    assert np.max(np.abs(r - L)) < 1e-5
    assert np.all(p[:, [1, 3, 4, 5]] == 0.0)


SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def _torque_free(model: str) -> str:
    """``scenarios/spherical.yaml`` turned into a free body: an asymmetric inertia (kg m^2,
    chosen distinct so that the motion tumbles), cables that cannot pull, a spin."""
    s = (SCENARIOS / "spherical.yaml").read_text()
    s = (s.replace("inertia: [1.0, 1.0, 1.0]", "inertia: [0.5, 1.0, 1.5]")
         .replace("tension: {min: 0.1, max: 1000.0}", "tension: {min: 0.0, max: 1.0e-12}")
         .replace("pose: [0.0, 0.0, 0.0]             # phi_x, phi_y, phi_z (rad), CASPR "
                  "q_initial", "pose: [0.1, -0.2, 0.3]\n  velocity: [0.6, -0.4, 2.0]"))
    return s[:s.index("trajectory:")] + (
        "trajectory:\n  - {type: hold, duration: 3.0}\ncontroller: {type: none}\n"
        f"allocator: {{method: bvls}}\nsimulation:\n  model: {model}\n  dt: 0.001\n"
        "  limits: {position_error: 100.0, orientation_error: 100.0}\n")


def _momentum_energy(f: h5py.File, inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World angular momentum ``R T R^T omega`` (N m s) and kinetic energy (J) per sample,
    R from the recorded Euler angles (``R = Rz Ry Rx``, SciPy's intrinsic ZYX)."""
    from scipy.spatial.transform import Rotation

    p, w = f["state/pose"][:], f["state/angular_velocity"][:]
    R = Rotation.from_euler("ZYX", p[:, [5, 4, 3]]).as_matrix()
    L = np.einsum("kij,jl,kml,km->ki", R, inertia, R, w)
    return L, 0.5 * np.einsum("ki,ki->k", w, L)


def test_rigid_body_on_3r_keeps_angular_momentum_and_energy(tmp_path: Path) -> None:
    T = np.diag([0.5, 1.0, 1.5])
    with _run(_torque_free("rigid_body"), tmp_path, "free") as f:
        L, E = _momentum_energy(f, T)
        pose = f["state/pose"][:]
    assert np.max(np.abs(L - L[0])) < 1e-9 * np.linalg.norm(L[0])
    assert np.max(np.abs(E - E[0])) < 1e-9 * E[0]
    assert np.all(pose[:, :3] == 0.0)  # the centre is held
    assert np.min(np.ptp(pose[:, 3:], axis=0)) > 0.3  # it tumbled about every axis


def test_planar_platform_with_an_offset_centre_of_mass_obeys_newton(tmp_path: Path) -> None:
    """1R2T (xy), centre of mass 5.4 cm off the origin O, in-plane gravity, a constant force
    at O, cables that cannot pull: the centre of mass G moves on the parabola of
    ``m a_G = F + m g`` whatever the platform's rotation, and the kinetic energy changes by
    the work of F (at O) and of gravity (at G)."""
    m, Izz = 10.0, 0.1  # kg, kg m^2 about G (small beside m r^2 = 0.029 so the coupling shows)
    rb, g, F = np.array([0.05, 0.02]), np.array([0.0, -9.81]), np.array([4.0, 2.0])
    s = (SCENARIOS / "planar4.yaml").read_text()
    s = (s.replace("inertia: [10.0, 10.0, 10.0]", "inertia: [0.1, 0.1, 0.1]\n"
                   "    com: [0.05, 0.02, 0.0]")
         .replace("tension: {min: 0.01, max: 1000.0}", "tension: {min: 0.0, max: 1.0e-12}")
         .replace("frame: {min: [-0.25, -0.25, -0.25], max: [1.25, 1.25, 0.25]}",
                  "frame: {min: [-9, -9, -1], max: [9, 9, 1]}")
         .replace("gravity: [0.0, 0.0, 0.0]", "gravity: [0.0, -9.81, 0.0]")
         .replace("pose: [0.5, 0.5, 0.0]             # CASPR q_initial: x, y (m), phi_z (rad)",
                  "pose: [0.5, 0.5, 0.3]\n  velocity: [0.3, 0.5, 2.0]"))
    s = s[:s.index("trajectory:")] + (
        "trajectory:\n  - {type: hold, duration: 1.0}\ndisturbances:\n"
        "  - {type: constant, value: [4.0, 2.0, 0.0, 0.0, 0.0, 0.0]}\n"
        "controller: {type: none}\nallocator: {method: bvls}\nsimulation:\n  dt: 0.001\n"
        "  limits: {position_error: 100.0, orientation_error: 100.0}\n")
    with _run(s, tmp_path, "com") as f:
        t, p, v = f["time"][:], f["state/pose"][:], f["state/velocity"][:]
    phi, w = p[:, 5], v[:, 5]
    c, sn = np.cos(phi), np.sin(phi)
    r = np.stack([c * rb[0] - sn * rb[1], sn * rb[0] + c * rb[1]], axis=1)  # O -> G, world
    pG = p[:, :2] + r
    vG = v[:, :2] + w[:, None] * np.stack([-r[:, 1], r[:, 0]], axis=1)
    parabola = pG[0] + vG[0] * t[:, None] + 0.5 * (g + F / m) * t[:, None] ** 2
    assert np.max(np.abs(pG - parabola)) < 1e-9
    kinetic = 0.5 * m * np.sum(vG ** 2, axis=1) + 0.5 * Izz * w ** 2
    work = (p[:, :2] - p[0, :2]) @ F + m * (pG - pG[0]) @ g
    assert np.max(np.abs(kinetic - kinetic[0] - work)) < 1e-9 * kinetic[0]
    assert np.ptp(w) > 1.0  # the force at O turned the platform about G
    assert np.all(p[:, 2:5] == 0.0)
