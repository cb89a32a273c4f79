"""Core performance benchmark: every target next to its baseline, one run.

Usage::

    python benchmarks/bench_core.py [--quick] [--json benchmarks/out/core.json]

Prints a table (target, measured, baseline, ratio, pass) and writes every number to
JSON. Sections:

1. closed loop: ``scenarios/case1.yaml`` with ``bvls``, RK4, one substep, in the
   simulator (``runner.simulate`` with a sink that discards, ``summary.elapsed``),
   against the plain NumPy/SciPy loop of :mod:`cdpr_cli.sim.reference_loop`
   (a shortened run, per step) and the largest pose difference between the two;
2. allocation: ``allocate_batch`` on random problems of the case 1 robot, half
   feasible and half not, against ``scipy.optimize.lsq_linear(method="bvls")``
   on a subset, with the optimal costs compared problem by problem;
3. end to end: ``cdpr run`` as a subprocess (warm cache, then a fresh numba cache
   for the compile time), ``cdpr --version`` and ``cdpr validate`` and what they import;
4. memory: peak RSS of a 2,000,000-step ``cdpr run`` (skipped with ``--quick``);
5. scaling: steps/s at 10^4, 10^5, 10^6 steps and for 6, 8 and 12 cables.

Timings are medians over repeats with the min-max spread; the machine's CPU, the
load average and the library versions are recorded. The timings are wall-clock
on a possibly shared machine: compare runs on the same machine only.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
HEAVY = ("numpy", "scipy", "numba", "h5py", "matplotlib", "qpsolvers", "pydantic_core")
"""Packages ``cdpr --version`` / ``cdpr validate`` must not import (pydantic_core is
reported, not a failure: ``validate`` needs pydantic)."""
NUMERIC = ("numpy", "scipy", "numba", "h5py", "matplotlib", "qpsolvers")

FloatArray = NDArray[np.float64]


# --- helpers ---------------------------------------------------------------------------------


def stats(values: Sequence[float]) -> dict[str, Any]:
    """Median, min, max and the values themselves (any unit)."""
    arr = np.asarray(values, dtype=float)
    return {"median": float(np.median(arr)), "min": float(arr.min()), "max": float(arr.max()),
            "n": int(arr.size), "values": [float(v) for v in arr]}


def fmt_spread(s: dict[str, Any], scale: float = 1.0, unit: str = "", digits: int = 3) -> str:
    """``median [min-max] unit`` with ``digits`` significant digits."""
    def g(v: float) -> str:
        return f"{v * scale:,.{digits}g}" if abs(v * scale) < 1e3 else f"{v * scale:,.0f}"
    return f"{g(s['median'])} [{g(s['min'])}-{g(s['max'])}]{(' ' + unit) if unit else ''}"


@dataclass
class Row:
    """One line of the printed table."""

    section: str
    target: str
    goal: str
    measured: str
    baseline: str = "-"
    ratio: str = "-"
    ok: bool | None = None  # None: reported, no target

    @property
    def verdict(self) -> str:
        """``pass``, ``FAIL`` or ``info``."""
        return "info" if self.ok is None else ("pass" if self.ok else "FAIL")


class NullSink:
    """A results sink that discards every sample (the loop alone is measured)."""

    def append(self, chunk: Any, n: int, feasible: Any) -> None:
        """Drop the samples."""


def cdpr_executable() -> str:
    """The ``cdpr`` console script of this interpreter's environment."""
    here = Path(sys.executable).parent / "cdpr"
    found = str(here) if here.exists() else shutil.which("cdpr")
    if found is None:
        raise SystemExit("the `cdpr` console script is not installed (pip install -e .)")
    return found


def timed_run(cmd: Sequence[str], env: dict[str, str] | None = None,
              cwd: Path = ROOT) -> tuple[float, subprocess.CompletedProcess[str]]:
    """Wall time (s) of a subprocess, process start to exit, and its result."""
    t0 = time.perf_counter()
    proc = subprocess.run(list(cmd), capture_output=True, text=True, env=env, cwd=cwd,
                          check=False)
    return time.perf_counter() - t0, proc


