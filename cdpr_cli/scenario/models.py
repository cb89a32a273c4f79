"""Pydantic models of a scenario file (schema version 1).

Every model forbids unknown keys and is frozen. Units are SI (m, kg, s, N, N m),
angles are radians, and every number must be finite. Cross-field rules (tension
bounds per cable, zero-length cables at the initial pose, circles that start on
the path) are model validators; each problem they find carries its own dotted
path, see :func:`problems_of`.

Only ``math`` is used here, never numpy: ``cdpr validate`` must stay fast.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    Field,
    Strict,
    model_validator,
)
from pydantic_core import PydanticCustomError

from cdpr_cli.allocation.registry import get_allocator
from cdpr_cli.scenario.control import (
    AllocatorConfig,
    Controller,
    CtcController,
    NoController,
    PluginController,
    SmcController,
)
from cdpr_cli.scenario.environment import BoxObstacle, Environment, SphereObstacle
from cdpr_cli.scenario.fields import (
    MAX_SAMPLES,
    MAX_SEED,
    ON_CIRCLE_TOL,
    SEMANTIC_ERROR,
    WORKSPACE_MAX_POSES,
    ZERO6,
    ZERO_LENGTH_TOL,
    Int,
    Loc,
    NonNegVec6,
    PosFloat,
    PosVec3,
    Problem,
    Vec3,
    Vec6,
    _fmt,
    _Model,
    _raise_problems,
)
from cdpr_cli.scenario.motion import (
    CircleSegment,
    HoldSegment,
    Initial,
    LineSegment,
    Segment,
)
from cdpr_cli.scenario.robot import (
    Box,
    Cable,
    Platform,
    Pulley,
    Robot,
    Tension,
)
from cdpr_cli.scenario.simulation import (
    ConstantDisturbance,
    Disturbance,
    Noise,
    RandomDisturbance,
    Sensing,
    Simulation,
    SineDisturbance,
    StepDisturbance,
)

__all__ = [
    "SEMANTIC_ERROR",
    "AllocatorConfig",
    "Box",
    "BoxObstacle",
    "Cable",
    "CircleSegment",
    "ConstantDisturbance",
    "Controller",
    "CtcController",
    "Disturbance",
    "Environment",
    "HoldSegment",
    "Initial",
    "LineSegment",
    "NoController",
    "Noise",
    "Platform",
    "PluginController",
    "Problem",
    "Pulley",
    "RandomDisturbance",
    "Robot",
    "Scenario",
    "Segment",
    "Sensing",
    "Simulation",
    "SineDisturbance",
    "SmcController",
    "SphereObstacle",
    "StepDisturbance",
    "Tension",
    "Vec3",
    "Vec6",
    "WorkspaceSpec",
    "allocator_problems",
    "cable_problems",
    "cross_problems",
    "grid_poses",
    "model_classes",
    "problems_of",
    "rotation_matrix",
    "simulation_problems",
    "trajectory_problems",
    "workspace_problems",
]


class WorkspaceSpec(_Model):
    """Defaults of ``cdpr workspace`` (flags override them).

    Attributes
    ----------
    bounds : Box or None
        Region to map, m; ``None`` is the robot's frame.
    resolution : float or Vec3
        Grid step, m, > 0 (one value or one per axis).
    orientations : list of Vec3
        Orientations ``[phi_x, phi_y, phi_z]`` (rad) every position must be feasible for.
    wrench_box : Vec6
        Half-widths of the required wrench box around gravity compensation (N, N m), >= 0.
    criterion : str
        One of :data:`WRENCH_CRITERIA` or ``interference_free``, or one of each joined
        by ``+`` (``wrench_feasible+interference_free``); see :func:`split_criterion`.
    grid : {"cells", "nodes"}
        Evaluate cell centres, or cell corners with the bounds included.
    velocity_box, acceleration_box : Vec6 or None
        Half-widths of the boxes of ``dynamic_feasible`` (m/s, rad/s and m/s^2,
        rad/s^2), centred on zero, >= 0. When neither is given, both are the largest
        absolute velocity and acceleration, per coordinate, along the reference path.
    """

    bounds: Box | None = None
    resolution: PosFloat | PosVec3 = 0.05
    orientations: Annotated[list[Vec3], Field(min_length=1)] = [(0.0, 0.0, 0.0)]  # noqa: RUF012
    wrench_box: NonNegVec6 = ZERO6
    criterion: Annotated[str, Strict(), AfterValidator(lambda v: _criterion(v))] = \
        "wrench_feasible"
    grid: Literal["cells", "nodes"] = "cells"
    velocity_box: NonNegVec6 | None = None
    acceleration_box: NonNegVec6 | None = None


# --- workspace criteria (combinable with "+") --------------------------------------------------

WRENCH_CRITERIA = ("wrench_feasible", "wrench_closure", "dynamic_feasible")
"""Criteria on the wrench the cables can produce (at most one per map)."""
OTHER_CRITERIA = ("interference_free",)
"""Geometric criteria, combinable with one wrench criterion."""


def split_criterion(text: str) -> tuple[str, ...]:
    """The parts of a criterion such as ``wrench_feasible+interference_free``.

    Raises
    ------
    ValueError
        An unknown part, a repeated one, or two wrench criteria.
    """
    parts = tuple(p.strip() for p in str(text).split("+"))
    known = WRENCH_CRITERIA + OTHER_CRITERIA
    for p in parts:
        if p not in known:
            raise ValueError(f"unknown criterion {p!r}; expected one of {', '.join(known)}, "
                             "or one wrench criterion and interference_free joined by '+'")
    if len(set(parts)) != len(parts):
        raise ValueError(f"criterion {text!r} names a part twice")
    if sum(p in WRENCH_CRITERIA for p in parts) > 1:
        raise ValueError(f"criterion {text!r} combines two of {', '.join(WRENCH_CRITERIA)}; "
                         "choose one")
    return parts


def _criterion(value: str) -> str:
    try:
        split_criterion(value)
    except ValueError as exc:
        raise PydanticCustomError("criterion", "{message}", {"message": str(exc)}) from None
    return "+".join(p.strip() for p in value.split("+"))


# --- the scenario ------------------------------------------------------------------------------


def _schema_version(value: Any) -> Any:
    if isinstance(value, bool) or value != 1:
        raise PydanticCustomError(
            "schema_version", "unsupported schema_version {got}; this cdpr reads version 1",
            {"got": repr(value)},
        )
    return 1


_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


def _file_name(value: str) -> str:
    if not _NAME.match(value):
        raise PydanticCustomError(
            "scenario_name",
            "name must be usable as a file name: letters, digits, '.', '_' and '-', "
            "not starting with '.', '_' or '-'; got {got}", {"got": repr(value)},
        )
    return value


class Scenario(_Model):
    """A whole scenario: robot, reference path, controller, allocator, simulation.

    Attributes
    ----------
    schema_version : 1
    name : str
        Usable as a file name (default output ``results/<name>.h5``).
    description : str
    robot : Robot
    gravity : Vec3
        m/s^2, default ``(0, 0, -9.8)``.
    initial : Initial
    trajectory : list of Segment
        At least one; it starts at ``initial.pose``.
    controller : SmcController or CtcController or NoController
    allocator : AllocatorConfig
    simulation : Simulation
    disturbances : list of Disturbance
    noise : Noise or None
    sensing : Sensing or None
        What the controller measures; ``None`` is ``type: state``.
    workspace : WorkspaceSpec or None
    environment : Environment or None
        Obstacles (for the interference checks).
    seed : int
        Seed of every random draw (disturbances, noise).
    """

    schema_version: Annotated[Literal[1], BeforeValidator(_schema_version)]
    name: Annotated[str, Strict(), AfterValidator(_file_name)]
    description: Annotated[str, Strict()] = ""
    robot: Robot
    gravity: Vec3 = (0.0, 0.0, -9.8)
    initial: Initial
    trajectory: Annotated[list[Segment], Field(min_length=1)]
    controller: Controller
    allocator: AllocatorConfig
    simulation: Simulation = Simulation()
    disturbances: list[Disturbance] = []  # noqa: RUF012
    noise: Noise | None = None
    sensing: Sensing | None = None
    workspace: WorkspaceSpec | None = None
    environment: Environment | None = None
    seed: Annotated[Int, Field(ge=0, le=MAX_SEED)] = 0

    @model_validator(mode="before")
    @classmethod
    def _motion_vectors(cls, data: Any) -> Any:
        from cdpr_cli.scenario.reduced import expand_motion

        return expand_motion(data)

    @model_validator(mode="after")
    def _consistent(self) -> Scenario:
        from cdpr_cli.scenario.reduced import pattern_problems

        problems = (problems_of(self) + simulation_problems(self) + workspace_problems(self)
                    + pattern_problems(self))
        if problems:
            _raise_problems(problems)
        return self

    @property
    def trajectory_duration(self) -> float:
        """Sum of the segment durations, s."""
        return math.fsum(seg.duration for seg in self.trajectory)

    @property
    def duration(self) -> float:
        """Simulated time, s: ``simulation.duration`` or the trajectory's length."""
        d = self.simulation.duration
        return self.trajectory_duration if d is None else d


