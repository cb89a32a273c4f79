"""Catenary cables in the dynamics (``robot.cable_model: {type: catenary, mass_per_length,
EA}``): a quasi-static elastic catenary on ideal winches.

Model
-----
Each cable is at every instant the elastic catenary (:mod:`cdpr_cli.model.catenary`)
between its anchor ``C_i`` and its platform point ``D_i``, for its current unstrained
length ``L0_i``: it pulls the platform with ``H e_h + V e_z`` (Newton on Irvine's two
span equations, warm-started from the last solve), so the force's direction leans from
the chord by the sag and its size changes with the platform's motion through the cable's
(sag and axial) stiffness.

The winches are ideal length servos updated once per control period: at sample ``t_k``
each winch sets ``L0_i`` to the length whose catenary, at the platform's pose at
``t_k``, has the platform-end tension the allocator asked for (clipped to
``[0, max]``); ``L0`` is then held over ``[t_k, t_k+1)``, while the platform moves and
the cable forces follow. The applied tension recorded at ``t_k`` is the catenary's at
that instant (the request, unless no catenary has it: below the least tension that can
hold the cable's own weight between the two points, the winch keeps its last length).
A request of 0 N also keeps the last length (a winch does not pay out a slack cable).

Why no drum dynamics (``robot.winches`` is refused): the elastic model's tension loop and
drum are a separate study, and an ideal winch keeps the catenary's effect (directions,
sag stiffness) apart from the drive's.

Assumptions (quasi-static): the cable's own inertia and waves are ignored. That holds
when its mass is small against the platform's and its lowest natural frequencies are
far above the control bandwidth (see ``docs/plant-models.md``, *Catenary cables*, for
CoGiRo's numbers). Moments are taken about the platform origin (centre of mass at the
origin, no swivel pulleys).

Integration: the platform's model (``paper``: X, V; ``rigid_body``: x, q, v, omega) by RK4
over the control period in ``simulation.substeps`` steps, the cable forces re-solved at
every stage.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.catenary import OK, end_force, plane_of, tension_state
from cdpr_cli.model.dynamics import acceleration_into
from cdpr_cli.model.geometry import rotation_into
from cdpr_cli.plant.base import Plant, rk4_finish_into, rk4_stage_into
from cdpr_cli.plant.elastic import Cables, lengths_rates_into
from cdpr_cli.plant.registry import CATENARY, RIGID_BODY
from cdpr_cli.plant.rigid_body import (
    normalise_quaternion,
    platform_state_into,
    platform_state_out,
    pose_of_state_into,
    rhs_given_w,
)

if TYPE_CHECKING:
    from cdpr_cli.scenario.models import Scenario

FloatArray = NDArray[np.float64]

NP = 13  # platform part of the integrator state (paper uses the first 12)


class CatenaryWork(NamedTuple):
    """Scratch space of the catenary step (each cable model has its own: numba increfs every
    array of a tuple passed to a kernel, on every call)."""

    W: FloatArray  # (6, m) wrench matrix of the sagged directions
    R: FloatArray  # (3, 3)
    f: FloatArray  # (6,)
    pose: FloatArray  # (6,) stage pose
    tau: FloatArray  # (m,) stage tensions, N
    tau_d: FloatArray  # (m,) requested tensions the winches set the lengths for, N
    xs: FloatArray  # (6,)
    z: FloatArray  # (13 + 2m,) platform state (the first 13 are used)
    zs: FloatArray
    kz: FloatArray  # (4, 13 + 2m)
    # unstrained lengths (m) set by the winches and the last end forces H, V (N, Newton's
    # warm start), kept between periods
    cat: FloatArray  # (3, m)
    buf: FloatArray  # (9,) scratch of the catenary solves


def make_work(m: int) -> CatenaryWork:
    """Scratch space for a robot with ``m`` cables."""
    n = NP + 2 * m
    return CatenaryWork(np.zeros((6, m)), np.zeros((3, 3)), np.zeros(6), np.zeros(6),
                        np.zeros(m), np.zeros(m), np.zeros(6), np.zeros(n), np.zeros(n),
                        np.zeros((4, n)), np.zeros((3, m)), np.zeros(9))


def build_catenary(scenario: Scenario, plant: Plant) -> Cables:
    """Kernel parameters of catenary cables: EA (N) and weight per length (N/m) per cable.

    Raises ScenarioError when ``simulation.substeps`` is too few for the platform's
    mode on its cables (the rule of :data:`~cdpr_cli.plant.cables.SUBSTEP_RULE`, with
    the straight cable's ``EA / L`` at the initial pose, an upper bound of the
    catenary's axial stiffness).
    """
    from cdpr_cli.model.geometry import cable_lengths
    from cdpr_cli.plant.cables import cable_EA, require_substeps

    robot = scenario.robot
    model = robot.cable_model
    m = len(robot.cables)
    EA = cable_EA(robot)
    g = float(np.linalg.norm(np.asarray(scenario.gravity, dtype=float)))
    mu = float(model.mass_per_length or 0.0)
    L = cable_lengths(np.array(scenario.initial.pose, dtype=float), plant.base, plant.platform)
    z = np.zeros(m)
    cab = Cables(CATENARY, EA, z.copy(), L.copy(), 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
                 0.0, True, np.full(m, mu * g))
    require_substeps(scenario, math.sqrt(float(np.sum(EA / L)) / plant.mass),
                     "the catenary cables: the platform's fastest mode on them")
    return cab


@numba.njit(cache=True, inline="always")
def _up_of(gravity: FloatArray, up: FloatArray) -> None:
    n = np.sqrt(gravity[0] ** 2 + gravity[1] ** 2 + gravity[2] ** 2)
    for a in range(3):
        up[a] = -gravity[a] / n


@numba.njit(cache=True, inline="always")
def catenary_forces(plant: Plant, cab: Cables, pose: FloatArray, wk: CatenaryWork,
                    tau: FloatArray, set_length: bool, target: FloatArray) -> None:
    """The cables' pull at ``pose``: tensions ``tau`` (N, platform end) and ``wk.W`` (6, m)
    of their unit directions and moments about the platform origin.

    With ``set_length`` the winches first set ``wk.cat[0]`` (unstrained lengths, m) to
    the catenary whose platform-end tension is ``target`` (N) at this pose, where one
    exists and ``target > 0``.
    """
    W, R, cat, up = wk.W, wk.R, wk.cat, wk.f
    rotation_into(pose[3:6], R)
    _up_of(plant.gravity, up)
    base, platform, buf = plant.base, plant.platform, wk.buf
    for i in range(tau.shape[0]):
        p0, p1, p2 = platform[i, 0], platform[i, 1], platform[i, 2]
        r0 = R[0, 0] * p0 + R[0, 1] * p1 + R[0, 2] * p2
        r1 = R[1, 0] * p0 + R[1, 1] * p1 + R[1, 2] * p2
        r2 = R[2, 0] * p0 + R[2, 1] * p1 + R[2, 2] * p2
        span, h, e0, e1, e2 = plane_of(base[i, 0], base[i, 1], base[i, 2], pose[0] + r0,
                                    pose[1] + r1, pose[2] + r2, up)
        w, EA = cab.weight[i], cab.EA[i]
        solved = False
        if set_length and target[i] > 0.0:
            H, V, L0, st = tension_state(span, h, target[i], w, EA, cat[1, i], cat[2, i],
                                         cat[0, i], buf)
            if st != OK and cat[0, i] > 0.0:  # a warm start far off: retry from straight
                H, V, L0, st = tension_state(span, h, target[i], w, EA, 0.0, 0.0, 0.0, buf)
            if st == OK:
                cat[0, i] = L0
                cat[1, i] = H
                cat[2, i] = V
                solved = True
        if solved:
            # the winch met the request: sqrt(H^2 + V^2) is target[i] to Newton's 1e-13
            t = target[i]
        else:
            if cat[0, i] <= 0.0:  # no length yet (first request 0 N): the chord
                cat[0, i] = np.sqrt(span * span + h * h)
            H, V, st, _ = end_force(span, h, cat[0, i], w, EA, cat[1, i], cat[2, i], buf)
            if st != OK:
                H, V, st, _ = end_force(span, h, cat[0, i], w, EA, 0.0, 0.0, buf)
            if st == OK:
                cat[1, i] = H
                cat[2, i] = V
            else:  # slack (weightless and too long) or unsolved: no pull
                H, V = 0.0, 0.0
            t = np.sqrt(H * H + V * V)
        tau[i] = t
        n = np.sqrt(H * H + V * V)
        if n > 0.0:
            d0 = (H * e0 + V * up[0]) / n
            d1 = (H * e1 + V * up[1]) / n
            d2 = (H * e2 + V * up[2]) / n
        else:
            d0, d1, d2 = 0.0, 0.0, 0.0
        W[0, i], W[1, i], W[2, i] = d0, d1, d2
        W[3, i] = r1 * d2 - r2 * d1
        W[4, i] = r2 * d0 - r0 * d2
        W[5, i] = r0 * d1 - r1 * d0


@numba.njit(cache=True, inline="always")
def _rhs(plant: Plant, cab: Cables, z: FloatArray, H: FloatArray, wk: CatenaryWork,
         dz: FloatArray) -> None:
    pose, tau, R = wk.pose, wk.tau, wk.R
    rigid = plant.model == RIGID_BODY
    if rigid:
        pose_of_state_into(z, R, pose)
    else:
        for a in range(6):
            pose[a] = z[a]
    catenary_forces(plant, cab, pose, wk, tau, False, tau)
    if rigid:
        pose_of_state_into(z, R, pose)  # R again: catenary_forces overwrote the scratch
        rhs_given_w(plant.mass, plant.gravity, plant.inertia, plant.inertia_inv, z, tau, H,
                    wk.W, R, wk.xs, dz)
    else:
        for a in range(6):
            dz[a] = z[6 + a]
        acceleration_into(plant.mass, plant.inertia, plant.inertia_inv, plant.gravity, wk.W,
                          tau, H, z[6:12], wk.xs, dz[6:12])
        dz[12] = 0.0


@numba.njit(cache=True, **NO_REFCOUNTS)
def step_kernel(plant: Plant, cab: Cables, X: FloatArray, V: FloatArray, tau: FloatArray,
                H: FloatArray, dt: float, substeps: int, wk: CatenaryWork) -> None:
    """Advance the platform (``X``, ``V``) by ``dt`` (s) in ``substeps`` RK4 steps on
    catenary cables of the unstrained lengths ``wk.cat[0]`` (set by
    :func:`record_kernel`); ``tau`` is not read, ``H`` (6,) is held."""
    z, zs, k = wk.z, wk.zs, wk.kz
    rigid = plant.model == RIGID_BODY
    platform_state_into(rigid, X, V, z)
    h = dt / substeps
    for _ in range(substeps):
        for stage in range(4):
            rk4_stage_into(z, k, stage, h, NP, zs)
            _rhs(plant, cab, zs, H, wk, k[stage])
        rk4_finish_into(z, k, h, NP)
        if rigid:
            normalise_quaternion(z)
    platform_state_out(rigid, z, X, V, wk.R)


@numba.njit(cache=True, **NO_REFCOUNTS)
def record_kernel(plant: Plant, cab: Cables, X: FloatArray, V: FloatArray,
                  applied: FloatArray, rec: Any, i: int, wk: CatenaryWork) -> None:
    """Sample ``i``: the winches set the unstrained lengths for the clipped request in
    ``applied`` at the true pose ``X``; ``applied`` becomes the catenaries' platform-end
    tensions now; chord lengths, their rates and the angular velocity are recorded."""
    lengths_rates_into(X, V, plant.base, plant.platform, rec.cable_length, rec.cable_velocity,
                       rec.angular_velocity, i)
    pose = wk.pose
    for a in range(6):
        pose[a] = X[a]
    target = wk.tau_d
    for j in range(applied.shape[0]):
        target[j] = applied[j]
    catenary_forces(plant, cab, pose, wk, applied, True, target)
    rest = rec.rest_length[i]
    for j in range(applied.shape[0]):
        rest[j] = wk.cat[0, j]



def static_state(poses: Any, base: Any, platform: Any, wrench: Any, mass_per_length: Any,
                 EA: Any, tension_min: Any, tension_max: Any, *, gravity: Any,
                 method: str = "bvls", options: dict[str, Any] | None = None) -> Any:
    """Sag-aware static inverse kinematics: at each pose, the tensions the allocator
    ``method`` gives for ``wrench`` through the sagged cables' own directions, and the
    unstrained lengths that hold the platform there under them.

    The tensions and the directions depend on each other; they are iterated to a fixed
    point by :func:`cdpr_cli.model.catenary.static_fixed_point`.

    Parameters
    ----------
    poses : (K, 6) array
        Poses, m and rad.
    base, platform : (m, 3) arrays
        Anchors (world frame) and platform points (platform frame), m.
    wrench : (6,) or (K, 6) array
        Wrench the cables must produce, N and N m (``-P`` for statics).
    mass_per_length, EA : scalar or (m,) arrays
        kg/m and N.
    tension_min, tension_max : scalar or (m,) arrays
        Bounds of the platform-end tensions, N.
    gravity : (3,) array
        m/s^2.
    method : str
        Allocator (registry name).
    options : dict, optional
        The allocator's options.

    Returns
    -------
    cdpr_cli.model.catenary.FixedPoint
    """
    from cdpr_cli.allocation.batch import allocate_batch
    from cdpr_cli.model.catenary import static_fixed_point

    opts = dict(options or {})

    def allocate(W: FloatArray, U: FloatArray) -> FloatArray:
        tau = allocate_batch(method, W, U, tension_min, tension_max, **opts).tension
        return np.asarray(tau, dtype=np.float64)

    return static_fixed_point(poses, base, platform, wrench, mass_per_length, EA, allocate,
                              gravity=gravity)
