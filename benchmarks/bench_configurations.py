"""The core's gates: loop speed per configuration against the loop before the families, and
the compile time of a first and a second configuration.

Usage::

    python benchmarks/bench_configurations.py [--repeats 5] [--compile-repeats 3] \\
        [--json benchmarks/out/configs.json]

1. **Loop against the old loop.** ``cdpr run scenarios/case1.yaml --set
   simulation.duration=200`` (200,001 steps, paper plant, BVLS) as a subprocess, here and
   in a temporary worktree of commit ``5c2ce35`` (the project's loop before the plant,
   cable, sensing and controller families), alternating, each with its own warm numba
   cache; the steps/s are the ones ``cdpr run`` prints (loop time only, the file writer
   included). The results of the two are compared sample by sample.
2. **Configurations**, same command and same reading: ``rigid_body``; encoders with forward
   kinematics; elastic cables on winches at 4 substeps; a plugin allocator that is a copy
   of ``nullspace`` (``examples/plugins``, put on ``PYTHONPATH``) against the built-in.
3. **Compile.** A fresh ``NUMBA_CACHE_DIR``: the user CPU time of the first ``cdpr run`` of
   case 1, then of ``rigid_body`` + ``nullspace`` on the same cache (what the second
   configuration adds), then the old loop's first run on its own fresh cache;
   ``--compile-repeats`` rounds of the three, alternating.

Timings are medians of ``--repeats`` runs with their min-max; the load average is printed
first. Compare numbers of one run only.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "5c2ce35"
CASE1 = "scenarios/case1.yaml"
LONG = ["--set", "simulation.duration=200"]
RATE = re.compile(r"\(([\d,]+) steps/s\)")


def cdpr(tree: Path, args: list[str], cache: Path, env: dict[str, str] | None = None
         ) -> tuple[subprocess.CompletedProcess[str], float]:
    """Run ``python -m cdpr_cli ARGS`` from ``tree``; returns the process and its user CPU s."""
    e = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(tree), **(env or {})}
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
    r = subprocess.run([sys.executable, "-m", "cdpr_cli", *args], cwd=tree, env=e,
                       capture_output=True, text=True, timeout=3600)
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - before
    if r.returncode != 0:
        raise RuntimeError(f"cdpr {' '.join(args)} failed in {tree}:\n{r.stderr}")
    return r, cpu


def steps_per_s(tree: Path, args: list[str], cache: Path, out: Path,
                env: dict[str, str] | None = None) -> float:
    r, _ = cdpr(tree, ["run", *args, "-o", str(out), "-q"], cache, env)
    m = RATE.search(r.stderr)
    if m is None:
        raise RuntimeError(f"no steps/s in: {r.stderr}")
    return float(m.group(1).replace(",", ""))


def spread(values: list[float]) -> dict[str, Any]:
    return {"median": float(np.median(values)), "min": min(values), "max": max(values),
            "all": values}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--compile-repeats", type=int, default=3)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                            capture_output=True).stdout.strip()
    print(f"load average {os.getloadavg()}; commit {commit}", flush=True)
    report: dict[str, Any] = {}
    # the baseline's worktree and both warm caches persist in benchmarks/out/ (ignored by
    # git), so that a second run does not compile again; compile times use fresh caches
    keep = ROOT / "benchmarks" / "out" / "configurations"
    old = keep / f"worktree-{BASELINE}"
    if not (old / "cdpr_cli").is_dir():
        shutil.rmtree(old, ignore_errors=True)
        subprocess.run(["git", "worktree", "prune"], cwd=ROOT, check=True)
        subprocess.run(["git", "worktree", "add", "--detach", str(old), BASELINE], cwd=ROOT,
                       check=True, capture_output=True)
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        cache_old, cache_new = keep / "cache-old", keep / "cache-new"
        plugin = t / "plugin-site"
        subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                        "--no-build-isolation", "--target", str(plugin),
                        str(ROOT / "examples" / "plugins")], check=True)
        penv = {"PYTHONPATH": f"{ROOT}{os.pathsep}{plugin}"}
        cases: dict[str, tuple[Path, list[str], Path, dict[str, str] | None]] = {
            "old loop (5c2ce35), paper + bvls": (old, [CASE1, *LONG], cache_old, None),
            "paper + bvls": (ROOT, [CASE1, *LONG], cache_new, None),
            "rigid_body + bvls": (ROOT, [CASE1, *LONG, "--set",
                                         "simulation.model=rigid_body"], cache_new, None),
            "encoders (FK) + bvls": (ROOT, [CASE1, *LONG, "--set",
                                            "sensing={type: encoders}"], cache_new, None),
            "elastic, 4 substeps": (ROOT, [CASE1, *LONG, "--set",
                                           "robot.cable_model={type: elastic}", "--set",
                                           "robot.winches={}", "--set",
                                           "simulation.substeps=4"], cache_new, None),
            "nullspace (built-in)": (ROOT, [CASE1, *LONG, "-a", "nullspace"], cache_new,
                                     None),
            "nullspace (plugin copy)": (ROOT, [CASE1, *LONG, "-a", "example_nullspace"],
                                        cache_new, penv),
        }
        rates: dict[str, list[float]] = {k: [] for k in cases}
        for tree, a, cache, env in cases.values():  # warm every cache once
            steps_per_s(tree, a, cache, t / "warm.h5", env)
        for rep in range(args.repeats):
            for name, (tree, a, cache, env) in cases.items():
                rates[name].append(steps_per_s(tree, a, cache, t / f"{rep}.h5", env))
            print(f"repeat {rep + 1}/{args.repeats} done", flush=True)
        report["loop"] = {k: spread(v) for k, v in rates.items()}
        print(json.dumps({k: v["median"] for k, v in report["loop"].items()}), flush=True)
        # same results as the old loop
        steps_per_s(old, [CASE1], cache_old, t / "old.h5")
        steps_per_s(ROOT, [CASE1], cache_new, t / "new.h5")
        import h5py

        with h5py.File(t / "old.h5") as f, h5py.File(t / "new.h5") as g:
            same = all(np.array_equal(f[k][()], g[k][()]) for k in
                       ("state/pose", "state/velocity", "tension/requested",
                        "tension/applied", "control/wrench"))
        report["bit_identical_to_old_loop"] = same
        # compile: fresh caches, alternating the two trees (this VM's speed drifts by up
        # to a third within minutes: only runs side by side compare)
        first, second, old_first = [], [], []
        for rep in range(args.compile_repeats):
            fresh = t / f"cache-fresh-{rep}"
            first.append(cdpr(ROOT, ["run", CASE1, "-o", str(t / "c1.h5"), "-q"], fresh)[1])
            second.append(cdpr(ROOT, ["run", CASE1, "--set", "simulation.model=rigid_body",
                                      "-a", "nullspace", "-o", str(t / "c2.h5"), "-q"],
                               fresh)[1])
            old_first.append(cdpr(old, ["run", CASE1, "-o", str(t / "c0.h5"), "-q"],
                                  t / f"cache-old-fresh-{rep}")[1])
            shutil.rmtree(fresh)
            print(f"compile {rep + 1}/{args.compile_repeats}: first {first[-1]:.1f} s, "
                  f"second +{second[-1]:.1f} s, old loop {old_first[-1]:.1f} s", flush=True)
        report["compile_user_cpu_s"] = {
            "first run, case 1": spread(first),
            "second configuration (rigid_body + nullspace)": spread(second),
            "old loop (5c2ce35), first run": spread(old_first)}
    base = report["loop"]["old loop (5c2ce35), paper + bvls"]["median"]
    print("\n| configuration | steps/s median [min-max] | vs old loop |")
    print("|---|---:|---:|")
    for name, r in report["loop"].items():
        print(f"| {name} | {r['median']:,.0f} [{r['min']:,.0f}-{r['max']:,.0f}] | "
              f"{r['median'] / base:.2f}x |")
    builtin = report["loop"]["nullspace (built-in)"]["median"]
    print(f"\nplugin nullspace / built-in: "
          f"{report['loop']['nullspace (plugin copy)']['median'] / builtin:.2f}x")
    print(f"case 1 bit-identical to the old loop: {report['bit_identical_to_old_loop']}")
    print("\n| compile (fresh cache) | user CPU s median [min-max] |")
    print("|---|---:|")
    for name, v in report["compile_user_cpu_s"].items():
        print(f"| {name} | {v['median']:.1f} [{v['min']:.1f}-{v['max']:.1f}] |")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
