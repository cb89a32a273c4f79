"""``qp`` allocator: ``min ||tau - reference||^2`` s.t. ``W tau = U``, ``min <= tau <= max``.

Solved through qpsolvers (DAQP by default). This is the slow path: one Python call
per problem (~15 µs for DAQP, ~0.5-1 ms for OSQP). When the equality cannot be
met within the bounds, or the solver fails, it falls back to the bounded
least-squares answer of :mod:`cdpr_cli.allocation.bvls` and the status says so;
it never raises for a numerical reason.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation.bvls import BvlsWork, bvls_nearest, numerical_rank
from cdpr_cli.allocation.closed_form import bound_and_residual_status
from cdpr_cli.allocation.status import STATUS_SINGULAR, STATUS_SOLVER_FAILED
from cdpr_cli.errors import UnknownNameError

FloatArray = NDArray[np.float64]

# solvers' default tolerances leave ~1e-6 N of bound violation (DAQP) or ~1e-3 (first-order
# methods), which clipping turns into a wrench error; ask for the equality to hold
_TIGHT: dict[str, dict[str, Any]] = {
    "daqp": {"primal_tol": 1e-12},
    "osqp": {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True, "max_iter": 200_000},
    "scs": {"eps_abs": 1e-10, "eps_rel": 1e-10},
}


def check_solver(solver: str) -> None:
    """Raise UnknownNameError unless ``solver`` is an installed qpsolvers backend."""
    import qpsolvers

    if solver not in qpsolvers.available_solvers:
        raise UnknownNameError("QP solver", solver, qpsolvers.available_solvers)


class QpAllocator:
    """Callable QP allocator with its scratch space; one instance per run.

    Parameters
    ----------
    m : int
        Number of cables.
    solver : str
        qpsolvers backend name.
    max_iter : int
        Iteration cap of the fallback BVLS.
    """

    def __init__(self, m: int, solver: str = "daqp", max_iter: int = 100) -> None:
        from cdpr_cli.allocation.bvls import make_bvls_work

        check_solver(solver)
        self.solver = solver
        self.P = np.eye(m)
        self.work: BvlsWork = make_bvls_work(m)
        self.max_iter = max_iter
        self.kwargs = _TIGHT.get(solver, {})

    def __call__(self, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                 ref: FloatArray, out: FloatArray) -> int:
        """Tensions (N) into ``out``; return status bits."""
        import qpsolvers

        failed = 0
        try:
            with warnings.catch_warnings():
                # sparse-conversion and "infeasible" notes: the status says it all
                warnings.simplefilter("ignore")
                x = qpsolvers.solve_qp(self.P, -ref, A=W, b=U, lb=lo, ub=hi,
                                       solver=self.solver, **self.kwargs)
        except Exception:  # a backend's internal failure is a failed step, not a crash
            x, failed = None, STATUS_SOLVER_FAILED
        if x is not None and np.all(np.isfinite(x)):
            out[:] = np.clip(x, lo, hi)
            singular = STATUS_SINGULAR if numerical_rank(W, self.work) < W.shape[0] else 0
            return int(bound_and_residual_status(W, U, lo, hi, out)) | singular
        if x is not None:
            failed = STATUS_SOLVER_FAILED
        # None means "infeasible": the bounded least-squares answer, whose own
        # residual test marks the step
        return int(bvls_nearest(W, U, lo, hi, ref, out, self.work, self.max_iter)) | failed


def make(m: int, options: dict[str, Any], max_iter: int = 100) -> QpAllocator:
    """The registry's factory of ``qp`` (``options`` are validated)."""
    return QpAllocator(m, solver=options.get("solver", "daqp"), max_iter=max_iter)
