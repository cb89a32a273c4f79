"""Allocators against outside oracles: SciPy's BVLS, DAQP, NumPy's pseudo-inverse."""

from __future__ import annotations

import numpy as np
import pytest
from allocation_problems import HI, LO, random_problems
from scipy.optimize import lsq_linear

from cdpr_cli.allocation import allocate, allocate_batch, allocator_names, get_allocator
from cdpr_cli.allocation.status import STATUS_OUT_OF_BOUNDS, STATUS_RESIDUAL
from cdpr_cli.errors import UnknownNameError
from cdpr_cli.model.geometry import wrench_matrices


def _cost(W: np.ndarray, U: np.ndarray, tau: np.ndarray) -> np.ndarray:
    r = np.einsum("kij,kj->ki", W, tau) - U
    return 0.5 * np.sum(r * r, axis=-1)


@pytest.mark.parametrize("scale", [1.0, 4.0])
def test_bvls_cost_equals_scipy_bvls(robot: dict, scale: float) -> None:
    W, U = random_problems(robot, 1500, seed=int(scale), scale=scale)
    res = allocate_batch("bvls", W, U, LO, HI)
    ours = _cost(W, U, res.tension)
    theirs = np.array([lsq_linear(W[k], U[k], bounds=(LO, HI), method="bvls").cost
                       for k in range(len(U))])
    # relative 1e-9 on the cost; feasible problems have cost ~1e-25 on both sides
    assert np.all(np.abs(ours - theirs) <= 1e-9 * theirs + 1e-18 * (1 + np.sum(U * U, axis=1)))
    assert np.all(res.tension >= LO) and np.all(res.tension <= HI)
    feasible = theirs < 1e-16
    assert 0.05 < feasible.mean() < 0.95  # both kinds are exercised
    np.testing.assert_array_equal(res.feasible, ~((res.status & STATUS_RESIDUAL) != 0))
    assert np.all(res.feasible[feasible]) and not np.any(res.feasible[theirs > 1e-6])


def test_bvls_near_the_feasibility_boundary(robot: dict) -> None:
    """Wrenches scaled to just inside and outside the reachable set along a ray."""
    W, U = random_problems(robot, 300, seed=7)
    for k in range(len(U)):
        ok = lambda s, k=k: lsq_linear(W[k], s * U[k], (LO, HI), method="bvls").cost < 1e-14  # noqa: E731
        lo_s, hi_s = 0.0, 20.0
        if ok(hi_s):
            continue
        for _ in range(40):  # bisect the largest feasible scale
            mid = 0.5 * (lo_s + hi_s)
            lo_s, hi_s = (mid, hi_s) if ok(mid) else (lo_s, mid)
        for s in (lo_s * (1 - 1e-7), hi_s * (1 + 1e-7)):
            tau = allocate("bvls", W[k], s * U[k], LO, HI).tension
            ours = _cost(W[k][None], s * U[k][None], tau)[0]
            theirs = lsq_linear(W[k], s * U[k], (LO, HI), method="bvls").cost
            assert ours <= theirs * (1 + 1e-9) + 1e-18 * (1 + s * s * U[k] @ U[k])


def test_bvls_picks_the_minimiser_nearest_the_reference_as_daqp(robot: dict) -> None:
    """On reachable wrenches the answer is min ||tau - ref|| s.t. W tau = U, bounds."""
    import daqp  # noqa: F401 (oracle backend must be present)
    import qpsolvers

    W, U = random_problems(robot, 400, seed=11)
    for ref in (0.0, 60.0):
        res = allocate_batch("bvls", W, U, LO, HI, reference=ref)
        checked = 0
        for k in np.flatnonzero(res.feasible):
            x = qpsolvers.solve_qp(np.eye(8), -np.full(8, ref), A=W[k], b=U[k], lb=np.zeros(8),
                                   ub=np.full(8, HI), solver="daqp")
            assert x is not None
            np.testing.assert_allclose(res.tension[k], x, atol=1e-7)
            checked += 1
        assert checked > 100


def _max_step_along_circle(robot: dict, n: int, reference: float) -> float:
    s = np.linspace(0, 1, n)
    poses = np.c_[1 + 0.5 * np.cos(2 * np.pi * s), 1 + 0.5 * np.sin(2 * np.pi * s),
                  np.full_like(s, 2.0), 0.05 * np.sin(6 * np.pi * s), np.zeros_like(s),
                  0.1 * np.cos(2 * np.pi * s)]
    W = wrench_matrices(poses, robot["base_points"], robot["platform_points"])
    U = np.tile([0.0, 0.0, 98.0, 0.0, 0.0, 0.0], (n, 1))
    U[:, 0] = 20 * np.sin(4 * np.pi * s)
    res = allocate_batch("bvls", W, U, LO, HI, reference=reference)
    assert res.feasible.all()
    return float(np.abs(np.diff(res.tension, axis=0)).max())