# --- cross-field checks ------------------------------------------------------------------------


def rotation_matrix(phi_x: float, phi_y: float, phi_z: float) -> list[list[float]]:
    """``R = Rz(phi_z) Ry(phi_y) Rx(phi_x)`` of eq. (4) (angles in rad), nested lists."""
    from cdpr_cli.model.rotation import rzyx_entries

    rows = rzyx_entries(math.cos(phi_x), math.sin(phi_x), math.cos(phi_y), math.sin(phi_y),
                        math.cos(phi_z), math.sin(phi_z))
    return [list(row) for row in rows]


def cable_problems(robot: Robot, initial: Initial) -> list[Problem]:
    """Cables of zero length (< 1e-9 m) at the initial pose, located at ``robot.cables.i``."""
    x, y, z, px, py, pz = initial.pose
    R = rotation_matrix(px, py, pz)
    problems: list[Problem] = []
    for i, cable in enumerate(robot.cables):
        d = [sum(R[r][c] * cable.platform[c] for c in range(3)) + (x, y, z)[r] for r in range(3)]
        if math.dist(cable.base, d) < ZERO_LENGTH_TOL:
            problems.append(((("robot", "cables", i)),
                             f"cable {i} has zero length at the initial pose: its base point "
                             f"{_fmt(cable.base)} coincides with its platform attachment "
                             f"{_fmt(d)}, so its direction is undefined"))
    return problems


