"""Where a first run's compile goes: a cold ``cdpr run scenarios/case1.yaml``, in-process.

Usage::

    python benchmarks/bench_compile.py [--commit REV ...]

For this tree and for each ``--commit`` (checked out into a temporary worktree), one cold
run into an empty ``NUMBA_CACHE_DIR``, alternating, in a child process that records
numba's compile events (exclusive time per compiled function) and times LLVM's work
(each code library's function passes, module passes and machine-code generation). It
prints, per tree: the run's CPU time, LLVM's share, the generated loop's exclusive time,
BVLS's and the path check's margin kernel's inclusive times. One cold run each: compare
trees of one run only (this VM's speed drifts).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

ROWS = {"loop": ("run_chunk", "excl"), "bvls": ("cdpr_cli.allocation.bvls.kernel", "incl"),
        "path check": ("cdpr_cli.workspace.margin._margins_of_matrices", "incl")}


def child(cache: str, out: str) -> None:
    """One cold run of case 1 with the compile events and LLVM's time recorded."""
    os.environ["NUMBA_CACHE_DIR"] = cache
    from numba.core import codegen
    from numba.core import event as ev

    llvm = [0.0]
    for name in ("_optimize_final_module", "_finalize_specific", "add_llvm_module"):
        original = getattr(codegen.JITCodeLibrary, name)

        def timed(self: Any, *a: Any, _f: Any = original, **k: Any) -> Any:
            t = time.process_time()
            try:
                return _f(self, *a, **k)
            finally:
                llvm[0] += time.process_time() - t

        setattr(codegen.JITCodeLibrary, name, timed)
    stack: list[list[Any]] = []
    spent: dict[str, list[float]] = {}

    class Listener(ev.Listener):
        def on_start(self, event: Any) -> None:
            f = event.data["dispatcher"].py_func
            stack.append([f"{f.__module__}.{f.__qualname__}", time.process_time(), 0.0])

        def on_end(self, event: Any) -> None:
            name, t0, nested = stack.pop()
            dt = time.process_time() - t0
            row = spent.setdefault(name, [0.0, 0.0])
            row[0] += dt - nested
            row[1] += dt
            if stack:
                stack[-1][2] += dt

    ev.register("numba:compile", Listener())
    t = time.process_time()
    from cdpr_cli.cli.app import main

    sys.argv = ["cdpr", "run", str(Path.cwd() / "scenarios" / "case1.yaml"), "-q", "-o",
                str(Path(cache) / "out.h5")]
    try:
        main()
    except SystemExit:
        pass
    report: dict[str, float] = {"cpu": time.process_time() - t, "llvm": llvm[0]}
    for row, (suffix, kind) in ROWS.items():
        found = [v for n, v in spent.items() if n.endswith(suffix)]
        report[row] = sum(v[0 if kind == "excl" else 1] for v in found)
    Path(out).write_text(json.dumps(report))


def measure(tree: Path, tmp: Path) -> dict[str, float]:
    cache, out = tmp / f"cache-{tree.name}", tmp / f"{tree.name}.json"
    env = {**os.environ, "PYTHONPATH": str(tree)}
    subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", str(cache),
                    str(out)], cwd=tree, env=env, check=True, capture_output=True,
                   timeout=3600)
    return dict(json.loads(out.read_text()))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--commit", action="append", default=[])
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(*args.child)
        return 0
    print(f"load average {os.getloadavg()}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        trees = {"this tree": ROOT}
        for rev in args.commit:
            wt = t / f"worktree-{rev}"
            subprocess.run(["git", "worktree", "add", "--detach", str(wt), rev], cwd=ROOT,
                           check=True, capture_output=True)
            trees[rev] = wt
        try:
            results = {name: measure(tree, t) for name, tree in trees.items()}
        finally:
            for rev in args.commit:
                subprocess.run(["git", "worktree", "remove", "--force",
                                str(t / f"worktree-{rev}")], cwd=ROOT, capture_output=True)
    names = list(results)
    print("\n| CPU s | " + " | ".join(names) + " |")
    print("|---|" + "---:|" * len(names))
    labels = {"cpu": "the whole first run", "llvm": "of which LLVM (optimisation, machine code)",
              "loop": "the generated loop, exclusive", "bvls": "BVLS and its linear algebra",
              "path check": "the path check's margin kernel"}
    for key, label in labels.items():
        print(f"| {label} | " + " | ".join(f"{results[n][key]:.1f}" for n in names) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
