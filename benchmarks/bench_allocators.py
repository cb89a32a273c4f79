"""Every registered allocator on the same problems: time, success against an LP, bound
violation, continuity along the case 2 path. Writes the table of docs/allocators.md.

Usage::

    python benchmarks/bench_allocators.py [--quick] [--json benchmarks/out/allocators.json]
                                          [--doc docs/allocators.md]

1. Random problems of the case 1 robot (poses in the frame, wrenches around the weight,
   sigma 60 N / 6 N m: about half reachable). Each is classified by the LP of the
   largest margin (HiGHS): reachable when the margin exceeds 1e-4 N. Per method: median
   and p99 of the per-problem solve time (the batch API's own timer, inside the compiled
   kernel or around the Python call), the success rate (reported feasible / reachable),
   false positives, and the largest bound violation of the requested tensions.
2. The case 2 path: the closed loop of ``scenarios/case2.yaml`` is run once with ``bvls``;
   its 20,001 (W at the measured pose, SMC wrench) problems are then given to every method
   as one sequence; largest and mean |delta tau| per step (N), over all cables.
3. Baselines in the same run: ``nullspace`` (the closed form that improved_closed_form and
   puncture start from) and ``scipy.optimize.lsq_linear(method="bvls")`` on a subset.

Speed goals: compiled improved_closed_form and puncture <= 3 us median,
polygon <= 4 us, for 8 cables on one core. Timings are wall-clock on a possibly shared
machine; the load average is recorded.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
GOALS_US = {"improved_closed_form": 3.0, "puncture": 3.0, "polygon": 4.0}
BAND = 1e-4
BEGIN, END = "<!-- bench_allocators:begin -->", "<!-- bench_allocators:end -->"


def lp_margins(W: np.ndarray, U: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """max t s.t. W tau = U, lo + t <= tau <= hi - t, by HiGHS (-inf: U out of W's range)."""
    from scipy.optimize import linprog

    K, _, m = W.shape
    A_ub = np.block([[-np.eye(m), np.ones((m, 1))], [np.eye(m), np.ones((m, 1))]])
    out = np.empty(K)
    for k in range(K):
        r = linprog(np.r_[np.zeros(m), -1.0], A_ub=A_ub, b_ub=np.r_[-lo, hi],
                    A_eq=np.c_[W[k], np.zeros(6)], b_eq=U[k], bounds=[(None, None)] * (m + 1),
                    method="highs", options={"primal_feasibility_tolerance": 1e-10})
        out[k] = r.x[m] if r.status == 0 else -np.inf
    return out


def random_problems(robot: dict[str, Any], K: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    from cdpr_cli.model.geometry import wrench_matrices

    rng = np.random.default_rng(seed)
    poses = np.c_[rng.uniform(0.3, 1.7, (K, 2)), rng.uniform(0.5, 3.5, K),
                  rng.uniform(-0.3, 0.3, (K, 3))]
    W = wrench_matrices(poses, robot["base_points"], robot["platform_points"])
    U = np.c_[rng.normal(0, 60, (K, 3)) + np.array([0, 0, 98]), rng.normal(0, 6, (K, 3))]
    return W, U


def case2_problems() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(W, U) of every step of the case 2 closed loop run with bvls, and its bounds."""
    from cdpr_cli.model.geometry import wrench_matrices
    from cdpr_cli.model.robot import robot_arrays
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.sim.runner import simulate_in_memory

    scenario = load_scenario(ROOT / "scenarios" / "case2.yaml").model
    robot = robot_arrays(scenario)
    _, arrays = simulate_in_memory(scenario, allocator="bvls")
    W = wrench_matrices(arrays["measured_pose"], robot["base_points"],
                        robot["platform_points"])
    return W, arrays["wrench"], robot["tension_min"], robot["tension_max"]


def machine() -> dict[str, Any]:
    cpu = platform.processor()
    try:
        text = Path("/proc/cpuinfo").read_text()
        found = re.search(r"model name\s*:\s*(.*)", text)
        cpu = found.group(1).strip() if found else cpu
    except OSError:
        pass
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        commit = ""
    import numba
    import qpsolvers
    import scipy

    return {"cpu": cpu, "cores": os.cpu_count(), "load": os.getloadavg(),
            "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "numba": numba.__version__,
            "qpsolvers": qpsolvers.__version__, "commit": commit}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer problems and repeats")
    parser.add_argument("--json", type=Path, help="write every number here")
    parser.add_argument("--doc", type=Path, default=ROOT / "docs" / "allocators.md",
                        help="markdown file whose marked section receives the table")
    args = parser.parse_args(argv)

    from scipy.optimize import lsq_linear

    from cdpr_cli.allocation import allocate_batch, allocator_names, get_allocator
    from cdpr_cli.model.robot import robot_arrays
    from cdpr_cli.scenario.loader import load_scenario

    K = 2000 if args.quick else 10000
    K_py = 200 if args.quick else 1000
    repeats = 2 if args.quick else 5
    robot = robot_arrays(load_scenario(ROOT / "scenarios" / "case1.yaml").model)
    lo, hi = robot["tension_min"], robot["tension_max"]
    W, U = random_problems(robot, K, seed=11)
    t0 = time.perf_counter()
    margin = lp_margins(W, U, lo, hi)
    lp_time = (time.perf_counter() - t0) / K
    reach = margin > BAND
    print(f"{K} problems, {reach.mean():.1%} reachable (LP margin > {BAND} N); "
          f"load {os.getloadavg()[0]:.2f}", file=sys.stderr)
    W2, U2, lo2, hi2 = case2_problems()
    names = allocator_names()
    for name in names:  # compile or load every kernel before timing
        allocate_batch(name, W[:2], U[:2], lo, hi)

    results: dict[str, Any] = {}
    for name in names:
        spec = get_allocator(name)
        n = K if spec.compiled else K_py
        times = []
        res = None
        for _ in range(repeats if spec.compiled else 1):
            res = allocate_batch(name, W[:n], U[:n], lo, hi)
            times.append(res.solve_time)
        assert res is not None
        st = np.concatenate(times)
        med = [float(np.median(t)) for t in times]
        viol = float(np.max(np.maximum(lo - res.tension, res.tension - hi).clip(min=0)))
        r = reach[:n]
        path_res = allocate_batch(name, W2, U2, lo2, hi2)
        dtau = np.abs(np.diff(path_res.tension, axis=0))
        results[name] = {
            "n": n, "compiled": spec.compiled, "enforces_bounds": spec.enforces_bounds,
            "median_us": float(np.median(st)) * 1e6,
            "median_us_repeats": [m * 1e6 for m in med],
            "p99_us": float(np.percentile(st, 99)) * 1e6,
            "success": float(np.mean(res.feasible[r])),
            "false_positive": int(np.sum(res.feasible & (margin[:n] < -BAND))),
            "max_bound_violation": viol,
            "path_max_step": float(dtau.max()), "path_mean_step": float(dtau.mean()),
            "path_infeasible": int(np.sum(~path_res.feasible)),
        }
        print(f"{name:22s} {results[name]['median_us']:9.2f} us  success "
              f"{results[name]['success']:.4f}", file=sys.stderr)
    n_sp = 300 if args.quick else 1000
    sp = []
    for k in range(n_sp):
        t0 = time.perf_counter_ns()
        lsq_linear(W[k], U[k], bounds=(lo, hi), method="bvls")
        sp.append((time.perf_counter_ns() - t0) * 1e-3)
    baseline = {"scipy_bvls_median_us": float(np.median(sp)),
                "scipy_bvls_p99_us": float(np.percentile(sp, 99)),
                "highs_lp_margin_us": lp_time * 1e6}

    info = machine()
    table = render(results, baseline, info, K, float(reach.mean()), len(U2))
    print(table)
    if args.doc:
        update_doc(args.doc, table)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"machine": info, "results": results,
                                         "baseline": baseline, "K": K,
                                         "reachable": float(reach.mean())}, indent=1))
    failed = [n for n, goal in GOALS_US.items() if results[n]["median_us"] > goal]
    return 1 if failed else 0


def render(results: dict[str, Any], baseline: dict[str, float], info: dict[str, Any], K: int,
           reachable: float, n_path: int) -> str:
    lines = [
        f"Measured by `python benchmarks/bench_allocators.py` on {info['cpu']} "
        f"({info['cores']} logical cores, load {info['load'][0]:.2f}); python "
        f"{info['python']}, numpy {info['numpy']}, scipy {info['scipy']}, numba "
        f"{info['numba']}, qpsolvers {info['qpsolvers']}; cdpr @ {info['commit']}. "
        f"Random problems of the case 1 robot ({reachable:.1%} of {K:,} reachable by the "
        f"LP): each method's count is in the Problems column (the methods that are not "
        f"compiled get the first {min(r['n'] for r in results.values()):,}); the case 2 "
        f"path has {n_path:,} steps.",
        "",
        "| Method | Compiled | Problems | Median (µs) | p99 (µs) | Goal | Success vs LP | False "
        "feasible | Max bound violation (N) | Case 2 path: max \\|Δτ\\| (N) | mean \\|Δτ\\| (N) "
        "| infeasible steps |",
        "|---|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, r in results.items():
        goal = GOALS_US.get(name)
        verdict = "-" if goal is None else (
            f"≤ {goal:g} µs: {'pass' if r['median_us'] <= goal else 'FAIL'}")
        lines.append(
            f"| `{name}` | {'yes' if r['compiled'] else 'no'} | {r['n']:,} | "
            f"{r['median_us']:.2f} | "
            f"{r['p99_us']:.2f} | {verdict} | {r['success']:.2%} | {r['false_positive']} | "
            f"{r['max_bound_violation']:.3g} | {r['path_max_step']:.4g} | "
            f"{r['path_mean_step']:.3g} | {r['path_infeasible']} |")
    lines += ["", f"Baselines in the same run: SciPy `lsq_linear(method=\"bvls\")` "
              f"{baseline['scipy_bvls_median_us']:.0f} µs median "
              f"({baseline['scipy_bvls_p99_us']:.0f} µs p99); the HiGHS margin LP "
              f"{baseline['highs_lp_margin_us']:.0f} µs a problem; `nullspace` (the "
              f"closed form) {results['nullspace']['median_us']:.2f} µs."]
    return "\n".join(lines)


def update_doc(path: Path, table: str) -> None:
    text = path.read_text() if path.exists() else f"{BEGIN}\n{END}\n"
    if BEGIN not in text or END not in text:
        text += f"\n{BEGIN}\n{END}\n"
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    path.write_text(f"{head}{BEGIN}\n{table}\n{END}{tail}")


if __name__ == "__main__":
    sys.exit(main())
