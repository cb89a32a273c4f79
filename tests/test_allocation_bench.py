"""One bench for every registered allocator (a new allocator is tested by being registered).

On the same random problems of the case 1 robot and of CoGiRo: bounds held where the
registry says so, status bits that tell the truth, feasible iff an LP finds a tension (for
the methods that claim completeness), the cost optimal where claimed (DAQP for the 2-norm,
brute-force vertex enumeration for the LP objectives), continuity along a slowly moving pose,
and agreement of qp, polygon and bvls.
"""

from __future__ import annotations

import itertools
from functools import cache

import numpy as np
import pytest
from scipy.linalg import null_space
from scipy.optimize import linprog

from cdpr_cli.allocation import allocate_batch, allocator_names, get_allocator
from cdpr_cli.allocation.batch import BatchResult
from cdpr_cli.allocation.status import RESIDUAL_RTOL
from cdpr_cli.model.geometry import wrench_matrices

ROBOTS = ("case1", "cogiro")
K_COMPILED, K_PYTHON = 300, 50  # the Python-level methods take ~1 ms a problem
BAND = 1e-4  # N: the LP's best margin must be this clear of 0 for an iff verdict


def _arrays(name: str) -> dict[str, np.ndarray]:
    from cdpr_cli.model.robot import robot_arrays
    from cdpr_cli.scenario.loader import load_scenario
    from tests.conftest import SCENARIOS

    return robot_arrays(load_scenario(SCENARIOS / f"{name}.yaml").model)


@cache
def bench(name: str) -> dict[str, np.ndarray]:
    """Random poses and wrenches (about half reachable), their bounds and LP verdicts.

    case 1: poses in the 2 x 2 x 4 m frame, wrenches around the 98 N weight (sigma 60 N,
    6 N m); CoGiRo: poses within 3 m x 2 m of the home position, wrenches around its
    892 N weight (sigma 800 N, 200 N m), bounds 100-5000 N (scenarios/cogiro.yaml).
    """
    arrays = _arrays(name)
    rng = np.random.default_rng(2024)
    K = K_COMPILED
    if name == "case1":
        poses = np.c_[rng.uniform(0.3, 1.7, (K, 2)), rng.uniform(0.5, 3.5, K),
                      rng.uniform(-0.3, 0.3, (K, 3))]
        U = np.c_[rng.normal(0, 60, (K, 3)) + np.array([0, 0, 98]), rng.normal(0, 6, (K, 3))]
    else:
        poses = np.c_[rng.uniform(-3, 3, K), rng.uniform(-2, 2, K), rng.uniform(1.5, 3.5, K),
                      rng.uniform(-0.1, 0.1, (K, 3))]
        U = np.c_[rng.normal(0, 800, (K, 3)) + np.array([0, 0, 892.4]), rng.normal(0, 200, (K, 3))]
    W = wrench_matrices(poses, arrays["base_points"], arrays["platform_points"])
    lo, hi = arrays["tension_min"], arrays["tension_max"]
    # the LP's best margin t: max t s.t. W tau = U, lo + t <= tau <= hi - t (t < 0: how far
    # from feasible); its sign is the outside verdict on feasibility
    margin = np.empty(K)
    m = W.shape[2]
    for k in range(K):
        A_ub = np.block([[-np.eye(m), np.ones((m, 1))], [np.eye(m), np.ones((m, 1))]])
        r = linprog(np.r_[np.zeros(m), -1.0], A_ub=A_ub, b_ub=np.r_[-lo, hi],
                    A_eq=np.c_[W[k], np.zeros(6)], b_eq=U[k], bounds=[(None, None)] * (m + 1),
                    method="highs", options={"primal_feasibility_tolerance": 1e-10})
        margin[k] = r.x[m] if r.status == 0 else -np.inf
    return {"W": W, "U": U, "lo": lo, "hi": hi, "margin": margin}


