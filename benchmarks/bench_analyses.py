"""Benchmark of the design analyses: cable interference, CASPR's Table I, dynamic workspace.

Run from the repository root::

    python benchmarks/bench_analyses.py             # about 1-3 minutes
    python benchmarks/bench_analyses.py --quick     # fewer repeats, LP check on a sample

Prints a table and writes ``benchmarks/out/analyses.json`` (every number, CPU model,
load average, library versions). Sections:

- interference: :func:`cdpr_cli.model.interference.interference_of_poses` on 200,000
  random poses of IPAnema 2 (``scenarios/robots/ipanema2.yaml``, 8 cables, 28 pairs,
  platform hull of 12 facets), positions uniform in its workspace bounds, angles uniform
  in +-0.5 rad, cable diameter 6 mm; without obstacles and with one box and one sphere;
  1 numba thread (one core) and 2. Target: >= 100,000 poses/s on one core.
- caspr_table1: CASPR IROS 2016 Table I, the wrench-closure workspace of IPAnema 2
  (cable set 1 = ``original``) at the orientation (30, -30, 5) deg in CASPR's
  SPATIAL_EULER_XYZ convention (R = Rx Ry Rz, converted to cdpr's R = Rz Ry Rx through
  the rotation matrix), nodes X in [-4, 4], Y in [-3, 3] at 0.1 m, Z in {2, 3, 4}
  (81 x 61 x 3 = 14,823 nodes), ``compute_map(criterion="wrench_closure")``, 1 thread;
  the number of closure nodes, and every node checked with an independent LP
  (SciPy HiGHS, ``max s : W tau = 0, s <= tau <= 1``; closure iff s > 1e-9).
- dynamic: ``compute_map(criterion="dynamic_feasible")`` on the IPAnema 2 grid at 0.2 m
  with velocity box 0.5 m/s, 0.5 rad/s and acceleration box 1 m/s^2, 1 rad/s^2
  (the angular 2^3 x 2^3 = 64 corners that matter, IPAnema 2 having an offset centre
  of mass), 1 thread, 3 repeats.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_workspace import cpu_info, stats, timed, versions  # noqa: E402

IPANEMA2 = ROOT / "scenarios" / "robots" / "ipanema2.yaml"
OUT = ROOT / "benchmarks" / "out" / "analyses.json"

CASPR_ORIENTATION_DEG = (30.0, -30.0, 5.0)
"""CASPR IROS 2016 Table I: the platform's SPATIAL_EULER_XYZ angles, deg."""


def table1_orientation() -> np.ndarray:
    """CASPR's (30, -30, 5) deg, R = Rx Ry Rz, as cdpr's angles (R = Rz Ry Rx), rad."""
    from cdpr_cli.importers.caspr import pose_from_caspr

    q = np.array([0.0, 0.0, 0.0, *np.radians(CASPR_ORIENTATION_DEG)])
    return np.asarray(pose_from_caspr(q))[3:]


def table1_grid() -> Any:
    from cdpr_cli.workspace.grid import build_grid

    return build_grid((-4.0, -3.0, 2.0), (4.0, 3.0, 4.0), (0.1, 0.1, 1.0), "nodes")


