"""Settings of a workspace map: the scenario's ``workspace`` section, overridden by flags.

Problems are reported as :class:`~cdpr_cli.errors.Issue` items: a bad flag as
``--flag:0:0: workspace.field: message`` (as ``--set`` overrides are), a problem
of the scenario file at the line and column of the offending key.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from cdpr_cli.errors import Issue, ScenarioError

FLAG_OF_FIELD = {
    "bounds": "--bounds",
    "resolution": "--resolution",
    "orientations": "--orientations",
    "wrench_box": "--wrench-box",
    "criterion": "--criterion",
    "grid": "--grid",
    "velocity_box": "--velocity-box",
    "acceleration_box": "--acceleration-box",
}


@dataclass(frozen=True)
class WorkspaceSettings:
    """Resolved settings (plain tuples; no numpy here).

    Attributes
    ----------
    lower, upper : 3-tuples of float
        Bounds of the map, m.
    resolution : 3-tuple of float
        Largest grid step per axis, m.
    orientations : tuple of 3-tuples
        Orientation set, rad.
    wrench_box : 6-tuple of float
        Half-widths of the required wrench box, N and N m.
    criterion : str
        A criterion or ``+``-joined criteria (see ``WorkspaceSpec``).
    grid : str
        ``cells`` or ``nodes``.
    velocity_box, acceleration_box : 6-tuples of float or None
        Boxes of ``dynamic_feasible`` (m/s, rad/s; m/s^2, rad/s^2).
    bounds_from : str
        Where the bounds came from: ``"--bounds"``, ``"workspace.bounds"`` or ``"robot.frame"``.
    """

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    resolution: tuple[float, float, float]
    orientations: tuple[tuple[float, float, float], ...]
    wrench_box: tuple[float, float, float, float, float, float]
    criterion: str
    bounds_from: str
    grid: str = "cells"
    velocity_box: tuple[float, ...] | None = None
    acceleration_box: tuple[float, ...] | None = None


def _numbers(text: str, flag: str, field: str, counts: Sequence[int]) -> tuple[list[float] | None,
                                                                              Issue | None]:
    items = [p.strip() for p in text.split(",")]
    try:
        values = [float(p) for p in items]
    except ValueError:
        return None, Issue(flag, 0, 0, f"workspace.{field}",
                           f"expected {' or '.join(map(str, counts))} comma-separated numbers, "
                           f"got {text!r}")
    if len(values) not in counts:
        return None, Issue(flag, 0, 0, f"workspace.{field}",
                           f"expected {' or '.join(map(str, counts))} comma-separated numbers, "
                           f"got {len(values)} in {text!r}")
    return values, None


def parse_flags(
    *,
    bounds: str | None = None,
    resolution: str | None = None,
    orientations: str | None = None,
    wrench_box: str | None = None,
    criterion: str | None = None,
    grid: str | None = None,
    velocity_box: str | None = None,
    acceleration_box: str | None = None,
) -> tuple[dict[str, Any], list[Issue]]:
    """Turn flag strings into ``workspace`` section values (not yet validated).

    Returns
    -------
    values : dict
        Section keys to values, for the flags given.
    issues : list of Issue
        Malformed flags.
    """
    values: dict[str, Any] = {}
    issues: list[Issue] = []
    if bounds is not None:
        v, issue = _numbers(bounds, "--bounds", "bounds", (6,))
        if issue:
            issues.append(Issue(issue.file, 0, 0, issue.path,
                                issue.message + " (x0,y0,z0,x1,y1,z1 in m)"))
        elif v is not None:
            values["bounds"] = {"min": v[:3], "max": v[3:]}
    if resolution is not None:
        v, issue = _numbers(resolution, "--resolution", "resolution", (1, 3))
        if issue:
            issues.append(issue)
        elif v is not None:
            values["resolution"] = v[0] if len(v) == 1 else v
    if orientations is not None:
        rows: list[list[float]] = []
        for part in orientations.split(";"):
            if not part.strip():
                continue
            v, issue = _numbers(part, "--orientations", "orientations", (3,))
            if issue:
                issues.append(Issue(issue.file, 0, 0, issue.path,
                                    issue.message + " per orientation (phi_x,phi_y,phi_z in rad; "
                                    "orientations separated by ';')"))
                break
            if v is not None:
                rows.append(v)
        else:
            if not rows:
                issues.append(Issue("--orientations", 0, 0, "workspace.orientations",
                                    "no orientation given; e.g. \"0,0,0;0,0,0.2\""))
            else:
                values["orientations"] = rows
    if wrench_box is not None:
        v, issue = _numbers(wrench_box, "--wrench-box", "wrench_box", (6,))
        if issue:
            issues.append(Issue(issue.file, 0, 0, issue.path,
                                issue.message + " (fx,fy,fz in N, mx,my,mz in N m)"))
        elif v is not None:
            values["wrench_box"] = v
    if criterion is not None:
        values["criterion"] = criterion
    if grid is not None:
        values["grid"] = grid
    for key, flag, text, units in (
            ("velocity_box", "--velocity-box", velocity_box, "vx,vy,vz in m/s, wx,wy,wz in rad/s"),
            ("acceleration_box", "--acceleration-box", acceleration_box,
             "ax,ay,az in m/s^2, alphax,alphay,alphaz in rad/s^2")):
        if text is not None:
            v, issue = _numbers(text, flag, key, (6,))
            if issue:
                issues.append(Issue(issue.file, 0, 0, issue.path, issue.message + f" ({units})"))
            elif v is not None:
                values[key] = v
    return values, issues


def _key_position(text: str, file: str, path: tuple[Any, ...]) -> tuple[int, int]:
    from cdpr_cli.scenario.loader import parse_yaml

    _, positions, _ = parse_yaml(text, file)
    for p in (path, path[:-1], path[:1]):
        if p in positions.keys:
            return positions.keys[p]
    return (0, 0)


def resolve_settings(
    loaded: Any,
    *,
    bounds: str | None = None,
    resolution: str | None = None,
    orientations: str | None = None,
    wrench_box: str | None = None,
    criterion: str | None = None,
    grid: str | None = None,
    velocity_box: str | None = None,
    acceleration_box: str | None = None,
) -> WorkspaceSettings:
    """Merge the scenario's ``workspace`` section with the flags and validate.

    Parameters
    ----------
    loaded : cdpr_cli.scenario.loader.LoadedScenario
        The validated scenario with its text and path.
    bounds, resolution, orientations, wrench_box, criterion : str, optional
        Flag values as typed: ``"x0,y0,z0,x1,y1,z1"``, ``"R"`` or ``"rx,ry,rz"``,
        ``"a,b,c;d,e,f"``, ``"fx,fy,fz,mx,my,mz"``, a criterion name.

    Raises
    ------
    ScenarioError
        Malformed or invalid flags, or no bounds at all (no frame, no
        ``workspace.bounds``, no ``--bounds``).
    """
    from cdpr_cli.scenario.models import WorkspaceSpec

    scenario = loaded.model
    values, issues = parse_flags(bounds=bounds, resolution=resolution, orientations=orientations,
                                 wrench_box=wrench_box, criterion=criterion, grid=grid,
                                 velocity_box=velocity_box, acceleration_box=acceleration_box)
    issues += _check_values(values)
    if issues:
        raise ScenarioError(issues)
    section = scenario.workspace or WorkspaceSpec()
    merged = section.model_dump()
    merged.update(values)
    if merged.get("bounds") is None:
        merged.pop("bounds", None)
    spec = WorkspaceSpec.model_validate(merged)
    if spec.bounds is not None:
        lower, upper = spec.bounds.min, spec.bounds.max
        origin = "--bounds" if "bounds" in values else "workspace.bounds"
    elif scenario.robot.frame is not None:
        lower, upper = scenario.robot.frame.min, scenario.robot.frame.max
        origin = "robot.frame"
    else:
        line, col = _key_position(loaded.text, loaded.path, ("robot", "frame"))
        raise ScenarioError([Issue(
            loaded.path, line, col, "robot.frame",
            "the robot has no frame, so a workspace map needs bounds: add "
            "`workspace: {bounds: {min: [x0, y0, z0], max: [x1, y1, z1]}}` to the scenario "
            "or pass --bounds x0,y0,z0,x1,y1,z1 (m)")])
    res = spec.resolution
    res3 = (float(res), float(res), float(res)) if isinstance(res, int | float) else tuple(res)
    return WorkspaceSettings(
        lower=(float(lower[0]), float(lower[1]), float(lower[2])),
        upper=(float(upper[0]), float(upper[1]), float(upper[2])),
        resolution=(float(res3[0]), float(res3[1]), float(res3[2])),
        orientations=tuple((float(o[0]), float(o[1]), float(o[2])) for o in spec.orientations),
        wrench_box=tuple(float(v) for v in spec.wrench_box),  # type: ignore[arg-type]
        criterion=str(spec.criterion),
        bounds_from=origin,
        grid=str(spec.grid),
        velocity_box=None if spec.velocity_box is None else tuple(spec.velocity_box),
        acceleration_box=None if spec.acceleration_box is None else tuple(spec.acceleration_box),
    )


def _check_values(values: dict[str, Any]) -> list[Issue]:
    """Range checks of parsed flag values (the same rules as the ``workspace`` section)."""
    import math

    issues: list[Issue] = []

    def bad(key: str, message: str) -> None:
        issues.append(Issue(FLAG_OF_FIELD[key], 0, 0, f"workspace.{key}", message))

    def finite(seq: Sequence[float]) -> bool:
        return all(math.isfinite(v) for v in seq)

    if "bounds" in values:
        lo, hi = values["bounds"]["min"], values["bounds"]["max"]
        if not finite([*lo, *hi]):
            bad("bounds", f"must be finite numbers, got {_fmt([*lo, *hi])}")
        elif not all(a < b for a, b in zip(lo, hi, strict=True)):
            bad("bounds", f"min {_fmt(lo)} must be below max {_fmt(hi)} in every coordinate")
    if "resolution" in values:
        r = values["resolution"]
        rs = [r] if isinstance(r, float) else list(r)
        if not finite(rs) or not all(v > 0 for v in rs):
            bad("resolution", f"must be finite and > 0 (m), got {_fmt(rs)}")
    if "orientations" in values:
        for i, o in enumerate(values["orientations"]):
            if not finite(o):
                bad("orientations", f"orientation {i} must be finite (rad), got {_fmt(o)}")
    if "wrench_box" in values:
        w = values["wrench_box"]
        if not finite(w) or not all(v >= 0 for v in w):
            bad("wrench_box", f"half-widths must be finite and >= 0 (N, N m), got {_fmt(w)}")
    if "criterion" in values:
        from cdpr_cli.scenario.models import split_criterion

        try:
            split_criterion(values["criterion"])
        except ValueError as exc:
            bad("criterion", str(exc))
    for key in ("velocity_box", "acceleration_box"):
        if key in values:
            w = values[key]
            if not finite(w) or not all(v >= 0 for v in w):
                bad(key, f"half-widths must be finite and >= 0, got {_fmt(w)}")
    if "grid" in values and values["grid"] not in ("cells", "nodes"):
        bad("grid", f"must be cells or nodes, got {values['grid']!r}")
    return issues


def _fmt(values: Sequence[float]) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in values) + ")"


def grid_size_issue(loaded: Any, settings: WorkspaceSettings, n_poses: int, limit: int,
                    resolution_flag: bool) -> Issue:
    """The issue of a grid with too many poses, at the resolution's origin."""
    message = (f"the map would have {n_poses:,} poses (positions x orientations), more than "
               f"the limit of {limit:,}; use a coarser resolution or smaller bounds")
    if resolution_flag:
        return Issue("--resolution", 0, 0, "workspace.resolution", message)
    line, col = _key_position(loaded.text, loaded.path, ("workspace", "resolution"))
    return Issue(loaded.path, line, col, "workspace.resolution", message)