@cache
def solve(method: str, name: str) -> BatchResult:
    b = bench(name)
    K = K_COMPILED if get_allocator(method).compiled else K_PYTHON
    return allocate_batch(method, b["W"][:K], b["U"][:K], b["lo"], b["hi"])


def _cases(pred: object = None) -> list[tuple[str, str]]:
    names = [n for n in allocator_names() if pred is None or pred(get_allocator(n))]  # type: ignore[operator]
    return list(itertools.product(names, ROBOTS))


def test_the_bench_mixes_feasible_and_infeasible_problems() -> None:
    for name in ROBOTS:
        margin = bench(name)["margin"]
        assert 0.25 < np.mean(margin > BAND) < 0.75
        assert np.mean(np.abs(margin) < BAND) < 0.02


@pytest.mark.parametrize(("method", "robot_name"), _cases())
def test_bounds_and_status_tell_the_truth(method: str, robot_name: str) -> None:
    b = bench(robot_name)
    res = solve(method, robot_name)
    K = len(res.status)
    W, U, lo, hi = b["W"][:K], b["U"][:K], b["lo"], b["hi"]
    t = res.tension
    assert np.all(np.isfinite(t)) and np.all(res.solve_time > 0)
    inside = np.all((t >= lo) & (t <= hi), axis=1)
    if get_allocator(method).enforces_bounds:
        assert inside.all()
    resid = np.linalg.norm(np.einsum("kij,kj->ki", W, t) - U, axis=1)
    met = resid <= RESIDUAL_RTOL * (1 + np.linalg.norm(U, axis=1))
    np.testing.assert_array_equal(res.feasible, met & inside)
    assert not np.any(res.feasible & (b["margin"][:K] < -BAND))  # sound: never a false yes


@pytest.mark.parametrize(("method", "robot_name"), _cases(lambda s: s.complete))
def test_complete_methods_are_feasible_iff_an_lp_is(method: str, robot_name: str) -> None:
    margin = bench(robot_name)["margin"]
    res = solve(method, robot_name)
    margin = margin[:len(res.status)]
    assert np.all(res.feasible[margin > BAND])
    assert not np.any(res.feasible[margin < -BAND])


def _vertex_optimum(W: np.ndarray, U: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                    kind: str) -> float:
    """Optimum of the LP in (lam, t) over tau = W+ U + N lam (8 cables: lam in R^2), by
    enumerating every vertex (each triple of constraint planes): no LP solver involved."""
    N = null_space(W)
    tp = np.linalg.pinv(W) @ U
    z = np.zeros((8, 1))
    one = np.ones((8, 1))
    if kind == "safe":  # max t: t <= tau - lo, t <= hi - tau
        A = np.r_[np.c_[-N, one], np.c_[N, one]]
        b = np.r_[tp - lo, hi - tp]
        sign = 1.0
    else:  # min_max: min t: tau <= t, lo <= tau <= hi
        A = np.r_[np.c_[N, -one], np.c_[-N, z], np.c_[N, z]]
        b = np.r_[-tp, tp - lo, hi - tp]
        sign = -1.0
    best = -np.inf
    for tri in itertools.combinations(range(len(b)), 3):
        M = A[list(tri)]
        if abs(np.linalg.det(M)) < 1e-12:
            continue
        y = np.linalg.solve(M, b[list(tri)])
        if np.all(A @ y <= b + 1e-7 * (1 + np.abs(b))):
            best = max(best, sign * y[2])
    return sign * best