def trajectory_problems(initial: Initial, trajectory: Sequence[Any]) -> list[Problem]:
    """Circle segments that do not start on their circle, located at ``trajectory.k``.

    The path is walked from ``initial.pose``: a line ends at ``to`` (3 values move
    the position only), a circle ends at ``theta0 + 2 pi turns`` about its centre
    in the plane ``z = center_z``, a hold stays.
    """
    pose = list(initial.pose)
    problems: list[Problem] = []
    for k, seg in enumerate(trajectory):
        if isinstance(seg, LineSegment):
            pose[: len(seg.to)] = seg.to
        elif isinstance(seg, CircleSegment):
            cx, cy, cz = seg.center
            dx, dy = pose[0] - cx, pose[1] - cy
            rho = math.hypot(dx, dy)
            if abs(pose[2] - cz) > ON_CIRCLE_TOL or abs(rho - seg.radius) > ON_CIRCLE_TOL:
                # Nearest point of the circle to where the path is (any point if at the axis).
                ux, uy = (dx / rho, dy / rho) if rho > ON_CIRCLE_TOL else (1.0, 0.0)
                start = (cx + seg.radius * ux, cy + seg.radius * uy, cz)
                problems.append(((("trajectory", k)),
                                 f"circle must start on its circle, e.g. at {_fmt(start)} "
                                 f"(its nearest point), but the path is at {_fmt(pose[:3])} "
                                 f"when it starts ({rho:.6g} m from the axis instead of "
                                 f"{seg.radius:.6g} m, height {pose[2]:.6g} m instead of "
                                 f"{cz:.6g} m); add a line to the start point first"))
                theta0 = math.atan2(uy, ux)
            else:
                theta0 = math.atan2(dy, dx)
            theta1 = theta0 + 2.0 * math.pi * seg.turns
            pose[0] = cx + seg.radius * math.cos(theta1)
            pose[1] = cy + seg.radius * math.sin(theta1)
            pose[2] = cz
    return problems


