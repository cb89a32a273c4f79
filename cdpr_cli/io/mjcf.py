"""A scenario's robot as a MuJoCo model (MJCF), for ``cdpr export SCENARIO --format mjcf``.

What the file holds (SI units, angles in radians, ``<compiler angle="radian">``):

- ``<option>``: the scenario's gravity; ``timestep`` = ``simulation.dt / substeps`` and
  MuJoCo's RK4 integrator (the integrator of cdpr's plants).
- ``platform``: a free body (``<freejoint>``) whose frame is the platform frame, with
  ``<inertial>`` = the platform's mass, its inertia about the centre of mass (full
  matrix, platform frame) and the centre of mass (``robot.platform.com``). It starts at
  ``initial.pose``. Its geometry is the convex hull of the attachment points (a mesh),
  or a thin box around them when they are planar; visual only (no contacts), so it
  does not change the dynamics.
- sites ``anchor_i`` (the base points ``C_i``, world), ``platform_i`` (the attachment
  points ``D_i,s``, platform frame) and, for cables with a swivel pulley, ``exit_i``:
  the point where the cable leaves the pulley at the initial pose. MuJoCo's spatial
  tendons run between fixed sites, so a pulley cable is exported from that exit point:
  exact at the initial pose, an approximation elsewhere (the swivel is not modelled).
- one spatial tendon ``cable_i`` per cable, from its anchor (or exit point) to its
  platform point, and one ``<motor>`` per tendon with ``gear="-1"``,
  ``ctrlrange = forcerange = [tension min, tension max]`` (N): MuJoCo applies an
  actuator force ``f`` along the tendon as the generalised force ``gear * f * dL/dq``,
  so a positive force with gear 1 *lengthens* the tendon; with gear -1 a control
  ``tau >= 0`` is a cable pulling with the tension ``tau`` (tension only: the ranges
  cannot go below ``tension min >= 0``).
- elastic cables (``cable_model: {type: elastic}``): each tendon also gets
  ``stiffness = EA / L0`` (N/m), ``damping = c / L0`` (N s/m) and the dead band
  ``springlength="0 L0"`` (MuJoCo's tension-only spring: no force while shorter than
  ``L0``), ``L0`` = the cable's length at the initial pose: springs on locked winches,
  unloaded at the start, with the motors standing for the winch tension on top.
  MuJoCo's tendon damping acts in both directions, unlike cdpr's tension-only cable.
- the frame box (``robot.frame``) drawn as 12 thin capsules, and the obstacles
  (``environment.obstacles``) as boxes and spheres; visual only (``contype="0"
  conaffinity="0"``): in MuJoCo tendons do not collide.

cdpr's pose ``[x, y, z, phi_x, phi_y, phi_z]`` with ``R = Rz Ry Rx`` becomes MuJoCo's
``qpos = [x, y, z, q_w, q_x, q_y, q_z]`` (the quaternion of the same R).
"""

from __future__ import annotations

import math
from itertools import product
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

FRAME_RADIUS = 0.01
"""Radius (m) of the capsules that draw the frame box (display only)."""
SITE_SIZE = 0.02
"""Radius (m) of the sites (display only)."""


def _num(v: float) -> str:
    return repr(float(v))


def _vec(values: Any) -> str:
    return " ".join(_num(v) for v in np.ravel(values))


def quaternion_wxyz(phi: Any) -> FloatArray:
    """Unit quaternion ``[w, x, y, z]`` of ``R = Rz(phi_z) Ry(phi_y) Rx(phi_x)`` (rad)."""
    cx, sx = math.cos(phi[0] / 2), math.sin(phi[0] / 2)
    cy, sy = math.cos(phi[1] / 2), math.sin(phi[1] / 2)
    cz, sz = math.cos(phi[2] / 2), math.sin(phi[2] / 2)
    return np.array([cz * cy * cx + sz * sy * sx, cz * cy * sx - sz * sy * cx,
                     cz * sy * cx + sz * cy * sx, sz * cy * cx - cz * sy * sx])