def machine() -> dict[str, Any]:
    """CPU model, core count, OS, Python and library versions, git commit, load."""
    import numba
    import scipy

    import cdpr_cli

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {"python": platform.python_version(), "numpy": np.__version__,
                "scipy": scipy.__version__, "numba": numba.__version__,
                "cdpr": cdpr_cli.__version__}
    for name in ("qpsolvers", "daqp", "osqp", "h5py"):
        try:
            from importlib.metadata import version

            versions[name] = version(name)
        except Exception:
            versions[name] = "not installed"
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                capture_output=True, text=True, check=False).stdout.strip()
        dirty = bool(subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                                    cwd=ROOT, capture_output=True, text=True,
                                    check=False).stdout.strip())
    except OSError:
        commit, dirty = "unknown", False
    return {"cpu": cpu, "logical_cpus": os.cpu_count(), "platform": platform.platform(),
            "versions": versions, "git_commit": commit, "git_dirty": dirty,
            "loadavg_start": list(os.getloadavg())}


# --- 1. closed loop --------------------------------------------------------------------------


def bench_closed_loop(quick: bool) -> tuple[dict[str, Any], list[Row]]:
    """Compiled loop on case 1 (bvls) vs the NumPy/SciPy baseline."""
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.sim.reference_loop import simulate_reference
    from cdpr_cli.sim.runner import simulate, simulate_in_memory

    scenario = load_scenario(CASE1).model
    warm = simulate(scenario, NullSink())  # compile or load the kernels
    runs = [simulate(scenario, NullSink()) for _ in range(5 if quick else 9)]
    n = runs[0].n_samples
    elapsed = stats([r.elapsed for r in runs])
    rate = stats([r.n_samples / r.elapsed for r in runs])
    alloc_median = float(np.median([r.metrics["solve_time_median"] for r in runs]))

    base_duration = 2.0
    short = load_scenario(CASE1, [f"simulation.duration={base_duration:g}"]).model
    base_runs = [simulate_reference(short) for _ in range(3 if quick else 5)]
    n_short = len(base_runs[0]["time"])
    base_step = stats([b["elapsed"] / n_short for b in base_runs])
    base_rate = stats([n_short / b["elapsed"] for b in base_runs])
    _, kern_short = simulate_in_memory(short)
    diff_short = float(np.max(np.abs(kern_short["pose"] - base_runs[-1]["pose"])))
    ratio = rate["median"] / base_rate["median"]

    result: dict[str, Any] = {
        "scenario": "scenarios/case1.yaml", "allocator": "bvls", "integrator": "rk4",
        "substeps": 1, "n_samples": n, "startup_s": warm.startup,
        "loop_elapsed_s": elapsed, "steps_per_s": rate,
        "allocation_median_in_loop_s": alloc_median,
        "baseline": {"duration_s": base_duration, "n_samples": n_short,
                     "seconds_per_step": base_step, "steps_per_s": base_rate,
                     "note": "plain NumPy/SciPy loop (cdpr_cli.sim.reference_loop) on a "
                             f"{base_duration:g} s run, per step"},
        "ratio": ratio, "max_abs_pose_diff_short": diff_short,
    }
    diff_rows = [Row("closed loop", f"|pose - baseline|, {base_duration:g} s run", "<= 1e-9",
                     f"{diff_short:.2e} m/rad", ok=diff_short <= 1e-9)]
    if not quick:  # the whole 20 s once: the agreement claim and the long-run baseline rate
        full = simulate_reference(scenario)
        _, kern_full = simulate_in_memory(scenario)
        diff_full = float(np.max(np.abs(kern_full["pose"] - full["pose"])))
        result["baseline"]["full_run"] = {"elapsed_s": full["elapsed"],
                                         "steps_per_s": len(full["time"]) / full["elapsed"]}
        result["max_abs_pose_diff_full"] = diff_full
        diff_rows.append(Row("closed loop", "|pose - baseline|, whole 20 s run", "<= 1e-9",
                             f"{diff_full:.2e} m/rad",
                             f"baseline 20 s: {full['elapsed']:.1f} s", ok=diff_full <= 1e-9))
    rows = [
        Row("closed loop", "case1 bvls RK4x1: steps/s in the simulator", ">= 100,000",
            fmt_spread(rate, unit="steps/s"), fmt_spread(base_rate, unit="steps/s"),
            f"{ratio:,.0f}x", ok=rate["median"] >= 1e5),
        Row("closed loop", "speed-up over the NumPy/SciPy loop", ">= 50x", f"{ratio:,.0f}x",
            f"{base_step['median'] * 1e6:,.0f} us/step", f"{ratio:,.0f}x", ok=ratio >= 50),
        Row("closed loop", f"20 s run ({n:,} steps), loop time", "<= 0.2 s",
            fmt_spread(elapsed, unit="s"),
            f"~{base_step['median'] * n:,.1f} s (extrapolated)", ok=elapsed["median"] <= 0.2),
        *diff_rows,
        Row("closed loop", "bvls inside the loop, median per step", "-",
            f"{alloc_median * 1e6:.2f} us"),
    ]
    return result, rows