def allocator_problems(robot: Robot, allocator: AllocatorConfig) -> list[Problem]:
    """A per-cable ``reference`` option whose length is not the number of cables."""
    ref = allocator.options.get("reference")
    if isinstance(ref, list | tuple) and len(ref) != robot.n_cables:
        return [(("allocator", "reference"),
                 f"must have one value per cable ({robot.n_cables}), got {len(ref)}")]
    red = get_allocator(allocator.method).redundancy
    p = robot.motion.pattern()
    if red is not None and robot.n_cables - p.n != red:
        need = p.n + red
        if p.is_spatial:
            return [(("allocator", "method"),
                     f"{allocator.method} works only with {need} cables (a 2-D null space), "
                     f"the robot has {robot.n_cables}")]
        return [(("allocator", "method"),
                 f"{allocator.method} works only with m - n = {red} (a 2-D null space): "
                 f"motion {p.label} has n = {p.n} DOF, so it needs {need} cables; "
                 f"the robot has {robot.n_cables} (m - n = {robot.n_cables - p.n})")]
    return []


def cross_problems(
    robot: Robot | None,
    initial: Initial | None,
    trajectory: Sequence[Any] | None,
    allocator: AllocatorConfig | None,
) -> list[Problem]:
    """Problems across sections, for whichever sections are valid (``None`` = invalid).

    The loader calls this on the valid parts of a scenario that failed elsewhere,
    so that every problem of a file is reported at once.
    """
    problems: list[Problem] = []
    if robot is not None and initial is not None:
        problems += cable_problems(robot, initial)
    if initial is not None and trajectory is not None:
        problems += trajectory_problems(initial, trajectory)
    if robot is not None and allocator is not None:
        problems += allocator_problems(robot, allocator)
    return problems


def plant_support_problems(scenario: Scenario) -> list[Problem]:
    """Robot features the chosen plant does not model yet: a centre of mass off the platform
    origin and swivel pulleys are simulated by the ``paper`` model with ideal cables only."""
    problems: list[Problem] = []
    from cdpr_cli.plant.registry import get_cable_model, get_plant

    sim_model = scenario.simulation.model
    cables = scenario.robot.cable_model.type
    if get_cable_model(cables).sags:
        if all(g == 0.0 for g in scenario.gravity):
            problems.append((("gravity",), "catenary cables hang in the vertical plane "
                             "that gravity defines: gravity must not be zero"))
        from cdpr_cli.sensing.registry import get_sensing

        sensing = scenario.sensing
        if sensing is not None and not get_sensing(sensing.type).models_sag:
            problems.append((("sensing", "type"), f"{sensing.type!r} sensing with catenary "
                             "cables is not modelled yet (its length model is the straight "
                             "cable's); use sensing: {type: encoders} or {type: state}"))
        elif (sensing is not None and get_sensing(sensing.type).records_lengths
              and sensing.velocity == "jacobian"):
            problems.append((("sensing", "velocity"), "velocity: jacobian maps straight-cable "
                             "length rates to the pose rate; with catenary cables the "
                             "encoders count unstrained length, whose rate also follows the "
                             "tension: use velocity: difference or aided"))
    if get_plant(sim_model).models_offsets and get_cable_model(cables).models_offsets:
        return problems
    why = f"simulation.model {sim_model!r} with {cables} cables does not model it yet " \
          "(use model: paper with ideal cables)"
    com = scenario.robot.platform.com
    if com is not None and any(c != 0.0 for c in com):
        problems.append((("robot", "platform", "com"), f"a centre of mass off the origin: {why}"))
    for i, cable in enumerate(scenario.robot.cables):
        if cable.pulley is not None:
            problems.append((("robot", "cables", i, "pulley"), f"a swivel pulley: {why}"))
    return problems


