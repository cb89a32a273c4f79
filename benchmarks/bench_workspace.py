"""Benchmark of ``cdpr workspace``: kernel throughput, 1M-point map, LP and BVLS per pose.

Run from the repository root::

    python benchmarks/bench_workspace.py            # about 1-2 minutes
    python benchmarks/bench_workspace.py --quick    # fewer repeats

Prints a table and writes ``benchmarks/out/workspace.json``. Everything is
measured in the same run on the same poses: the 8-cable case-1 robot
(scenarios/case1.yaml), static case (gravity only, zero wrench box), random
positions in the frame at zero orientation.

- kernel: :func:`cdpr_cli.workspace.margin.capacity_margin` on 200,000 poses, with
  1 and 2 numba threads; median over repeats, min-max spread;
- map: :func:`cdpr_cli.workspace.grid.compute_map` on a 100 x 100 x 100 grid with
  2 jobs, and the whole command ``cdpr workspace ... --jobs 2`` in a subprocess
  (start-up, scenario, kernel load, map, HDF5 write);
- oracles: ``scipy.optimize.linprog(method="highs")`` (one feasibility LP per
  pose, i.e. per corner of the static wrench set) and
  ``scipy.optimize.lsq_linear(method="bvls")`` (residual test) per pose, with
  the agreement of their verdicts with the kernel's;
- compile: the kernel compiled into an empty numba cache (subprocess), and
  loaded from a warm cache, reported separately.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
OUT = ROOT / "benchmarks" / "out" / "workspace.json"


def cpu_info() -> dict[str, Any]:
    """CPU model, logical CPUs and load average of this machine."""
    model = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    return {"model": model, "logical_cpus": os.cpu_count(), "loadavg_at_start": list(load)}


def versions() -> dict[str, str]:
    import h5py
    import numba
    import scipy

    from cdpr_cli import __version__

    return {"python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "numba": numba.__version__, "h5py": h5py.__version__,
            "cdpr": __version__, "platform": platform.platform()}


def _cpu(children: bool = False) -> float:
    """User + system CPU time (s) of this process (all threads) or of its children."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN if children else resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _machine_busy() -> float:
    """CPU time (s) used by everything on the machine so far, from /proc/stat."""
    try:
        fields = Path("/proc/stat").read_text().splitlines()[0].split()[1:]
    except OSError:
        return float("nan")
    user, nice, system, _idle, _iowait, irq, softirq, steal = (int(v) for v in fields[:8])
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


Measured = tuple[list[float], list[float], list[float]]


def timed(fn: Callable[[], Any], repeats: int, children: bool = False) -> Measured:
    """Wall times, own CPU times and other processes' CPU times (s) of ``repeats`` calls."""
    wall, cpu, other = [], [], []
    for _ in range(repeats):
        c = _cpu(children)
        b = _machine_busy()
        t = time.perf_counter()
        fn()
        wall.append(time.perf_counter() - t)
        cpu.append(_cpu(children) - c)
        other.append(max(0.0, _machine_busy() - b - cpu[-1]))
    return wall, cpu, other


def stats(measured: Measured, per: int) -> dict[str, float]:
    """Median and min-max of wall times, per-item figures (``per`` items each), CPU time.

    ``cpu_per_wall`` near the number of jobs means the threads really ran in
    parallel; near 1 on a 2-job run means the machine had no second core free,
    which ``other_cpu_per_wall`` (cores used by other processes meanwhile) shows.
    """
    times, cpu, other = measured
    med = statistics.median(times)
    return {"median_s": med, "min_s": min(times), "max_s": max(times), "repeats": len(times),
            "cpu_median_s": statistics.median(cpu),
            "cpu_per_wall": statistics.median(c / w for c, w in zip(cpu, times, strict=True)),
            "other_cpu_per_wall": statistics.median(o / w for o, w in zip(other, times,
                                                                          strict=True)),
            "items": per, "per_item_us": 1e6 * med / per,
            "per_item_us_min": 1e6 * min(times) / per, "per_item_us_max": 1e6 * max(times) / per,
            "items_per_s": per / med, "items_per_s_min": per / max(times),
            "items_per_s_max": per / min(times)}