def _exit_points(scenario: Any) -> FloatArray | None:
    """Pulley exit points (m, 3) at the initial pose (world), or None without pulleys."""
    from cdpr_cli.model.interference import InterferenceModel, cable_segments

    model = InterferenceModel.from_scenario(scenario)
    if model.pulleys.shape[0] == 0:
        return None
    return cable_segments(np.asarray(scenario.initial.pose, dtype=float), model)[:, :3]


def scenario_mjcf(scenario: Any) -> str:
    """The MJCF text of a validated :class:`cdpr_cli.scenario.models.Scenario`."""
    from cdpr_cli.model.geometry import cable_lengths_pulley
    from cdpr_cli.model.interference import InterferenceModel, platform_hull

    robot = scenario.robot
    m = robot.n_cables
    base = np.array([c.base for c in robot.cables], dtype=float)
    platform = np.array([c.platform for c in robot.cables], dtype=float)
    tmin, tmax = robot.tension.bounds(m)
    T = np.asarray(robot.platform.inertia_matrix(), dtype=float)
    com = np.asarray(robot.platform.com or (0.0, 0.0, 0.0), dtype=float)
    pose = np.asarray(scenario.initial.pose, dtype=float)
    exits = _exit_points(scenario)
    sim = scenario.simulation
    lines: list[str] = []
    w = lines.append
    w(f"<mujoco model={quoteattr(scenario.name)}>")
    w("  <!-- written by `cdpr export SCENARIO --format mjcf`; SI units -->")
    w('  <compiler angle="radian" autolimits="true"/>')
    w(f'  <option timestep="{_num(sim.dt / sim.substeps)}" integrator="RK4" '
      f'gravity="{_vec(scenario.gravity)}"/>')
    w('  <visual><global offwidth="1280" offheight="960"/></visual>')
    hull_n, _ = platform_hull(platform)
    if hull_n.shape[0]:
        w("  <asset>")
        w(f'    <mesh name="platform_hull" vertex="{_vec(platform)}"/>')
        w("  </asset>")
    w("  <worldbody>")
    w('    <light pos="0 0 10" dir="0 0 -1" directional="true"/>')
    frame = robot.frame
    if frame is not None:
        lo, hi = np.asarray(frame.min, float), np.asarray(frame.max, float)
        corners = [np.array(c) for c in product(*zip(lo, hi, strict=True))]
        k = 0
        for a in range(len(corners)):
            for b in range(a + 1, len(corners)):
                if np.count_nonzero(corners[a] != corners[b]) == 1:
                    w(f'    <geom name="frame_edge_{k}" type="capsule" size="{FRAME_RADIUS}" '
                      f'fromto="{_vec(corners[a])} {_vec(corners[b])}" contype="0" '
                      'conaffinity="0" rgba="0.5 0.5 0.5 1"/>')
                    k += 1
    env = getattr(scenario, "environment", None)
    for k, ob in enumerate(env.obstacles if env is not None else ()):
        if ob.type == "sphere":
            w(f'    <geom name="obstacle_{k}" type="sphere" pos="{_vec(ob.center)}" '
              f'size="{_num(ob.radius)}" contype="0" conaffinity="0" rgba="0.8 0.3 0.3 0.6"/>')
        else:
            lo, hi = np.asarray(ob.min, float), np.asarray(ob.max, float)
            w(f'    <geom name="obstacle_{k}" type="box" pos="{_vec((lo + hi) / 2)}" '
              f'size="{_vec((hi - lo) / 2)}" contype="0" conaffinity="0" '
              'rgba="0.8 0.3 0.3 0.6"/>')
    for i in range(m):
        w(f'    <site name="anchor_{i}" pos="{_vec(base[i])}" size="{SITE_SIZE}" '
          'rgba="0 0 1 1"/>')
        if exits is not None and robot.cables[i].pulley is not None:
            w(f'    <site name="exit_{i}" pos="{_vec(exits[i])}" size="{SITE_SIZE}" '
              'rgba="0 0.6 1 1"/>')
    w(f'    <body name="platform" pos="{_vec(pose[:3])}" quat="{_vec(quaternion_wxyz(pose[3:]))}">')
    w('      <freejoint name="platform"/>')
    w(f'      <inertial pos="{_vec(com)}" mass="{_num(robot.platform.mass)}" '
      f'fullinertia="{_vec([T[0, 0], T[1, 1], T[2, 2], T[0, 1], T[0, 2], T[1, 2]])}"/>')
    if hull_n.shape[0]:
        w('      <geom name="platform" type="mesh" mesh="platform_hull" contype="0" '
          'conaffinity="0" mass="0" rgba="0.9 0.7 0.2 0.8"/>')
    else:
        lo, hi = platform.min(axis=0), platform.max(axis=0)
        half = np.maximum((hi - lo) / 2, 0.005)
        w(f'      <geom name="platform" type="box" pos="{_vec((lo + hi) / 2)}" '
          f'size="{_vec(half)}" contype="0" conaffinity="0" mass="0" '
          'rgba="0.9 0.7 0.2 0.8"/>')
    for i in range(m):
        w(f'      <site name="platform_{i}" pos="{_vec(platform[i])}" size="{SITE_SIZE}" '
          'rgba="1 0 0 1"/>')
    w("    </body>")
    w("  </worldbody>")
    # springs for cables on simulated winches: a validated scenario has `winches` exactly
    # when its cable model has them (elastic); catenary cables export as straight tendons
    elastic = robot.winches is not None
    lengths = cable_lengths_pulley(pose, base, platform,
                                   InterferenceModel.from_scenario(scenario).pulleys)
    w("  <tendon>")
    for i, cable in enumerate(robot.cables):
        start = f"exit_{i}" if exits is not None and cable.pulley is not None else f"anchor_{i}"
        spring = ""
        if elastic:
            EA = cable.EA if cable.EA is not None else robot.cable_model.EA
            c = cable.damping if cable.damping is not None else robot.cable_model.damping
            L0 = float(lengths[i])
            spring = (f' stiffness="{_num(EA / L0)}" damping="{_num(c / L0)}" '
                      f'springlength="0 {_num(L0)}"')
        w(f'    <spatial name="cable_{i}" width="0.005"{spring}>'
          f'<site site="{start}"/><site site="platform_{i}"/></spatial>')
    w("  </tendon>")
    w("  <actuator>")
    for i in range(m):
        rng = f"{_num(tmin[i])} {_num(tmax[i])}"
        w(f'    <motor name="tension_{i}" tendon="cable_{i}" gear="-1" ctrlrange="{rng}" '
          f'forcerange="{rng}"/>')
    w("  </actuator>")
    w("</mujoco>")
    return "\n".join(lines) + "\n"


