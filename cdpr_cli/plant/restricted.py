"""The plant of a motion pattern: the paper's dynamics restricted to the free coordinates.

With the selection matrix ``S`` (n x 6) of :mod:`cdpr_cli.model.motion` and the locked
coordinates held (their rates and accelerations zero), the free coordinates obey

``(S A S^T) qdd = S (W tau + P + H - Q(Xd) Xd)``,

the rows of the locked coordinates being carried by the joint that holds them. With the
centre of mass at the platform origin (the only case a pattern accepts) ``A`` is
``diag(m I3, T)``, so ``S A S^T`` is the mass for each free translation and the block of
``T`` of the free rotations: the step below is the 6-DOF stage of
:mod:`cdpr_cli.plant.base` with ``T^-1`` replaced by the inverse of that block and the
locked rows zeroed.

For ``1R2T``, ``2T`` and ``3T`` this is also the exact rigid-body (Newton-Euler)
dynamics: a platform rotating about one fixed axis has ``omega = phi_dot e`` exactly,
``(R T R^T)_ee = T_ee`` for rotations about ``e``, and the gyroscopic moment
``omega x (T omega)`` is normal to ``e`` (carried by the joint). On those patterns both
models run the steps of :mod:`cdpr_cli.plant.fixed_axis` (the same arithmetic on the free
rows only, bit-identical to :func:`kernel`); :func:`kernel` is the paper model's step on
``3R``, and the reference those steps are tested against. For ``3R`` the paper's model takes
the Euler rates as the angular velocity; ``rigid_body`` on ``3R`` is
:func:`rigid_kernel`: the Newton-Euler step of :mod:`cdpr_cli.plant.rigid_body` with the
translation held (the centre of mass is the fixed centre, so the joint's reaction force
carries the force rows and exerts no moment about it).

Elastic cables on winches (:func:`elastic_kernel`) integrate the restricted platform
with the winch states of :mod:`cdpr_cli.plant.elastic` in one RK4 step, the cable tensions
re-evaluated at every stage.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from cdpr_cli.jit import NO_REFCOUNTS
from cdpr_cli.model.dynamics import acceleration_into, com_wrench_into
from cdpr_cli.model.geometry import cable_wrench_into
from cdpr_cli.plant.base import (
    Plant,
    make_rk4_work,
    rk4_pair_finish_into,
    rk4_pair_stage_into,
)
from cdpr_cli.plant.elastic import ElasticWork, elastic_step
from cdpr_cli.plant.elastic import make_work as make_elastic_work
from cdpr_cli.plant.elastic import record_kernel as elastic_record_kernel
from cdpr_cli.plant.registry import RIGID_BODY
from cdpr_cli.plant.rigid_body import (
    RigidWork,
    rigid_body_step,
)
from cdpr_cli.plant.rigid_body import make_work as make_rigid_work

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


class RestrictedWork(NamedTuple):
    """Scratch space of the restricted step: the fields of the paper model's RK4 scratch
    (:class:`~cdpr_cli.plant.base.Rk4Work`) and the pattern's tables of :func:`tables`
    (constant over a run), in one flat tuple (a nested one costs a refcount pair per
    array each time it is read)."""

    W: FloatArray  # (6, m)
    R: FloatArray  # (3, 3)
    f: FloatArray  # (6,)
    kx: FloatArray  # (4, 6) stage velocities
    kv: FloatArray  # (4, 6) stage accelerations
    xs: FloatArray  # (6,) stage pose
    vs: FloatArray  # (6,) stage velocity
    free: FloatArray  # (6,) 1 for a free pose coordinate, 0 for a locked one
    rot_inv: FloatArray  # (3, 3) inverse of the free rotations' inertia block, 0 elsewhere


def make_work(m: int, free: FloatArray, rot_inv: FloatArray) -> RestrictedWork:
    """Scratch space for a robot with ``m`` cables and a pattern's tables (:func:`tables`)."""
    rk4 = make_rk4_work(m)
    return RestrictedWork(rk4.W, rk4.R, rk4.f, rk4.kx, rk4.kv, rk4.xs, rk4.vs,
                          np.asarray(free, dtype=np.float64),
                          np.asarray(rot_inv, dtype=np.float64))