def compile_times() -> dict[str, float]:
    """First-call time of the kernel with an empty cache (compile) and a warm cache (load)."""
    code = ("import time, numpy as np\n"
            "t0 = time.perf_counter()\n"
            "from cdpr_cli.workspace.robot import WorkspaceRobot\n"
            "from cdpr_cli.workspace.margin import capacity_margin\n"
            "t1 = time.perf_counter()\n"
            "b = np.array([[0,2,0],[2,2,0],[2,0,0],[0,0,0],[0,2,4],[2,2,4],[2,0,4],[0,0,4.]])\n"
            "p = 0.1 * np.ones((8, 3)) * np.array([1, -1, 1])\n"
            "r = WorkspaceRobot(b, p + 0.01 * np.arange(24).reshape(8, 3), 0.0, 200.0, mass=10)\n"
            "capacity_margin(np.array([[1, 1, 2, 0, 0, 0.]]), r)\n"
            "t2 = time.perf_counter()\n"
            "print(t1 - t0, t2 - t1)\n")
    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as cache:
        for label in ("cold", "warm"):
            env = {**os.environ, "NUMBA_CACHE_DIR": cache}
            res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                 env=env, check=True, cwd=ROOT)
            imp, first = (float(v) for v in res.stdout.split())
            out[f"{label}_import_s"] = imp
            out[f"{label}_first_call_s"] = first
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and oracle poses")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    repeats = 3 if args.quick else 7
    n_oracle = 200 if args.quick else 1000

    from scipy.optimize import linprog, lsq_linear

    from cdpr_cli.model.geometry import wrench_matrices
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.workspace.grid import build_grid, compute_map, numba_threads
    from cdpr_cli.workspace.margin import capacity_margin
    from cdpr_cli.workspace.robot import WorkspaceRobot

    report: dict[str, Any] = {"cpu": cpu_info(), "versions": versions(),
                              "robot": "scenarios/case1.yaml (8 cables, 10 kg, 0..200 N), "
                                       "static (gravity only), zero orientation"}
    print(f"CPU: {report['cpu']['model']} x {report['cpu']['logical_cpus']}, load "
          f"{report['cpu']['loadavg_at_start'][0]:.2f}", flush=True)
    report["compile"] = compile_times()

    robot = WorkspaceRobot.from_scenario(load_scenario(CASE1).model)
    rng = np.random.default_rng(0)
    n = 200_000
    poses = np.zeros((n, 6))
    poses[:, :3] = rng.uniform((0.0, 0.0, 0.0), (2.0, 2.0, 4.0), size=(n, 3))
    capacity_margin(poses[:10], robot)  # load the kernel

    kernel: dict[str, Any] = {}
    for jobs in (1, 2):
        with numba_threads(jobs) as used:
            capacity_margin(poses[:1000], robot)
            times = timed(lambda: capacity_margin(poses, robot), repeats)
        kernel[f"jobs_{used}"] = stats(times, n)
    report["kernel"] = kernel

    # a 1,000,000-point map, 2 jobs: library call and the whole command
    grid = build_grid((0, 0, 0), (2, 2, 4), (0.02, 0.02, 0.04))
    assert grid.n_points == 1_000_000
    maps: list[Any] = []
    map_times = timed(lambda: maps.append(compute_map(robot, grid, [(0.0, 0.0, 0.0)], jobs=2)),
                      max(2, repeats // 2))
    report["map_1M_jobs2"] = stats(map_times, grid.n_points)
    report["map_1M_jobs2"]["feasible_fraction"] = maps[-1].summary()["feasible_fraction"]
    with tempfile.TemporaryDirectory() as tmp:
        command = [sys.executable, "-m", "cdpr_cli", "workspace", str(CASE1), "--resolution",
                   "0.02,0.02,0.04", "--jobs", "2", "-o", str(Path(tmp) / "ws.h5")]
        # one untimed run fills the kernel cache for the current sources
        subprocess.run(command, check=True, capture_output=True, cwd=ROOT)
        cli_times = timed(lambda: subprocess.run(command, check=True, capture_output=True,
                                                 cwd=ROOT), max(2, repeats // 2), children=True)
    report["cli_1M_jobs2"] = stats(cli_times, grid.n_points)

    # oracles on the same kind of poses, one LP / BVLS per pose
    sub = poses[:n_oracle]
    Ws = wrench_matrices(sub, robot.base, robot.platform)
    w = robot.static_wrench()
    bounds = list(zip(robot.tension_min, robot.tension_max, strict=True))
    zeros = np.zeros(robot.n_cables)

    def lp_all() -> list[bool]:
        return [linprog(zeros, A_eq=W, b_eq=w, bounds=bounds, method="highs").status == 0
                for W in Ws]

    def bvls_all() -> list[bool]:
        out = []
        for W in Ws:
            x = lsq_linear(W, w, bounds=(robot.tension_min, robot.tension_max),
                           method="bvls").x
            out.append(bool(np.linalg.norm(W @ x - w) <= 1e-9 * (1 + np.linalg.norm(w))))
        return out

    oracle_repeats = 3 if args.quick else 5
    report["linprog_highs"] = stats(timed(lp_all, oracle_repeats), n_oracle)
    report["lsq_linear_bvls"] = stats(timed(bvls_all, oracle_repeats), n_oracle)
    ours = capacity_margin(sub, robot).feasible
    lp, bv = np.array(lp_all()), np.array(bvls_all())
    report["agreement"] = {"poses": n_oracle, "feasible_fraction": float(ours.mean()),
                           "kernel_vs_lp_disagree": int(np.sum(ours != lp)),
                           "kernel_vs_bvls_disagree": int(np.sum(ours != bv))}
    k1 = report["kernel"]["jobs_1"]["per_item_us"]
    report["speedup_vs_lp"] = report["linprog_highs"]["per_item_us"] / k1
    report["speedup_vs_bvls"] = report["lsq_linear_bvls"]["per_item_us"] / k1
    report["cpu"]["loadavg_at_end"] = list(os.getloadavg())

    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")

    rows = [
        ("kernel, 1 job", report["kernel"]["jobs_1"], "poses/s"),
        ("kernel, 2 jobs", report["kernel"].get("jobs_2", report["kernel"]["jobs_1"]),
         "poses/s"),
        ("1M map, 2 jobs (compute_map)", report["map_1M_jobs2"], "s"),
        ("1M map, 2 jobs (whole cdpr command)", report["cli_1M_jobs2"], "s"),
        ("linprog HiGHS, 1 LP per pose", report["linprog_highs"], "us/pose"),
        ("lsq_linear bvls per pose", report["lsq_linear_bvls"], "us/pose"),
    ]
    print(f"\n{'what':40s} {'median':>14s} {'min .. max':>26s}")
    for name, s, unit in rows:
        if unit == "poses/s":
            print(f"{name:40s} {s['items_per_s']:>12,.0f}/s {s['items_per_s_min']:>12,.0f} .. "
                  f"{s['items_per_s_max']:,.0f}  ({s['per_item_us']:.2f} us/pose, "
                  f"CPU/wall {s['cpu_per_wall']:.2f}, others {s['other_cpu_per_wall']:.2f})")
        elif unit == "s":
            print(f"{name:40s} {s['median_s']:>13.2f}s {s['min_s']:>12.2f} .. {s['max_s']:.2f}"
                  f"  (CPU/wall {s['cpu_per_wall']:.2f}, others {s['other_cpu_per_wall']:.2f})")
        else:
            print(f"{name:40s} {s['per_item_us']:>11.1f} us {s['per_item_us_min']:>12.1f} .. "
                  f"{s['per_item_us_max']:.1f}")
    c = report["compile"]
    print(f"\ncompile (empty cache): first call {c['cold_first_call_s']:.2f} s; "
          f"warm cache: {c['warm_first_call_s']:.2f} s")
    a = report["agreement"]
    print(f"verdicts on {a['poses']} poses ({100 * a['feasible_fraction']:.1f} % feasible): "
          f"kernel vs LP differ on {a['kernel_vs_lp_disagree']}, vs BVLS on "
          f"{a['kernel_vs_bvls_disagree']}")
    print(f"kernel (1 job) is {report['speedup_vs_lp']:,.0f}x faster than the LP and "
          f"{report['speedup_vs_bvls']:,.0f}x faster than BVLS per pose")
    print(f"wrote {args.out.relative_to(ROOT) if args.out.is_relative_to(ROOT) else args.out}")


if __name__ == "__main__":
    main()
