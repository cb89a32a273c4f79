"""``controller: {type: mpc}``: linear time-varying MPC over the platform dynamics, with the
cable tensions as decision variables and their bounds (and rate limit) as hard constraints.

Model (the paper's, eq. (7)-(8), with the controller's believed mass and inertia): the
tracking error ``x = [e, e_dot]`` (12,), ``e = X - X_d``, obeys over one period ``dt``
(tensions held)::

    e_dd = A^-1 (W_j tau_j - b_j) - Xdd_d,j,   b = Q(Xd) Xd - P

linearised along the reference: ``W_j`` and ``b_j`` are taken at the reference pose and
velocity of period ``k + j`` (at the measured ones for ``j = 0``), so the prediction is
affine in the tensions; the error's own effect on W and Q (tensions times pose error over
cable length, ~0.1 N per mm) is left out. Discretised as a double integrator with the
acceleration held, ``e_j+1 = e_j + dt e_dot_j + dt^2/2 e_dd_j``, ``e_dot_j+1 = e_dot_j +
dt e_dd_j``.

QP over ``tau_0 .. tau_N-1`` (m N values)::

    min  sum_j=1..N-1 (e_j^T Qp e_j + e_dot_j^T Qv e_dot_j)  +  x_N^T P x_N
         + sum_j=0..N-1 u_j^T Ra u_j  +  lam sum_j |tau_j - tau_ref|^2
    s.t. lo <= tau_j <= hi,   |tau_j - tau_j-1| <= max_rate dt  (when the allocator has one)

with ``u_j = e_dd_j`` the predicted error acceleration and ``P`` per axis the LQR cost-to-go
of the double integrator under ``(Qp, Qv, Ra)`` (:func:`terminal_weights`): away from the
bounds the MPC is then that LQR whatever the horizon, a loop of chosen bandwidth; the
horizon lets the bounds and the rate limit act ahead. With ``Ra = 0`` there is no ``u`` or
terminal term and the last period is weighted by ``Qp, Qv`` like the others: a pure
tracking cost, which with a short horizon makes a near-deadbeat, high-gain loop (it
diverges under a 2 kN/s rate limit). The applied ``tau_0`` is clipped to the first step's
bounds and rate limit (the solver's tolerance).

It is solved by qpsolvers (DAQP or OSQP), warm-started from the previous solution shifted by one
period; ``tau_0`` is applied. It runs at Python level, between the compiled loop's
``control`` and ``apply`` halves (as the Python-level allocators do).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation.status import STATUS_RESIDUAL, STATUS_SOLVER_FAILED

FloatArray = NDArray[np.float64]

REGULARISATION = 1e-10
"""Added to the scaled Hessian's unit diagonal: with ``lam = 0`` and more
cables than DOF the cost is flat along W's null space, and DAQP needs it positive definite."""
SOLVER_TOL = 1e-6
"""N: the applied tensions are always clipped to the step's bounds and rate limit; a solver
answer outside them by more than this is also counted as a failed step."""


def _vec6(v: Any) -> FloatArray:
    return np.array(list(v) if isinstance(v, tuple | list) else [float(v)] * 6, dtype=float)