@pytest.mark.parametrize("reference", [0.0, 100.0])
def test_bvls_tensions_are_continuous_along_a_slow_path(robot: dict, reference: float) -> None:
    """Tensions along a slowly varying problem are Lipschitz: halving the sampling step
    halves the largest tension step (an active-set jump would not shrink)."""
    coarse = _max_step_along_circle(robot, 1001, reference)
    fine = _max_step_along_circle(robot, 2001, reference)
    assert coarse < 2.0  # N per 1/1000 of the path
    assert fine < 0.6 * coarse


def test_qp_matches_a_direct_daqp_call(robot: dict) -> None:
    from ctypes import c_int

    import daqp

    W, U = random_problems(robot, 200, seed=5)
    res = allocate_batch("qp", W, U, LO, HI, reference=10.0)
    for k in range(len(U)):
        H = np.eye(8)
        f = -np.full(8, 10.0)
        A = W[k]
        bupper = np.r_[np.full(8, HI), U[k]]
        blower = np.r_[np.full(8, LO), U[k]]
        sense = np.r_[np.zeros(8), np.full(6, 5)].astype(c_int)  # 5: equality
        x, _fval, exitflag, _info = daqp.solve(H, f, A, bupper, blower, sense)
        if exitflag == 1:
            np.testing.assert_allclose(res.tension[k], x, atol=1e-7)
            assert res.feasible[k]
        else:
            assert not res.feasible[k]  # fell back to bounded least squares
            ls = lsq_linear(W[k], U[k], (LO, HI), method="bvls").cost
            assert _cost(W[k][None], U[k][None], res.tension[k][None])[0] <= ls * (1 + 1e-9)


def test_qp_with_osqp_agrees_with_daqp(robot: dict) -> None:
    W, U = random_problems(robot, 30, seed=9)
    a = allocate_batch("qp", W, U, LO, HI)
    b = allocate_batch("qp", W, U, LO, HI, solver="osqp")
    both = a.feasible & b.feasible
    assert both.sum() > 10
    np.testing.assert_allclose(a.tension[both], b.tension[both], atol=1e-4)


def test_pinv_and_nullspace_match_numpy(robot: dict) -> None:
    W, U = random_problems(robot, 200, seed=3)
    pinv = allocate_batch("pinv", W, U, LO, HI)
    ns = allocate_batch("nullspace", W, U, LO, HI)
    ns_ref = allocate_batch("nullspace", W, U, LO, HI, reference=25.0)
    for k in range(len(U)):
        P = np.linalg.pinv(W[k])
        np.testing.assert_allclose(pinv.tension[k], P @ U[k], atol=1e-9)
        mid = np.full(8, 100.0)
        np.testing.assert_allclose(ns.tension[k], mid + P @ (U[k] - W[k] @ mid), atol=1e-9)
        r = np.full(8, 25.0)
        np.testing.assert_allclose(ns_ref.tension[k], r + P @ (U[k] - W[k] @ r), atol=1e-9)
    outside = np.any((ns.tension < LO) | (ns.tension > HI), axis=1)
    assert outside.any()
    np.testing.assert_array_equal((ns.status & STATUS_OUT_OF_BOUNDS) != 0, outside)


def test_minimum_norm_least_squares_kernel_matches_lstsq() -> None:
    from cdpr_cli.allocation._linalg import make_lsq_work, minnorm_lstsq

    rng = np.random.default_rng(0)
    wk = make_lsq_work(12)
    for trial in range(2000):
        n = int(rng.integers(1, 13))
        A = rng.standard_normal((6, n))
        if trial % 3 == 0 and n > 2:  # rank-deficient columns
            A[:, -1] = 2 * A[:, 0] - A[:, 1]
        if trial % 5 == 0:  # rank-deficient rows
            A[-1] = A[0]
        b = rng.standard_normal(6)
        z = np.zeros(12)
        minnorm_lstsq(A, np.arange(n, dtype=np.int64), n, b, z, wk)
        np.testing.assert_allclose(z[:n], np.linalg.lstsq(A, b, rcond=None)[0], atol=1e-8)


def test_registry_lists_the_valid_names() -> None:
    assert allocator_names() == ["bvls", "nullspace", "pinv", "qp", "improved_closed_form",
                                 "puncture", "polygon", "optimally_safe", "min_max"]
    with pytest.raises(UnknownNameError, match="bvls, improved_closed_form, min_max, nullspace"):
        get_allocator("simplex")
    with pytest.raises(UnknownNameError, match="daqp"):
        allocate_batch("qp", np.zeros((1, 6, 8)), np.zeros((1, 6)), 0, 1, solver="nosuch")


def test_allocators_for_a_robot() -> None:
    from cdpr_cli.allocation.registry import allocators_for

    assert allocators_for(8) == allocator_names()
    assert "polygon" not in allocators_for(6) and "bvls" in allocators_for(12)


