"""Sweep benchmark: a Monte Carlo of case 2 with ``store: metrics``.

Usage::

    python benchmarks/bench_sweep.py [--cases 1000] [--duration SECONDS] [--json FILE]

Runs the same ``--cases``-case Monte Carlo of ``scenarios/case2.yaml`` (platform mass
uniform in [7, 13] kg, the x amplitude of the sine disturbance uniform in [0, 4] N, one
child seed per case, ``store: metrics``) three ways, each in a fresh folder:

1. 1 worker (the in-process engine, ``-j 1``);
2. 2 worker processes (``-j 2``, spawn and kernel loading included);
3. baseline in the same run: the bare closed loop, ``runner.simulate`` on each case's
   validated scenario with a sink that discards, in this process (no sweep machinery).

Reported: wall time at 1 and 2 workers and the speed-up (target >= 1.7x on 2 cores),
per-case overhead = (sweep wall time at 1 worker - baseline wall time) / cases
(target <= 30 ms; it holds validation, setup, metrics, summary writes and progress),
and the same in CPU seconds (insensitive to the share of a core the runs got),
the median loop time per case, peak RSS of the parent and of the largest worker,
and the disk used by each folder. ``--duration`` shortens every case (default: the
whole 20 s trajectory); the number of cases and the duration are printed with the
results. Timings are wall clock: on a shared machine the load average (printed) matters,
and so does the CPU the sweep actually received (CPU seconds of the sweep's processes
over its wall time, printed as "cores received"): a speed-up needs a second core to get.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _sweep_file(folder: Path, cases: int, duration: float | None) -> Path:
    path = folder / "bench.yaml"
    extra = f"set: {{simulation.duration: {duration}}}\n" if duration else ""
    path.write_text(
        "schema_version: 1\nname: bench\n"
        f"base: {ROOT / 'scenarios' / 'case2.yaml'}\n{extra}"
        f"random:\n  n: {cases}\n  robot.platform.mass: {{uniform: [7.0, 13.0]}}\n"
        "  disturbances.0.amplitude.0: {uniform: [0.0, 4.0]}\n"
        "seeds: 1\nseed: 13\nstore: metrics\n")
    return path


def _du(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def _run_cli(sweep: Path, out: Path, jobs: int) -> dict[str, float]:
    """``cdpr sweep`` as a subprocess: wall time and the child's peak RSS."""
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    before = ru0.ru_maxrss
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "cdpr_cli", "sweep", str(sweep), "-o", str(out),
                        "-j", str(jobs), "--no-report", "-q"], capture_output=True, text=True,
                       env={**os.environ, "PYTHONPATH": str(ROOT)})
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"sweep failed ({r.returncode}): {r.stderr}")
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    after = ru1.ru_maxrss
    cpu = (ru1.ru_utime + ru1.ru_stime) - (ru0.ru_utime + ru0.ru_stime)
    timing = (out / "timing.csv").read_text().splitlines()[1:]
    loops = sorted(float(line.split(",")[2]) for line in timing)
    return {"wall_s": wall, "cpu_s": cpu, "cores_received": cpu / wall,
            "peak_rss_children_mb": max(before, after) / 1024,
            "median_loop_s": loops[len(loops) // 2], "sum_loop_s": sum(loops),
            "disk_bytes": _du(out), "rows": len(timing)}


def _baseline(sweep: Path) -> dict[str, float]:
    """The bare loop: ``simulate`` on every case's scenario, in this process."""
    from cdpr_cli.sim.runner import simulate
    from cdpr_cli.study.runner import plan
    from cdpr_cli.study.spec import load_sweep
    from cdpr_cli.study.worker import _NullSink

    p = plan(load_sweep(sweep))
    from cdpr_cli.study.cases import build_scenario, parse_base

    data = parse_base(p.base_text, str(p.spec.base))
    models = [build_scenario(p.base_text, "b", data, c.overrides).model for c in p.cases]
    simulate(models[0], _NullSink())  # load the kernels outside the timing
    t0, c0 = time.perf_counter(), time.process_time()
    loop = 0.0
    for m in models:
        loop += simulate(m, _NullSink()).elapsed
    return {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
            "sum_loop_s": loop}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=1000)
    ap.add_argument("--duration", type=float, default=None,
                    help="simulated seconds per case (default: case 2's 20 s)")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    load = os.getloadavg()
    tmp = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        sweep = _sweep_file(tmp, args.cases, args.duration)
        # warm the kernel cache so neither timed run pays the compilation
        subprocess.run([sys.executable, "-m", "cdpr_cli", "run", str(ROOT / "scenarios" /
                        "case2.yaml"), "--set", "simulation.duration=0.01", "-o",
                        str(tmp / "warm.h5"), "-q"], check=True, capture_output=True,
                       env={**os.environ, "PYTHONPATH": str(ROOT)})
        one = _run_cli(sweep, tmp / "j1", 1)
        two = _run_cli(sweep, tmp / "j2", 2)
        base = _baseline(sweep)
        same = (tmp / "j1" / "summary.csv").read_bytes() == (tmp / "j2" / "summary.csv"
                                                             ).read_bytes()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    n = args.cases
    speedup = one["wall_s"] / two["wall_s"]
    overhead = (one["wall_s"] - base["wall_s"]) / n
    # the same in CPU time: what the machinery costs, whatever share of a core it got
    overhead_cpu = (one["cpu_s"] - base["cpu_s"]) / n
    result = {
        "cases": n, "duration_s": args.duration or 20.0, "cores": os.cpu_count(),
        "loadavg_before": load, "loadavg_after": os.getloadavg(),
        "one_worker": one, "two_workers": two, "baseline_bare_loop": base,
        "speedup": speedup, "overhead_per_case_s": overhead,
        "overhead_cpu_per_case_s": overhead_cpu,
        "summaries_identical": same,
        "peak_rss_bench_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }
    print(f"{n} cases of case 2 ({result['duration_s']:g} s each, store: metrics), "
          f"load average {load[0]:.2f} before, {result['loadavg_after'][0]:.2f} after")
    print(f"  1 worker : {one['wall_s']:8.1f} s   ({one['wall_s'] / n * 1e3:.1f} ms/case), "
          f"CPU {one['cpu_s']:.1f} s = {one['cores_received']:.2f} cores received")
    print(f"  2 workers: {two['wall_s']:8.1f} s   speed-up {speedup:.2f}x "
          f"(target >= 1.7x) {'pass' if speedup >= 1.7 else 'FAIL'}, CPU {two['cpu_s']:.1f} s "
          f"= {two['cores_received']:.2f} cores received")
    print(f"  bare loop: {base['wall_s']:8.1f} s   (baseline, this process), CPU "
          f"{base['cpu_s']:.1f} s")
    print(f"  overhead : {overhead * 1e3:8.1f} ms/case (target <= 30 ms) "
          f"{'pass' if overhead <= 0.030 else 'FAIL'}; median loop "
          f"{one['median_loop_s'] * 1e3:.1f} ms/case; in CPU time {overhead_cpu * 1e3:.1f} "
          "ms/case (process start, validation, setup, metrics, summary)")
    rss = max(one["peak_rss_children_mb"], two["peak_rss_children_mb"])
    print(f"  peak RSS : {rss:.0f} MB (largest sweep process), bench "
          f"{result['peak_rss_bench_mb']:.0f} MB")
    print(f"  disk     : {one['disk_bytes'] / 1e6:.2f} MB for {n} cases "
          f"({one['disk_bytes'] / n:.0f} B/case); summaries identical: {same}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
