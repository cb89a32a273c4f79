"""A plain NumPy/SciPy implementation of the closed loop: the benchmark's baseline.

:func:`simulate_reference` runs the same closed loop as the compiled kernels of
:mod:`cdpr_cli.sim.loop` (driven by :func:`cdpr_cli.sim.runner.simulate`), written
independently from them in straightforward NumPy, one control period at a time:

- sample k holds the true state at ``t_k = k dt``, the reference at ``t_k``, the
  control computed at ``t_k`` and the tension applied over ``[t_k, t_k+1)``;
- the controller measures ``X + pose_std n``, ``Xd + velocity_std n`` and runs the
  paper's sliding-mode law (``U = A (Xdd_d - alpha sw(s) - C e_dot) - P + Q Xd``);
- the allocator sees ``W(X_meas)``; the outside oracles do the allocation:
  ``bvls`` is ``scipy.optimize.lsq_linear(method="bvls")`` followed by the QP
  ``min ||tau - ref||^2`` s.t. ``W tau = W tau_bvls`` and the bounds through
  ``qpsolvers``/DAQP (the minimiser nearest the reference); ``nullspace`` is
  ``ref + pinv(W) (U - W ref)``; ``pinv`` is ``pinv(W) U``; ``qp`` is the QP with
  ``W tau = U`` through qpsolvers, falling back to the ``bvls`` answer;
- the plant applies ``clip(tau, 0, max)`` and the disturbance ``H(t_k)`` over the
  period (zero-order hold) and is integrated by classical RK4 with ``substeps``
  steps, the wrench matrix re-evaluated at every stage;
- the random streams are the children of ``numpy.random.SeedSequence(seed).spawn(3)``
  (random disturbances, pose noise, velocity noise), drawn for the whole run with
  the shapes the runner draws chunk by chunk, so that both see the same numbers.

It exists to be measured (the "plain NumPy/SciPy" baseline of docs/performance.md) and to
check the compiled loop independently; the CLI does not use it. Units are SI and
radians throughout.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np
import qpsolvers
from numpy.typing import NDArray
from scipy.optimize import lsq_linear

from cdpr_cli.allocation.batch import reference_tension
from cdpr_cli.sim.divergence import PHI_Y_LIMIT

if TYPE_CHECKING:
    from cdpr_cli.scenario.models import Scenario

FloatArray = NDArray[np.float64]

RESIDUAL_RTOL = 1e-6
"""A step is infeasible when ``||W tau_applied - U|| > RESIDUAL_RTOL (1 + ||U||)``
(docs/failures.md)."""

DAQP_PRIMAL_TOL = 1e-12
"""DAQP's default primal tolerance (1e-6) accepts bound violations of ~1e-6 N, which the
clip to the bounds turns into wrench errors of ~1e-6 N (and, on case 1 at t ~ 18.8 s,
pose differences of ~3e-9 m by the end of the run); the baseline asks for 1e-12."""

# status bits, as cdpr_cli.allocation.status (so the arrays compare one to one)
_RESIDUAL = 1
_OUT_OF_BOUNDS = 4


# --- model ----------------------------------------------------------------------------------


def rotation(phi: FloatArray) -> FloatArray:
    """``R = Rz(phi_z) Ry(phi_y) Rx(phi_x)`` (eq. 4) for ``phi = [phi_x, phi_y, phi_z]`` (rad)."""
    from cdpr_cli.model.rotation import rzyx_entries

    c, s = np.cos(phi), np.sin(phi)
    return np.array(rzyx_entries(c[0], s[0], c[1], s[1], c[2], s[2]))


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product over the last axis (length 3) of ``a`` and ``b``.

    The textbook formula; ``np.cross`` gives the same numbers but spends ~40 µs of
    axis handling per call, which would make this baseline needlessly slow.
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def wrench_matrix(pose: FloatArray, base: FloatArray, platform: FloatArray) -> FloatArray:
    """``W = [u; rho]`` (6, m) of eq. (5)-(6) at ``pose`` (m, rad).

    Parameters
    ----------
    pose : (6,) array
        ``[x, y, z, phi_x, phi_y, phi_z]``.
    base : (m, 3) array
        Base points ``C_i``, world frame, m.
    platform : (m, 3) array
        Platform points ``D_i,s``, platform frame, m.
    """
    arm = platform @ rotation(pose[3:6]).T  # R D_i,s, one row per cable
    d = base - (arm + pose[:3])  # C_i - D_i
    u = d / np.linalg.norm(d, axis=1, keepdims=True)
    rho = cross(arm, u)
    return np.vstack([u.T, rho.T])


def coriolis(inertia: FloatArray, velocity: FloatArray) -> FloatArray:
    """``Q(Xd) Xd = [0; omega x (T omega)]`` (6,), N m, with ``omega = Xd[3:]`` (rad/s)."""
    w = velocity[3:6]
    return np.concatenate([np.zeros(3), cross(w, inertia @ w)])


def mass_matrix(mass: float, inertia: FloatArray) -> FloatArray:
    """``A = diag(m I3, T)`` (6, 6) of eq. (7), kg and kg m^2."""
    A = np.zeros((6, 6))
    A[:3, :3] = mass * np.eye(3)
    A[3:, 3:] = inertia
    return A


# --- reference path and disturbances --------------------------------------------------------


def _quintic(tau: float, T: float) -> tuple[float, float, float]:
    """``s, ds/dt, d2s/dt2`` of ``s = 10 tau^3 - 15 tau^4 + 6 tau^5`` with ``tau = t / T``."""
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    sd = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / T
    sdd = (60 * tau - 180 * tau**2 + 120 * tau**3) / T**2
    return s, sd, sdd


class ReferencePath:
    """The scenario's reference path with exact derivatives (docs/scenario.md, ``motion``).

    Parameters
    ----------
    scenario : Scenario
        Validated scenario; the path starts at ``initial.pose``.
    """

    def __init__(self, scenario: Scenario) -> None:
        self.segments: list[dict[str, Any]] = []
        pose = np.array(scenario.initial.pose, dtype=float)
        t0 = 0.0
        for seg in scenario.trajectory:
            item: dict[str, Any] = {"type": seg.type, "t0": t0, "T": float(seg.duration),
                                    "start": pose.copy()}
            end = pose.copy()
            if seg.type == "line":
                to = np.array(seg.to, dtype=float)
                end[: to.size] = to
            elif seg.type == "circle":
                cx, cy = float(seg.center[0]), float(seg.center[1])
                theta0 = np.arctan2(pose[1] - cy, pose[0] - cx)
                sweep = 2 * np.pi * float(seg.turns)
                item.update(cx=cx, cy=cy, r=float(seg.radius), theta0=theta0, sweep=sweep)
                end[0] = cx + seg.radius * np.cos(theta0 + sweep)
                end[1] = cy + seg.radius * np.sin(theta0 + sweep)
            item["end"] = end
            self.segments.append(item)
            pose = end
            t0 += float(seg.duration)

    def __call__(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Reference pose (m, rad), velocity and acceleration (6,) each at ``t`` (s)."""
        seg = self.segments[-1]
        for candidate in self.segments:
            if t < candidate["t0"] + candidate["T"]:
                seg = candidate
                break
        tau = (t - seg["t0"]) / seg["T"]
        zero = np.zeros(6)
        if tau >= 1.0:  # after the last segment: hold its final pose
            return seg["end"].copy(), zero, zero.copy()
        s, sd, sdd = _quintic(max(tau, 0.0), seg["T"])
        if seg["type"] == "circle":
            theta = seg["theta0"] + seg["sweep"] * s
            thd, thdd = seg["sweep"] * sd, seg["sweep"] * sdd
            r, c, sn = seg["r"], np.cos(theta), np.sin(theta)
            # z and orientation held at the segment start (on the circle's plane)
            pose = seg["start"].copy()
            pose[0], pose[1] = seg["cx"] + r * c, seg["cy"] + r * sn
            vel, acc = np.zeros(6), np.zeros(6)
            vel[0], vel[1] = -r * sn * thd, r * c * thd
            acc[0] = -r * (c * thd**2 + sn * thdd)
            acc[1] = r * (c * thdd - sn * thd**2)
            return pose, vel, acc
        delta = seg["end"] - seg["start"]  # zero for a hold
        return seg["start"] + delta * s, delta * sd, delta * sdd


