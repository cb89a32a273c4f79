"""The tension-rate limit ``max_rate`` of bvls, qp and polygon, in the batch API and the loop."""

from __future__ import annotations

import numpy as np
import pytest

from cdpr_cli.allocation import allocate_batch
from cdpr_cli.allocation.status import STATUS_RATE_LIMITED
from cdpr_cli.model.geometry import wrench_matrices

LO, HI = 0.0, 200.0
DT = 1e-3  # s


def _path(robot: dict, n: int) -> tuple[np.ndarray, np.ndarray]:
    """A slow pose change with a 40 N jump of the side force half-way (a winch cannot follow)."""
    s = np.linspace(0, 1, n)
    poses = np.c_[1 + 0.2 * s, np.full_like(s, 1.0), np.full_like(s, 2.0), np.zeros((n, 3))]
    W = wrench_matrices(poses, robot["base_points"], robot["platform_points"])
    U = np.tile([0.0, 0.0, 98.0, 0.0, 0.0, 0.0], (n, 1))
    U[n // 2:, 0] = 40.0
    return W, U


@pytest.mark.parametrize("method", ["bvls", "qp", "polygon"])
def test_rate_limit_bounds_each_step_and_says_when_it_decided(robot: dict, method: str) -> None:
    import qpsolvers

    rate = 2000.0  # N/s: 2 N per 1 ms step
    n = 120
    W, U = _path(robot, n)
    free = allocate_batch(method, W, U, LO, HI)
    lim = allocate_batch(method, W, U, LO, HI, max_rate=rate, dt=DT)
    steps = np.abs(np.diff(lim.tension, axis=0))
    assert steps.max() <= rate * DT + 1e-9
    assert np.abs(np.diff(free.tension, axis=0)).max() > 5 * rate * DT  # the jump needs it
    limited = (lim.status & STATUS_RATE_LIMITED) != 0
    assert not limited[: n // 2].any()  # the slow part is below the rate: same answers
    np.testing.assert_allclose(lim.tension[: n // 2], free.tension[: n // 2], atol=1e-9)
    assert limited[n // 2]  # the jump: the rate decided
    assert not limited[-1]  # settled again
    np.testing.assert_allclose(lim.tension[-1], free.tension[-1], atol=1e-6)
    # each step is the unlimited method's problem with the narrowed bounds (DAQP as the oracle)
    for k in range(n // 2, n):
        prev = lim.tension[k - 1]
        lo = np.maximum(LO, prev - rate * DT)
        hi = np.minimum(HI, prev + rate * DT)
        x = qpsolvers.solve_qp(np.eye(8), np.zeros(8), A=W[k], b=U[k], lb=lo, ub=hi,
                               solver="daqp")
        if x is not None:
            assert lim.feasible[k]
            np.testing.assert_allclose(lim.tension[k], x, atol=1e-6)
        else:
            assert not lim.feasible[k] and limited[k]
            assert np.all(lim.tension[k] >= lo - 1e-12) and np.all(lim.tension[k] <= hi + 1e-12)


def test_rate_limit_needs_dt(robot: dict) -> None:
    W, U = _path(robot, 3)
    with pytest.raises(ValueError, match="dt"):
        allocate_batch("bvls", W, U, LO, HI, max_rate=100.0)


@pytest.mark.slow
def test_rate_limit_in_the_closed_loop(case2_path) -> None:  # type: ignore[no-untyped-def]
    """case 2 (steps and noise in the disturbance) with a 500 N/s winch limit: every
    requested step within rate dt, and the status records the steps the rate decided."""
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.sim.runner import simulate_in_memory

    rate = 500.0
    for method in ("bvls", "polygon", "qp"):
        duration = "0.3" if method == "qp" else "1.0"
        scenario = load_scenario(case2_path, [
            f"allocator={{method: {method}, max_rate: {rate}}}",
            f"simulation.duration={duration}"]).model
        summary, arrays = simulate_in_memory(scenario)
        assert summary.status == "complete"
        req = arrays["tension_requested"]
        assert np.abs(np.diff(req, axis=0)).max() <= rate * scenario.simulation.dt + 1e-9
        assert np.any((arrays["status"] & STATUS_RATE_LIMITED) != 0), method
