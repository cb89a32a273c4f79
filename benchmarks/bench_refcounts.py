"""Reference-count operations per step of the compiled loop, here and at commit 5c2ce35.

Usage::

    python benchmarks/bench_refcounts.py [--steps 200]

numba increments and decrements the reference count of every array of a tuple each time
the tuple is read or bound to an argument; each is an atomic operation, and in the
closed loop they cost more time than the arithmetic. Unlike a timing, their number does
not depend on the machine's load, so this benchmark counts them: it runs ``--steps``
steps of case 1 (after 50 steps of warm-up) in a child process, with ``gdb`` attached
counting the calls of ``NRT_incref``, for each configuration, and for the loop of commit
``5c2ce35`` (the project's loop before the plant, cable, sensing and controller
families; its worktree is the one of ``bench_configurations.py``). Needs ``gdb``.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "5c2ce35"
WARMUP = 50

# the child: build case 1's kernel inputs as `cdpr run` does, run WARMUP steps, wait for
# gdb, run the counted steps, then stop itself with SIGTRAP so gdb reads its counters
CHILD = r'''
import os, signal, sys, time
import numpy as np
overrides = sys.argv[1].split(";") if sys.argv[1] else []
steps, warmup = int(sys.argv[2]), int(sys.argv[3])
path = sys.argv[4] if len(sys.argv) > 4 else "scenarios/case1.yaml"
from cdpr_cli.scenario.loader import load_scenario
scenario = load_scenario(path, overrides).model
from cdpr_cli.allocation.bvls import make_bvls_work
from cdpr_cli.sim.loop import Noise, Scratch, make_chunk
from cdpr_cli.sim import runner
m, size = len(scenario.robot.cables), warmup + steps
if hasattr(runner, "build_plan"):  # this tree: one loop per configuration
    from cdpr_cli.plant.registry import make_work
    from cdpr_cli.sensing.kernels import make_sensing_work
    plan = runner.build_plan(scenario, None)
    setup, run_chunk = runner.build_setup(plan), plan.compiled().run_chunk
    n = plan.motion.n
    if n == 6:
        work = make_work(plan.dynamics.code, plan.cable_model.code, m)
    else:  # a motion pattern's restricted plant, as the runner builds it
        from cdpr_cli.plant.restricted import make_pattern_work
        work = make_pattern_work(plan.dynamics.code, plan.cable_model.code, m,
                                 plan.motion.free, setup.plant.inertia, plan.com_offset)
    scr = Scratch(np.zeros((6, m)), np.zeros((3, 3)), np.zeros(6), np.zeros(2, np.int64),
                  work, make_bvls_work(m), np.zeros(2),
                  make_sensing_work(setup.sensing, m, plan.motion.free), np.zeros((n, m)),
                  np.zeros(n))
    noise = Noise(np.zeros((size, 1, 6)), np.zeros((size, 6)), np.zeros((size, 6)),
                  np.zeros((size, m)))
    args = (10**15,)
else:  # the loop of 5c2ce35
    from cdpr_cli.sim.integrators import make_rk4_work
    from cdpr_cli.sim.loop import run_chunk
    setup = runner.build_setup(scenario, None)[0]
    scr = Scratch(np.zeros((6, m)), np.zeros((3, 3)), np.zeros(6), np.zeros(2, np.int64),
                  make_rk4_work(m), make_bvls_work(m))
    noise = Noise(np.zeros((size, 1, 6)), np.zeros((size, 6)), np.zeros((size, 6)))
    args = ()
total = runner.n_samples(scenario)
X, V = np.array(scenario.initial.pose, float), np.array(scenario.initial.velocity, float)
out = make_chunk(size, m)
run_chunk(setup, 0, warmup, total, X, V, noise, out, scr, *args)
print("ready", flush=True)
time.sleep(5)
run_chunk(setup, warmup, steps, total, X, V, noise, out, scr, *args)
os.kill(os.getpid(), signal.SIGTRAP)
'''

CASES = {
    "paper + bvls": "",
    "rigid_body + bvls": "simulation.model=rigid_body",
    "encoders (FK) + bvls": "sensing={type: encoders}",
    "elastic cables on winches, 4 substeps":
        "robot.cable_model={type: elastic};robot.winches={};simulation.substeps=4",
}


MOTION = {
    "case 1 (6 DOF, 8 cables)": "scenarios/case1.yaml",
    "planar4 (1R2T, 4 cables)": "scenarios/planar4.yaml",
    "point_xz (2T, 4 cables)": "scenarios/point_xz.yaml",
    "crane3t (3T, 4 cables)": "scenarios/crane3t.yaml",
}
"""``--motion``: paper + bvls on the motion-pattern examples beside case 1 (this tree only)."""


def increfs_per_step(tree: Path, overrides: str, steps: int, cache: Path,
                     scenario: str = "scenarios/case1.yaml") -> float:
    """``NRT_incref`` calls per step of ``steps`` steps of ``scenario`` (default case 1)
    with ``overrides``."""
    env = {**os.environ, "PYTHONPATH": str(tree), "NUMBA_CACHE_DIR": str(cache)}
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "child.py"
        script.write_text(CHILD)
        child = subprocess.Popen([sys.executable, str(script), overrides, str(steps),
                                  str(WARMUP), scenario], cwd=tree, env=env, stdout=subprocess.PIPE,
                                 stderr=subprocess.DEVNULL, text=True)
        assert child.stdout is not None
        if child.stdout.readline().strip() != "ready":  # compiles first, if it must
            child.kill()
            raise RuntimeError(f"the child did not start in {tree} ({overrides!r})")
        gdb = subprocess.run(
            ["gdb", "-p", str(child.pid), "-batch", "-ex", "break NRT_incref", "-ex",
             "ignore 1 1000000000", "-ex", "continue", "-ex", "info breakpoints", "-ex",
             "kill"], capture_output=True, text=True, timeout=1800)
        child.wait()
    hits = re.search(r"already hit (\d+) time", gdb.stdout)
    if hits is None:
        raise RuntimeError(f"gdb counted nothing:\n{gdb.stdout[-2000:]}")
    return int(hits.group(1)) / steps


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--motion", action="store_true",
                    help="count the motion-pattern examples beside case 1 (no baseline)")
    args = ap.parse_args()
    if shutil.which("gdb") is None:
        print("needs gdb (apt-get install gdb)", file=sys.stderr)
        return 2
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                            capture_output=True).stdout.strip()
    keep = ROOT / "benchmarks" / "out" / "configurations"
    if args.motion:
        print(f"commit {commit}; {args.steps} steps after {WARMUP} of warm-up, paper + bvls\n")
        print("| scenario | NRT_incref per step |")
        print("|---|---:|")
        for name, path in MOTION.items():
            n = increfs_per_step(ROOT, "", args.steps, keep / "cache-new", path)
            print(f"| {name} | {n:,.0f} |", flush=True)
        return 0
    old = keep / f"worktree-{BASELINE}"
    if not (old / "cdpr_cli").is_dir():
        subprocess.run(["git", "worktree", "add", "--detach", str(old), BASELINE], cwd=ROOT,
                       check=True, capture_output=True)
    start = time.perf_counter()
    print(f"commit {commit}; {args.steps} steps of case 1 after {WARMUP} of warm-up\n")
    print("| loop | configuration | NRT_incref per step |")
    print("|---|---|---:|")
    base = increfs_per_step(old, "", args.steps, keep / "cache-old")
    print(f"| {BASELINE} | paper + bvls | {base:,.0f} |", flush=True)
    for name, overrides in CASES.items():
        n = increfs_per_step(ROOT, overrides, args.steps, keep / "cache-new")
        print(f"| {commit} | {name} | {n:,.0f} |", flush=True)
    print(f"\n({time.perf_counter() - start:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
