"""``cdpr kinematics SCENARIO``: inverse kinematics of a pose, or forward kinematics of lengths.

``--pose x,y,z,phi_x,phi_y,phi_z`` prints the cable lengths, unit vectors, the wrench
matrix W and the tensions every allocator gives for gravity compensation
(``W tau = -P``, the static wrench the cables must produce; ``P`` is gravity's wrench
about the platform origin with the centre of mass at ``robot.platform.com``, the wrench
the dynamics uses). With catenary cables it also prints, for the scenario's allocator,
each cable's sag, unstrained length and both end tensions at the static tensions
through the sagged directions. ``--lengths l1,...,lm`` solves forward kinematics from ``--guess``
(default the scenario's initial pose) and prints the pose, the solver's status and the
length residual; a solve that does not converge to ``--tolerance`` exits with code 1.
Lengths are printed with the shortest digits that read back as the same float, so
they round-trip into ``--lengths``. Tables on stdout, ``--format json`` for machines:
strict JSON, where a value that is not finite (an allocator's infinite residual, say)
is ``null``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from cdpr_cli.cli.common import DEBUG_OPTION, EXIT_FAILED_RUN, fail, parse_list, reported_errors

if TYPE_CHECKING:
    from cdpr_cli.model.motion import MotionPattern

SCENARIO_ARGUMENT: Any = typer.Argument(..., help="Scenario YAML file (its robot is used).")
POSE_OPTION: Any = typer.Option(None, "--pose", metavar="x,y,z,phi_x,phi_y,phi_z",
                                help="Inverse kinematics of this pose (m, rad); with a "
                                     "robot.motion other than 3R3T its n free coordinates.")
LENGTHS_OPTION: Any = typer.Option(None, "--lengths", metavar="l1,...,lm",
                                   help="Forward kinematics of these cable lengths (m).")
GUESS_OPTION: Any = typer.Option(None, "--guess", metavar="x,y,z,phi_x,phi_y,phi_z",
                                 help="Starting pose of forward kinematics "
                                      "(default: the scenario's initial pose).")
FORMAT_OPTION: Any = typer.Option("table", "--format", "-f", metavar="FORMAT",
                                  help="table or json.")
SET_OPTION: Any = typer.Option(None, "--set", metavar="KEY=VALUE",
                               help="Override a scenario field before validation (repeatable).")
TOLERANCE_OPTION: Any = typer.Option(
    None, "--tolerance", metavar="METRES", min=0.0,
    help="Forward kinematics: largest length residual max |l_i(pose) - l_i| accepted as "
         "converged (m, default 1e-9).")
FORMATS = ("table", "json")


def _finite_or_none(value: Any) -> Any:
    """``value`` with every float that is not finite replaced by None (JSON ``null``)."""
    import math

    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite_or_none(v) for v in value]
    return value


def to_json(data: dict[str, Any]) -> str:
    """Strict JSON (RFC 8259) of ``data``: no ``Infinity`` or ``NaN``, those are ``null``."""
    return json.dumps(_finite_or_none(data), indent=2, allow_nan=False)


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


def _exact(v: Any) -> str:
    """The shortest decimal that reads back as the same float (``repr``)."""
    return repr(float(v))


_ROWS = ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")


def _catenary_report(robot: dict[str, Any], pose: list[float], U: Any,
                     cat: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """The sagging cables at ``pose`` under the scenario allocator's static tensions."""
    import numpy as np

    from cdpr_cli.plant.catenary import static_state

    fp = static_state(np.array([pose]), robot["base_points"], robot["platform_points"], U,
                      cat["mass_per_length"], cat["EA"], robot["tension_min"],
                      robot["tension_max"], gravity=robot["gravity"], method=cat["method"],
                      options=cat["options"])
    st = fp.statics[0]
    chord = np.hypot(st.span, st.height)
    straight = np.column_stack([st.span, st.height]) / chord[:, None]
    lean = np.degrees(np.arctan2(st.V, st.H) - np.arctan2(straight[:, 1], straight[:, 0]))
    residual = float(np.linalg.norm(fp.W[0] @ fp.tension[0] - U))
    data = {"method": cat["method"], "mass_per_length": cat["mass_per_length"],
            "converged": bool(fp.converged[0]), "iterations": int(fp.iterations[0]),
            "residual": residual, "sag": st.sag.tolist(), "chord": chord.tolist(),
            "rest_length": st.rest_length.tolist(), "tension_platform": st.tension.tolist(),
            "tension_anchor": st.anchor_tension.tolist(), "direction": st.direction.tolist(),
            "direction_change_deg": lean.tolist()}
    lines = ["", f"catenary cables ({cat['mass_per_length']:g} kg/m): {cat['method']}'s static "
             f"tensions through the sagged directions, "
             f"{'converged' if fp.converged[0] else 'NOT converged'} after "
             f"{int(fp.iterations[0])} iterations, residual {residual:.3g} N",
             f"{'cable':>5} {'sag (m)':>10} {'chord (m)':>12} {'L0 (m)':>12} "
             f"{'T platform (N)':>15} {'T anchor (N)':>13} {'lean (deg)':>11}"]
    for i in range(st.sag.shape[0]):
        lines.append(f"{i:>5} {st.sag[i]:>10.4g} {chord[i]:>12.6f} {st.rest_length[i]:>12.6f} "
                     f"{st.tension[i]:>15.6g} {st.anchor_tension[i]:>13.6g} {lean[i]:>11.4g}")
    lines.append("(sag: largest vertical distance below the chord; lean: the platform-end "
                 "force's angle above the chord, in the cable's vertical plane)")
    return data, lines