def qpos_of_pose(pose: Any) -> FloatArray:
    """MuJoCo ``qpos`` (7,) of the free joint for a cdpr pose (6,) (m, rad)."""
    p = np.asarray(pose, dtype=float)
    return np.concatenate([p[:3], quaternion_wxyz(p[3:])])


def pose_of_qpos(qpos: Any, reference: Any = (0.0, 0.0, 0.0)) -> FloatArray:
    """cdpr pose (6,) of MuJoCo's free-joint ``qpos`` (7,); Euler angles (R = Rz Ry Rx) on
    the branch nearest ``reference`` (3,) for phi_x and phi_z."""
    q = np.asarray(qpos, dtype=float)
    w_, x, y, z = q[3:7] / np.linalg.norm(q[3:7])
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w_), 2 * (x * z + y * w_)],
                  [2 * (x * y + z * w_), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w_)],
                  [2 * (x * z - y * w_), 2 * (y * z + x * w_), 1 - 2 * (x * x + y * y)]])
    phi = np.array([math.atan2(R[2, 1], R[2, 2]),
                    math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0])),
                    math.atan2(R[1, 0], R[0, 0])])
    ref = np.asarray(reference, dtype=float)
    for a in (0, 2):
        phi[a] += 2 * math.pi * round((ref[a] - phi[a]) / (2 * math.pi))
    return np.concatenate([q[:3], phi])


SCENARIO_SUFFIXES = (".yaml", ".yml")
"""Inputs of ``cdpr export`` that are scenarios (exported as MJCF), not results files."""