def tables(free: tuple[int, ...], inertia: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(free mask (6,), rot_inv (3, 3))`` of a pattern's free coordinates ``free`` for a
    platform of inertia ``inertia`` (3x3, kg m^2, about the centre of mass)."""
    mask = np.zeros(6)
    mask[list(free)] = 1.0
    rot = [i - 3 for i in free if i >= 3]
    rot_inv = np.zeros((3, 3))
    if rot:
        T = np.asarray(inertia, dtype=float)
        rot_inv[np.ix_(rot, rot)] = np.linalg.inv(T[np.ix_(rot, rot)])
    return mask, rot_inv


@numba.njit(cache=True, **NO_REFCOUNTS)
def kernel(plant: Plant, cab: Any, X: FloatArray, V: FloatArray, tau: FloatArray,
           H: FloatArray, dt: float, substeps: int, wk: RestrictedWork) -> None:
    """Advance pose ``X`` (m, rad) and rate ``V`` by one control period ``dt`` (s) in
    ``substeps`` RK4 steps (tensions ``tau`` in N and ``H`` held), the locked coordinates
    of ``wk.free`` held: the plant step of any motion pattern other than ``3R3T`` (bound
    on ``3R``; ``1R2T``, ``2T`` and ``3T`` bind the equivalent, shorter steps of
    :mod:`cdpr_cli.plant.fixed_axis`)."""
    h = dt / substeps
    # Tuple fields are read once and the four stages run in this body, not in a helper
    # (as in cdpr_cli.plant.base.rk4_step): numba increfs every array of a tuple each time
    # it is read or bound to an argument.
    mass, inertia, gravity = plant.mass, plant.inertia, plant.gravity
    base, platform, pulleys = plant.base, plant.platform, plant.pulleys
    W, R, f, kx, kv, xs, vs = wk.W, wk.R, wk.f, wk.kx, wk.kv, wk.xs, wk.vs
    rot_inv, free = wk.rot_inv, wk.free
    for _ in range(substeps):
        for stage in range(4):
            rk4_pair_stage_into(X, V, kx, kv, stage, h, xs, vs)
            cable_wrench_into(xs, base, platform, pulleys, W, R)
            acceleration_into(mass, inertia, rot_inv, gravity, W, tau, H, vs, f, kv[stage])
            for a in range(6):
                kv[stage, a] *= free[a]
                kx[stage, a] = vs[a]
        rk4_pair_finish_into(X, V, kx, kv, h)


class RestrictedComWork(NamedTuple):
    """Scratch space of :func:`com_kernel`: the RK4 stages, the 6x6 mass matrix about the
    platform origin and the pattern's free coordinates."""

    W: FloatArray  # (6, m)
    R: FloatArray  # (3, 3)
    f: FloatArray  # (6,) cable and disturbance wrench
    b: FloatArray  # (6,) velocity and gravity terms
    zero: FloatArray  # (6,) zeros
    M: FloatArray  # (6, 6)
    A: FloatArray  # (n, n + 1) the free rows' augmented system
    kx: FloatArray  # (4, 6)
    kv: FloatArray  # (4, 6)
    xs: FloatArray  # (6,)
    vs: FloatArray  # (6,)
    idx: IntArray  # (n,) free coordinates


def make_com_work(m: int, free: tuple[int, ...]) -> RestrictedComWork:
    """Scratch space of :func:`com_kernel` for ``m`` cables and free coordinates ``free``."""
    n = len(free)
    return RestrictedComWork(np.zeros((6, m)), np.zeros((3, 3)), np.zeros(6), np.zeros(6),
                             np.zeros(6), np.zeros((6, 6)), np.zeros((n, n + 1)),
                             np.zeros((4, 6)), np.zeros((4, 6)), np.zeros(6), np.zeros(6),
                             np.array(free, dtype=np.int64))


@numba.njit(cache=True, inline="always")
def com_mass_matrix_into(mass: float, inertia: FloatArray, R: FloatArray, com: FloatArray,
                         M: FloatArray) -> None:
    """The paper model's mass matrix about the platform origin O with the centre of mass
    at ``r = R com`` (m): ``[[m I, -m [r]x], [m [r]x, T - m [r]x^2]]`` (6x6), the linear
    part of :func:`cdpr_cli.model.dynamics.com_wrench_into` in the accelerations."""
    r0 = R[0, 0] * com[0] + R[0, 1] * com[1] + R[0, 2] * com[2]
    r1 = R[1, 0] * com[0] + R[1, 1] * com[1] + R[1, 2] * com[2]
    r2 = R[2, 0] * com[0] + R[2, 1] * com[1] + R[2, 2] * com[2]
    # K = [r]x
    K00, K01, K02 = 0.0, -r2, r1
    K10, K11, K12 = r2, 0.0, -r0
    K20, K21, K22 = -r1, r0, 0.0
    K = ((K00, K01, K02), (K10, K11, K12), (K20, K21, K22))
    for i in range(3):
        for j in range(3):
            M[i, j] = mass if i == j else 0.0
            M[i, 3 + j] = -mass * K[i][j]
            M[3 + i, j] = mass * K[i][j]
            kk = K[i][0] * K[0][j] + K[i][1] * K[1][j] + K[i][2] * K[2][j]
            M[3 + i, 3 + j] = inertia[i, j] - mass * kk


@numba.njit(cache=True, **NO_REFCOUNTS)
def com_kernel(plant: Plant, cab: Any, X: FloatArray, V: FloatArray, tau: FloatArray,
               H: FloatArray, dt: float, substeps: int, wk: RestrictedComWork) -> None:
    """The restricted paper model with the centre of mass off the platform origin
    (``robot.platform.com``): at each RK4 stage ``(S M S^T) qdd = S (W tau + H - b)``,
    ``M`` (:func:`com_mass_matrix_into`) and ``b = U(0)`` of
    :func:`cdpr_cli.model.dynamics.com_wrench_into` (the wrench needed for zero
    acceleration: centripetal, gyroscopic and gravity terms) at the stage state, solved by
    Gaussian elimination with partial pivoting; the locked coordinates are held."""
    h = dt / substeps
    mass, inertia, gravity, com = plant.mass, plant.inertia, plant.gravity, plant.com
    base, platform, pulleys = plant.base, plant.platform, plant.pulleys
    W, R, f, b, zero, M, A = wk.W, wk.R, wk.f, wk.b, wk.zero, wk.M, wk.A
    kx, kv, xs, vs, idx = wk.kx, wk.kv, wk.xs, wk.vs, wk.idx
    n = idx.shape[0]
    m = tau.shape[0]
    for _ in range(substeps):
        for stage in range(4):
            rk4_pair_stage_into(X, V, kx, kv, stage, h, xs, vs)
            cable_wrench_into(xs, base, platform, pulleys, W, R)  # R: rotation at xs
            for a in range(6):
                s = H[a]
                for j in range(m):
                    s += W[a, j] * tau[j]
                f[a] = s
            com_wrench_into(mass, inertia, gravity, com, R, vs, zero, b)
            com_mass_matrix_into(mass, inertia, R, com, M)
            for r in range(n):
                for c2 in range(n):
                    A[r, c2] = M[idx[r], idx[c2]]
                A[r, n] = f[idx[r]] - b[idx[r]]
            _solve_augmented(A, n)
            for a in range(6):
                kv[stage, a] = 0.0
                kx[stage, a] = vs[a]
            for r in range(n):
                kv[stage, idx[r]] = A[r, n]
        rk4_pair_finish_into(X, V, kx, kv, h)


@numba.njit(cache=True, inline="always")
def _solve_augmented(A: FloatArray, n: int) -> None:
    """Solve ``A[:, :n] x = A[:, n]`` in place (the solution left in ``A[:, n]``) by
    Gaussian elimination with partial pivoting (n <= 6; the mass matrix is positive
    definite)."""
    for k in range(n):
        p = k
        for r in range(k + 1, n):
            if abs(A[r, k]) > abs(A[p, k]):
                p = r
        if p != k:
            for c in range(n + 1):
                A[k, c], A[p, c] = A[p, c], A[k, c]
        for r in range(k + 1, n):
            q = A[r, k] / A[k, k]
            for c in range(k, n + 1):
                A[r, c] -= q * A[k, c]
    for k in range(n - 1, -1, -1):
        s = A[k, n]
        for c in range(k + 1, n):
            s -= A[k, c] * A[c, n]
        A[k, n] = s / A[k, k]


class RestrictedRigidWork(NamedTuple):
    """Scratch space of :func:`rigid_kernel` (``rigid_body`` on ``3R``)."""

    rigid: RigidWork


class RestrictedElasticWork(NamedTuple):
    """Scratch space of :func:`elastic_kernel`: the elastic step's scratch (its winch
    state persists between control periods) and the pattern's tables."""

    elastic: ElasticWork
    free: FloatArray  # (6,) 1 for a free pose coordinate, 0 for a locked one
    rot_inv: FloatArray  # (3, 3) inverse of the free rotations' inertia block, 0 elsewhere


def make_pattern_work(plant_code: int, cable_code: int, m: int, free: tuple[int, ...],
                      inertia: FloatArray, com_offset: bool = False) -> Any:
    """The scratch space of the plant step that the run plan binds
    (:meth:`cdpr_cli.sim.plan.RunPlan.binding`) for a pattern's free coordinates
    ``free``, a dynamics model and a cable model (their codes, of
    :mod:`cdpr_cli.plant.registry`), ``m`` cables, the inertia (3x3, kg m^2) and whether
    the centre of mass is off the platform origin."""
    from cdpr_cli.plant.registry import ELASTIC, PLANTS

    mask, rot_inv = tables(free, inertia)
    if com_offset:
        return make_com_work(m, free)
    if cable_code == ELASTIC:
        return RestrictedElasticWork(make_elastic_work(m, mask), mask, rot_inv)
    rotations = len([i for i in free if i >= 3])
    if plant_code == RIGID_BODY and rotations == 3:
        return RestrictedRigidWork(make_rigid_work(m))
    spec = next(p for p in PLANTS if p.code == plant_code)
    if rotations == 0 and spec.point_kernel:
        from cdpr_cli.plant.fixed_axis import make_point_work

        return make_point_work(free)
    if rotations == 1 and spec.planar_kernel:
        from cdpr_cli.plant.fixed_axis import make_planar_work

        return make_planar_work(free, rot_inv)
    return make_work(m, mask, rot_inv)


@numba.njit(cache=True, **NO_REFCOUNTS)
def rigid_kernel(plant: Plant, cab: Any, X: FloatArray, V: FloatArray, tau: FloatArray,
                 H: FloatArray, dt: float, substeps: int, wk: RestrictedRigidWork) -> None:
    """``rigid_body`` on ``3R``: the Newton-Euler step of
    :func:`cdpr_cli.plant.rigid_body.rigid_body_step` (quaternion state, world angular
    velocity, gyroscopic term) with the position ``X[:3]`` held (its rates zero)."""
    rigid_body_step(plant, X, V, tau, H, dt, substeps, wk.rigid, True)


@numba.njit(cache=True, **NO_REFCOUNTS)
def elastic_kernel(plant: Plant, cab: Any, X: FloatArray, V: FloatArray, tau: FloatArray,
                   H: FloatArray, dt: float, substeps: int, wk: RestrictedElasticWork) -> None:
    """Elastic cables on winches on a motion pattern: the step of
    :func:`cdpr_cli.plant.elastic.elastic_step` (desired tensions ``wk.elastic.tau_d``,
    set by :func:`elastic_record`; ``tau`` is not read) with the restricted platform:
    ``rigid_body`` on ``3R`` is Newton-Euler with the centre held, every other case the
    restricted paper model (exact rigid-body dynamics for ``1R2T``, ``2T`` and ``3T``,
    module docstring)."""
    ew, free = wk.elastic, wk.free
    rigid = plant.model == RIGID_BODY and free[3] * free[4] * free[5] == 1.0
    inv = plant.inertia_inv if rigid else wk.rot_inv
    elastic_step(plant, cab, X, V, ew.tau_d, H, dt, substeps, ew, inv, rigid, rigid)


@numba.njit(cache=True, **NO_REFCOUNTS)
def elastic_record(plant: Plant, cab: Any, X: FloatArray, V: FloatArray,
                   applied: FloatArray, rec: Any, i: int, wk: RestrictedElasticWork) -> None:
    """:func:`cdpr_cli.plant.elastic.record_kernel` with the scratch of
    :func:`elastic_kernel`."""
    elastic_record_kernel(plant, cab, X, V, applied, rec, i, wk.elastic)