def bench_interference(repeats: int) -> dict[str, Any]:
    from cdpr_cli.model.interference import InterferenceModel, interference_of_poses
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.workspace.grid import numba_threads

    sc = load_scenario(IPANEMA2).model
    rng = np.random.default_rng(0)
    n = 200_000
    lo, hi = sc.workspace.bounds.min, sc.workspace.bounds.max
    poses = np.column_stack([rng.uniform(lo, hi, (n, 3)), rng.uniform(-0.5, 0.5, (n, 3))])
    base = np.array([c.base for c in sc.robot.cables])
    platform = np.array([c.platform for c in sc.robot.cables])
    plain = InterferenceModel(base, platform, diameter=0.006)
    with_obstacles = InterferenceModel(base, platform, diameter=0.006,
                                       spheres=[[0.5, -1.0, 2.0, 0.3]],
                                       boxes=[[-3.0, 1.5, 3.0, -1.5, 2.5, 3.6]])
    out: dict[str, Any] = {"poses": n, "cables": 8, "pairs": 28,
                           "hull_facets": int(plain.hull_normals.shape[0])}
    for name, model in (("no_obstacles", plain), ("box_and_sphere", with_obstacles)):
        interference_of_poses(poses[:10], model)  # load the kernel
        res = interference_of_poses(poses, model)
        out[f"{name}_colliding_fraction"] = res.n_colliding / n
        for jobs in (1, 2):
            with numba_threads(jobs) as used:
                out[f"{name}_jobs_{used}"] = stats(
                    timed(lambda m=model: interference_of_poses(poses, m), repeats), n)
    return out


def lp_closure_verdicts(robot: Any, poses: np.ndarray) -> np.ndarray:
    """Closure by the LP ``max s : W tau = 0, s <= tau <= 1`` (HiGHS), s > 1e-9."""
    from cdpr_cli.model.geometry import cable_wrench_matrices
    from cdpr_cli.workspace.oracle import lp_closure

    Ws = cable_wrench_matrices(poses, robot.base, robot.platform, robot.pulleys)
    return np.array([lp_closure(W) > 1e-9 for W in Ws])


def bench_table1(repeats: int, lp_sample: int | None) -> dict[str, Any]:
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.workspace.grid import compute_map
    from cdpr_cli.workspace.robot import WorkspaceRobot

    robot = WorkspaceRobot.from_scenario(load_scenario(IPANEMA2).model)
    grid = table1_grid()
    rot = table1_orientation()
    compute_map(robot, grid, [rot], criterion="wrench_closure")  # load the kernel
    wmap = None

    def run() -> None:
        nonlocal wmap
        wmap = compute_map(robot, grid, [rot], criterion="wrench_closure", jobs=1)

    measured = timed(run, repeats)
    assert wmap is not None
    closure = wmap.feasible_all.reshape(-1)
    poses = np.column_stack([grid.positions(np.arange(grid.n_points)),
                             np.tile(rot, (grid.n_points, 1))])
    idx = np.arange(grid.n_points)
    if lp_sample is not None and lp_sample < grid.n_points:
        idx = np.sort(np.random.default_rng(1).choice(grid.n_points, lp_sample, replace=False))
    t0 = time.perf_counter()
    lp = lp_closure_verdicts(robot, poses[idx])
    lp_time = time.perf_counter() - t0
    per_z = {f"z={z:g}": int(np.count_nonzero(wmap.feasible_all[:, :, k]))
             for k, z in enumerate(grid.z)}
    return {"grid": list(grid.shape), "nodes": grid.n_points,
            "orientation_caspr_deg": list(CASPR_ORIENTATION_DEG),
            "orientation_cdpr_rad": rot.tolist(),
            "closure_nodes": int(np.count_nonzero(closure)), "closure_nodes_per_z": per_z,
            "n_boundary": int(wmap.summary()["n_boundary"]),
            "time": stats(measured, grid.n_points),
            "lp_checked": int(idx.size), "lp_disagreements": int(np.count_nonzero(
                lp != closure[idx])), "lp_time_s": lp_time,
            "lp_closure_nodes": int(np.count_nonzero(lp))}


