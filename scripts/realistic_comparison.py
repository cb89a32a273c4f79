"""The paper's comparison on the realistic robot: run both sweeps, write the table and the
figure of docs/realistic-comparison.md.

Usage::

    python scripts/realistic_comparison.py [--jobs N] [--out results]
    python scripts/realistic_comparison.py --table-only     # reuse finished sweep folders

It runs ``cdpr sweep run`` on ``scenarios/sweeps/realistic-case2.yaml`` and
``...-case3.yaml`` (metrics only; 40 cases each: SMC and CTC x BVLS and the null-space
method x 10 seeds) and on ``realistic-mpc-case2.yaml`` and ``...-case3.yaml`` (MPC, 10
seeds each, the same seeds),
reads their ``summary.csv``, and writes

- the block between ``<!-- realistic_comparison:begin -->`` and ``...:end -->`` of
  ``docs/realistic-comparison.md``: per case and combination, the cases that completed
  and, over the seeds, the median [min-max] of the largest per-axis RMSE of position (m)
  and angle (rad), of the largest angle error (rad), and of the samples whose requested
  tensions left the bounds;
- ``docs/figures/realistic-comparison.png``: those RMSEs per seed, one panel per case
  and quantity;
- the block ``realistic_slack``: case 2 with SMC + BVLS, SMC + the null-space method and
  MPC, with elastic and with ideal cables (all else as in the sweep, scenario seed 0), and
  how often a cable is asked for less than 1 N.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASES = ("case2", "case3")
PAGE = ROOT / "docs" / "realistic-comparison.md"
FIGURE = ROOT / "docs" / "figures" / "realistic-comparison.png"
POS = ("rmse_x", "rmse_y", "rmse_z")
ROT = ("rmse_phi_x", "rmse_phi_y", "rmse_phi_z")
ME_ROT = ("me_phi_x", "me_phi_y", "me_phi_z")


SWEEPS = ("realistic-{case}", "realistic-mpc-{case}")
"""The sweep files of each case in the table (``scenarios/sweeps/``): the controller x
allocator grid, and MPC (no allocator) on the same seeds."""


def run_sweeps(out: Path, jobs: int) -> None:
    """Run every sweep file into ``out/sweep-NAME`` (replacing earlier runs)."""
    for case in CASES:
        for pattern in SWEEPS:
            name = pattern.format(case=case)
            cmd = [sys.executable, "-m", "cdpr_cli", "sweep", "run",
                   str(ROOT / "scenarios" / "sweeps" / f"{name}.yaml"), "-o",
                   str(out / f"sweep-{name}"), "--overwrite", "-j", str(jobs), "--no-report"]
            subprocess.run(cmd, check=True, cwd=ROOT)


def combination(row: dict[str, str]) -> str:
    """``SMC + BVLS`` etc. from a summary row's swept values (``MPC`` has no allocator)."""
    if "controller" not in row:
        return "MPC"
    ctrl = json.loads(row["controller"])["type"].upper()
    alloc = {"bvls": "BVLS", "nullspace": "null-space"}[row["allocator.method"]]
    return f"{ctrl} + {alloc}"


def load(out: Path) -> dict[str, dict[str, list[dict[str, Any]]]]:
    """Per case, per combination: the summary rows."""
    data: dict[str, dict[str, list[dict[str, Any]]]] = {}
    for case in CASES:
        rows = []
        for pattern in SWEEPS:
            folder = out / f"sweep-{pattern.format(case=case)}"
            with open(folder / "summary.csv", newline="") as fh:
                rows += list(csv.DictReader(fh))
        groups: dict[str, list[dict[str, Any]]] = {}
        for r in rows:
            groups.setdefault(combination(r), []).append(r)
        data[case] = groups
    return data


def _values(rows: list[dict[str, Any]], cols: tuple[str, ...]) -> np.ndarray:
    return np.array([max(float(r[c]) for c in cols) for r in rows if r["status"] == "complete"])


def _cell(v: np.ndarray, fmt: str) -> str:
    if v.size == 0:
        return "–"
    return f"{np.median(v):{fmt}} [{np.min(v):{fmt}}–{np.max(v):{fmt}}]"


