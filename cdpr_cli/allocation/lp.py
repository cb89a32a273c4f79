"""The linear-programming allocators ``optimally_safe`` and ``min_max`` (HiGHS through SciPy).

- ``optimally_safe`` (Borgstrom, Jordan, Borgstrom, Stealey, Sukhatme, Batalin & Kaiser,
  "NIMS-PL: a cable-driven robot with self-calibration capabilities", IEEE T-RO 25(5),
  2009): maximise the smallest distance ``t`` of a tension to its bounds,
  ``max t`` s.t. ``W tau = U``, ``lo + t <= tau <= hi - t``.
- ``min_max`` (Gosselin & Grenier, "On the determination of the force distribution in
  overconstrained cable-driven parallel mechanisms", Meccanica 46(1), 2011): minimise the
  largest tension, ``min t`` s.t. ``W tau = U``, ``lo <= tau <= hi``, ``tau <= t``.

Each is one ``scipy.optimize.linprog(method="highs")`` call per problem (about a
millisecond: the slow path, timed like every other). Their optimal tensions need not be
unique (HiGHS returns a vertex of the optimal face), so they can jump along a path where
the optimal face turns; docs/allocators.md shows by how much. When no tension within
bounds meets U (``optimally_safe``: the best margin is negative; ``min_max``: infeasible
LP), or HiGHS fails, the answer is the bounded least-squares tension nearest 0
(:func:`~cdpr_cli.allocation.bvls.bvls_nearest`) with its residual status, as ``qp`` does.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation.bvls import BvlsWork, bvls_nearest, make_bvls_work, numerical_rank
from cdpr_cli.allocation.closed_form import bound_and_residual_status
from cdpr_cli.allocation.status import STATUS_SINGULAR, STATUS_SOLVER_FAILED

FloatArray = NDArray[np.float64]

# HiGHS's default feasibility tolerance (1e-7) would leave bound violations that clipping
# turns into wrench errors near the residual test's 1e-6 (1 + |U|)
_HIGHS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


def lp_problem(method: str, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray
               ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray,
                          list[tuple[float | None, float | None]]]:
    """``(c, A_ub, b_ub, A_eq, b_eq, bounds)`` of the LP in ``x = [tau, t]``."""
    p, m = W.shape
    eye = np.eye(m)
    ones = np.ones((m, 1))
    A_eq = np.hstack([W, np.zeros((p, 1))])
    c = np.zeros(m + 1)
    bounds: list[tuple[float | None, float | None]]
    if method == "optimally_safe":
        c[m] = -1.0  # maximise t
        A_ub = np.vstack([np.hstack([-eye, ones]), np.hstack([eye, ones])])
        b_ub = np.concatenate([-lo, hi])
        bounds = [(None, None)] * (m + 1)  # t < 0 measures how far from feasible
    elif method == "min_max":
        c[m] = 1.0
        A_ub = np.hstack([eye, -ones])
        b_ub = np.zeros(m)
        bounds = [(float(a), float(b)) for a, b in zip(lo, hi, strict=True)] + [(None, None)]
    else:
        raise ValueError(f"not an LP allocator: {method}")
    return c, A_ub, b_ub, A_eq, np.asarray(U, dtype=float), bounds


class LpAllocator:
    """Callable LP allocator (``optimally_safe`` or ``min_max``) with its scratch space.

    Parameters
    ----------
    method : str
        ``optimally_safe`` or ``min_max``.
    m : int
        Number of cables.
    max_iter : int
        Iteration cap of the bounded least-squares fallback.
    """

    def __init__(self, method: str, m: int, max_iter: int = 100) -> None:
        lp_problem(method, np.zeros((6, m)), np.zeros(6), np.zeros(m), np.ones(m))  # checks
        self.method = method
        self.work: BvlsWork = make_bvls_work(m)
        self.max_iter = max_iter

    def __call__(self, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                 ref: FloatArray, out: FloatArray) -> int:
        """Tensions (N) into ``out``; return status bits."""
        from scipy.optimize import linprog

        m = W.shape[1]
        singular = STATUS_SINGULAR if numerical_rank(W, self.work) < W.shape[0] else 0
        c, A_ub, b_ub, A_eq, b_eq, bounds = lp_problem(self.method, W, U, lo, hi)
        failed = 0
        try:
            res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds,
                          method="highs", options=_HIGHS)
        except Exception:  # an internal solver failure is a failed step, not a crash
            res, failed = None, STATUS_SOLVER_FAILED
        if res is not None and res.status == 0 and np.all(np.isfinite(res.x)):
            x = res.x
            if self.method != "optimally_safe" or x[m] >= -1e-9 * (1.0 + np.max(np.abs(hi))):
                out[:] = np.clip(x[:m], lo, hi)
                return int(bound_and_residual_status(W, U, lo, hi, out)) | singular
        elif res is not None and res.status not in (2,):  # 2: infeasible, a normal outcome
            failed = STATUS_SOLVER_FAILED
        status = bvls_nearest(W, U, lo, hi, np.zeros(m), out, self.work, self.max_iter)
        return int(status) | failed | singular


def make_optimally_safe(m: int, options: dict[str, Any], max_iter: int = 100) -> LpAllocator:
    """The registry's factory of ``optimally_safe`` (``options`` are validated)."""
    return LpAllocator("optimally_safe", m, max_iter=max_iter)


def make_min_max(m: int, options: dict[str, Any], max_iter: int = 100) -> LpAllocator:
    """The registry's factory of ``min_max`` (``options`` are validated)."""
    return LpAllocator("min_max", m, max_iter=max_iter)