def bench_dynamic(repeats: int) -> dict[str, Any]:
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.workspace.grid import build_grid, compute_map
    from cdpr_cli.workspace.robot import WorkspaceRobot

    sc = load_scenario(IPANEMA2).model
    robot = WorkspaceRobot.from_scenario(sc)
    grid = build_grid(sc.workspace.bounds.min, sc.workspace.bounds.max, 0.2)
    vel = (0.5, 0.5, 0.5, 0.5, 0.5, 0.5)
    acc = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    kw = {"criterion": "dynamic_feasible", "velocity_box": vel, "acceleration_box": acc}
    compute_map(robot, grid, [(0.0, 0.0, 0.0)], **kw)  # load
    wmap = None

    def run() -> None:
        nonlocal wmap
        wmap = compute_map(robot, grid, [(0.0, 0.0, 0.0)], jobs=1, **kw)

    measured = timed(run, repeats)
    assert wmap is not None
    static = compute_map(robot, grid, [(0.0, 0.0, 0.0)], criterion="wrench_feasible")
    return {"grid": list(grid.shape), "points": grid.n_points, "velocity_box": vel,
            "acceleration_box": acc, "time": stats(measured, grid.n_points),
            "dynamic_feasible_points": int(np.count_nonzero(wmap.feasible_all)),
            "static_feasible_points": int(np.count_nonzero(static.feasible_all))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, LP on 1,000 nodes")
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--only", choices=("interference", "table1", "dynamic"), default=None)
    args = parser.parse_args()
    repeats = 3 if args.quick else 7
    report: dict[str, Any] = {"cpu": cpu_info(), "versions": versions()}
    print(f"CPU: {report['cpu']['model']} x {report['cpu']['logical_cpus']}, load "
          f"{report['cpu']['loadavg_at_start'][0]:.2f}", flush=True)
    rows: list[tuple[str, str, str, str]] = []
    if args.only in (None, "interference"):
        r = report["interference"] = bench_interference(repeats)
        for name in ("no_obstacles", "box_and_sphere"):
            for jobs in (1, 2):
                s = r.get(f"{name}_jobs_{jobs}")
                if s is None:
                    continue
                ok = "pass" if jobs > 1 or s["items_per_s"] >= 100_000 else "FAIL"
                rows.append((f"interference, {name}, {jobs} thread(s)",
                             ">= 100,000 poses/s" if jobs == 1 else "-",
                             f"{s['items_per_s']:,.0f} [{s['items_per_s_min']:,.0f}-"
                             f"{s['items_per_s_max']:,.0f}] poses/s",
                             ok if jobs == 1 else "info"))
    if args.only in (None, "table1"):
        r = report["caspr_table1"] = bench_table1(repeats, 1000 if args.quick else None)
        t = r["time"]
        rows.append(("CASPR Table I: wrench closure, 14,823 nodes, 1 thread", "-",
                     f"{t['median_s']:.3g} s [{t['min_s']:.3g}-{t['max_s']:.3g}]", "info"))
        rows.append(("CASPR Table I: closure nodes", "-",
                     f"{r['closure_nodes']:,} of {r['nodes']:,} ({r['closure_nodes_per_z']})",
                     "info"))
        rows.append((f"CASPR Table I: LP (HiGHS) on {r['lp_checked']:,} nodes", "0 disagree",
                     f"{r['lp_disagreements']} disagree, {r['lp_time_s']:.3g} s",
                     "pass" if r["lp_disagreements"] == 0 else "FAIL"))
    if args.only in (None, "dynamic"):
        try:
            r = report["dynamic"] = bench_dynamic(min(repeats, 3))
        except ImportError as exc:  # pragma: no cover - before the dynamic workspace exists
            print(f"dynamic: skipped ({exc})")
        else:
            t = r["time"]
            rows.append((f"dynamic_feasible, {r['points']:,} points x 64 corners, 1 thread",
                         "-", f"{t['median_s']:.3g} s ({t['items_per_s']:,.0f} points/s); "
                         f"{r['dynamic_feasible_points']:,} feasible vs "
                         f"{r['static_feasible_points']:,} static", "info"))
    width = max(len(r[0]) for r in rows)
    for name, goal, value, verdict in rows:
        print(f"{name:<{width}}  {goal:<20}  {value}  {verdict}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2))
    print(f"wrote {args.out}")
    if any(v == "FAIL" for *_, v in rows):
        sys.exit(1)


if __name__ == "__main__":
    main()