def test_batch_shapes_and_per_cable_bounds(robot: dict) -> None:
    W, U = random_problems(robot, 10, seed=1)
    lo = np.linspace(0, 7, 8)
    res = allocate_batch("bvls", W, U, lo, 150.0)
    assert res.tension.shape == (10, 8) and res.status.shape == (10,)
    assert np.all(res.tension >= lo - 1e-12) and np.all(res.tension <= 150.0)
    assert np.all(res.solve_time > 0)
    with pytest.raises(ValueError, match="expected W"):
        allocate_batch("bvls", W[:, :5], U, 0, 1)


def test_registry_entries_name_their_kernels() -> None:
    from cdpr_cli.registry import resolve

    for name in allocator_names():
        spec = get_allocator(name)
        if spec.compiled:
            kernel = spec.load_kernel()
            assert hasattr(kernel, "py_func"), name  # a numba dispatcher
        else:
            assert callable(resolve(spec.python)), name
    assert [n for n in allocator_names() if not get_allocator(n).compiled] == [
        "qp", "optimally_safe", "min_max"]


# --- singular wrench matrices (issue 15: a rank-deficient W is a state, never an exception) ---

_FRAME_CORNERS = np.array([[0, 2, 0], [2, 2, 0], [2, 0, 0], [0, 0, 0],
                           [0, 2, 4], [2, 2, 4], [2, 0, 4], [0, 0, 4]], dtype=float)


def _singularrandom_problems(layout: str, K: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Problems at (exactly, or 1e-9 m/rad from) a pose where W loses rank.

    ``corners``: each cable to the corresponding platform corner (rank 5 at the centre: no
    yaw moment); ``centre``: every platform point at the centre (rank 3: no moment at all).
    """
    rng = np.random.default_rng(seed)
    if layout == "corners":
        plat = np.sign(_FRAME_CORNERS - [1.0, 1.0, 2.0]) * 0.1
    else:
        plat = np.zeros((8, 3))
    poses = np.tile([1.0, 1.0, 2.0, 0.0, 0.0, 0.0], (K, 1))
    poses[K // 2:] += rng.normal(0, 1e-9, (K - K // 2, 6))
    W = wrench_matrices(poses, _FRAME_CORNERS, plat)
    U = np.c_[rng.normal(0, 30, (K, 3)) + np.array([0, 0, 98]), rng.normal(0, 3, (K, 3))]
    return W, U


@pytest.mark.parametrize("layout", ["corners", "centre"])
def test_singular_wrench_matrices_never_raise(layout: str) -> None:
    """Every allocator returns finite tensions and status bits on (near-)singular W; the
    exactly singular ones carry STATUS_SINGULAR (rank by NumPy's SVD as the oracle), and
    BVLS keeps SciPy's optimal cost on them."""
    from cdpr_cli.allocation.status import STATUS_MAX_ITER, STATUS_SINGULAR

    W, U = _singularrandom_problems(layout, 200, seed=0)
    exact = np.array([np.linalg.matrix_rank(w) for w in W]) < 6
    assert exact[:100].all()
    for name in allocator_names():
        spec = get_allocator(name)
        K = 200 if spec.compiled else 40  # the Python-level paths are slow
        res = allocate_batch(name, W[:K], U[:K], LO, HI)
        assert np.all(np.isfinite(res.tension)), name
        assert np.all((res.status[exact[:K]] & STATUS_SINGULAR) != 0), name
        if spec.enforces_bounds:
            assert np.all(res.tension >= LO) and np.all(res.tension <= HI), name
    res = allocate_batch("bvls", W, U, LO, HI)
    ours = _cost(W, U, res.tension)
    theirs = np.array([lsq_linear(W[k], U[k], (LO, HI), method="bvls").cost
                       for k in range(len(U))])
    good = ours <= theirs * (1 + 1e-9) + 1e-18 * (1 + np.sum(U * U, axis=1))
    assert good[exact].all()  # exactly rank-deficient: optimal
    # condition number ~1e10: optimal, or flagged (singular / iteration cap) and close
    flagged = (res.status & (STATUS_SINGULAR | STATUS_MAX_ITER)) != 0
    assert np.all(good | flagged)
    assert np.all(ours <= theirs * (1 + 1e-2) + 1e-12)


def test_corner_to_corner_layout_runs_closed_loop(case2_path) -> None:  # type: ignore[no-untyped-def]
    """The rank-5 layout of the paper's robot runs as a scenario with finite tensions (a
    regression check: measurement noise keeps W's condition number near 1e5 here, and the
    closed loop did not raise before the fix either; the batch problems above did)."""
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.sim.runner import simulate_in_memory

    plat = np.sign(_FRAME_CORNERS - [1.0, 1.0, 2.0]) * 0.1
    overrides = [f"robot.cables.{i}.platform={[float(v) for v in plat[i]]}" for i in range(8)]
    scenario = load_scenario(case2_path, [*overrides, "simulation.duration=0.5"]).model
    for name in ("bvls", "nullspace"):
        summary, arrays = simulate_in_memory(scenario, allocator=name)
        assert summary.status in ("complete", "diverged")
        assert np.all(np.isfinite(arrays["tension_requested"]))
