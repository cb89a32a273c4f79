"""Plant-model speed: control steps/s of case 1 per plant model, baseline in the run.

Usage::

    python benchmarks/bench_plant.py [--repeats 7] [--json benchmarks/out/plant.json]

``scenarios/case1.yaml`` with ``bvls``, RK4, in the simulator (``runner.simulate`` with a
sink that discards, ``summary.elapsed``: the compiled loop alone), one run per variant
in round-robin order so that load changes hit every variant alike:

- ``paper`` (the baseline: today's plant),
- ``rigid_body`` with ideal cables (target >= 150,000 steps/s),
- elastic cables on winches with the substeps the default cable needs (4 for case 1;
  target >= 40,000 steps/s), on both plant models.

Prints a Markdown table (median and min-max over the repeats) and writes JSON with
every value, the CPU and the load average. Timings are wall-clock on a possibly shared
machine: compare rows of the same run only.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_core import NullSink, machine  # noqa: E402

from cdpr_cli.scenario.loader import load_scenario  # noqa: E402
from cdpr_cli.sim.runner import simulate  # noqa: E402

CASE1 = ROOT / "scenarios" / "case1.yaml"
VARIANTS: dict[str, tuple[list[str], float | None]] = {
    "paper (baseline)": ([], None),
    "rigid_body, ideal cables": (["simulation.model=rigid_body"], 150_000.0),
    # substeps: the rule of cdpr_cli.plant.cables gives 4 for case 1's default cable
    "paper, elastic cables (4 substeps)": (["robot.cable_model={type: elastic}",
                                           "robot.winches={}", "simulation.substeps=4"],
                                          40_000.0),
    "rigid_body, elastic cables (4 substeps)": (["simulation.model=rigid_body",
                                                "robot.cable_model={type: elastic}",
                                                "robot.winches={}", "simulation.substeps=4"],
                                               None),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--json", type=Path, default=ROOT / "benchmarks/out/plant.json")
    args = ap.parse_args()
    mach = machine()
    scenarios = {name: load_scenario(CASE1, over).model for name, (over, _) in VARIANTS.items()}
    for sc in scenarios.values():
        simulate(sc, NullSink())  # compile or load the kernels
    rates: dict[str, list[float]] = {name: [] for name in VARIANTS}
    for _ in range(args.repeats):
        for name, sc in scenarios.items():
            s = simulate(sc, NullSink())
            assert s.status == "complete"
            rates[name].append(s.n_samples / s.elapsed)
    mach["loadavg_end"] = list(os.getloadavg())
    base = float(np.median(rates["paper (baseline)"]))
    print(f"cpu: {mach['cpu']}, load {mach['loadavg_start'][0]:.2f} -> "
          f"{mach['loadavg_end'][0]:.2f}, {args.repeats} repeats")
    print("| variant | steps/s median | min - max | vs paper | target | pass |")
    print("|---|---:|---:|---:|---:|---|")
    out: dict[str, Any] = {"machine": mach, "variants": {}}
    for name, (_, target) in VARIANTS.items():
        r = np.array(rates[name])
        med = float(np.median(r))
        ok = None if target is None else med >= target
        print(f"| {name} | {med:,.0f} | {r.min():,.0f} - {r.max():,.0f} | {med / base:.2f} "
              f"| {'-' if target is None else f'{target:,.0f}'} "
              f"| {'info' if ok is None else ('pass' if ok else 'FAIL')} |")
        out["variants"][name] = {"rates": r.tolist(), "median": med, "target": target,
                                 "pass": ok}
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