def _ik_report(scenario: Any, robot: dict[str, Any], pose: list[float],
               motion: MotionPattern | None = None, catenary: dict[str, Any] | None = None
               ) -> tuple[dict[str, Any], str]:
    """The IK report of ``pose``: 6 values, or the ``n`` free coordinates of ``motion``
    (then W, -P and the allocations are those of the pattern's n rows, ``S W``); with
    ``catenary`` (its cables' parameters) the sagging cables too."""
    import numpy as np

    from cdpr_cli import api
    from cdpr_cli import kinematics as kin
    from cdpr_cli.allocation.registry import allocator_names
    from cdpr_cli.errors import UnsupportedRobotError
    from cdpr_cli.model.dynamics import gravity_wrench, gravity_wrenches, has_com_offset

    reduced = motion is not None and not motion.is_spatial
    free = list(motion.free) if motion is not None and reduced else list(range(6))
    full = list(motion.expand(pose)) if motion is not None and reduced else pose
    ik = kin.ik(scenario, full)
    if has_com_offset(robot.get("com")):
        P = gravity_wrenches(robot["mass"], robot["gravity"], robot["com"], np.array(full))[0]
    else:
        P = gravity_wrench(robot["mass"], robot["gravity"])
    U = 0.0 - P[free]  # 0.0 - : no "-0" printed
    W = ik.W[free]
    tensions: dict[str, Any] = {}
    for name in allocator_names():
        try:
            res = api.allocate(name, W, U, robot["tension_min"], robot["tension_max"])
        except (ImportError, UnsupportedRobotError) as exc:  # qp without qpsolvers; polygon
            tensions[name] = {"error": str(exc)}
            continue
        tau = res.tension
        tensions[name] = {"tension": tau.tolist(), "feasible": bool(res.feasible),
                          "residual": float(np.linalg.norm(W @ tau - U))}
    data = {"pose": pose, "lengths": ik.lengths.tolist(),
            "unit_vectors": ik.unit_vectors.tolist(), "W": W.tolist(),
            "gravity_wrench": U.tolist(), "tensions": tensions}
    m = ik.lengths.shape[0]
    if reduced and motion is not None:
        data["motion"] = motion.label
        data["dof_names"] = list(motion.names)
        data["wrench_rows"] = [_ROWS[i] for i in free]
    width = max(20, *(len(_exact(v)) for v in ik.lengths))
    names = ("x, y, z, phi_x, phi_y, phi_z" if not reduced or motion is None
             else f"motion {motion.label}: {', '.join(motion.names)}")
    lines = [f"pose (m, rad; {names}): {_fmt_row(pose)}", "",
             f"{'cable':>5} {'length (m)':>{width}} {'u_x':>12} {'u_y':>12} {'u_z':>12}"]
    for i in range(m):
        lines.append(f"{i:>5} {_exact(ik.lengths[i]):>{width}} "
                     f"{_fmt_row(ik.unit_vectors[i])}")
    lines += ["", "lengths for --lengths: " + ",".join(_exact(v) for v in ik.lengths)]
    rows = " ".join(_ROWS[i] for i in free)
    lines += ["", f"W (rows {rows}, one column per cable):"]
    for i, row in zip(free, W, strict=True):
        lines.append(f"{_ROWS[i]:>5} {_fmt_row(row)}")
    if m == len(free):
        lines += ["", f"m = n = {m}: W is square, so the tension is unique where W is "
                      "regular: every allocator that meets the wrench gives the same one"]
    name_w = max(len("allocator"), *(len(n) for n in tensions))
    lines += ["", f"gravity compensation, W tau = -P = {_fmt_row(U)} (N, N m):",
              f"{'allocator':>{name_w}} {'feasible':>8} {'residual':>10}  tensions (N)"]
    for name, t in tensions.items():
        if "error" in t:
            lines.append(f"{name:>{name_w}} unavailable: {t['error']}")
        else:
            lines.append(f"{name:>{name_w}} {t['feasible']!s:>8} {t['residual']:>10.3g}  "
                         + " ".join(f"{v:.4g}" for v in t["tension"]))
    if catenary is not None:
        data["catenary"], more = _catenary_report(robot, pose, U, catenary)
        lines += more
    return data, "\n".join(lines) + "\n"