def simulation_problems(scenario: Scenario) -> list[Problem]:
    """Time base problems: a duration that overflows, more than :data:`MAX_SAMPLES`
    samples, or a ``dt`` longer than the whole run (a single sample)."""
    total = sum(seg.duration for seg in scenario.trajectory)  # fsum raises on overflow
    if not math.isfinite(total):
        return [(("trajectory",), "the segment durations add up to more than a float can "
                                  "hold; give durations in s that a run can cover")]
    sim = scenario.simulation
    duration = total if sim.duration is None else sim.duration
    ratio = duration / sim.dt
    # blame dt when it is below a nanosecond, else whatever set the duration
    blame: Loc = (("simulation", "dt") if sim.dt < 1e-9 else ("simulation", "duration")
                  if sim.duration is not None else ("trajectory",))
    if not math.isfinite(ratio) or ratio + 1 > MAX_SAMPLES:
        return [(blame, f"{duration:g} s at dt = {sim.dt:g} s would be {ratio + 1:.3g} "
                        f"samples, more than any run can hold ({MAX_SAMPLES:.3g}); use a "
                        "larger dt or a shorter duration")]
    if sim.dt > duration:
        return [(("simulation", "dt"), f"dt ({sim.dt:g} s) is longer than the whole run "
                                       f"({duration:g} s): it would have a single sample")]
    return []


def grid_poses(lower: Sequence[float], upper: Sequence[float],
               resolution: float | Sequence[float], n_orientations: int) -> float:
    """Poses of a workspace map, as a float that may be huge or inf (never overflows).

    The grid has ``ceil(length / resolution)`` cells per axis (at least 1), as
    :func:`cdpr_cli.workspace.grid.grid_shape`, times the orientations.
    """
    res = [float(resolution)] * 3 if isinstance(resolution, int | float) else list(resolution)
    total = float(n_orientations)
    for lo, hi, r in zip(lower, upper, res, strict=True):
        cells = (hi - lo) / r
        total *= max(1.0, math.ceil(cells) if math.isfinite(cells) else math.inf)
    return total


def workspace_problems(scenario: Scenario) -> list[Problem]:
    """A ``workspace`` section whose map would exceed :data:`WORKSPACE_MAX_POSES`."""
    spec = scenario.workspace
    box = spec.bounds if spec is not None and spec.bounds is not None else scenario.robot.frame
    if spec is None or box is None:
        return []
    n = grid_poses(box.min, box.max, spec.resolution, len(spec.orientations))
    if n <= WORKSPACE_MAX_POSES:
        return []
    return [(("workspace", "resolution"),
             f"the map would have {n:.3g} poses (positions x orientations), more than the "
             f"limit of {WORKSPACE_MAX_POSES:,}; use a coarser resolution or smaller bounds")]


def model_classes() -> list[type[BaseModel]]:
    """Every pydantic model of the scenario schema, module by module in file order."""
    import sys

    found: list[type[BaseModel]] = []
    for part in ("fields", "robot", "motion", "control", "simulation", "environment",
                 "models"):
        module = sys.modules[f"cdpr_cli.scenario.{part}"]
        found += [obj for obj in vars(module).values() if isinstance(obj, type)
                  and issubclass(obj, BaseModel) and obj.__module__ == module.__name__]
    return found


def problems_of(scenario: Scenario) -> list[Problem]:
    """All cross-section problems of a scenario (cables at the initial pose, circles, options,
    robot features the plant does not model)."""
    return cross_problems(scenario.robot, scenario.initial, scenario.trajectory,
                          scenario.allocator) + plant_support_problems(scenario)