def terminal_weights(qp: FloatArray, qv: FloatArray, ra: FloatArray, dt: float
                     ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The LQR cost-to-go of each axis: ``P`` (2, 2) solving the discrete algebraic Riccati
    equation of ``x+ = [[1, dt], [0, 1]] x + [dt^2/2, dt] u`` with the stage cost
    ``qp e^2 + qv e_dot^2 + ra u^2``, returned as its entries ``P11, P12, P22`` (6,) each
    (units of ``qp``, ``qp`` s, ``qp`` s^2).

    With it as the terminal weight the unconstrained MPC is that LQR for any horizon (the
    principle of optimality); the horizon then only lets the constraints act ahead."""
    from scipy.linalg import solve_discrete_are

    A = np.array([[1.0, dt], [0.0, 1.0]])
    B = np.array([[0.5 * dt * dt], [dt]])
    out = np.zeros((3, 6))
    for ax in range(6):
        P = solve_discrete_are(A, B, np.diag([qp[ax], qv[ax]]), np.array([[ra[ax]]]))
        out[:, ax] = P[0, 0], 0.5 * (P[0, 1] + P[1, 0]), P[1, 1]
    return out[0], out[1], out[2]


class Mpc:
    """The MPC of one run (state: the reference along the run, the warm start).

    Parameters
    ----------
    options : MpcController
        The scenario's ``controller`` block.
    mass, inertia, gravity
        The controller's model (kg, kg m^2 (3, 3), m/s^2 (3,)).
    ref_pose, ref_vel, ref_acc : (n, 6) arrays
        The reference at ``t_k = k dt`` for ``k = 0 .. n-1`` (n >= run length + horizon).
    W_ref : (n, 6, m) array
        W at the reference poses (the controller's geometry).
    lo, hi, tau_ref : (m,) arrays
        Bounds and the reference tension of the tension cost (N).
    dt : float
        Control period (s).
    max_rate : float or None
        Tension-rate limit (N/s).
    """

    def __init__(self, options: Any, mass: float, inertia: FloatArray, gravity: FloatArray,
                 ref_pose: FloatArray, ref_vel: FloatArray, ref_acc: FloatArray,
                 W_ref: FloatArray, lo: FloatArray, hi: FloatArray, tau_ref: FloatArray,
                 dt: float, max_rate: float | None) -> None:
        from cdpr_cli.allocation.qp import check_solver

        check_solver(options.solver)
        self.solver = options.solver
        self.N = N = int(options.horizon)
        self.qp, self.qv = _vec6(options.position_weight), _vec6(options.velocity_weight)
        self.ra = _vec6(options.acceleration_weight)
        self.lam = float(options.tension_weight)
        # the terminal weight: the per-axis LQR cost-to-go (2, 2) of the discrete double
        # integrator under the stage cost (see the module docstring); none when ra = 0
        self.terminal = bool(np.all(self.ra > 0.0))
        self.P11 = self.P12 = self.P22 = np.zeros(6)
        if self.terminal:
            self.P11, self.P12, self.P22 = terminal_weights(self.qp, self.qv, self.ra, float(dt))
        self.mass, self.inertia = float(mass), np.asarray(inertia, dtype=float)
        self.P = np.concatenate([mass * np.asarray(gravity, dtype=float), np.zeros(3)])
        A = np.zeros((6, 6))
        A[:3, :3] = mass * np.eye(3)
        A[3:, 3:] = self.inertia
        self.Ainv = np.linalg.inv(A)
        self.ref_pose, self.ref_vel, self.ref_acc, self.W_ref = ref_pose, ref_vel, ref_acc, W_ref
        self.lo, self.hi, self.tau_ref, self.dt = lo, hi, tau_ref, float(dt)
        m = lo.shape[0]
        self.m = m
        self.lb, self.ub = np.tile(lo, N), np.tile(hi, N)
        # a_ji = (j - i - 1/2) dt^2 for i < j: the position effect of the acceleration of
        # period i at the end of period j (its velocity effect is dt)
        j = np.arange(1, N + 1)[:, None]
        i = np.arange(N)[None, :]
        a = np.where(i < j, (j - i - 0.5) * dt * dt, 0.0)  # (N, N): rows j = 1..N
        self.a = a
        self.count = (i < j).astype(float)  # sum over i < j, times dt, for the velocity
        # stage weights of the ends of periods 1..N: the last is the terminal weight's
        last = 0.0 if self.terminal else 1.0
        self.wp = np.concatenate([np.tile(self.qp, N - 1), last * self.qp])
        self.wv = np.concatenate([np.tile(self.qv, N - 1), last * self.qv])
        self.rate_dt = None if max_rate is None else float(max_rate) * dt
        self.G: FloatArray | None = None
        self.h: FloatArray | None = None
        if self.rate_dt is not None:
            self.G, self.h = self._rate_rows()
        self.prev_tau: FloatArray | None = None
        self.warm: FloatArray | None = None
        self.kwargs: dict[str, Any] = ({"primal_tol": 1e-12} if self.solver == "daqp" else
                                       {"eps_abs": 1e-9, "eps_rel": 1e-9, "polishing": True})

    def _rate_rows(self) -> tuple[FloatArray, FloatArray]:
        """``G x <= h`` rows of ``|tau_j - tau_j-1| <= rate dt`` for j >= 1 (j = 0 is a
        bound change, see :meth:`solve`)."""
        m, N = self.m, self.N
        rows = []
        for jj in range(1, N):
            D = np.zeros((m, m * N))
            D[:, jj * m:(jj + 1) * m] = np.eye(m)
            D[:, (jj - 1) * m:jj * m] = -np.eye(m)
            rows += [D, -D]
        G = np.vstack(rows) if rows else np.zeros((0, m * N))
        assert self.rate_dt is not None
        return G, np.full(G.shape[0], self.rate_dt)

    def qp_matrices(self, k: int, pose: FloatArray, vel: FloatArray, W0: FloatArray
                    ) -> tuple[FloatArray, FloatArray]:
        """Hessian (mN, mN) and gradient (mN,) of the QP at sample ``k`` from the measured
        ``pose``, ``vel`` (6,) and ``W0 = W(pose)`` (6, m)."""
        N, dt = self.N, self.dt
        e0 = pose - self.ref_pose[k]
        ed0 = vel - self.ref_vel[k]
        Ws = self.W_ref[k:k + N].copy()
        Ws[0] = W0
        vels = self.ref_vel[k:k + N].copy()
        vels[0] = vel
        from cdpr_cli.model.dynamics import coriolis_wrench

        b = coriolis_wrench(self.inertia, vels) - self.P  # (N, 6)
        B = np.einsum("ab,jbm->jam", self.Ainv, Ws)  # (N, 6, m)
        d = -(b @ self.Ainv.T) - self.ref_acc[k:k + N]  # (N, 6)
        jj = np.arange(1, N + 1)[:, None]
        fe = e0 + jj * dt * ed0 + self.a @ d  # free response at the ends of periods 1..N
        fv = ed0 + dt * (self.count @ d)
        # the prediction's tension matrices: end-of-period j errors from period i tensions
        N6, Nm = 6 * N, N * self.m
        Gp = (self.a[:, None, :, None, None] * B[None, None, :, :, :])  # (N, 1, N, 6, m)
        Gp = Gp[:, 0].transpose(0, 2, 1, 3).reshape(N6, Nm)
        Gv = (dt * self.count[:, None, :, None, None] * B[None, None, :, :, :])
        Gv = Gv[:, 0].transpose(0, 2, 1, 3).reshape(N6, Nm)
        qp, qv = self.wp, self.wv
        fe, fv = fe.reshape(-1), fv.reshape(-1)
        H = Gp.T @ (qp[:, None] * Gp) + Gv.T @ (qv[:, None] * Gv)
        g = Gp.T @ (qp * fe) + Gv.T @ (qv * fv)
        if self.terminal:
            m = self.m
            # the error accelerations u_j = B_j tau_j + d_j, weighted by ra (block diagonal)
            RB = self.ra[None, :, None] * B  # (N, 6, m)
            diag = np.arange(N)
            H.reshape(N, m, N, m)[diag, :, diag, :] += np.einsum("jam,jan->jmn", B, RB)
            g.reshape(N, m)[:] += np.einsum("jam,ja->jm", RB, d)
            # x_N^T P x_N, per axis [e, e_dot] with P = [[P11, P12], [P12, P22]]
            GpN, GvN = Gp[-6:], Gv[-6:]
            feN, fvN = fe[-6:], fv[-6:]
            P11, P12, P22 = self.P11[:, None], self.P12[:, None], self.P22[:, None]
            cross = GpN.T @ (P12 * GvN)
            H += GpN.T @ (P11 * GpN) + cross + cross.T + GvN.T @ (P22 * GvN)
            g += GpN.T @ (self.P11 * feN + self.P12 * fvN) + GvN.T @ (self.P12 * feN
                                                                       + self.P22 * fvN)
        if self.lam > 0.0:
            H = H + self.lam * np.eye(N * self.m)
            g = g - self.lam * np.tile(self.tau_ref, N)
        # scaled to a unit diagonal: the minimiser is the same, and the solvers' absolute
        # tolerances then mean the same for any weights (the raw entries are ~1e-8)
        scale = 1.0 / max(float(np.max(np.diag(H))), 1e-300)
        H = scale * H + REGULARISATION * np.eye(N * self.m)
        return H, scale * g

    def solve(self, k: int, pose: FloatArray, vel: FloatArray, W0: FloatArray,
              out: FloatArray) -> int:
        """Tensions (N) of sample ``k`` into ``out`` (m,); returns status bits
        (``STATUS_SOLVER_FAILED | STATUS_RESIDUAL`` when the solver gave nothing, counted in
        ``infeasible_steps``: the previous tensions, or the reference ones at the first
        sample, are kept; with bounds and a rate limit around tensions within the bounds the
        QP itself is always feasible)."""
        import qpsolvers

        H, g = self.qp_matrices(k, pose, vel, W0)
        lb, ub = self.lb, self.ub
        if self.rate_dt is not None and self.prev_tau is not None:
            lb, ub = lb.copy(), ub.copy()
            lb[:self.m] = np.maximum(self.lo, self.prev_tau - self.rate_dt)
            ub[:self.m] = np.minimum(self.hi, self.prev_tau + self.rate_dt)
        status = 0
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                x = qpsolvers.solve_qp(H, g, self.G, self.h, lb=lb, ub=ub, solver=self.solver,
                                       initvals=self.warm, **self.kwargs)
        except Exception:  # a backend failure is a failed step, not a crash
            x = None
        if x is None or not np.all(np.isfinite(x)):
            status = STATUS_SOLVER_FAILED | STATUS_RESIDUAL  # counted as an infeasible step
            x = np.tile(self.prev_tau if self.prev_tau is not None else self.tau_ref, self.N)
        tau = x[:self.m]
        # the applied tensions are the first step's box (bounds, and the rate limit about the
        # previous tensions) exactly: a solver answer outside it by its tolerance is put on
        # it; one outside by more than SOLVER_TOL is a failed step
        lo0, hi0 = lb[:self.m], ub[:self.m]
        if not status and (np.any(tau < lo0 - SOLVER_TOL) or np.any(tau > hi0 + SOLVER_TOL)):
            status = STATUS_SOLVER_FAILED | STATUS_RESIDUAL
        tau = np.minimum(np.maximum(tau, lo0), hi0)
        out[:] = tau
        self.prev_tau = tau.copy()
        self.warm = np.concatenate([x[self.m:], x[-self.m:]])  # shifted by one period
        return status


def make(plan: Any, setup: Any, n_total: int) -> Mpc:
    """The MPC of a run plan (``setup`` is the loop's :class:`~cdpr_cli.sim.loop.Setup`)."""
    from cdpr_cli.model.geometry import cable_wrench_matrices
    from cdpr_cli.trajectory import Trajectory

    sc = plan.scenario
    c = sc.controller
    n = n_total + int(c.horizon)
    t = np.arange(n) * float(sc.simulation.dt)
    pose, vel, acc = Trajectory.from_scenario(sc).evaluate(t)
    b = setup.controller_plant
    W = cable_wrench_matrices(pose, b.base, b.platform, b.pulleys)
    rate = plan.allocator_options.get("max_rate")
    return Mpc(c, float(b.mass), b.inertia, b.gravity, np.ascontiguousarray(pose),
               np.ascontiguousarray(vel), np.ascontiguousarray(acc), W, setup.tension_min,
               setup.tension_max, setup.reference, float(sc.simulation.dt),
               None if rate is None else float(rate))
