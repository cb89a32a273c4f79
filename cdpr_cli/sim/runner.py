"""Run a scenario: build the kernel inputs, loop over chunks, stream the results.

``simulate(scenario, sink)`` is the engine; ``run_scenario(loaded, output)`` writes
an HDF5 results file; ``simulate_in_memory(scenario)`` returns arrays (library use).
Randomness comes from ``numpy.random.SeedSequence(scenario.seed)``, one child
stream per noise source, so results do not depend on the chunk size.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from cdpr_cli.allocation.batch import reference_tension
from cdpr_cli.allocation.status import RESIDUAL_RTOL, STATUS_RESIDUAL, is_feasible
from cdpr_cli.model.robot import frame_box, pulley_array, robot_arrays
from cdpr_cli.plant.belief import controller_plant
from cdpr_cli.sim.interference import run_interference
from cdpr_cli.sim.interrupts import CHUNK_BUDGET_S, Interrupts
from cdpr_cli.sim.plan import RunPlan, build_plan

if TYPE_CHECKING:
    from cdpr_cli.scenario.loader import LoadedScenario
    from cdpr_cli.scenario.models import Scenario
    from cdpr_cli.sim.loop import Chunk, Setup

FloatArray = NDArray[np.float64]
Progress = Callable[[int, int], None]

COMPLETE, DIVERGED, INTERRUPTED = "complete", "diverged", "interrupted"
DEFAULT_CHUNK = 10_000


class Sink(Protocol):
    """Where samples go: :class:`~cdpr_cli.io.writer.ResultsWriter` or memory."""

    def append(self, chunk: Chunk, n: int, feasible: NDArray[np.bool_]) -> None: ...


def allocator_choice(scenario: Scenario, override: str | None) -> tuple[str, dict[str, Any]]:
    """Method name and validated options (see :func:`cdpr_cli.sim.plan.build_plan`)."""
    plan = build_plan(scenario, override)
    return plan.method, plan.allocator_options


def n_samples(scenario: Scenario) -> int:
    """``N = round(duration / dt) + 1``."""
    return round(scenario.duration / scenario.simulation.dt) + 1


def build_setup(plan: RunPlan) -> Setup:
    """The kernel inputs of a run plan (:class:`~cdpr_cli.sim.loop.Setup`)."""
    from cdpr_cli.allocation.batch import check_cables
    from cdpr_cli.allocation.compiled import allocator_params
    from cdpr_cli.plant.base import Plant
    from cdpr_cli.plant.disturbance import disturbance_table
    from cdpr_cli.sim.loop import Setup
    from cdpr_cli.trajectory import Trajectory

    scenario = plan.scenario
    arrays = robot_arrays(scenario)
    method, options = plan.method, plan.allocator_options
    check_cables(method, len(scenario.robot.cables), plan.motion.n)
    lo, hi = arrays["tension_min"], arrays["tension_max"]
    noise = scenario.noise
    box_min, box_max = frame_box(scenario)
    inertia = arrays["inertia"]
    plant = Plant(arrays["mass"], inertia, np.linalg.inv(inertia), arrays["gravity"],
                  arrays["base_points"], arrays["platform_points"], pulley_array(scenario),
                  np.array(scenario.robot.platform.com or (0.0, 0.0, 0.0), dtype=float),
                  plan.dynamics.code)
    belief, belief_com = controller_plant(scenario, plant, plan.belief.code)
    return Setup(
        plant=plant,
        trajectory=Trajectory.from_scenario(scenario).table,
        disturbances=disturbance_table([d.model_dump() for d in scenario.disturbances]),
        pose_std=np.array(noise.pose_std if noise else np.zeros(6), dtype=float),
        velocity_std=np.array(noise.velocity_std if noise else np.zeros(6), dtype=float),
        tension_min=lo, tension_max=hi,
        reference=reference_tension(method, options, lo, hi),
        max_iter=int(options.get("max_iter", 100)),
        dt=float(scenario.simulation.dt), substeps=int(scenario.simulation.substeps),
        box_min=box_min, box_max=box_max,
        limits=np.array([scenario.simulation.limits.position_error,
                         scenario.simulation.limits.orientation_error], dtype=float),
        alloc_params=allocator_params(options, float(scenario.simulation.dt)),
        controller_plant=belief, controller_com=belief_com,
        cables=plan.cable_model.load_setup()(scenario, plant, method, options),
        gains=plan.controller.load_setup()(plan),
        sensing=plan.sensing.load_setup()(scenario, len(scenario.robot.cables)),
        free=np.array(plan.motion.free, dtype=np.int64),
    )


def build_setup_of(scenario: Scenario, allocator: str | None = None) -> Setup:
    """The kernel inputs of ``scenario`` (its run plan built on the way)."""
    return build_setup(build_plan(scenario, allocator))


class SolveTimeQuantiles:
    """Median and p99 of the solve times in O(1) memory: a histogram of log-spaced bins.

    200 bins per decade from 1 ns to 100 s: a quantile is returned as the geometric
    centre of its bin, within 0.6 % of the exact value (tested against numpy).
    """

    LO, HI, PER_DECADE = -9.0, 2.0, 200

    def __init__(self) -> None:
        self.counts = np.zeros(int((self.HI - self.LO) * self.PER_DECADE) + 2, dtype=np.int64)

    def add(self, t: FloatArray) -> None:
        """Fold solve times ``t`` (s) in."""
        x = (np.log10(np.maximum(t, 10.0 ** self.LO)) - self.LO) * self.PER_DECADE
        idx = np.clip(x.astype(np.int64) + 1, 0, self.counts.size - 1)
        self.counts += np.bincount(idx, minlength=self.counts.size)

    def quantile(self, q: float) -> float:
        """The ``q``-quantile (0..1), s; 0 when empty."""
        total = int(self.counts.sum())
        if total == 0:
            return 0.0
        k = int(np.searchsorted(np.cumsum(self.counts), q * total, side="left"))
        if k == 0:
            return 0.0
        return float(10.0 ** (self.LO + (k - 0.5) / self.PER_DECADE))


@dataclass
class Metrics:
    """Run metrics accumulated chunk by chunk, in memory independent of run length."""

    n: int = 0
    sq: FloatArray = field(default_factory=lambda: np.zeros(6))
    me: FloatArray = field(default_factory=lambda: np.zeros(6))
    bound_violations: int = 0
    clipped_steps: int = 0
    applied_bound_violations: int = 0
    applied_bound_excess_max: float = 0.0
    tracking_sq: float = 0.0  # sum of squared tracking errors, N^2, over tracking_n values
    tracking_n: int = 0
    tension_tracking_max: float = 0.0
    infeasible_steps: int = 0
    wrench_missed_steps: int = 0
    wrench_miss_max: float = 0.0
    wrench_miss_first_time: float = -1.0
    max_tension_step: float = 0.0
    last_tension: FloatArray | None = None
    solve_times: SolveTimeQuantiles = field(default_factory=SolveTimeQuantiles)
    nonfinite_time: float | None = None  # first sample whose U or residual is not finite

    def update(self, c: Chunk, n: int, lo: FloatArray, hi: FloatArray) -> None:
        """Fold the first ``n`` samples of chunk ``c`` in."""
        if n == 0:
            return
        e = c.pose[:n] - c.reference_pose[:n]
        self.n += n
        self.sq += np.sum(e * e, axis=0)
        self.me = np.maximum(self.me, np.max(np.abs(e), axis=0))
        req, tau = c.tension_requested[:n], c.tension_applied[:n]
        self.bound_violations += int(np.sum(np.any((req < lo) | (req > hi), axis=1)))
        # what the plant was asked to apply: the request clipped to [0, max], as the loop
        # does (ideal cables apply it; elastic cables' winch loop tracks it)
        desired = np.minimum(np.maximum(req, 0.0), hi)
        self.clipped_steps += int(np.sum(np.any(desired != req, axis=1)))
        with np.errstate(over="ignore", invalid="ignore"):  # non-finite: diverged anyway
            track = np.abs(tau - desired)
            excess = np.maximum(np.maximum(tau - hi, lo - tau), 0.0)
        self.tracking_sq += float(np.sum(track * track))
        self.tracking_n += track.size
        self.tension_tracking_max = max(self.tension_tracking_max, float(np.max(track)))
        self.applied_bound_violations += int(np.sum(np.any((tau < lo) | (tau > hi), axis=1)))
        self.applied_bound_excess_max = max(self.applied_bound_excess_max,
                                            float(np.max(excess)))
        self.infeasible_steps += int(np.sum((c.status[:n] & STATUS_RESIDUAL) != 0))
        with np.errstate(over="ignore", invalid="ignore"):  # huge U: inf, flagged below
            unorm = np.linalg.norm(c.wrench[:n], axis=1)
        bad = ~(np.isfinite(unorm) & np.isfinite(c.residual[:n]))
        if self.nonfinite_time is None and np.any(bad):
            self.nonfinite_time = float(c.time[int(np.argmax(bad))])
        missed = bad | (c.residual[:n] > RESIDUAL_RTOL * (1 + unorm))
        if np.any(missed):
            if self.wrench_missed_steps == 0:
                self.wrench_miss_first_time = float(c.time[int(np.argmax(missed))])
            self.wrench_missed_steps += int(np.sum(missed))
            self.wrench_miss_max = max(self.wrench_miss_max, float(np.max(c.residual[:n])))
        if self.last_tension is not None:
            tau = np.vstack([self.last_tension, tau])
        if tau.shape[0] > 1:
            self.max_tension_step = max(self.max_tension_step,
                                        float(np.max(np.abs(np.diff(tau, axis=0)))))
        self.last_tension = c.tension_applied[n - 1].copy()
        self.solve_times.add(c.solve_time[:n])

    def result(self) -> dict[str, Any]:
        """The ``metrics/*`` datasets (see :data:`cdpr_cli.io.writer.METRIC_DOCS`)."""
        return {
            "rmse": np.sqrt(self.sq / max(self.n, 1)),
            "me": self.me.copy(),
            "clipped_steps": self.clipped_steps,
            "wrench_missed_steps": self.wrench_missed_steps,
            "infeasible_steps": self.infeasible_steps,
            "bound_violations": self.bound_violations,
            "applied_bound_violations": self.applied_bound_violations,
            "applied_bound_excess_max": self.applied_bound_excess_max,
            "tension_tracking_max": self.tension_tracking_max,
            "tension_tracking_rms": float(np.sqrt(self.tracking_sq / max(self.tracking_n, 1))),
            "wrench_miss_max": self.wrench_miss_max,
            "wrench_miss_first_time": self.wrench_miss_first_time,
            "max_tension_step": self.max_tension_step,
            "solve_time_median": self.solve_times.quantile(0.5),
            "solve_time_p99": self.solve_times.quantile(0.99),
        }


@dataclass(frozen=True)
class RunSummary:
    """What a run did.

    Attributes
    ----------
    status : str
        ``complete``, ``diverged`` or ``interrupted``.
    n_samples, n_planned : int
        Samples computed and planned.
    metrics : dict
        As stored under ``metrics/`` (rmse and me per DOF in m and rad).
    elapsed : float
        Wall time of the loop, s.
    startup : float
        Time to compile or load the kernels, s.
    method : str
        Allocator used.
    path : Path or None
        The results file, when one was written.
    error : Exception or None
        What ended the run early, when it was not an interrupt (the caller re-raises it
        after saving the samples).
    reason : str
        For a diverged run, one sentence saying what happened and when; else ``""``.
    """

    status: str
    n_samples: int
    n_planned: int
    metrics: dict[str, Any]
    elapsed: float
    startup: float
    method: str
    path: Path | None = None
    error: Exception | None = None
    reason: str = ""


def simulate(scenario: Scenario, sink: Sink, *, allocator: str | None = None,
             progress: Progress | None = None, chunk_size: int = DEFAULT_CHUNK,
             interrupts: Interrupts | None = None) -> RunSummary:
    """Run the closed loop of ``scenario``, appending samples to ``sink``.

    ``progress(done, total)`` is called once the kernels are ready (``done = 0``) and
    after every chunk. A KeyboardInterrupt, or a signal recorded by ``interrupts``
    (read between chunks, which last at most
    :data:`~cdpr_cli.sim.interrupts.CHUNK_BUDGET_S`), ends the run with status
    ``interrupted``; the samples computed so far are kept.
    """
    from cdpr_cli.allocation.bvls import make_bvls_work
    from cdpr_cli.plant.disturbance import n_random_terms
    from cdpr_cli.plant.registry import make_work
    from cdpr_cli.sensing.kernels import length_noise_stream, make_sensing_work
    from cdpr_cli.sim.divergence import describe
    from cdpr_cli.sim.loop import Noise, Scratch, make_chunk

    plan = build_plan(scenario, allocator)
    setup = build_setup(plan)
    method, options, spec = plan.method, plan.allocator_options, plan.allocator
    compiled = plan.compiled()
    m = setup.tension_max.shape[0]
    total = plan.n_samples
    n_rand = n_random_terms(setup.disturbances)
    streams = [np.random.default_rng(s) for s in np.random.SeedSequence(scenario.seed).spawn(3)]
    noisy = bool(np.any(setup.pose_std) or np.any(setup.velocity_std))
    n_dof = setup.free.shape[0]
    if plan.motion.is_spatial:
        work = make_work(plan.dynamics.code, plan.cable_model.code, m)
    else:  # the restricted plant of a motion pattern (cdpr_cli.plant.restricted)
        from cdpr_cli.plant.restricted import make_pattern_work

        work = make_pattern_work(plan.dynamics.code, plan.cable_model.code, m,
                                 plan.motion.free, setup.plant.inertia, plan.com_offset)
    scr = Scratch(np.zeros((6, m)), np.zeros((3, 3)), np.zeros(6), np.zeros(2, np.int64),
                  work, make_bvls_work(m), np.zeros(2),
                  make_sensing_work(setup.sensing, m, plan.motion.free),
                  np.zeros((n_dof, m)), np.zeros(n_dof))
    length_noise = (length_noise_stream(scenario.seed)
                    if plan.sensing.records_lengths and setup.sensing.noise_std > 0 else None)
    X = np.array(scenario.initial.pose, dtype=float)
    V = np.array(scenario.initial.velocity, dtype=float)
    size = min(chunk_size, total)
    out = make_chunk(size, m)
    metrics = Metrics()
    qp = None
    if not spec.compiled:
        from cdpr_cli.allocation.python_level import make_python_allocator

        qp = make_python_allocator(method, m, options, setup.max_iter, setup.dt)
    if plan.controller.python_level:  # MPC: returns the tensions itself, no allocator
        from cdpr_cli.registry import resolve

        qp = resolve(plan.controller.python_level)(plan, setup, total)
    empty = Noise(np.zeros((0, max(n_rand, 1), 6)), np.zeros((0, 6)), np.zeros((0, 6)),
                  np.zeros((0, m)))
    budget = int(CHUNK_BUDGET_S * 1e9)
    status, reason = COMPLETE, ""
    error: Exception | None = None
    done = 0
    startup = 0.0
    t0 = time.perf_counter()
    try:
        compiled.run_chunk(setup, 0, 0, total, X, V, empty, out, scr, budget)  # compile or load
        startup = time.perf_counter() - t0
        if progress is not None:
            progress(0, total)
        if interrupts is not None:
            interrupts.check()
            interrupts.deferred = True  # from here on a signal only ends the run between chunks
        t0 = time.perf_counter()
        pending, used = empty, 0  # noise drawn for a chunk, and how much of it is used
        while done < total:
            if used == pending.pose.shape[0]:
                n = min(size, total - done)
                pending, used = Noise(
                    streams[0].standard_normal((n, max(n_rand, 1), 6)) if n_rand
                    else np.zeros((n, 1, 6)),
                    streams[1].standard_normal((n, 6)) if noisy else np.zeros((n, 6)),
                    streams[2].standard_normal((n, 6)) if noisy else np.zeros((n, 6)),
                    length_noise.standard_normal((n, m)) if length_noise is not None
                    else np.zeros((n, m)),
                ), 0
            # a chunk cut short by its time budget leaves draws for the next one, so the
            # results do not depend on how the run was cut into chunks
            noise = Noise(pending.disturbance[used:], pending.pose[used:],
                          pending.velocity[used:], pending.lengths[used:])
            n = noise.pose.shape[0]
            if qp is None:
                written, code = compiled.run_chunk(setup, done, n, total, X, V, noise, out, scr,
                                                   budget)
                interrupted = False
            else:
                written, code, interrupted = _python_chunk(setup, done, n, total, X, V, noise,
                                                           out, scr, qp, budget, compiled)
            used += written
            metrics.update(out, written, setup.tension_min, setup.tension_max)
            sink.append(out, written, is_feasible(out.status[:written]))
            done += written
            if interrupted:
                raise KeyboardInterrupt
            if progress is not None:
                progress(done, total)
            if interrupts is not None:
                interrupts.check()
            if code != 0:
                status = DIVERGED
                reason = describe(code, float(out.time[written - 1]), float(scr.why[0]),
                                  float(scr.why[1]))
                break
            if metrics.nonfinite_time is not None:  # overflow: no step after it means much
                status = DIVERGED
                reason = (f"the wanted wrench U or the residual ||W tau - U|| is not finite "
                          f"at t = {metrics.nonfinite_time:.4g} s (overflow: gains or inputs "
                          "too large)")
                break
    except KeyboardInterrupt:
        status = INTERRUPTED
    except Exception as exc:  # saved as interrupted, then re-raised by the caller
        status, error = INTERRUPTED, plan.blame(exc)
    finally:
        if interrupts is not None:
            interrupts.deferred = False
    return RunSummary(status, done, total, metrics.result(), time.perf_counter() - t0, startup,
                      method, error=error, reason=reason)


def _python_chunk(setup: Setup, k0: int, n: int, total: int, X: FloatArray, V: FloatArray,
                  noise: Any, out: Chunk, scr: Any, qp: Any, budget_ns: int, compiled: Any
                  ) -> tuple[int, int, bool]:
    """The loop of :func:`~cdpr_cli.sim.loop.chunk_loop` around a Python-level allocator, or
    a Python-level controller (``qp.solve``: MPC) that returns the tensions itself.

    Returns ``(samples written, divergence code, interrupted)``: a KeyboardInterrupt
    ends the chunk after the last whole sample, so nothing computed is lost.
    """
    i = 0
    controller = hasattr(qp, "solve")
    start = time.perf_counter_ns()
    try:
        for i in range(n):
            k = k0 + i
            compiled.control(setup, k0, i, total, X, V, noise, out, scr)
            t0 = time.perf_counter_ns()
            if controller:  # the tensions of a Python-level controller; U is what they make
                tau = out.tension_requested[i]
                out.status[i] = qp.solve(k, out.measured_pose[i], out.measured_velocity[i],
                                         scr.W, tau)
                out.wrench[i] = scr.W @ tau
            else:
                # a motion pattern's loop leaves S W and S U in scr.Wn, scr.Un
                W, U = ((scr.W, out.wrench[i]) if scr.Un.shape[0] == 6 else (scr.Wn, scr.Un))
                out.status[i] = qp(W, U, setup.tension_min, setup.tension_max,
                                   setup.reference, out.tension_requested[i])
            out.solve_time[i] = (time.perf_counter_ns() - t0) * 1e-9
            code = compiled.apply(setup, k0, i, total, X, V, noise, out, scr)
            if code != 0:
                return i + 1, code, False
            if time.perf_counter_ns() - start > budget_ns:
                return i + 1, 0, False
    except KeyboardInterrupt:
        # sample i is incomplete (and the state may be half-advanced): keep 0..i-1
        return i, 0, True
    return n, 0, False


OPTIONAL_SERIES = ("estimate_covariance",)
"""Chunk fields a run holds only when its plan produces them (:func:`omitted_series`)."""


def omitted_series(plan: RunPlan) -> frozenset[str]:
    """The chunk fields ``plan``'s run does not produce (left out of a MemorySink)."""
    return frozenset() if plan.sensing.records_covariance else frozenset(OPTIONAL_SERIES)


class MemorySink:
    """Collects samples in memory (for library use and tests).

    ``omit`` names chunk fields not to keep (:func:`omitted_series`: what the run does not
    produce; by default the estimator's covariance).
    """

    def __init__(self, omit: frozenset[str] = frozenset(OPTIONAL_SERIES)) -> None:
        self.parts: list[dict[str, NDArray[Any]]] = []
        self.omit = omit

    def append(self, chunk: Chunk, n: int, feasible: NDArray[np.bool_]) -> None:
        """Copy the first ``n`` samples."""
        part = {name: np.array(getattr(chunk, name)[:n]) for name in chunk._fields
                if name not in self.omit}
        part["feasible"] = np.array(feasible[:n])
        self.parts.append(part)

    def arrays(self) -> dict[str, NDArray[Any]]:
        """All samples, concatenated per field (names of :class:`~cdpr_cli.sim.loop.Chunk`)."""
        if not self.parts:
            return {}
        return {k: np.concatenate([p[k] for p in self.parts]) for k in self.parts[0]}


def simulate_to_memory(scenario: Scenario, *, allocator: str | None = None,
                       progress: Progress | None = None, chunk_size: int = DEFAULT_CHUNK,
                       interrupts: Interrupts | None = None
                       ) -> tuple[RunSummary, dict[str, NDArray[Any]]]:
    """Run ``scenario`` in memory: its summary and every sample as arrays (the fields of
    :class:`~cdpr_cli.sim.loop.Chunk`, ``feasible``, and the
    :data:`~cdpr_cli.io.writer.INTERFERENCE_SERIES` fields when the scenario asks for
    interference), what :func:`run_scenario` writes to its file.

    The summary's ``error`` is left for the caller (the samples up to it are returned).
    """
    sink = MemorySink(omitted_series(build_plan(scenario, allocator)))
    summary = simulate(scenario, sink, allocator=allocator, progress=progress,
                       chunk_size=chunk_size, interrupts=interrupts)
    arrays = sink.arrays()
    if summary.error is None and summary.n_samples:
        pose = arrays["pose"]
        found = run_interference(scenario, lambda a, b: pose[a:b], summary.n_samples)
        if found is not None:
            arrays.update(found.series())
            summary = RunSummary(**{**summary.__dict__,
                                    "metrics": {**summary.metrics, **found.metrics()}})
    return summary, arrays


def simulate_in_memory(scenario: Scenario, *, allocator: str | None = None,
                       chunk_size: int = DEFAULT_CHUNK
                       ) -> tuple[RunSummary, dict[str, NDArray[Any]]]:
    """Run ``scenario`` and return its summary and all samples as arrays."""
    summary, arrays = simulate_to_memory(scenario, allocator=allocator,
                                         chunk_size=chunk_size)
    if summary.error is not None:
        raise summary.error
    return summary, arrays


def run_scenario(loaded: LoadedScenario, output: Path, *, allocator: str | None = None,
                 progress: Progress | None = None, chunk_size: int = DEFAULT_CHUNK,
                 interrupts: Interrupts | None = None) -> RunSummary:
    """Run a loaded scenario and write its ``cdpr-results`` HDF5 file at ``output``.

    A run interrupted before its first sample writes nothing (``path`` is ``None``).

    The output is checked before the run starts (:func:`cdpr_cli.io.output.check_output`;
    it may not be the scenario file). The file appears at ``output`` only when finished;
    a run that does not complete never replaces a complete file there but is saved
    beside it (:func:`cdpr_cli.io.writer.partial_path`). An exception that is not an
    interrupt still saves the samples computed and their metrics, with status
    ``interrupted``, before it propagates.
    """
    from cdpr_cli.io.writer import ResultsWriter

    scenario = loaded.model
    plan = build_plan(scenario, allocator)
    attrs = plan.attrs()
    encoders = plan.sensing.records_lengths
    inputs = [loaded.path] if loaded.path != "<string>" else []
    with ResultsWriter(Path(output), plan.n_samples, len(scenario.robot.cables), attrs,
                       loaded.text, loaded.resolved_json(), robot_arrays(scenario),
                       inputs=inputs, sensing=encoders,
                       covariance=plan.sensing.records_covariance,
                       cable_series=plan.cable_model.series) as writer:
        summary = simulate(scenario, writer, allocator=allocator, progress=progress,
                           chunk_size=chunk_size, interrupts=interrupts)
        if summary.error is None and summary.n_samples:
            found = run_interference(scenario, lambda a, b: writer.read("pose", a, b),
                                     summary.n_samples)
            if found is not None:
                for key, values in found.series().items():
                    writer.write_series(key, values)
                summary = RunSummary(**{**summary.__dict__,
                                        "metrics": {**summary.metrics, **found.metrics()}})
        end = {"reason": summary.reason} if summary.reason else {}
        if summary.error is not None:
            end = {"reason": f"internal error: {type(summary.error).__name__}: {summary.error}"}
        path: Path | None = None
        if summary.n_samples or summary.status != INTERRUPTED:
            try:
                path = writer.finish(summary.status, summary.metrics, end)
            except Exception:
                if summary.error is None:
                    raise
                writer.abort()  # the file cannot be finished either: report the first error
        else:  # stopped before the first sample: nothing to keep, nothing replaced
            writer.abort()
    if summary.error is not None:
        raise summary.error
    return RunSummary(**{**summary.__dict__, "path": path})