def table(data: dict[str, dict[str, list[dict[str, Any]]]]) -> str:
    """The markdown table (see the module docstring)."""
    lines = ["| case | controller + allocator | complete | RMSE position (m) | RMSE angle "
             "(rad) | max angle error (rad) | samples with requests out of bounds |",
             "|---|---|---:|---|---|---|---|"]
    for case, groups in data.items():
        for name, rows in groups.items():
            ok = sum(r["status"] == "complete" for r in rows)
            viol = np.array([float(r["bound_violations"]) for r in rows
                             if r["status"] == "complete"])
            lines.append(f"| {case} | {name} | {ok}/{len(rows)} | "
                         f"{_cell(_values(rows, POS), '.2e')} | "
                         f"{_cell(_values(rows, ROT), '.2e')} | "
                         f"{_cell(_values(rows, ME_ROT), '.2e')} | {_cell(viol, ',.0f')} |")
    return "\n".join(lines)


def figure(data: dict[str, dict[str, list[dict[str, Any]]]], path: Path) -> None:
    """RMSE of position and angle per seed, per combination, one panel per case."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 7), constrained_layout=True)
    for col, (case, groups) in enumerate(data.items()):
        for row, (cols, label) in enumerate(((POS, "RMSE position, largest axis (m)"),
                                             (ROT, "RMSE angle, largest axis (rad)"))):
            ax = axes[row, col]
            names = list(groups)
            vals = [_values(groups[n], cols) for n in names]
            ax.boxplot(vals, showfliers=False)
            for i, v in enumerate(vals):
                ax.scatter(np.full(v.size, i + 1.0) + np.linspace(-0.12, 0.12, v.size), v,
                           s=10, alpha=0.7)
            ax.set_xticks(range(1, len(names) + 1), names, rotation=15, fontsize=8)
            ax.set_yscale("log")
            ax.set_ylabel(label)
            ax.set_title(f"{case}, realistic robot (10 seeds)", fontsize=10)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


REALISTIC = ["simulation.model=rigid_body", "robot.cable_model={type: elastic}",
             "robot.winches={tension_loop: cascaded}", "simulation.substeps=12",
             "sensing={type: ekf, resolution: 1.0e-6, delay: 1}"]
IDEAL = ["robot.cable_model={type: ideal}", "robot.winches=null", "simulation.substeps=1"]


def slack_table() -> str:
    """Case 2, the sweep's first seed's scenario seed 0: SMC with BVLS and with the
    null-space method, and MPC, each with elastic and with ideal cables (all else
    realistic), and how often a cable is asked for less than 1 N (a slack cable on a
    winch)."""
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.sim.runner import simulate_in_memory

    lines = ["| controller + allocator | cables | RMSE angle (rad) | max angle error (rad) | "
             "samples with a cable asked < 1 N | smallest request (N) |",
             "|---|---|---:|---:|---:|---:|"]
    runs = (("SMC + BVLS", ["allocator.method=bvls"]),
            ("SMC + null-space", ["allocator.method=nullspace"]),
            ("MPC", ["controller={type: mpc, horizon: 10}"]))
    for name, sets in runs:
        for cables, extra in (("elastic", []), ("ideal", IDEAL)):
            sc = load_scenario(ROOT / "scenarios" / "case2.yaml",
                               [*REALISTIC, *sets, *extra]).model
            summary, arr = simulate_in_memory(sc)
            req = arr["tension_requested"]
            err = np.abs(arr["pose"] - arr["reference_pose"])[:, 3:].max(axis=1)
            lines.append(f"| {name} | {cables} | {np.max(summary.metrics['rmse'][3:]):.2e} | "
                         f"{err.max():.2e} | {np.mean(req.min(axis=1) < 1.0):.1%} | "
                         f"{req.min():.1f} |")
    return "\n".join(lines)


def write_block(text: str, name: str = "realistic_comparison") -> None:
    """Replace the marked block ``name`` of the docs page."""
    page = PAGE.read_text(encoding="utf-8")
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    new = re.sub(re.escape(begin) + ".*?" + re.escape(end),
                 lambda _: f"{begin}\n{text}\n{end}", page, flags=re.S)
    PAGE.write_text(new, encoding="utf-8")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--jobs", "-j", type=int, default=2)
    ap.add_argument("--out", type=Path, default=ROOT / "results")
    ap.add_argument("--table-only", action="store_true")
    args = ap.parse_args()
    if not args.table_only:
        run_sweeps(args.out, args.jobs)
    data = load(args.out)
    text = table(data)
    print(text)
    write_block(text)
    slack = slack_table()
    print(slack)
    write_block(slack, "realistic_slack")
    figure(data, FIGURE)
    print(f"wrote {PAGE} and {FIGURE}")


if __name__ == "__main__":
    main()
