"""Scenarios of motion patterns other than ``3R3T``: the n-entry vectors of the file read
into the 6-entry ones the rest of cdpr uses, and the rules such a pattern adds.

A scenario whose ``robot.motion`` frees ``n < 6`` pose coordinates writes its pose, its
velocity, its line targets, its controller gains, its noise and its workspace boxes
with ``n`` entries, the free coordinates in the order of :mod:`cdpr_cli.model.motion`
(e.g. ``[x, y, phi_z]`` for ``1R2T`` in xy). :func:`expand_motion` runs before the
scenario's fields are validated and writes them as 6-vectors: the locked coordinates
of a pose take the pattern's held values, the locked rates and standard deviations
zero, the locked gains 1 (never used: a locked coordinate has no error). A count other
than ``n`` is a located problem.

Only ``math``-level Python: ``cdpr validate`` must stay fast.
"""

from __future__ import annotations

import copy
from typing import Any

from cdpr_cli.scenario.fields import Problem, _fmt, _raise_problems

_GAINS = {"smc": ("C", "alpha"), "ctc": ("Kp", "Kd", "natural_frequency", "damping_ratio")}


def expand_motion(data: Any) -> Any:
    """``data`` (raw scenario mapping) with its n-entry vectors written as 6-vectors.

    Returns ``data`` itself for ``3R3T`` (or when the pattern is invalid: the robot's
    validation reports it); else a copy.

    Raises
    ------
    pydantic_core.PydanticCustomError
        A vector of the wrong length, located at its path.
    """
    from pydantic import ValidationError

    from cdpr_cli.scenario.robot import Motion, _motion_shorthand

    robot = data.get("robot") if isinstance(data, dict) else None
    if not isinstance(robot, dict) or "motion" not in robot:
        return data
    try:
        p = Motion.model_validate(_motion_shorthand(robot["motion"])).pattern()
    except ValidationError as exc:
        # without a valid pattern the vectors' lengths cannot be judged: say only that
        _raise_problems([], [{**e, "loc": ("robot", "motion", *e["loc"])}
                             for e in exc.errors(include_url=False)])
    if p.is_spatial:
        return data
    data = copy.deepcopy(data)
    problems: list[Problem] = []
    want = f"for motion {p.label}: [{', '.join(p.names)}]"
    zeros = (0.0,) * 6
    ones = (1.0,) * 6

    def fix(parent: Any, key: Any, loc: tuple[Any, ...], fill: tuple[float, ...],
            scalar_ok: bool = False) -> None:
        if not isinstance(parent, dict | list):
            return
        if isinstance(parent, dict) and key not in parent:
            return
        value = parent[key]
        if scalar_ok and not isinstance(value, list | tuple):
            return
        if not isinstance(value, list | tuple):
            return  # the field's own validator says what is wrong
        if len(value) != p.n:
            problems.append((loc, f"must have {p.n} values {want}, got {len(value)}"))
            return
        parent[key] = list(p.expand(list(value), fill))

    initial = data.get("initial")
    if isinstance(initial, dict):
        fix(initial, "pose", ("initial", "pose"), p.locked)
        fix(initial, "velocity", ("initial", "velocity"), zeros)
    trajectory = data.get("trajectory")
    if isinstance(trajectory, list):
        for k, seg in enumerate(trajectory):
            if not isinstance(seg, dict):
                continue
            if seg.get("type") == "line":
                fix(seg, "to", ("trajectory", k, "to"), p.locked)
            elif seg.get("type") == "circle" and not {0, 1} <= set(p.free_translations):
                problems.append((("trajectory", k, "type"),
                                 f"a circle moves in x and y, which motion {p.label} does "
                                 f"not free ([{', '.join(p.names)}]); use lines"))
    ctrl = data.get("controller")
    if isinstance(ctrl, dict):
        for key in _GAINS.get(str(ctrl.get("type")), ()):
            fix(ctrl, key, ("controller", key), ones, scalar_ok=True)
    noise = data.get("noise")
    if isinstance(noise, dict):
        for key in ("pose_std", "velocity_std"):
            fix(noise, key, ("noise", key), zeros)
    ws = data.get("workspace")
    if isinstance(ws, dict):
        for key in ("wrench_box", "velocity_box", "acceleration_box"):
            if ws.get(key) is not None:
                fix(ws, key, ("workspace", key), zeros)
    if problems:
        _raise_problems(problems)
    return data


def pattern_problems(scenario: Any) -> list[Problem]:
    """What a motion pattern other than ``3R3T`` refuses (``scenario`` validated).

    - gravity along a locked translation (the joint holding it would carry it; cdpr
      does not model that support, so the file must say gravity acts in the plane);
    - a cable model that replaces the plant step without a restricted step (catenary
      cables: not modelled on n DOF yet).
    """
    p = scenario.robot.motion.pattern()
    if p.is_spatial:
        return []
    problems: list[Problem] = []
    g = scenario.gravity
    locked_t = [a for a in range(3) if a not in p.free]
    along = [a for a in locked_t if g[a] != 0.0]
    if along:
        axes = ", ".join("xyz"[a] for a in along)
        where = ("the plane" if p.plane else "the fixed centre" if p.name == "3R" else
                 "the motion")
        problems.append((("gravity",),
                         f"motion {p.label} holds {axes} fixed, but gravity {_fmt(g)} has a "
                         f"component along {axes}: {where} would have to carry it, which "
                         "cdpr does not model; give gravity along the free axes only (e.g. "
                         "[0, 0, 0] for a robot lying on a table)"))
    from cdpr_cli.plant.registry import get_cable_model

    if not get_cable_model(scenario.robot.cable_model.type).on_patterns:
        problems.append((("robot", "cable_model", "type"),
                         f"motion {p.label} is simulated with ideal or elastic cables only "
                         f"({scenario.robot.cable_model.type} cables on n DOF are not "
                         "modelled yet)"))
    return problems