def disturbance(scenario: Scenario, t: float, normals: FloatArray) -> FloatArray:
    """External wrench ``H(t)`` (6,), N and N m; ``normals`` (R, 6): this period's draws."""
    H = np.zeros(6)
    r = 0
    for term in scenario.disturbances:
        active = term.start <= t and (term.stop is None or t < term.stop)
        if term.type == "random":
            if active:
                H += np.asarray(term.std) * normals[r]
            r += 1
        elif not active:
            continue
        elif term.type == "sine":
            H += np.asarray(term.amplitude) * np.sin(2 * np.pi * term.frequency * t + term.phase)
        elif term.type == "step":
            if t >= term.at:
                H += np.asarray(term.value)
        else:  # constant
            H += np.asarray(term.value)
    return H


# --- allocators (outside oracles) ------------------------------------------------------------


def _nearest_minimiser(W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
                       ref: FloatArray) -> FloatArray:
    """SciPy's BVLS, then the minimiser of the same wrench nearest ``ref`` (DAQP)."""
    tau = np.clip(lsq_linear(W, U, bounds=(lo, hi), method="bvls").x, lo, hi)
    x = qpsolvers.solve_qp(P=np.eye(W.shape[1]), q=-ref, A=W, b=W @ tau, lb=lo, ub=hi,
                           solver="daqp", primal_tol=DAQP_PRIMAL_TOL)
    return tau if x is None else np.clip(x, lo, hi)