@pytest.mark.parametrize(("method", "robot_name"), _cases(lambda s: s.optimal is not None))
def test_optimal_where_claimed(method: str, robot_name: str) -> None:
    import qpsolvers

    b = bench(robot_name)
    res = solve(method, robot_name)
    lo, hi = b["lo"], b["hi"]
    kind = get_allocator(method).optimal
    checked = 0
    for k in np.flatnonzero(b["margin"][:len(res.status)] > BAND)[:40]:
        W, U, t = b["W"][k], b["U"][k], res.tension[k]
        if kind == "norm2":  # reference 0 by default
            x = qpsolvers.solve_qp(np.eye(8), np.zeros(8), A=W, b=U, lb=lo, ub=hi,
                                   solver="daqp")
            np.testing.assert_allclose(t, x, atol=1e-6 * (1 + np.abs(hi).max() / 200))
        elif kind == "safe":
            want = _vertex_optimum(W, U, lo, hi, "safe")
            assert np.min(np.minimum(t - lo, hi - t)) == pytest.approx(want, abs=1e-6, rel=1e-7)
        elif kind == "min_max":
            want = _vertex_optimum(W, U, lo, hi, "min_max")
            assert t.max() == pytest.approx(want, abs=1e-6, rel=1e-7)
        else:
            raise AssertionError(f"no oracle for optimality claim {kind!r}")
        checked += 1
    assert checked >= 10


def _slow_path(name: str, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A slowly moving pose sampled n times, its wrench reachable throughout."""
    a = _arrays(name)
    s = np.linspace(0, 1, n)
    if name == "case1":  # the circle of case 1 with a wobble, weight plus a side force
        poses = np.c_[1 + 0.5 * np.cos(2 * np.pi * s), 1 + 0.5 * np.sin(2 * np.pi * s),
                      np.full_like(s, 2.0), 0.05 * np.sin(6 * np.pi * s), np.zeros_like(s),
                      0.1 * np.cos(2 * np.pi * s)]
        U = np.tile([0.0, 0.0, 98.0, 0.0, 0.0, 0.0], (n, 1))
        U[:, 0] = 20 * np.sin(4 * np.pi * s)
    else:  # CoGiRo: a 2 m line through the home position, yawing
        poses = np.c_[-1 + 2 * s, 0.5 * np.sin(np.pi * s), np.full_like(s, 2.5),
                      np.zeros_like(s), np.zeros_like(s), 0.1 * np.sin(2 * np.pi * s)]
        U = np.tile([0.0, 0.0, 892.4, 0.0, 0.0, 0.0], (n, 1))
        U[:, 1] = 100 * np.sin(4 * np.pi * s)
    W = wrench_matrices(poses, a["base_points"], a["platform_points"])
    return W, U, a["tension_min"], a["tension_max"]


@pytest.mark.parametrize(("method", "robot_name"), _cases(lambda s: s.continuous))
def test_continuous_along_a_slowly_moving_pose(method: str, robot_name: str) -> None:
    """Halving the sampling step halves the largest tension step (a jump would not shrink),
    over the steps between solved problems (an incomplete method may miss some of the path)."""
    spec = get_allocator(method)
    steps = []
    for n in (201, 401) if not spec.compiled else (1001, 2001):
        W, U, lo, hi = _slow_path(robot_name, n)
        res = allocate_batch(method, W, U, lo, hi)
        pair = res.feasible[1:] & res.feasible[:-1] if spec.enforces_bounds else np.ones(
            n - 1, bool)
        if spec.complete:
            assert res.feasible.all()
        assert pair.mean() > 0.5
        steps.append(float(np.abs(np.diff(res.tension, axis=0))[pair].max()))
    assert steps[1] < 0.6 * steps[0]


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_qp_polygon_and_bvls_agree(robot_name: str) -> None:
    b = bench(robot_name)
    qp, poly, bvls = (solve(n, robot_name) for n in ("qp", "polygon", "bvls"))
    K = len(qp.status)
    both = qp.feasible & poly.feasible[:K] & bvls.feasible[:K]
    assert both.sum() >= 10
    atol = 1e-6 * (1 + np.abs(b["hi"]).max() / 200)
    np.testing.assert_allclose(poly.tension[:K][both], qp.tension[both], atol=atol)
    np.testing.assert_allclose(bvls.tension[:K][both], qp.tension[both], atol=atol)
    np.testing.assert_array_equal(poly.feasible, bvls.feasible)
