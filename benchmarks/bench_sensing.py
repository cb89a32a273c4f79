"""Sensing benchmark: FK per solve and the closed loop with encoders, each next to
its baseline in the same run.

Usage::

    python benchmarks/bench_sensing.py [--quick] [--json benchmarks/out/sensing.json]

1. FK alone: the case 1 robot (8 cables), the lengths of case 1's reference path (20,001
   samples 1 ms apart), exact and quantised to 1e-6 m; each solve warm-started from the
   previous one's estimate and timed on its own inside compiled code (CLOCK_MONOTONIC,
   ~20 ns per read, included). Baseline: ``scipy.optimize.least_squares`` (trust-region
   reflective with the analytic Jacobian, warm-started the same way) on the first 500.
2. Closed loop: ``scenarios/case1.yaml`` with ``bvls``, steps/s in the simulator
   (``runner.simulate`` with a sink that discards, ``summary.elapsed``) with
   ``sensing: {type: encoders, resolution: 1e-6}`` (FK every period) against the same
   scenario with state sensing, interleaved repeats. Reported per second of the thread's
   CPU time (``time.thread_time``: the time it actually had a core, which is what "on one
   core" means on a shared machine; the target is checked on it) and per wall-clock second.

Timings are wall-clock medians with the min-max spread on a possibly shared machine;
the load average is recorded before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_core import NullSink, machine

from cdpr_cli._clock import monotonic_ns
from cdpr_cli.model.kinematics import (
    DEFAULT_MAX_ITER,
    DEFAULT_XTOL,
    fk_solve_into,
    make_fk_work_jit,
)

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"


@numba.njit(cache=False)
def _timed_warm_fk(lengths: np.ndarray, base: np.ndarray, platform: np.ndarray,
                   start: np.ndarray, poses: np.ndarray, times: np.ndarray,
                   status: np.ndarray, iters: np.ndarray) -> None:
    buf = np.zeros(2, np.int64)
    pulleys = np.zeros((0, 7))
    work = make_fk_work_jit(base.shape[0])
    prev = start.copy()
    for k in range(lengths.shape[0]):
        t0 = monotonic_ns(buf)
        s, n, _ = fk_solve_into(lengths[k], base, platform, pulleys, prev, poses[k], work,
                                DEFAULT_MAX_ITER, DEFAULT_XTOL, 1e-5)
        times[k] = monotonic_ns(buf) - t0
        status[k] = s
        iters[k] = n
        for a in range(6):
            prev[a] = poses[k, a]


def _stats(values: list[float]) -> dict[str, float]:
    return {"median": float(np.median(values)), "min": float(np.min(values)),
            "max": float(np.max(values)), "n": len(values)}


def bench_fk(quick: bool) -> dict[str, Any]:
    from scipy.optimize import least_squares

    from cdpr_cli.model.kinematics import inverse_kinematics
    from cdpr_cli.model.robot import robot_arrays
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.trajectory import Trajectory

    sc = load_scenario(CASE1).model
    r = robot_arrays(sc)
    base, plat = r["base_points"], r["platform_points"]
    traj = Trajectory.from_scenario(sc)
    t = np.arange(20001) * 1e-3
    ref = traj.evaluate(t)[0]
    exact = np.array([inverse_kinematics(p, base, plat).lengths for p in ref])
    out: dict[str, Any] = {}
    for name, L in (("exact", exact), ("quantised 1e-6 m", 1e-6 * np.round(exact / 1e-6))):
        poses = np.empty_like(ref)
        times = np.empty(len(L), np.int64)
        status = np.empty(len(L), np.int64)
        iters = np.empty(len(L), np.int64)
        _timed_warm_fk(L, base, plat, ref[0], poses, times, status, iters)  # compile, warm
        medians = []
        for _ in range(3 if quick else 7):
            _timed_warm_fk(L, base, plat, ref[0], poses, times, status, iters)
            medians.append(float(np.median(times[1:])) * 1e-3)  # us; solve 0 starts exact
        out[name] = {"median_us": _stats(medians), "p99_us": float(np.percentile(times, 99)) * 1e-3,
                     "iterations_median": float(np.median(iters[1:])),
                     "iterations_max": int(iters.max()),
                     "status_counts": np.bincount(status, minlength=5).tolist(),
                     "max_pose_error": float(np.abs(poses - ref).max())}
        # baseline: SciPy least_squares, warm-started, analytic Jacobian
        n_base = 200 if quick else 500
        prev = ref[0].copy()
        dur = []
        for k in range(1, n_base + 1):
            def fun(x: np.ndarray, k: int = k, L: np.ndarray = L) -> np.ndarray:
                return inverse_kinematics(x, base, plat).lengths - L[k]

            def jac(x: np.ndarray) -> np.ndarray:
                return inverse_kinematics(x, base, plat).jacobian

            t0 = time.perf_counter()
            sol = least_squares(fun, prev, jac=jac, xtol=1e-10, ftol=1e-12, gtol=1e-12)
            dur.append(time.perf_counter() - t0)
            prev = sol.x
        out[name]["scipy_median_us"] = float(np.median(dur)) * 1e6
    return out


def bench_loop(quick: bool) -> dict[str, Any]:
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.sim.runner import simulate

    variants = {"state": [], "encoders 1e-6 m": ["sensing={type: encoders, resolution: 1.0e-6}"],
                "encoders 1e-6 m, jacobian velocity":
                    ["sensing={type: encoders, resolution: 1.0e-6, velocity: jacobian}"]}
    models = {k: load_scenario(CASE1, v).model for k, v in variants.items()}
    for m in models.values():
        simulate(m, NullSink(), chunk_size=10_000)  # compile / load kernels
    wall: dict[str, list[float]] = {k: [] for k in models}
    cpu: dict[str, list[float]] = {k: [] for k in models}
    for _ in range(3 if quick else 7):
        for k, m in models.items():  # interleaved: load changes hit every variant alike
            t0 = time.thread_time()
            s = simulate(m, NullSink(), chunk_size=10_000)
            cpu[k].append(s.n_samples / (time.thread_time() - t0))
            wall[k].append(s.n_samples / s.elapsed)
    return {k: {"wall": _stats(wall[k]), "cpu": _stats(cpu[k])} for k in models}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", type=Path, default=ROOT / "benchmarks" / "out" / "sensing.json")
    args = ap.parse_args()
    mach = machine()
    fk = bench_fk(args.quick)
    loop = bench_loop(args.quick)
    mach["loadavg_end"] = list(os.getloadavg())
    print(f"CPU: {mach['cpu']} ({mach['logical_cpus']} logical), load "
          f"{mach['loadavg_start'][0]:.2f} -> {mach['loadavg_end'][0]:.2f}")
    rows = []
    for name, v in fk.items():
        med = v["median_us"]
        rows.append((f"FK warm-started, 8 cables, {name}: median per solve", "<= 2 us",
                     f"{med['median']:.2f} [{med['min']:.2f}-{med['max']:.2f}] us "
                     f"({v['iterations_median']:.0f} it.)",
                     f"{v['scipy_median_us']:.0f} us scipy",
                     "pass" if med["median"] <= 2.0 else "FAIL"))
    for clock in ("cpu", "wall"):
        base = loop["state"][clock]["median"]
        for name, v in loop.items():
            c = v[clock]
            goal = ">= 100,000" if name == "encoders 1e-6 m" and clock == "cpu" else "-"
            ok = ("pass" if c["median"] >= 1e5 else "FAIL") if goal != "-" else "info"
            rows.append((f"closed loop case1 bvls, {name}: steps per {clock} second", goal,
                         f"{c['median']:,.0f} [{c['min']:,.0f}-{c['max']:,.0f}]",
                         f"{base:,.0f} state sensing ({base / c['median']:.2f}x)", ok))
    widths = [max(len(r[i]) for r in rows) for i in range(5)]
    for r in rows:
        print(" | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"machine": mach, "fk": fk, "loop": loop,
                                     "rows": rows}, indent=2))
    print(f"wrote {args.json}")
    if any(r[4] == "FAIL" for r in rows):
        raise SystemExit(1)


if __name__ == "__main__":
    main()
