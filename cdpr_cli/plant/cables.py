"""Build the cable and winch kernel parameters of a scenario (:mod:`cdpr_cli.plant.elastic`).

Elastic cables start pre-tensioned: the rest lengths ``L0(0)`` are those at which the
cables exert, at ``initial.pose``, the tensions the scenario's allocator gives for the
static wrench ``-P = [-m g; 0]``, so the platform starts in static equilibrium.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from cdpr_cli.errors import Issue, ScenarioError

if TYPE_CHECKING:
    from cdpr_cli.plant.base import Plant
    from cdpr_cli.plant.elastic import Cables
    from cdpr_cli.scenario.models import Scenario

SUBSTEP_RULE = 0.5
"""Largest ``h * w_max`` allowed, h the RK4 step (s), w_max the fastest cable/winch mode
(rad/s, :func:`~cdpr_cli.plant.elastic.fastest_mode`). RK4 is stable up to 2.8 but damps
an undamped oscillation by ~(h w)^6/144 per step, i.e. 2 pi (h w)^5/144 per cycle: 4.4 %
at h w = 1, 0.14 % at 0.5, a tenth of the default cable damping's ~12 % per cycle."""


def static_tensions(scenario: Scenario, plant: Plant, method: str,
                    options: dict[str, Any]) -> np.ndarray:
    """Tensions (m,) in N the allocator gives for ``-P`` at ``initial.pose``, clipped to bounds
    (the free rows of a motion pattern: the joint carries the others)."""
    from cdpr_cli.allocation.batch import allocate_batch
    from cdpr_cli.model.geometry import wrench_matrix

    pose = np.array(scenario.initial.pose, dtype=float)
    W = wrench_matrix(pose, plant.base, plant.platform)
    U = np.zeros(6)
    U[:3] = -plant.mass * plant.gravity
    free = list(scenario.robot.motion.pattern().free)  # a motion pattern's rows only
    W, U = W[free], U[free]
    lo, hi = scenario.robot.tension.bounds(len(plant.base))
    # one problem, with no step before it: the allocator's rate limit does not apply
    single = {k: v for k, v in options.items() if k != "max_rate"}
    res = allocate_batch(method, W[None], U[None], lo, hi, **single)
    return np.clip(res.tension[0], 0.0, np.array(hi, dtype=float))


BANDWIDTH_FACTOR = 4.0
"""The cascaded tension loop's default bandwidth, in units of the platform's fastest mode
on its cables. A tension loop of bandwidth w_c leaves a force error ``(k / w_c^2) L_ddot``
per cable (k = EA/L), so the platform moves as if its mass matrix M had grown by
``K / w_c^2`` (K = W diag(k) W^T); with ``w_c = 4 w_p``, ``w_p^2`` the largest eigenvalue of
``M^-1 K``, that is at most 1/16 of M in any direction."""


def platform_mode(scenario: Scenario, plant: Plant, stiffness: np.ndarray) -> float:
    """The platform's fastest mode on its cables (rad/s) at ``initial.pose``:
    ``sqrt(max eig(M^-1 K))``, ``K = W diag(stiffness) W^T`` (stiffness in N/m per cable),
    ``M = diag(m I, R I_p R^T)`` about the platform origin (the centre-of-mass offset and
    the geometric stiffness of the tensions are left out: both are small beside EA/L)."""
    import scipy.linalg

    from cdpr_cli.model.geometry import rotation_matrix, wrench_matrix

    pose = np.array(scenario.initial.pose, dtype=float)
    W = wrench_matrix(pose, plant.base, plant.platform)
    K = W @ np.diag(stiffness) @ W.T
    R = rotation_matrix(pose[3:6])
    M = np.zeros((6, 6))
    M[:3, :3] = plant.mass * np.eye(3)
    M[3:, 3:] = R @ plant.inertia @ R.T
    free = list(scenario.robot.motion.pattern().free)  # a motion pattern's free rows
    K, M = K[np.ix_(free, free)], M[np.ix_(free, free)]
    return float(np.sqrt(np.max(scipy.linalg.eigh(K, M, eigvals_only=True))))


def build_cables(scenario: Scenario, plant: Plant, method: str,
                 options: dict[str, Any]) -> Cables:
    """Kernel parameters of the scenario's cables; raises ScenarioError when
    ``simulation.substeps`` is too few for the elastic cable mode."""
    from cdpr_cli.model.geometry import cable_lengths
    from cdpr_cli.plant.elastic import (
        CASCADED,
        PD_LAW,
        Cables,
        default_kd,
        fastest_mode,
        ideal_cables,
        rest_lengths,
    )
    from cdpr_cli.plant.registry import CATENARY, ELASTIC, get_cable_model

    robot = scenario.robot
    m = len(robot.cables)
    code = get_cable_model(robot.cable_model.type).code
    if code == CATENARY:
        from cdpr_cli.plant.catenary import build_catenary

        return build_catenary(scenario, plant)
    if code != ELASTIC:
        return ideal_cables(m)
    w = robot.winches
    assert w is not None  # the model validator requires winches with elastic cables
    model = robot.cable_model
    EA = cable_EA(robot)
    damping = np.array([c.damping if c.damping is not None else model.damping
                        for c in robot.cables], dtype=float)
    L = cable_lengths(np.array(scenario.initial.pose, dtype=float), plant.base, plant.platform)
    rest0 = rest_lengths(EA, L, static_tensions(scenario, plant, method, options))
    r = float(w.drum_radius)
    kd = (float(w.tension_kd) if w.tension_kd is not None
          else default_kd(EA, rest0, r, float(w.inertia), float(w.tension_kp)))
    loop, bandwidth, zeta = PD_LAW, 0.0, 0.0
    if w.tension_loop == "cascaded":
        loop, zeta = CASCADED, float(w.damping_ratio)
        bandwidth = (float(w.bandwidth) if w.bandwidth is not None
                     else BANDWIDTH_FACTOR * platform_mode(scenario, plant, EA / L))
    cab = Cables(ELASTIC, EA, damping, rest0, r, float(w.inertia), float(w.viscous_friction),
                 float(w.coulomb_friction), float(w.coulomb_smoothing), float(w.torque_max),
                 float(w.speed_max) / r, float(w.tension_kp), kd, bool(w.locked), np.zeros(m),
                 loop, bandwidth, zeta)
    require_substeps(scenario, fastest_mode(cab, plant.mass), "the elastic cables: their "
                     "fastest mode")
    return cab


def cable_EA(robot: Any) -> np.ndarray:
    """Axial stiffness EA (N) of each cable of ``robot``: its own, else the cable model's."""
    model = robot.cable_model
    return np.array([c.EA if c.EA is not None else model.EA for c in robot.cables], dtype=float)


def require_substeps(scenario: Scenario, rate: float, what: str) -> None:
    """Raise ScenarioError (at ``simulation.substeps``) unless the RK4 substep ``h`` resolves
    the mode of ``rate`` (rad/s) by :data:`SUBSTEP_RULE`; ``what`` names the mode."""
    h = scenario.simulation.dt / scenario.simulation.substeps
    if h * rate > SUBSTEP_RULE:
        need = math.ceil(scenario.simulation.dt * rate / SUBSTEP_RULE)
        raise ScenarioError([Issue(
            scenario.name, 0, 0, "simulation.substeps",
            f"{scenario.simulation.substeps} RK4 substeps are too few for {what} is "
            f"{rate:.4g} rad/s and h * w must be <= {SUBSTEP_RULE:g}; use substeps >= {need} "
            "(or a smaller dt)")])