# --- 2. allocation ---------------------------------------------------------------------------


def make_problems(K: int, seed: int = 2024) -> dict[str, Any]:
    """K allocation problems of the case 1 robot, half feasible, half not (in random order).

    Poses: centre uniform in [0.3, 1.7] x [0.3, 1.7] x [0.5, 3.5] m (the frame less
    margins), Euler angles uniform in +-0.2 rad. Wrenches: gravity compensation
    ``-P = [0, 0, 98, 0, 0, 0]`` plus Gaussian noise of 100 N / 10 N m per component.
    A candidate is classified by the outside oracle (DAQP through qpsolvers: does
    ``W tau = U`` have a solution within [0, 200] N?), and K/2 of each kind are kept.
    """
    import qpsolvers

    from cdpr_cli.model.geometry import wrench_matrices
    from cdpr_cli.model.robot import robot_arrays
    from cdpr_cli.scenario.loader import load_scenario

    robot = robot_arrays(load_scenario(CASE1).model)
    lo, hi = robot["tension_min"], robot["tension_max"]
    m = lo.size
    rng = np.random.default_rng(seed)
    pool = int(2.6 * K) + 100
    pos = rng.uniform([0.3, 0.3, 0.5], [1.7, 1.7, 3.5], (pool, 3))
    ang = rng.uniform(-0.2, 0.2, (pool, 3))
    W = wrench_matrices(np.hstack([pos, ang]), robot["base_points"], robot["platform_points"])
    grav = -robot["mass"] * np.concatenate([robot["gravity"], np.zeros(3)])
    U = grav + rng.normal(size=(pool, 6)) * np.array([100.0] * 3 + [10.0] * 3)
    feasible_pool = np.zeros(pool, bool)
    eye, zeros = np.eye(m), np.zeros(m)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for k in range(pool):
            x = qpsolvers.solve_qp(eye, zeros, A=W[k], b=U[k], lb=lo, ub=hi, solver="daqp")
            feasible_pool[k] = x is not None
    f_idx = np.flatnonzero(feasible_pool)[: K // 2]
    i_idx = np.flatnonzero(~feasible_pool)[: K - K // 2]
    if f_idx.size + i_idx.size < K:
        raise RuntimeError("not enough problems of each kind; enlarge the pool")
    idx = rng.permutation(np.concatenate([f_idx, i_idx]))
    return {"W": W[idx], "U": U[idx], "lo": lo, "hi": hi, "feasible": feasible_pool[idx],
            "description": "case1 robot, centre U[0.3,1.7]^2 x U[0.5,3.5] m, angles U(+-0.2) "
                           "rad; U = gravity compensation + N(0, 100 N / 10 N m); "
                           "50% feasible / 50% infeasible as classified by DAQP"}


def _batch_stats(method: str, prob: dict[str, Any], repeats: int, sl: slice = slice(None),
                 **options: Any) -> tuple[dict[str, Any], Any, FloatArray]:
    """Per-problem solve time of ``allocate_batch`` over ``repeats`` runs.

    Returns the statistics, the last result and the per-problem median solve time
    over the repeats (K,), s.
    """
    from cdpr_cli.allocation import allocate_batch

    W, U = prob["W"][sl], prob["U"][sl]
    feas = prob["feasible"][sl]
    allocate_batch(method, W[:50], U[:50], prob["lo"], prob["hi"], **options)  # warm up
    medians, p99s, walls, med_f, med_i, times = [], [], [], [], [], []
    res = None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for _ in range(repeats):
            t0 = time.perf_counter()
            res = allocate_batch(method, W, U, prob["lo"], prob["hi"], **options)
            walls.append((time.perf_counter() - t0) / W.shape[0])
            st = res.solve_time
            times.append(st)
            medians.append(float(np.median(st)))
            p99s.append(float(np.percentile(st, 99)))
            med_f.append(float(np.median(st[feas])))
            med_i.append(float(np.median(st[~feas])))
    assert res is not None
    out = {"method": method, "options": options, "K": int(W.shape[0]), "repeats": repeats,
           "median_s": stats(medians), "p99_s": stats(p99s), "mean_s": float(np.mean(times)),
           "wall_per_problem_s": stats(walls), "median_feasible_s": stats(med_f),
           "median_infeasible_s": stats(med_i),
           "feasible_fraction_reported": float(np.mean(res.feasible))}
    return out, res, np.median(np.array(times), axis=0)


def bench_allocation(quick: bool) -> tuple[dict[str, Any], list[Row]]:
    """``allocate_batch`` for every allocator vs per-problem ``lsq_linear(method="bvls")``.

    The problem set is half feasible, half infeasible, and the two kinds take
    different times (the infeasible ones need Stark-Parker's iterations). The
    median of a 50/50 mix lies between the two modes and swings with the exact
    mix, so the targets are checked on each half: "median <= 5 us whatever the mix".
    """
    from scipy.optimize import lsq_linear

    K, S, K_osqp = (5_000, 500, 100) if quick else (20_000, 2_000, 500)
    reps = 3 if quick else 5
    prob = make_problems(K)
    lo, hi = prob["lo"], prob["hi"]
    results: dict[str, Any] = {"problems": {"K": K, "description": prob["description"],
                                            "feasible_fraction": float(prob["feasible"].mean())}}
    bvls, bvls_res, bvls_t = _batch_stats("bvls", prob, reps)
    results["bvls"] = bvls
    results["nullspace"] = _batch_stats("nullspace", prob, reps)[0]
    results["pinv"] = _batch_stats("pinv", prob, reps)[0]
    results["qp_daqp"] = _batch_stats("qp", prob, 1 if quick else 3, solver="daqp")[0]
    results["qp_osqp"] = _batch_stats("qp", prob, 1, slice(0, K_osqp), solver="osqp")[0]

    # SciPy on the first S problems (same mix), per problem, in the same run
    W, U, feas = prob["W"][:S], prob["U"][:S], prob["feasible"][:S]
    sp_runs = []
    x_sp = np.zeros((S, lo.size))
    for _ in range(1 if quick else 3):
        t = np.zeros(S)
        for k in range(S):
            t0 = time.perf_counter_ns()
            r = lsq_linear(W[k], U[k], bounds=(lo, hi), method="bvls")
            t[k] = (time.perf_counter_ns() - t0) * 1e-9
            x_sp[k] = r.x
        sp_runs.append(t)
    sp_t = np.median(np.array(sp_runs), axis=0)
    sp_median = stats([float(np.median(t)) for t in sp_runs])
    sp_p99 = stats([float(np.percentile(t, 99)) for t in sp_runs])
    ours = bvls_t[:S]
    by_kind = {}
    for kind, mask in (("feasible", feas), ("infeasible", ~feas), ("all", np.ones(S, bool))):
        by_kind[kind] = {"n": int(mask.sum()),
                         "bvls_median_s": float(np.median(ours[mask])),
                         "scipy_median_s": float(np.median(sp_t[mask])),
                         "ratio_of_medians": float(np.median(sp_t[mask]) / np.median(ours[mask])),
                         "ratio_of_totals": float(sp_t[mask].sum() / ours[mask].sum())}
    ratio_min = min(by_kind["feasible"]["ratio_of_medians"],
                    by_kind["infeasible"]["ratio_of_medians"])

    # optimal cost, problem by problem: 0.5 ||W tau - U||^2 (N^2)
    tau = bvls_res.tension[:S]
    c_ours = 0.5 * np.sum((np.einsum("kij,kj->ki", W, tau) - U) ** 2, axis=1)
    c_sp = 0.5 * np.sum((np.einsum("kij,kj->ki", W, x_sp) - U) ** 2, axis=1)
    zero = c_sp <= 1e-12 * (1.0 + np.sum(U * U, axis=1))  # feasible: cost ~ 0, compare absolute
    rel = np.abs(c_ours - c_sp)[~zero] / c_sp[~zero]
    absd = np.abs(c_ours - c_sp)[zero]
    max_rel = float(rel.max()) if rel.size else 0.0
    max_abs = float(absd.max()) if absd.size else 0.0
    worse = int(np.sum((c_ours - c_sp)[~zero] > 1e-9 * c_sp[~zero]))
    better = int(np.sum((c_sp - c_ours)[~zero] > 1e-9 * c_sp[~zero]))
    in_bounds = bool(np.all((bvls_res.tension >= lo - 1e-12) & (bvls_res.tension <= hi + 1e-12)))
    results["scipy_lsq_linear_bvls"] = {"S": S, "repeats": len(sp_runs), "median_s": sp_median,
                                        "p99_s": sp_p99, "by_kind": by_kind,
                                        "ratio_min_over_kinds": ratio_min}
    results["cost_agreement"] = {
        "S": S, "n_zero_cost": int(zero.sum()), "n_positive_cost": int((~zero).sum()),
        "max_rel_diff_positive_cost": max_rel, "max_abs_diff_zero_cost_N2": max_abs,
        "n_ours_worse_1e-9": worse, "n_scipy_worse_1e-9": better,
        "bvls_tensions_within_bounds": in_bounds}
    agree = max_rel <= 1e-9 and max_abs <= 1e-9

    def us(s: dict[str, Any]) -> str:
        return fmt_spread(s, 1e6, "us")

    bf, bi = by_kind["feasible"], by_kind["infeasible"]
    rows = [
        Row("allocation", f"bvls median, feasible half (K={K // 2:,})", "<= 5 us",
            us(bvls["median_feasible_s"]), f"{bf['scipy_median_s'] * 1e6:.0f} us scipy",
            f"{bf['ratio_of_medians']:,.0f}x",
            ok=bvls["median_feasible_s"]["median"] <= 5e-6),
        Row("allocation", f"bvls median, infeasible half (K={K - K // 2:,})", "<= 5 us",
            us(bvls["median_infeasible_s"]), f"{bi['scipy_median_s'] * 1e6:.0f} us scipy",
            f"{bi['ratio_of_medians']:,.0f}x",
            ok=bvls["median_infeasible_s"]["median"] <= 5e-6),
        Row("allocation", "bvls median / mean / p99, 50/50 mix", "-",
            f"{us(bvls['median_s'])} / {bvls['mean_s'] * 1e6:.2f} / "
            f"{bvls['p99_s']['median'] * 1e6:.1f} us",
            f"{us(sp_median)} / {sp_t.mean() * 1e6:.0f} / {sp_p99['median'] * 1e6:.0f} us scipy",
            f"{by_kind['all']['ratio_of_totals']:,.0f}x (totals)"),
        Row("allocation", f"bvls vs lsq_linear(bvls), same {S:,} problems", ">= 30x",
            f"feasible {bf['ratio_of_medians']:,.0f}x, infeasible {bi['ratio_of_medians']:,.0f}x",
            us(sp_median), f"{ratio_min:,.0f}x", ok=ratio_min >= 30),
        Row("allocation", f"bvls cost = scipy cost, each of {S:,}", "rel <= 1e-9",
            f"rel {max_rel:.1e} ({int((~zero).sum())} infeas.), abs {max_abs:.1e} N^2 "
            f"({int(zero.sum())} feas.)", ok=agree and in_bounds),
    ]
    for key, label in (("nullspace", "nullspace"), ("pinv", "pinv"), ("qp_daqp", "qp (daqp)"),
                       ("qp_osqp", "qp (osqp)")):
        r = results[key]
        rows.append(Row("allocation", f"{label} median / p99 (K={r['K']:,})", "-",
                        f"{us(r['median_s'])} / {r['p99_s']['median'] * 1e6:,.1f} us",
                        us(sp_median) + " scipy",
                        f"{sp_median['median'] / r['median_s']['median']:,.1f}x"))
    return results, rows


# --- 3. end to end ---------------------------------------------------------------------------


def heavy_imports(cmd: Sequence[str]) -> list[str]:
    """Top-level packages of :data:`HEAVY` imported by ``python -X importtime cmd``."""
    proc = subprocess.run([sys.executable, "-X", "importtime", *cmd], capture_output=True,
                          text=True, cwd=ROOT, check=False)
    found = set()
    for line in proc.stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        name = line.rsplit("|", 1)[1].strip().split(".")[0]
        if name in HEAVY:
            found.add(name)
    return sorted(found)


def bench_end_to_end(quick: bool, tmp: Path) -> tuple[dict[str, Any], list[Row]]:
    """``cdpr run`` wall time (warm and fresh cache), ``--version`` and ``validate``."""
    cdpr = cdpr_executable()
    out = tmp / "e2e.h5"
    run_cmd = [cdpr, "run", str(CASE1), "-o", str(out), "-q"]
    timed_run(run_cmd)  # warm the cache
    walls, ok = [], True
    for _ in range(3 if quick else 5):
        out.unlink(missing_ok=True)
        wall, proc = timed_run(run_cmd)
        ok = ok and proc.returncode == 0 and out.exists()
        walls.append(wall)
    warm = stats(walls)

    cache = tmp / "numba-cache"
    cache.mkdir()
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    out.unlink(missing_ok=True)
    fresh_wall, proc = timed_run(run_cmd, env=env)
    fresh_ok = proc.returncode == 0 and out.exists()
    m = re.search(r"compiled the simulation kernels in ([0-9.]+) s", proc.stderr)
    reported = float(m.group(1)) if m else None
    out.unlink(missing_ok=True)
    second_wall, _ = timed_run(run_cmd, env=env)  # the same fresh cache, now filled

    version_walls = stats([timed_run([cdpr, "--version"])[0] for _ in range(5)])
    validate_walls = stats([timed_run([cdpr, "validate", str(CASE1)])[0] for _ in range(5)])
    imp_version = heavy_imports([cdpr, "--version"])
    imp_validate = heavy_imports([cdpr, "validate", str(CASE1)])

    def numeric(mods: list[str]) -> list[str]:
        return [x for x in mods if x in NUMERIC]

    result = {
        "run_warm_wall_s": warm, "run_ok": ok,
        "first_run_fresh_cache": {"wall_s": fresh_wall, "reported_compile_s": reported,
                                  "ok": fresh_ok, "second_run_same_cache_wall_s": second_wall},
        "version_wall_s": version_walls, "validate_wall_s": validate_walls,
        "version_imports": imp_version, "validate_imports": imp_validate,
    }
    rep = f"{reported:.1f} s reported" if reported is not None else "not reported"
    rows = [
        Row("end to end", "cdpr run case1 (process start to file), warm cache", "<= 2 s",
            fmt_spread(warm, unit="s"), ok=ok and warm["median"] <= 2.0),
        Row("end to end", "first run, fresh numba cache (compile)", "<= 30 s",
            f"{fresh_wall:.1f} s wall ({rep})", f"then {second_wall:.2f} s cached",
            ok=fresh_ok and fresh_wall <= 30.0),
        Row("end to end", "cdpr --version", "<= 0.5 s, no numpy",
            fmt_spread(version_walls, unit="s") + f"; imports: {numeric(imp_version) or 'none'}",
            ok=version_walls["median"] <= 0.5 and not numeric(imp_version)),
        Row("end to end", "cdpr validate case1", "<= 0.5 s, no numpy",
            fmt_spread(validate_walls, unit="s")
            + f"; imports: {numeric(imp_validate) or 'none'}",
            ok=validate_walls["median"] <= 0.5 and not numeric(imp_validate)),
    ]
    return result, rows


# --- 4. memory -------------------------------------------------------------------------------

_RSS_WRAPPER = (
    "import resource, subprocess, sys, time\n"
    "t = time.perf_counter()\n"
    "p = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
    "w = time.perf_counter() - t\n"
    "r = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss\n"
    "sys.stderr.write(p.stderr)\n"
    "print(r, w, p.returncode)\n"
)


def bench_memory(tmp: Path) -> tuple[dict[str, Any], list[Row]]:
    """Peak RSS of ``cdpr run`` over 2,000,000 steps (case 1, 2000 s)."""
    cdpr = cdpr_executable()
    out = tmp / "long.h5"
    cmd = [cdpr, "run", str(CASE1), "--set", "simulation.duration=2000", "-o", str(out), "-q"]
    proc = subprocess.run([sys.executable, "-c", _RSS_WRAPPER, *cmd], capture_output=True,
                          text=True, cwd=ROOT, check=False)
    rss_kb, wall, rc = proc.stdout.split()[-3:]
    rss_mb = int(rss_kb) / 1024.0  # ru_maxrss is in KiB on Linux
    m = re.search(r"(\d+)/(\d+) samples .* in ([0-9.]+) s \(([0-9,]+) steps/s\)", proc.stderr)
    steps = int(m.group(1)) if m else None
    loop_rate = float(m.group(4).replace(",", "")) if m else None
    size_mb = out.stat().st_size / 2**20 if out.exists() else None
    out.unlink(missing_ok=True)
    result = {"command": " ".join(["cdpr", *cmd[1:]]), "peak_rss_MiB": rss_mb,
              "wall_s": float(wall), "returncode": int(rc), "samples": steps,
              "loop_steps_per_s": loop_rate, "file_MiB": size_mb}
    rows = [Row("memory", "cdpr run, 2,000,001 steps: peak RSS", "< 500 MB",
                f"{rss_mb:,.0f} MiB (file {size_mb or 0:,.0f} MiB, {float(wall):.0f} s wall)",
                ok=int(rc) == 0 and rss_mb * 2**20 < 500e6)]
    return result, rows


# --- 5. scaling ------------------------------------------------------------------------------


def _variant(cables: list[dict[str, list[float]]], name: str) -> Any:
    """Case 1 with another cable set, validated."""
    from cdpr_cli.scenario.loader import load_scenario_text

    data = yaml.safe_load(CASE1.read_text(encoding="utf-8"))
    data["name"] = name
    data["robot"]["cables"] = cables
    return load_scenario_text(yaml.safe_dump(data, sort_keys=False), file=f"{name}.yaml").model


def cable_variants() -> dict[int, tuple[Any, str]]:
    """6-, 8- and 12-cable versions of case 1 (same platform, path, controller)."""
    from cdpr_cli.scenario.loader import load_scenario

    case1 = load_scenario(CASE1).model
    eight = [{"base": list(c.base), "platform": list(c.platform)} for c in case1.robot.cables]
    # 12: case 1's 8 plus an anchor at the middle of each top edge of the frame, to
    # the middle of the platform's nearest top edge
    extra = [([1.0, 0.0, 4.0], [0.0, -0.1, 0.1]), ([2.0, 1.0, 4.0], [0.1, 0.0, 0.1]),
             ([1.0, 2.0, 4.0], [0.0, 0.1, 0.1]), ([0.0, 1.0, 4.0], [-0.1, 0.0, 0.1])]
    twelve = eight + [{"base": b, "platform": p} for b, p in extra]
    # 6: suspended 3-3 (hexapod-like): base pairs at 90, 210, 330 deg +- 45 deg on a
    # circle of radius sqrt(2) m about (1, 1) at z = 4 m (two of them are frame
    # corners), each to the platform's top-face point at the pair's angle -+ 45 deg,
    # radius 0.1 m (crossed legs, for the yaw moment). Smaller base circles cannot
    # hold case 1's path at zero orientation with non-negative tensions.
    six = []
    for k in range(3):
        c = np.deg2rad(90.0 + 120.0 * k)
        for sgn in (-1.0, 1.0):
            a = np.deg2rad(45.0)
            base = [1.0 + np.sqrt(2.0) * np.cos(c + sgn * a),
                    1.0 + np.sqrt(2.0) * np.sin(c + sgn * a), 4.0]
            plat = [0.1 * np.cos(c - sgn * a), 0.1 * np.sin(c - sgn * a), 0.1]
            six.append({"base": [round(float(v), 9) for v in base],
                        "platform": [round(float(v), 9) for v in plat]})
    return {
        6: (_variant(six, "case1-6cables"), "suspended 3-3 hexapod-like, base radius sqrt(2) m"),
        8: (case1, "scenarios/case1.yaml"),
        12: (_variant(twelve, "case1-12cables"), "case 1 + 4 mid-top-edge anchors"),
    }


def _interleaved(scenarios: dict[str, Any], reps: dict[str, int]) -> dict[str, list[Any]]:
    """Run each scenario ``reps[key]`` times, round-robin, so that load bursts of a
    shared machine spread over all of them; returns the summaries per key."""
    from cdpr_cli.sim.runner import simulate

    runs: dict[str, list[Any]] = {k: [] for k in scenarios}
    for i in range(max(reps.values())):
        for key, sc in scenarios.items():
            if i < reps[key]:
                runs[key].append(simulate(sc, NullSink()))
    return runs


def bench_scaling(quick: bool) -> tuple[dict[str, Any], list[Row]]:
    """Steps/s against run length and number of cables (bvls, in the simulator)."""
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.sim.runner import simulate

    plan = {10: 5 if quick else 15, 100: 3 if quick else 5, 1000: 1 if quick else 3}
    scs = {str(d): load_scenario(CASE1, [f"simulation.duration={d}"]).model for d in plan}
    simulate(load_scenario(CASE1, ["simulation.duration=0.01"]).model, NullSink())  # warm
    runs = _interleaved(scs, {str(d): r for d, r in plan.items()})
    lengths: dict[str, Any] = {}
    for key, rs in runs.items():
        lengths[str(rs[0].n_samples)] = {
            "duration_s": float(key), "repeats": len(rs),
            "steps_per_s": stats([r.n_samples / r.elapsed for r in rs]),
            "status": rs[0].status, "infeasible_steps": rs[0].metrics["infeasible_steps"]}
    rates = [v["steps_per_s"]["median"] for v in lengths.values()]
    flat = min(rates) / max(rates)

    variants = cable_variants()
    scs = {str(m): sc for m, (sc, _) in variants.items()}
    for sc in scs.values():
        simulate(load_scenario_like(sc), NullSink())  # compile for this cable count
    runs = _interleaved(scs, dict.fromkeys(scs, 3 if quick else 5))
    cables: dict[str, Any] = {}
    for key, rs in runs.items():
        r0, sc = rs[0], scs[key]
        cables[key] = {
            "layout": variants[int(key)][1], "n_samples": r0.n_samples, "status": r0.status,
            "steps_per_s": stats([r.n_samples / r.elapsed for r in rs]),
            "infeasible_steps": r0.metrics["infeasible_steps"],
            "bound_violations": r0.metrics["bound_violations"],
            "me": [float(v) for v in r0.metrics["me"]],
            "allocation_median_s": r0.metrics["solve_time_median"],
            "cables": [{"base": list(c.base), "platform": list(c.platform)}
                       for c in sc.robot.cables]}
    rows = [Row("scaling", f"{int(n):,} steps", "-", fmt_spread(v["steps_per_s"], unit="steps/s"))
            for n, v in lengths.items()]
    rows.append(Row("scaling", "cost per step flat in run length (min/max median steps/s)",
                    ">= 0.8", f"{flat:.2f}", ok=flat >= 0.8))
    for m, v in cables.items():
        rows.append(Row("scaling", f"{m} cables, case 1 path ({v['layout']})", "-",
                        fmt_spread(v["steps_per_s"], unit="steps/s")
                        + f"; {v['infeasible_steps']} infeasible steps, {v['status']}"))
    return {"run_length": lengths, "flatness_min_over_max": flat, "cables": cables}, rows


def load_scenario_like(scenario: Any, duration: float = 0.01) -> Any:
    """A copy of ``scenario`` shortened to ``duration`` s (to warm the kernels up)."""
    sim = scenario.simulation.model_copy(update={"duration": duration})
    return scenario.model_copy(update={"simulation": sim})


# --- table and main --------------------------------------------------------------------------


def table(rows: list[Row]) -> str:
    """Markdown table of the rows."""
    head = ("Target", "Goal", "Measured: median [min-max]", "Baseline", "Ratio", "Result")
    body = [(f"{r.section}: {r.target}", r.goal, r.measured, r.baseline, r.ratio, r.verdict)
            for r in rows]
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(head)]

    def line(cells: Sequence[str]) -> str:
        return "| " + " | ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True)) + " |"

    return "\n".join([line(head), "|" + "|".join("-" * (w + 2) for w in widths) + "|",
                      *(line(b) for b in body)])


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; return 0 when every target passed, 1 otherwise."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="fewer repeats and problems; skip the 2,000,000-step memory run")
    ap.add_argument("--json", type=Path, default=None, help="write every number here")
    args = ap.parse_args(argv)

    report: dict[str, Any] = {"benchmark": "core", "quick": args.quick,
                              "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                              "machine": machine()}
    rows: list[Row] = []
    t_start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="cdpr-bench-") as tmpdir:
        tmp = Path(tmpdir)
        steps: list[tuple[str, Callable[[], tuple[dict[str, Any], list[Row]]]]] = [
            ("closed_loop", lambda: bench_closed_loop(args.quick)),
            ("allocation", lambda: bench_allocation(args.quick)),
            ("end_to_end", lambda: bench_end_to_end(args.quick, tmp)),
        ]
        if not args.quick:
            steps.append(("memory", lambda: bench_memory(tmp)))
        steps.append(("scaling", lambda: bench_scaling(args.quick)))
        for name, fn in steps:
            t0 = time.perf_counter()
            print(f"[bench] {name} ...", file=sys.stderr, flush=True)
            result, new_rows = fn()
            result["section_wall_s"] = time.perf_counter() - t0
            report[name] = result
            rows.extend(new_rows)
    if args.quick:
        report["memory"] = {"skipped": "--quick"}
    report["machine"]["loadavg_end"] = list(os.getloadavg())
    report["total_wall_s"] = time.perf_counter() - t_start
    report["rows"] = [asdict(r) | {"result": r.verdict} for r in rows]
    text = table(rows)
    report["table_markdown"] = text
    mach = report["machine"]
    v = mach["versions"]
    print(f"CPU: {mach['cpu']} ({mach['logical_cpus']} logical), load "
          f"{mach['loadavg_start'][0]:.2f} -> {mach['loadavg_end'][0]:.2f}; python "
          f"{v['python']}, numpy {v['numpy']}, scipy {v['scipy']}, numba {v['numba']}, "
          f"qpsolvers {v['qpsolvers']}, daqp {v['daqp']}, osqp {v['osqp']}; cdpr {v['cdpr']} "
          f"@ {mach['git_commit']}{' (dirty)' if mach['git_dirty'] else ''}")
    print(text)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")
    return 0 if all(r.ok is not False for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