def _fk_report(scenario: Any, lengths: list[float], guess: list[float],
               tolerance: float | None, motion: MotionPattern
               ) -> tuple[dict[str, Any], str, bool]:
    """FK of ``lengths`` from ``guess`` (6 values, or the n free coordinates of
    ``motion``): the pose in the same form."""
    from cdpr_cli import kinematics as kin
    from cdpr_cli.model.kinematics import DEFAULT_RESIDUAL_TOL

    tol = DEFAULT_RESIDUAL_TOL if tolerance is None else tolerance
    res = kin.fk(scenario, lengths, guess, tolerance=tol)
    pose = list(motion.reduce(res.pose.tolist()))
    data: dict[str, Any] = {"lengths": lengths, "guess": guess, "tolerance": tol,
                            "pose": pose, "status": res.status,
                            "iterations": res.iterations, "residual": res.residual}
    label = "pose (m, rad)"
    if not motion.is_spatial:
        data["motion"] = motion.label
        data["dof_names"] = list(motion.names)
        label = f"pose (m, rad; motion {motion.label}: {', '.join(motion.names)})"
    text = (f"{label}: {_fmt_row(pose)}\n"
            f"status: {res.status} after {res.iterations} iterations, "
            f"max |l_i(pose) - l_i| = {res.residual:.3g} m\n")
    return data, text, res.converged


def command(
    scenario: Path = SCENARIO_ARGUMENT,
    pose: str | None = POSE_OPTION,
    lengths: str | None = LENGTHS_OPTION,
    guess: str | None = GUESS_OPTION,
    fmt: str = FORMAT_OPTION,
    tolerance: float | None = TOLERANCE_OPTION,
    set_: list[str] | None = SET_OPTION,
    debug: bool = DEBUG_OPTION,
) -> None:
    """Inverse kinematics (--pose) or forward kinematics (--lengths) of a scenario's robot.

    --pose prints the cable lengths, unit vectors, W and every allocator's gravity
    compensation; --lengths solves for the pose (exit 1 when it does not converge).

    Examples:

        cdpr kinematics case1 --pose 1,1,2,0,0,0

        cdpr kinematics robots/cogiro --pose 0,0,2,0,0,0 --format json

        cdpr kinematics case1 --lengths 2.4,2.4,2.4,2.4,2.1,2.1,2.1,2.1 --tolerance 1e-6
    """
    with reported_errors(debug):
        from cdpr_cli import api
        from cdpr_cli.errors import UnknownNameError

        if fmt not in FORMATS:
            raise UnknownNameError("format", fmt, FORMATS)
        if (pose is None) == (lengths is None):
            fail("error: give exactly one of --pose (inverse kinematics) or --lengths "
                 "(forward kinematics)")
        if guess is not None and lengths is None:
            fail("error: --guess applies to --lengths (forward kinematics)")
        if tolerance is not None and lengths is None:
            fail("error: --tolerance applies to --lengths (forward kinematics)")
        if tolerance is not None and not 0.0 < tolerance < float("inf"):
            fail(f"error: --tolerance: a length in metres > 0, got {tolerance!r}")
        sc = api.load(scenario, overrides=list(set_ or []))
        loaded = sc._loaded
        from cdpr_cli.model.robot import robot_arrays

        robot = robot_arrays(loaded.model)
        robot["com"] = loaded.model.robot.platform.com
        m = len(loaded.model.robot.cables)
        motion = loaded.model.robot.motion.pattern()
        ok = True
        if pose is not None:
            model = loaded.model
            cm = model.robot.cable_model
            catenary = None
            from cdpr_cli.plant.registry import get_cable_model

            if get_cable_model(cm.type).sags:
                catenary = {"mass_per_length": float(cm.mass_per_length or 0.0),
                            "EA": [c.EA if c.EA is not None else cm.EA
                                   for c in model.robot.cables],
                            "method": model.allocator.method,
                            "options": model.allocator.options_model().model_dump()}
            data, text = _ik_report(sc, robot, _vector(pose, "--pose", motion.n), motion,
                                    catenary)
        else:
            start = (_vector(guess, "--guess", motion.n) if guess is not None
                     else list(motion.reduce(loaded.model.initial.pose)))
            data, text, ok = _fk_report(sc, _vector(lengths or "", "--lengths", m), start,
                                        tolerance, motion)
        sys.stdout.write(to_json(data) + "\n" if fmt == "json" else text)
        if not ok:
            raise typer.Exit(EXIT_FAILED_RUN)