def allocate(method: str, W: FloatArray, U: FloatArray, lo: FloatArray, hi: FloatArray,
             ref: FloatArray, solver: str = "daqp") -> FloatArray:
    """Requested tensions (m,), N, of allocator ``method`` for the wrench ``U`` (N, N m).

    Parameters
    ----------
    method : {"bvls", "nullspace", "pinv", "qp"}
    W : (6, m) array
        Wrench matrix at the measured pose.
    U : (6,) array
        Wrench the controller asks for.
    lo, hi : (m,) arrays
        Tension bounds, N.
    ref : (m,) array
        Reference tension, N (ignored by ``pinv``).
    solver : str
        qpsolvers backend of ``qp``.
    """
    if method == "bvls":
        return _nearest_minimiser(W, U, lo, hi, ref)
    if method == "nullspace":
        return np.asarray(ref + np.linalg.pinv(W) @ (U - W @ ref), dtype=float)
    if method == "pinv":
        return np.asarray(np.linalg.pinv(W) @ U, dtype=float)
    if method == "qp":
        tight: dict[str, Any] = {"primal_tol": DAQP_PRIMAL_TOL} if solver == "daqp" else {}
        x = qpsolvers.solve_qp(P=np.eye(W.shape[1]), q=-ref, A=W, b=U, lb=lo, ub=hi,
                               solver=solver, **tight)
        if x is None or not np.all(np.isfinite(x)):
            return _nearest_minimiser(W, U, lo, hi, ref)
        return np.clip(x, lo, hi)
    raise ValueError(f"unknown allocator {method!r}")


# --- the loop --------------------------------------------------------------------------------


