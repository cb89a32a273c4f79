"""MPC (``controller: {type: mpc}``): control steps per second with horizon 10 on case 1, and
tracking on case 3 with the ``rigid_body`` plant, each next to SMC + BVLS in the same run.

Usage::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_mpc.py [--quick] [--json benchmarks/out/mpc.json]

1. Speed: ``scenarios/case1.yaml`` for 5 s (5,001 steps) with ``controller: {type: mpc,
   horizon: 10}`` (the default weights), solver DAQP and OSQP, steps
   per second of the thread's CPU time (``time.thread_time``: the time it had a core; the
   machine is shared) and per wall-clock second; SMC + BVLS (compiled) in the same run.
   Medians and min-max over interleaved repeats.
2. Tracking: case 3 whole, ``simulation.model=rigid_body``: MPC (DAQP) against SMC + BVLS:
   the largest per-axis RMSE and ME, wrench-missed, infeasible and out-of-bounds counts.

Goals (docs/sensing-control.md): >= 1,000 steps/s with horizon 10 on case 1; on case 3 MPC
misses no wrench and tracks at least as well as SMC + BVLS.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_core import NullSink, machine

ROOT = Path(__file__).resolve().parents[1]
MPC = "controller={type: mpc, horizon: 10%s}"


def _load(path: str, *overrides: str) -> Any:
    from cdpr_cli.scenario.loader import load_scenario

    return load_scenario(ROOT / "scenarios" / path, list(overrides)).model


def speed(quick: bool) -> dict[str, dict[str, dict[str, float]]]:
    """Steps per CPU second and per wall second (see the module docstring)."""
    from cdpr_cli.sim.runner import simulate

    short = "simulation.duration=5"
    models = {"mpc daqp": _load("case1.yaml", short, MPC % ""),
              "mpc osqp": _load("case1.yaml", short, MPC % ", solver: osqp"),
              "smc + bvls": _load("case1.yaml", short)}
    for m in models.values():
        simulate(m, NullSink())  # compile or load every entry point
    cpu: dict[str, list[float]] = {k: [] for k in models}
    wall: dict[str, list[float]] = {k: [] for k in models}
    for _ in range(2 if quick else 5):
        for k, m in models.items():
            t0 = time.thread_time()
            s = simulate(m, NullSink())
            cpu[k].append(s.n_samples / (time.thread_time() - t0))
            wall[k].append(s.n_samples / s.elapsed)

    def stats(v: list[float]) -> dict[str, float]:
        return {"median": float(np.median(v)), "min": float(np.min(v)), "max": float(np.max(v))}

    return {k: {"cpu": stats(cpu[k]), "wall": stats(wall[k])} for k in models}


def tracking() -> dict[str, dict[str, Any]]:
    """Case 3, rigid-body plant: MPC against SMC + BVLS."""
    from cdpr_cli.sim.runner import simulate_in_memory

    out = {}
    for name, extra in (("smc + bvls", []), ("mpc daqp", [MPC % ""])):
        s, _ = simulate_in_memory(_load("case3.yaml", "simulation.model=rigid_body", *extra))
        m = s.metrics
        out[name] = {"status": s.status, "pos_rmse": float(np.max(m["rmse"][:3])),
                     "ang_rmse": float(np.max(m["rmse"][3:])),
                     "pos_me": float(np.max(m["me"][:3])), "ang_me": float(np.max(m["me"][3:])),
                     "wrench_missed": int(m["wrench_missed_steps"]),
                     "infeasible": int(m["infeasible_steps"]),
                     "out_of_bounds": int(m["bound_violations"]),
                     "solve_median_us": float(m["solve_time_median"]) * 1e6}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", type=Path, default=ROOT / "benchmarks" / "out" / "mpc.json")
    args = ap.parse_args()
    mach = machine()
    sp = speed(args.quick)
    tr = tracking()
    mach["loadavg_end"] = list(os.getloadavg())
    print(f"CPU: {mach['cpu']}, load {mach['loadavg_start'][0]:.2f} -> "
          f"{mach['loadavg_end'][0]:.2f}")
    print("| case 1, 5 s | steps per CPU second | steps per wall-clock second |")
    print("|---|---:|---:|")
    for k, v in sp.items():
        c, w = v["cpu"], v["wall"]
        print(f"| {k} | {c['median']:,.0f} [{c['min']:,.0f}–{c['max']:,.0f}] | "
              f"{w['median']:,.0f} [{w['min']:,.0f}–{w['max']:,.0f}] |")
    print("| case 3, rigid_body | RMSE position (m) | RMSE angle (rad) | ME position (m) | "
          "ME angle (rad) | wrench missed | infeasible | out of bounds | solve median (µs) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for k, r in tr.items():
        print(f"| {k} | {r['pos_rmse']:.2e} | {r['ang_rmse']:.2e} | {r['pos_me']:.2e} | "
              f"{r['ang_me']:.2e} | {r['wrench_missed']} | {r['infeasible']} | "
              f"{r['out_of_bounds']} | {r['solve_median_us']:.0f} |")
    fast = sp["mpc daqp"]["cpu"]["median"] >= 1000
    mpc, smc = tr["mpc daqp"], tr["smc + bvls"]
    track = (mpc["wrench_missed"] == 0 and mpc["pos_rmse"] <= smc["pos_rmse"]
             and mpc["ang_rmse"] <= smc["ang_rmse"])
    print(f"goal >= 1,000 steps per CPU s (DAQP): {'pass' if fast else 'FAIL'}; "
          f"case 3 no wrench missed, RMSE <= SMC + BVLS: {'pass' if track else 'FAIL'}")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"machine": mach, "speed": sp, "tracking": tr}, indent=2),
                         encoding="utf-8")
    sys.exit(0 if fast and track else 1)


if __name__ == "__main__":
    main()
