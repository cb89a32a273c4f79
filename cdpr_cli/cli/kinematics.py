"""``cdpr kinematics SCENARIO``: inverse kinematics of a pose, or forward kinematics of lengths.

``--pose x,y,z,phi_x,phi_y,phi_z`` prints the cable lengths, unit vectors, the wrench
matrix W and the tensions every allocator gives for gravity compensation
(``W tau = -P``, the static wrench the cables must produce). ``--lengths l1,...,lm``
solves forward kinematics from ``--guess`` (default the scenario's initial pose) and
prints the pose, the solver's status and the length residual; a solve that does not
converge exits with code 1. Tables on stdout, ``--format json`` for machines.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import typer

from cdpr_cli.cli.common import DEBUG_OPTION, EXIT_FAILED_RUN, fail, parse_list, reported_errors

SCENARIO_ARGUMENT: Any = typer.Argument(..., help="Scenario YAML file (its robot is used).")
POSE_OPTION: Any = typer.Option(None, "--pose", metavar="x,y,z,phi_x,phi_y,phi_z",
                                help="Inverse kinematics of this pose (m, rad).")
LENGTHS_OPTION: Any = typer.Option(None, "--lengths", metavar="l1,...,lm",
                                   help="Forward kinematics of these cable lengths (m).")
GUESS_OPTION: Any = typer.Option(None, "--guess", metavar="x,y,z,phi_x,phi_y,phi_z",
                                 help="Starting pose of forward kinematics "
                                      "(default: the scenario's initial pose).")
FORMAT_OPTION: Any = typer.Option("table", "--format", "-f", metavar="FORMAT",
                                  help="table or json.")
SET_OPTION: Any = typer.Option(None, "--set", metavar="KEY=VALUE",
                               help="Override a scenario field before validation (repeatable).")
FORMATS = ("table", "json")


def _vector(text: str, option: str, n: int | None) -> list[float]:
    try:
        values = parse_list(text, float)
    except ValueError:
        fail(f"error: {option}: expected comma-separated numbers, got {text!r}")
    if n is not None and len(values) != n:
        fail(f"error: {option}: expected {n} values, got {len(values)}")
    if not all(v == v and abs(v) != float("inf") for v in values):
        fail(f"error: {option}: values must be finite, got {text!r}")
    return values


def _fmt_row(values: Any) -> str:
    return " ".join(f"{float(v):>12.6g}" for v in values)


def _ik_report(robot: dict[str, Any], pose: list[float]) -> tuple[dict[str, Any], str]:
    import numpy as np

    from cdpr_cli.allocation.batch import allocate_batch
    from cdpr_cli.allocation.registry import allocator_names
    from cdpr_cli.model.dynamics import gravity_wrench
    from cdpr_cli.model.kinematics import inverse_kinematics

    ik = inverse_kinematics(np.array(pose), robot["base_points"], robot["platform_points"],
                            robot["pulleys"])
    U = 0.0 - gravity_wrench(robot["mass"], robot["gravity"])  # 0.0 - : no "-0" printed
    tensions: dict[str, Any] = {}
    for name in allocator_names():
        try:
            res = allocate_batch(name, ik.W[None], U[None], robot["tension_min"],
                                 robot["tension_max"])
        except ImportError as exc:  # qp without qpsolvers
            tensions[name] = {"error": str(exc)}
            continue
        tau = res.tension[0]
        tensions[name] = {"tension": tau.tolist(), "feasible": bool(res.feasible[0]),
                          "residual": float(np.linalg.norm(ik.W @ tau - U))}
    data = {"pose": pose, "lengths": ik.lengths.tolist(),
            "unit_vectors": ik.unit_vectors.tolist(), "W": ik.W.tolist(),
            "gravity_wrench": U.tolist(), "tensions": tensions}
    m = ik.lengths.shape[0]
    lines = [f"pose (m, rad): {_fmt_row(pose)}", "",
             f"{'cable':>5} {'length (m)':>12} {'u_x':>12} {'u_y':>12} {'u_z':>12}"]
    for i in range(m):
        lines.append(f"{i:>5} {_fmt_row([ik.lengths[i], *ik.unit_vectors[i]])}")
    lines += ["", "W (rows F_x F_y F_z M_x M_y M_z, one column per cable):"]
    for r, row in zip(("F_x", "F_y", "F_z", "M_x", "M_y", "M_z"), ik.W, strict=True):
        lines.append(f"{r:>5} {_fmt_row(row)}")
    lines += ["", f"gravity compensation, W tau = -P = {_fmt_row(U)} (N, N m):",
              f"{'allocator':>10} {'feasible':>8} {'residual':>10}  tensions (N)"]
    for name, t in tensions.items():
        if "error" in t:
            lines.append(f"{name:>10} unavailable: {t['error']}")
        else:
            lines.append(f"{name:>10} {t['feasible']!s:>8} {t['residual']:>10.3g}  "
                         + " ".join(f"{v:.4g}" for v in t["tension"]))
    return data, "\n".join(lines) + "\n"


def _fk_report(robot: dict[str, Any], lengths: list[float], guess: list[float]
               ) -> tuple[dict[str, Any], str, bool]:
    import numpy as np

    from cdpr_cli.model.kinematics import forward_kinematics

    res = forward_kinematics(np.array(lengths), robot["base_points"], robot["platform_points"],
                             np.array(guess), pulleys=robot["pulleys"])
    data = {"lengths": lengths, "guess": guess, "pose": res.pose.tolist(),
            "status": res.status_name, "iterations": res.iterations,
            "residual": res.residual}
    text = (f"pose (m, rad): {_fmt_row(res.pose)}\n"
            f"status: {res.status_name} after {res.iterations} iterations, "
            f"max |l_i(pose) - l_i| = {res.residual:.3g} m\n")
    return data, text, res.converged


def command(
    scenario: Path = SCENARIO_ARGUMENT,
    pose: str | None = POSE_OPTION,
    lengths: str | None = LENGTHS_OPTION,
    guess: str | None = GUESS_OPTION,
    fmt: str = FORMAT_OPTION,
    set_: list[str] | None = SET_OPTION,
    debug: bool = DEBUG_OPTION,
) -> None:
    """Inverse kinematics (--pose) or forward kinematics (--lengths) of a scenario's robot."""
    with reported_errors(debug):
        from cdpr_cli.errors import UnknownNameError
        from cdpr_cli.scenario.loader import load_scenario

        if fmt not in FORMATS:
            raise UnknownNameError("format", fmt, FORMATS)
        if (pose is None) == (lengths is None):
            fail("error: give exactly one of --pose (inverse kinematics) or --lengths "
                 "(forward kinematics)")
        if guess is not None and lengths is None:
            fail("error: --guess applies to --lengths (forward kinematics)")
        loaded = load_scenario(scenario, list(set_ or []))
        from cdpr_cli.model.robot import pulley_array, robot_arrays

        robot = robot_arrays(loaded.model)
        robot["pulleys"] = pulley_array(loaded.model)
        m = len(loaded.model.robot.cables)
        ok = True
        if pose is not None:
            data, text = _ik_report(robot, _vector(pose, "--pose", 6))
        else:
            start = (_vector(guess, "--guess", 6) if guess is not None
                     else list(loaded.model.initial.pose))
            data, text, ok = _fk_report(robot, _vector(lengths or "", "--lengths", m), start)
        sys.stdout.write(json.dumps(data, indent=2) + "\n" if fmt == "json" else text)
        if not ok:
            raise typer.Exit(EXIT_FAILED_RUN)