def simulate_reference(scenario: Scenario, allocator: str | None = None) -> dict[str, Any]:
    """Run the closed loop of ``scenario`` in plain NumPy/SciPy; return every sample.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario (``load_scenario(path).model``).
    allocator : str, optional
        Allocator overriding the scenario's; its options are then the defaults
        (as ``cdpr run --allocator``).

    Returns
    -------
    dict of arrays
        The keys of ``cdpr_cli.sim.runner.simulate_in_memory(...)[1]``: ``time`` (n,)
        s; ``pose``, ``velocity`` (true state), ``measured_pose``,
        ``measured_velocity``, ``reference_pose``, ``reference_velocity``,
        ``reference_acceleration``, ``sliding_surface``, ``wrench`` (U),
        ``disturbance`` (H), each (n, 6) in m, rad, s, N, N m; ``tension_requested``
        and ``tension_applied`` (n, m) N; ``residual`` (n,) N; ``status`` (n,) bits
        (1: wrench not met, 4: request out of bounds); ``feasible`` (n,) bool;
        ``solve_time`` (n,) s of each allocation. Plus ``diverged`` (bool) and
        ``elapsed`` (s, wall time of the loop). ``n`` is ``round(duration/dt) + 1``
        unless the run diverged (tracking error beyond ``simulation.limits``, non-finite
        state, centre outside the frame box, ``|phi_y|`` at the Euler singularity).
    """
    robot = scenario.robot
    if any(c.pulley is not None for c in robot.cables) or robot.platform.com is not None:
        # this baseline models ideal cables and the COM at the origin only
        raise ValueError("the reference loop has no swivel pulleys or centre-of-mass offset")
    m = len(robot.cables)
    base = np.array([c.base for c in robot.cables], dtype=float)
    platform = np.array([c.platform for c in robot.cables], dtype=float)
    mass = float(robot.platform.mass)
    inertia = np.array(robot.platform.inertia_matrix(), dtype=float)
    lo_list, hi_list = robot.tension.bounds(m)
    lo, hi = np.array(lo_list, dtype=float), np.array(hi_list, dtype=float)
    g = np.array(scenario.gravity, dtype=float)
    A = mass_matrix(mass, inertia)
    P = np.concatenate([mass * g, np.zeros(3)])
    if robot.frame is not None:
        box_lo, box_hi = np.array(robot.frame.min, float), np.array(robot.frame.max, float)
    else:
        diag = np.linalg.norm(base.max(axis=0) - base.min(axis=0))
        box_lo, box_hi = base.min(axis=0) - diag, base.max(axis=0) + diag

    method = allocator or scenario.allocator.method
    options = dict(scenario.allocator.options) if method == scenario.allocator.method else {}
    ref = reference_tension(method, options, lo, hi)  # option resolution, not numerics
    solver = str(options.get("solver", "daqp"))

    from cdpr_cli.scenario.models import SmcController

    ctrl = scenario.controller
    from cdpr_cli.sensing.registry import get_sensing

    if not isinstance(ctrl, SmcController) or (
            scenario.sensing is not None and get_sensing(scenario.sensing.type).records_lengths):
        from cdpr_cli.errors import CdprError

        raise CdprError("the reference loop implements SMC with state sensing only")
    if scenario.sensing is not None and scenario.sensing.delay:
        from cdpr_cli.errors import CdprError

        raise CdprError("the reference loop has no sensor delay")
    C, alpha = np.array(ctrl.C, dtype=float), np.array(ctrl.alpha, dtype=float)
    delta = float(ctrl.boundary_layer)
    noise = scenario.noise
    pose_std = np.array(noise.pose_std if noise else np.zeros(6), dtype=float)
    vel_std = np.array(noise.velocity_std if noise else np.zeros(6), dtype=float)

    dt = float(scenario.simulation.dt)
    substeps = int(scenario.simulation.substeps)
    h = dt / substeps
    N = round(scenario.duration / dt) + 1
    path = ReferencePath(scenario)

    # the runner's streams: disturbances, pose noise, velocity noise, each drawn only if used
    rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(scenario.seed).spawn(3)]
    n_random = sum(1 for d in scenario.disturbances if d.type == "random")
    noisy = bool(np.any(pose_std) or np.any(vel_std))
    dist_normals = (rngs[0].standard_normal((N, n_random, 6)) if n_random
                    else np.zeros((N, 1, 6)))
    pose_normals = rngs[1].standard_normal((N, 6)) if noisy else np.zeros((N, 6))
    vel_normals = rngs[2].standard_normal((N, 6)) if noisy else np.zeros((N, 6))

    def derivative(x: FloatArray, v: FloatArray, tau: FloatArray,
                   H: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(Xd, Xdd)`` of ``A Xdd + Q(Xd) Xd = W(X) tau + P + H``."""
        rhs = wrench_matrix(x, base, platform) @ tau + P + H - coriolis(inertia, v)
        return v, np.asarray(np.linalg.solve(A, rhs), dtype=np.float64)

    names6 = ("pose", "velocity", "measured_pose", "measured_velocity", "reference_pose",
              "reference_velocity", "reference_acceleration", "sliding_surface", "wrench",
              "disturbance")
    out: dict[str, Any] = {"time": np.zeros(N)}
    out.update({k: np.zeros((N, 6)) for k in names6})
    out.update(tension_requested=np.zeros((N, m)), tension_applied=np.zeros((N, m)),
               residual=np.zeros(N), status=np.zeros(N, np.int64), solve_time=np.zeros(N))

    X = np.array(scenario.initial.pose, dtype=float)
    V = np.array(scenario.initial.velocity, dtype=float)
    limits = scenario.simulation.limits
    n = N
    diverged = False
    start = time.perf_counter()
    for k in range(N):
        t = k * dt
        Xm = X + pose_std * pose_normals[k]
        Vm = V + vel_std * vel_normals[k]
        Xd, Vd, Ad = path(t)
        # sliding-mode control, eq. (9)-(11), (15)
        e, ed = Xm - Xd, Vm - Vd
        s = C * e + ed
        sw = np.sign(s) if ctrl.switching == "sign" else np.clip(s / delta, -1.0, 1.0)
        U = A @ (Ad - alpha * sw - C * ed) - P + coriolis(inertia, Vm)
        W = wrench_matrix(Xm, base, platform)
        H = disturbance(scenario, t, dist_normals[k])
        t0 = time.perf_counter()
        tau = allocate(method, W, U, lo, hi, ref, solver)
        solve_time = time.perf_counter() - t0
        applied = np.clip(tau, 0.0, hi)  # a cable cannot push, a winch saturates
        residual = float(np.linalg.norm(W @ applied - U))
        status = 0
        if residual > RESIDUAL_RTOL * (1.0 + np.linalg.norm(U)):
            status |= _RESIDUAL
        if np.any(tau < lo) or np.any(tau > hi):
            status |= _OUT_OF_BOUNDS
        for key, value in (("pose", X), ("velocity", V), ("measured_pose", Xm),
                           ("measured_velocity", Vm), ("reference_pose", Xd),
                           ("reference_velocity", Vd), ("reference_acceleration", Ad),
                           ("sliding_surface", s), ("wrench", U), ("disturbance", H),
                           ("tension_requested", tau), ("tension_applied", applied)):
            out[key][k] = value
        out["time"][k], out["residual"][k], out["status"][k] = t, residual, status
        out["solve_time"][k] = solve_time
        # the tracking-error limits of simulation.limits, on the recorded sample
        if (np.linalg.norm(X[:3] - Xd[:3]) > limits.position_error
                or np.max(np.abs(X[3:] - Xd[3:])) > limits.orientation_error):
            n, diverged = k + 1, True
            break
        if k + 1 == N:
            break
        for _ in range(substeps):  # classical RK4, tau and H held over the period
            k1x, k1v = derivative(X, V, applied, H)
            k2x, k2v = derivative(X + 0.5 * h * k1x, V + 0.5 * h * k1v, applied, H)
            k3x, k3v = derivative(X + 0.5 * h * k2x, V + 0.5 * h * k2v, applied, H)
            k4x, k4v = derivative(X + h * k3x, V + h * k3v, applied, H)
            X = X + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
            V = V + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        if (not (np.all(np.isfinite(X)) and np.all(np.isfinite(V)))
                or np.any(X[:3] < box_lo) or np.any(X[:3] > box_hi)
                or abs(X[4]) > PHI_Y_LIMIT):  # the Euler-angle singularity
            n, diverged = k + 1, True
            break
    elapsed = time.perf_counter() - start
    result: dict[str, Any] = {key: value[:n] for key, value in out.items()}
    result["feasible"] = (result["status"] & (_RESIDUAL | _OUT_OF_BOUNDS)) == 0
    result["diverged"] = diverged
    result["elapsed"] = elapsed
    return result
