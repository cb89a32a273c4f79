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
from typing import Annotated, Any, Literal, NoReturn

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    FiniteFloat,
    Strict,
    Tag,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from cdpr_cli.allocation.options import _Options
from cdpr_cli.allocation.registry import allocator_names, get_allocator
from cdpr_cli.errors import UnknownNameError

__all__ = [
    "SEMANTIC_ERROR",
    "AllocatorConfig",
    "Box",
    "Cable",
    "CircleSegment",
    "ConstantDisturbance",
    "Controller",
    "CtcController",
    "Disturbance",
    "HoldSegment",
    "Initial",
    "LineSegment",
    "NoController",
    "Noise",
    "Platform",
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
    "StepDisturbance",
    "Tension",
    "Vec3",
    "Vec6",
    "WorkspaceSpec",
    "allocator_problems",
    "cable_problems",
    "cross_problems",
    "grid_poses",
    "problems_of",
    "rotation_matrix",
    "simulation_problems",
    "trajectory_problems",
    "workspace_problems",
]

SEMANTIC_ERROR = "cdpr_semantic"
"""Pydantic error type of a cross-field check; its ``ctx["problems"]`` lists them all."""

ZERO_LENGTH_TOL = 1e-9
"""A cable shorter than this (m) at the initial pose has an undefined direction u_i."""

ON_CIRCLE_TOL = 1e-9
"""How far (m) the path may be from a circle segment's circle where that segment starts."""

MAX_SAMPLES = 2**40
"""Most samples any run can have (about 1.1e12): the results file alone would take some
700 TB. Beyond it (e.g. ``dt: 5e-324`` or ``duration: 1e300``) validation refuses; the
run command has a much lower limit of its own that ``--allow-large`` lifts."""

MAX_SUBSTEPS = 1_000_000
"""Most RK4 steps per control period: a millionth of ``dt`` is already far below what the
plant needs, and more would only add rounding (and hang the run)."""

WORKSPACE_MAX_POSES = 50_000_000
"""Most poses (positions x orientations) of a workspace map; the same limit as
``cdpr_cli.workspace.grid.MAX_POINTS`` (a test checks they agree)."""

MAX_SEED = 2**63 - 1
"""Largest seed: the results file stores it as a 64-bit integer."""

Loc = tuple[str | int, ...]
Problem = tuple[Loc, str]
"""One cross-field problem: location relative to the validated model, and message."""


# --- scalar and vector types -------------------------------------------------------------------


def _number(value: Any) -> Any:
    """Refuse strings and booleans where a number is expected (pydantic would coerce them)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise PydanticCustomError(
            "number_type", "must be a number, got {got}", {"got": _describe(value)}
        )
    return value


def _describe(value: Any) -> str:
    """Short description of a wrong value for messages: ``'abc' (a string)``."""
    kinds = {str: "a string", bool: "a boolean", list: "a list", dict: "a mapping",
             type(None): "nothing (null)"}
    kind = kinds.get(type(value), type(value).__name__)
    text = repr(value)
    if len(text) > 40:
        text = text[:37] + "..."
    return f"{text} ({kind})" if not isinstance(value, list | dict) else kind


Float = Annotated[FiniteFloat, BeforeValidator(_number)]
"""A finite real number; ints are accepted, strings and booleans are not."""
PosFloat = Annotated[Float, Field(gt=0)]
NonNegFloat = Annotated[Float, Field(ge=0)]
Int = Annotated[int, Strict()]


def _of_length(n: int) -> Any:
    """Before-validator: a list (or tuple) of exactly ``n`` items, with a readable message."""

    def check(value: Any) -> Any:
        if not isinstance(value, list | tuple):
            raise PydanticCustomError(
                "vector_type", "must be a list of {n} numbers, got {got}",
                {"n": n, "got": _describe(value)},
            )
        if len(value) != n:
            raise PydanticCustomError(
                "vector_length", "must have {n} values, got {got}", {"n": n, "got": len(value)}
            )
        return value

    return BeforeValidator(check)


Vec3 = Annotated[tuple[Float, Float, Float], _of_length(3)]
"""Three finite numbers, e.g. a point in m; YAML ``[x, y, z]``."""
Vec6 = Annotated[tuple[Float, Float, Float, Float, Float, Float], _of_length(6)]
"""Six finite numbers, e.g. a pose ``[x, y, z, phi_x, phi_y, phi_z]`` (m, rad) or a wrench."""
PosVec3 = Annotated[tuple[PosFloat, PosFloat, PosFloat], _of_length(3)]
PosVec6 = Annotated[
    tuple[PosFloat, PosFloat, PosFloat, PosFloat, PosFloat, PosFloat], _of_length(6)
]
NonNegVec6 = Annotated[
    tuple[NonNegFloat, NonNegFloat, NonNegFloat, NonNegFloat, NonNegFloat, NonNegFloat],
    _of_length(6),
]
Mat3 = Annotated[tuple[Vec3, Vec3, Vec3], _of_length(3)]
ZERO6: tuple[float, float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def _raise_problems(problems: Sequence[Problem], errors: Sequence[Any] = ()) -> NoReturn:
    """Raise one pydantic error carrying several located problems (the loader splits them).

    ``problems`` are ``(loc, message)`` pairs; ``errors`` are pydantic error dicts of a
    nested validation (e.g. allocator options). Both locations are relative to the
    model raising.
    """
    items = [*problems, *((tuple(e["loc"]), e["msg"]) for e in errors)]
    summary = "; ".join(
        (".".join(str(p) for p in loc) + ": " if loc else "") + msg for loc, msg in items
    )
    raise PydanticCustomError(SEMANTIC_ERROR, "{summary}", {
        "summary": summary, "problems": list(problems), "errors": list(errors)})


def _fmt(values: Sequence[float]) -> str:
    """Format a point for messages: ``(1, 1, 2)``, 6 significant digits."""
    return "(" + ", ".join(f"{v:.6g}" for v in values) + ")"


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# --- robot -------------------------------------------------------------------------------------


class Box(_Model):
    """An axis-aligned box, m.

    Attributes
    ----------
    min, max : Vec3
        Opposite corners, ``min < max`` componentwise.
    """

    min: Vec3
    max: Vec3

    @model_validator(mode="after")
    def _ordered(self) -> Box:
        if not all(a < b for a, b in zip(self.min, self.max, strict=True)):
            raise PydanticCustomError(
                "box_order", "box min {lo} must be below max {hi} in every coordinate",
                {"lo": _fmt(self.min), "hi": _fmt(self.max)},
            )
        return self


def _inertia_shape(value: Any) -> str:
    """Discriminate ``[Txx, Tyy, Tzz]`` from a 3x3 list without double error messages."""
    if isinstance(value, list | tuple) and value and isinstance(value[0], list | tuple):
        return "matrix"
    return "diagonal"


class Platform(_Model):
    """The moving platform, a rigid body.

    Attributes
    ----------
    mass : float
        Mass m, kg, > 0.
    size : Vec3 or None
        Box edges ``[p, q, r]`` (m) along the platform axes; gives the inertia of eq. (7).
    inertia : Vec3, 3x3 nested tuple or None
        Inertia about the centre (of mass) in the platform frame, kg m^2: the diagonal
        ``[Txx, Tyy, Tzz]`` or a full symmetric positive-definite matrix.
        Exactly one of ``size`` and ``inertia`` is given.
    com : Vec3 or None
        Centre of mass in the platform frame, m; None (the default) is the platform
        origin. Gravity then has a moment about the origin, and the dynamics, the
        controller's model and the workspace's required wrench account for it.
    """

    mass: PosFloat
    size: PosVec3 | None = None
    inertia: (
        Annotated[
            Annotated[PosVec3, Tag("diagonal")] | Annotated[Mat3, Tag("matrix")],
            Discriminator(_inertia_shape),
        ]
        | None
    ) = None
    com: Vec3 | None = None

    @model_validator(mode="after")
    def _one_of(self) -> Platform:
        if (self.size is None) == (self.inertia is None):
            raise PydanticCustomError(
                "platform_inertia", "give exactly one of `size` (box p, q, r in m) and `inertia`"
            )
        matrix = self._matrix()
        if matrix is not None:
            _check_spd(matrix)
        return self

    def _matrix(self) -> tuple[Vec3, Vec3, Vec3] | None:
        """The full inertia matrix when one was given, else None."""
        i = self.inertia
        if i is not None and isinstance(i[0], tuple):
            return (i[0], i[1], i[2])
        return None

    def inertia_matrix(self) -> list[list[float]]:
        """Inertia tensor about the centre, platform frame, kg m^2 (3x3 nested lists).

        From ``size`` it is the solid box of eq. (7): ``Txx = m/12 (q^2 + r^2)``,
        ``Tyy = m/12 (p^2 + r^2)``, ``Tzz = m/12 (p^2 + q^2)``.
        """
        diag: list[float]
        if self.size is not None:
            p, q, r = self.size
            k = self.mass / 12.0
            diag = [k * (q * q + r * r), k * (p * p + r * r), k * (p * p + q * q)]
        else:
            matrix = self._matrix()
            if matrix is not None:
                return [[float(v) for v in row] for row in matrix]
            diag = [float(v) for v in self.inertia or ()]  # type: ignore[arg-type]
        return [[diag[i] if i == j else 0.0 for j in range(3)] for i in range(3)]


def _check_spd(m: tuple[Vec3, Vec3, Vec3]) -> None:
    """Raise unless ``m`` is symmetric positive definite (Sylvester's criterion)."""
    scale = max(abs(v) for row in m for v in row) or 1.0
    if any(abs(m[i][j] - m[j][i]) > 1e-12 * scale for i in range(3) for j in range(i)):
        raise PydanticCustomError("inertia_matrix", "inertia matrix must be symmetric")
    d1 = m[0][0]
    d2 = m[0][0] * m[1][1] - m[0][1] * m[1][0]
    d3 = (
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    )
    if not (d1 > 0 and d2 > 0 and d3 > 0):
        raise PydanticCustomError("inertia_matrix", "inertia matrix must be positive definite")


class Pulley(_Model):
    """A swivel pulley feeding a cable (CASPR's ``base_rotating_pulley``).

    The cable arrives at ``point`` travelling along ``axis``, wraps round a pulley of
    ``radius`` that swivels about ``axis`` to face the platform point, and leaves it
    tangentially; the length is the straight part plus the wrapped arc.

    Attributes
    ----------
    radius : float
        m, >= 0 (0 is the ideal cable from ``point``).
    axis : Vec3
        Swivel axis, the direction the incoming cable travels in at ``point`` (world frame,
        normalised; not zero).
    point : Vec3 or None
        Where the incoming cable touches the pulley, world frame, m; default the cable's
        ``base``.
    """

    radius: NonNegFloat
    axis: Vec3
    point: Vec3 | None = None

    @field_validator("axis")
    @classmethod
    def _nonzero_axis(cls, axis: Vec3) -> Vec3:
        if math.hypot(*axis) == 0.0:
            raise PydanticCustomError("pulley_axis", "pulley axis must not be zero")
        return axis


class Cable(_Model):
    """One cable.

    Attributes
    ----------
    base : Vec3
        Exit point ``C_i`` on the frame, world frame, m.
    platform : Vec3
        Attachment point ``D_i,s`` on the platform, platform frame, m.
    EA, damping : float or None
        This cable's axial stiffness (N) and damping (N s), overriding
        ``robot.cable_model`` (elastic cables only).
    pulley : Pulley or None
        A swivel pulley at the exit; None is the ideal cable from ``base``.
    """

    base: Vec3
    platform: Vec3
    EA: PosFloat | None = None
    damping: NonNegFloat | None = None
    pulley: Pulley | None = None


class CableModel(_Model):
    """How cables behave (see :mod:`cdpr_cli.plant.elastic`).

    Attributes
    ----------
    type : {"ideal", "elastic"}
        ``ideal``: massless, inextensible, tension-only (the paper). ``elastic``: a
        tension-only spring-damper on a winch, ``tau = max(0, (EA/L0)(L - L0) +
        (c/L0)(L_dot - L0_dot))``.
    EA : float
        Axial stiffness, N. Default 3.11e6 N: 6 mm Dyneema at E = 110 GPa (IPAnema's
        cable, WireX ``config/robots/IPAnema.wcrfx``), ``110e9 * pi * 0.003^2``.
    damping : float
        c, N s (``c / L0`` in N s/m). Default 300 N s: no measured value was found
        (cable-models reference); 300 N s is ~2 % of critical damping of a 10 kg
        platform on one 2 m cable of the default EA.
    """

    type: Literal["ideal", "elastic"] = "ideal"
    EA: PosFloat = 3.11e6
    damping: NonNegFloat = 300.0


class Winches(_Model):
    """The winches of elastic cables (all the same; SI, at the drum).

    Defaults: IPAnema's drive (WireX config, cable-models reference): drum radius 0.1 m,
    motor inertia 0.001527 kg m^2 through a gear ratio of 3 (0.01374 kg m^2 at the
    drum), 720 N maximum force (72 N m at the drum), 2 m/s maximum cable speed. The
    friction values are our assumption (no source found): Coulomb 0.1 N m (1 N of
    cable tension, 0.5 % of case 1's maximum) and viscous 0.05 N m s/rad.

    Attributes
    ----------
    drum_radius : float
        r, m.
    inertia : float
        J, kg m^2.
    viscous_friction : float
        N m s/rad.
    coulomb_friction : float
        N m, smoothed as ``tanh(theta_dot / coulomb_smoothing)``.
    coulomb_smoothing : float
        rad/s (default 0.01: 1 mm/s of cable at r = 0.1 m).
    torque_max : float
        N m.
    speed_max : float
        Cable speed limit, m/s (the drum's is ``speed_max / r``).
    tension_kp : float
        Proportional gain of the tension loop, 1.
    tension_kd : float or None
        Tension-rate gain, s; ``None``: damping ratio 0.7 at the initial rest lengths.
    locked : bool
        Brakes on: the drums do not turn (L0 constant).
    """

    drum_radius: PosFloat = 0.1
    inertia: PosFloat = 0.01374
    viscous_friction: NonNegFloat = 0.05
    coulomb_friction: NonNegFloat = 0.1
    coulomb_smoothing: PosFloat = 0.01
    torque_max: PosFloat = 72.0
    speed_max: PosFloat = 2.0
    tension_kp: NonNegFloat = 1.0
    tension_kd: NonNegFloat | None = None
    locked: bool = False


def _tension_shape(value: Any) -> str:
    return "list" if isinstance(value, list | tuple) else "scalar"


TensionValue = Annotated[
    Annotated[Float, Tag("scalar")] | Annotated[list[Float], Tag("list")],
    Discriminator(_tension_shape),
]


class Tension(_Model):
    """Cable tension bounds, N.

    Attributes
    ----------
    min, max : float or list of float
        One value for every cable, or one value per cable; ``min < max`` per cable.
    """

    min: TensionValue
    max: TensionValue

    @model_validator(mode="after")
    def _ordered(self) -> Tension:
        # Per-cable lists are checked in Robot, which knows the number of cables.
        if isinstance(self.min, float) and isinstance(self.max, float) and self.min >= self.max:
            raise PydanticCustomError(
                "tension_order", "tension min ({lo} N) must be below max ({hi} N)",
                {"lo": self.min, "hi": self.max},
            )
        return self

    def bounds(self, n_cables: int) -> tuple[list[float], list[float]]:
        """Per-cable ``(min, max)`` lists of length ``n_cables``, N."""

        def expand(v: float | list[float]) -> list[float]:
            return list(v) if isinstance(v, list) else [float(v)] * n_cables

        return expand(self.min), expand(self.max)


def _frame_box(value: Any) -> Any:
    """``[m, n, k]`` is the paper's box ``[0, m] x [0, n] x [0, k]`` (origin at C4)."""
    if isinstance(value, list | tuple):
        return {"min": [0.0, 0.0, 0.0], "max": value}
    return value


class Robot(_Model):
    """Geometry and limits of the robot.

    Attributes
    ----------
    frame : Box or None
        Workspace box (m); the run stops as ``diverged`` when the platform centre leaves it.
        YAML also accepts ``[m, n, k]`` for ``[0, m] x [0, n] x [0, k]``.
    platform : Platform
    cables : list of Cable
        At least 6 (six degrees of freedom).
    tension : Tension
    cable_model : CableModel
        Default ideal cables.
    winches : Winches or None
        Required with elastic cables, refused with ideal ones.
    cable_diameter : float
        Cable diameter d, m, >= 0, used by the interference checks
        (:mod:`cdpr_cli.model.interference`): two cables collide when their centre lines
        are at most d apart. Default 0: only touching or crossing cables count (no
        diameter is known for most robots; cdpyr lists 6 mm Dyneema, Liros D-Pro SK78,
        for IPAnema 3 and CoGiRo).
    """

    frame: Annotated[Box | None, BeforeValidator(_frame_box)] = None
    platform: Platform
    cables: list[Cable]
    tension: Tension
    cable_model: CableModel = CableModel()
    winches: Winches | None = None
    cable_diameter: NonNegFloat = 0.0

    @field_validator("cables")
    @classmethod
    def _enough(cls, cables: list[Cable]) -> list[Cable]:
        if len(cables) < 6:
            raise PydanticCustomError(
                "too_few_cables",
                "a 6-DOF platform needs at least 6 cables, got {n}", {"n": len(cables)},
            )
        return cables

    @model_validator(mode="after")
    def _per_cable(self) -> Robot:
        n = len(self.cables)
        problems: list[Problem] = []
        for key in ("min", "max"):
            value = getattr(self.tension, key)
            if isinstance(value, list) and len(value) != n:
                problems.append(((("tension", key)),
                                 f"must have one value per cable ({n}), got {len(value)}"))
        if not problems:
            lo, hi = self.tension.bounds(n)
            for i, (a, b) in enumerate(zip(lo, hi, strict=True)):
                if a >= b:
                    problems.append((("tension",),
                                     f"cable {i}: tension min ({a:g} N) must be below max "
                                     f"({b:g} N)"))
        elastic = self.cable_model.type == "elastic"
        if elastic and self.winches is None:
            problems.append((("winches",), "elastic cables need `winches` (drum_radius, "
                             "inertia, ...; `{}` takes the documented defaults)"))
        if not elastic and self.winches is not None:
            problems.append((("winches",), "winches are only used with elastic cables "
                             "(cable_model: {type: elastic})"))
        if not elastic:
            for i, cable in enumerate(self.cables):
                for key in ("EA", "damping"):
                    if getattr(cable, key) is not None:
                        problems.append((("cables", i, key),
                                         f"{key} is only used with elastic cables"))
            problems += _negative_tension(self.tension)
        if problems:
            _raise_problems(problems)
        return self

    @property
    def n_cables(self) -> int:
        """Number of cables m."""
        return len(self.cables)


# --- initial state and trajectory --------------------------------------------------------------


class Initial(_Model):
    """Initial state of the platform.

    Attributes
    ----------
    pose : Vec6
        ``[x, y, z, phi_x, phi_y, phi_z]``, m and rad.
    velocity : Vec6
        Time derivative of the pose, m/s and rad/s; default zeros.
    """

    pose: Vec6
    velocity: Vec6 = ZERO6


def _three_or_six(value: tuple[float, ...]) -> tuple[float, ...]:
    if len(value) not in (3, 6):
        raise PydanticCustomError(
            "target_length",
            "must have 3 values (position; orientation held) or 6 (full pose), got {n}",
            {"n": len(value)},
        )
    return value


def _list_only(value: Any) -> Any:
    if not isinstance(value, list | tuple):
        raise PydanticCustomError(
            "vector_type", "must be a list of 3 or 6 numbers, got {got}", {"got": _describe(value)}
        )
    return value


class LineSegment(_Model):
    """Straight move from the current pose to ``to`` with quintic time scaling.

    Attributes
    ----------
    to : tuple of 3 or 6 float
        Target position (m; orientation held) or full pose (m, rad).
    duration : float
        s, > 0.
    """

    type: Literal["line"]
    to: Annotated[tuple[Float, ...], BeforeValidator(_list_only), AfterValidator(_three_or_six)]
    duration: PosFloat


class CircleSegment(_Model):
    """Circle in the horizontal plane ``z = center_z``, starting at the current point.

    Attributes
    ----------
    center : Vec3
        m.
    radius : float
        m, > 0.
    turns : float
        Number of revolutions, != 0; negative turns go clockwise (seen from +z).
    duration : float
        s, > 0.
    """

    type: Literal["circle"]
    center: Vec3
    radius: PosFloat
    turns: Float
    duration: PosFloat

    @field_validator("turns")
    @classmethod
    def _nonzero(cls, turns: float) -> float:
        if turns == 0:
            raise PydanticCustomError("turns_zero", "turns must not be 0 (use `hold` to stay)")
        return turns


class HoldSegment(_Model):
    """Stay at the current pose.

    Attributes
    ----------
    duration : float
        s, > 0.
    """

    type: Literal["hold"]
    duration: PosFloat


Segment = Annotated[LineSegment | CircleSegment | HoldSegment, Field(discriminator="type")]
"""One trajectory segment, chosen by its ``type``."""


# --- controller, allocator, simulation ---------------------------------------------------------


def _plant_model(name: str) -> str:
    from cdpr_cli.plant.registry import get_plant

    try:
        get_plant(name)
    except UnknownNameError as exc:
        raise PydanticCustomError("unknown_model", "{msg}", {"msg": str(exc)}) from None
    return name


class ModelError(_Model):
    """How the controller's belief differs from the plant (the plant keeps the true values).

    Attributes
    ----------
    mass_scale : float
        Believed mass / true mass, > 0 (0.9 is a -10 % error).
    inertia_scale : float
        Believed inertia / true inertia, > 0.
    com_offset : Vec3
        Where the controller believes the centre of mass is, platform frame, m (the
        plant's is at the platform origin).
    anchor_std : float
        Standard deviation (m) of the seeded Gaussian error added to each believed base
        point ``C_i`` (drawn from the scenario's seed), >= 0.
    """

    mass_scale: PosFloat = 1.0
    inertia_scale: PosFloat = 1.0
    com_offset: Vec3 = (0.0, 0.0, 0.0)
    anchor_std: NonNegFloat = 0.0


class SmcController(_Model):
    """Sliding-mode controller of eq. (10)-(15).

    Attributes
    ----------
    C : Vec6
        Sliding surface gains (1/s), > 0, eq. (10).
    alpha : Vec6
        Switching gains (m/s^2, rad/s^2), > 0, eq. (11).
    switching : {"sign", "sat"}
        Switching function; ``sat`` is sat(s / boundary_layer), eq. (15).
    boundary_layer : float
        Delta of eq. (15), > 0.
    model : str or None
        Dynamics model the controller computes U with (``paper`` | ``rigid_body``);
        ``None``: the plant's (``simulation.model``).
    model_error : ModelError or None
        The controller's parameters differ from the plant's (``None``: they are equal).
    """

    type: Literal["smc"]
    C: PosVec6
    alpha: PosVec6
    switching: Literal["sign", "sat"] = "sat"
    boundary_layer: PosFloat = 0.05
    model: Annotated[str, AfterValidator(_plant_model)] | None = None
    model_error: ModelError | None = None


PosScalarOr6 = PosFloat | PosVec6


class CtcController(_Model):
    """Computed-torque control with PD feedback (:mod:`cdpr_cli.controllers.ctc`).

    ``U = A (Xdd_d - Kd e_dot - Kp e) + Q(Xd) Xd - P`` with SMC's sign, ``e = X_meas - X_d``.
    Give either ``Kp`` and ``Kd`` or ``natural_frequency`` (and ``damping_ratio``).

    Attributes
    ----------
    Kp : Vec6 or None
        Proportional gains (1/s^2), > 0.
    Kd : Vec6 or None
        Derivative gains (1/s), > 0.
    natural_frequency : float or Vec6 or None
        wn (rad/s), > 0: ``Kp = wn^2``, ``Kd = 2 zeta wn``.
    damping_ratio : float or Vec6
        zeta, > 0; default 1 (critical damping, as CASPR's example ``Kd = 2 sqrt(Kp)``).
    model, model_error
        As for :class:`SmcController`: the model and parameters U is computed with.
    """

    type: Literal["ctc"]
    Kp: PosVec6 | None = None
    Kd: PosVec6 | None = None
    natural_frequency: PosScalarOr6 | None = None
    damping_ratio: PosScalarOr6 = 1.0
    model: Annotated[str, AfterValidator(_plant_model)] | None = None
    model_error: ModelError | None = None

    @model_validator(mode="after")
    def _gains(self) -> CtcController:
        pd = self.Kp is not None or self.Kd is not None
        if self.natural_frequency is not None and pd:
            raise PydanticCustomError(
                "ctc_gains", "give either Kp and Kd or natural_frequency (with "
                "damping_ratio), not both", {})
        if self.natural_frequency is None and (self.Kp is None or self.Kd is None):
            raise PydanticCustomError(
                "ctc_gains", "needs both Kp and Kd, or natural_frequency (and "
                "damping_ratio)", {})
        return self

    def gains(self) -> tuple[list[float], list[float]]:
        """``(Kp, Kd)`` as 6 values each (1/s^2, 1/s)."""
        if self.Kp is not None and self.Kd is not None:
            return list(self.Kp), list(self.Kd)
        wn, zeta = self.natural_frequency, self.damping_ratio
        wn6 = list(wn) if isinstance(wn, tuple) else [float(wn or 0.0)] * 6
        z6 = list(zeta) if isinstance(zeta, tuple) else [float(zeta)] * 6
        return [w * w for w in wn6], [2.0 * z * w for z, w in zip(z6, wn6, strict=True)]


class NoController(_Model):
    """No feedback: ``U = -P`` (static gravity compensation).

    ``model`` and ``model_error`` as for :class:`SmcController`: with a believed mass or
    centre of mass, the compensation is of the believed weight, at the believed point.
    """

    type: Literal["none"]
    model: Annotated[str, AfterValidator(_plant_model)] | None = None
    model_error: ModelError | None = None


Controller = Annotated[SmcController | CtcController | NoController,
                       Field(discriminator="type")]
"""The controller, chosen by its ``type`` (:mod:`cdpr_cli.controllers.registry`)."""


class AllocatorConfig(_Model):
    """Tension allocator and its options.

    The YAML is flat, ``{method: bvls, reference: 50}``: every key but ``method``
    is an option, validated against the registry's options model of ``method``.
    The nested form ``{method: ..., options: {...}}`` (as in the resolved JSON) is
    accepted too.

    Attributes
    ----------
    method : str
        A registered allocator name.
    options : dict
        Validated options, defaults filled.
    """

    method: str
    options: dict[str, Any] = Field(default_factory=dict)

    @model_validator(mode="before")
    @classmethod
    def _flat(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        if set(data) <= {"method", "options"} and isinstance(data.get("options"), dict):
            return data  # the nested form of the resolved JSON
        return {"method": data.get("method"),
                "options": {k: v for k, v in data.items() if k != "method"}}

    @field_validator("method", mode="before")
    @classmethod
    def _known(cls, method: Any) -> Any:
        if method is None:
            raise PydanticCustomError(
                "missing_method", "missing required key `method` (one of {names})",
                {"names": ", ".join(allocator_names())},
            )
        if not isinstance(method, str):
            raise PydanticCustomError("string_type", "must be an allocator name, got {got}",
                                      {"got": _describe(method)})
        try:
            get_allocator(method)
        except UnknownNameError as exc:
            raise PydanticCustomError("unknown_allocator", "{msg}", {"msg": str(exc)}) from None
        return method

    @model_validator(mode="after")
    def _options(self) -> AllocatorConfig:
        from pydantic import ValidationError

        try:
            validated = get_allocator(self.method).options.model_validate(self.options)
        except ValidationError as exc:
            _raise_problems([], exc.errors(include_url=False))
        # Store the validated options with their defaults, so the resolved JSON is complete.
        object.__setattr__(self, "options", validated.model_dump())
        return self

    def options_model(self) -> _Options:
        """The options as an instance of the allocator's options model."""
        return get_allocator(self.method).options.model_validate(self.options)


class Limits(_Model):
    """Tracking errors beyond which a run stops as ``diverged``.

    The defaults are far above any run that tracks (the shipped cases stay below
    1e-2 m and 1e-2 rad even with disturbances and noise) and far below what a
    platform that tumbles, falls or is left behind by its reference reaches within
    a fraction of a second (such runs grow to metres and tens of radians).

    Attributes
    ----------
    position_error : float
        Largest ``|p - p_ref|`` (Euclidean, m), > 0; default 0.25 m.
    orientation_error : float
        Largest ``|phi_a - phi_a,ref|`` over the three angles, rad, > 0; default 0.5
        rad (29 degrees).
    """

    position_error: PosFloat = 0.25
    orientation_error: PosFloat = 0.5


class Simulation(_Model):
    """Time stepping.

    Attributes
    ----------
    dt : float
        Control period, s, > 0.
    duration : float or None
        Simulated time, s, > 0; ``None`` is the trajectory's length.
    integrator : {"rk4"}
    substeps : int
        Plant RK4 steps per control period, >= 1.
    model : str
        Plant dynamics, a name of :mod:`cdpr_cli.plant.registry`: ``paper`` (eq. 2/7)
        or ``rigid_body`` (exact Newton-Euler).
    limits : Limits
        Tracking errors that end the run as ``diverged``.
    """

    dt: PosFloat = 0.001
    duration: PosFloat | None = None
    integrator: Literal["rk4"] = "rk4"
    substeps: Annotated[Int, Field(ge=1, le=MAX_SUBSTEPS)] = 1
    model: Annotated[str, AfterValidator(_plant_model)] = "paper"
    limits: Limits = Limits()


# --- disturbances, noise, workspace ------------------------------------------------------------


class _Windowed(_Model):
    """A disturbance term active for ``start <= t < stop`` (s); ``stop=None`` is forever."""

    start: Float = 0.0
    stop: Float | None = None

    @model_validator(mode="after")
    def _window(self) -> _Windowed:
        if self.stop is not None and self.stop <= self.start:
            raise PydanticCustomError(
                "window_order", "stop ({stop} s) must be after start ({start} s)",
                {"stop": self.stop, "start": self.start},
            )
        return self


class SineDisturbance(_Windowed):
    """``amplitude * sin(2 pi frequency t + phase)``, world-frame wrench [F; M] (N, N m)."""

    type: Literal["sine"]
    amplitude: Vec6
    frequency: NonNegFloat
    phase: Float = 0.0


class StepDisturbance(_Windowed):
    """``value`` (N, N m) for ``t >= at`` (s)."""

    type: Literal["step"]
    at: NonNegFloat
    value: Vec6


class ConstantDisturbance(_Windowed):
    """``value`` (N, N m) throughout its window."""

    type: Literal["constant"]
    value: Vec6


class RandomDisturbance(_Windowed):
    """Gaussian wrench of standard deviation ``std`` (N, N m), redrawn every control period."""

    type: Literal["random"]
    std: NonNegVec6


Disturbance = Annotated[
    SineDisturbance | StepDisturbance | ConstantDisturbance | RandomDisturbance,
    Field(discriminator="type"),
]
"""One external wrench term; the terms are summed."""


class Noise(_Model):
    """Gaussian measurement noise added to what the controller sees.

    Attributes
    ----------
    pose_std : Vec6
        m and rad, >= 0.
    velocity_std : Vec6
        m/s and rad/s, >= 0.
    """

    pose_std: NonNegVec6 = ZERO6
    velocity_std: NonNegVec6 = ZERO6


class Sensing(_Model):
    """What the controller measures (:mod:`cdpr_cli.sim.sensing`).

    ``type: state`` (the default) is the true state plus the ``noise:`` block.
    ``type: encoders`` measures cable lengths, ``res round((l + offset + n) / res)``,
    and the controller's pose comes from forward kinematics every control period.

    Attributes
    ----------
    type : {"state", "encoders"}
    resolution : float
        Encoder resolution, m of cable per count, >= 0 (0: not quantised). Default
        1e-6 m (the issue's example; GRAB's winches store 5.9e-8 m per count).
    noise_std : float
        Gaussian length noise, m, >= 0, redrawn every period (seeded).
    offset : {"absolute", "relative"}
        Relative encoders count from an imperfect homing: an unknown constant per
        cable, N(0, offset_std), drawn once from the seed.
    offset_std : float
        m, >= 0; only with ``offset: relative``.
    delay : int
        Control periods between a measurement and its use, >= 0 (applies to both types).
    velocity : {"difference", "jacobian"}
        Encoders only: the pose rate is the filtered difference of successive FK poses,
        or the least-squares solution of ``J Xd = l_dot`` from filtered length differences.
    velocity_cutoff : float or None
        Cut-off (Hz) of the first-order low-pass on those differences, > 0; ``None``
        leaves them unfiltered. Default 50 Hz: well above the closed loops' bandwidths
        (SMC C = 4 /s, CTC wn = 24.5 rad/s, i.e. <= 4 Hz), below the 500 Hz Nyquist rate
        of a 1 ms period where the quantisation noise of a difference lives.
    """

    type: Literal["state", "encoders"] = "state"
    resolution: NonNegFloat = 1.0e-6
    noise_std: NonNegFloat = 0.0
    offset: Literal["absolute", "relative"] = "absolute"
    offset_std: NonNegFloat = 0.0
    delay: Annotated[Int, Field(ge=0)] = 0
    velocity: Literal["difference", "jacobian"] = "difference"
    velocity_cutoff: PosFloat | None = 50.0

    @model_validator(mode="after")
    def _consistent(self) -> Sensing:
        if self.offset_std > 0 and self.offset != "relative":
            raise PydanticCustomError(
                "sensing_offset", "offset_std applies to `offset: relative` encoders", {})
        if self.type == "state" and (self.noise_std > 0 or self.offset != "absolute"):
            raise PydanticCustomError(
                "sensing_state", "noise_std and offset apply to `type: encoders`; with "
                "`type: state` use the `noise:` block", {})
        return self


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
    orientations: Annotated[list[Vec3], Field(min_length=1)] = [(0.0, 0.0, 0.0)]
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


# --- environment (obstacles for the interference checks) --------------------------------------


class BoxObstacle(_Model):
    """An axis-aligned box obstacle, world frame.

    Attributes
    ----------
    type : "box"
    min, max : Vec3
        Opposite corners, m, ``min < max`` componentwise.
    """

    type: Literal["box"]
    min: Vec3
    max: Vec3

    @model_validator(mode="after")
    def _ordered(self) -> BoxObstacle:
        if not all(a < b for a, b in zip(self.min, self.max, strict=True)):
            raise PydanticCustomError(
                "box_order", "box min {lo} must be below max {hi} in every coordinate",
                {"lo": _fmt(self.min), "hi": _fmt(self.max)},
            )
        return self


class SphereObstacle(_Model):
    """A spherical obstacle, world frame.

    Attributes
    ----------
    type : "sphere"
    center : Vec3
        m.
    radius : float
        m, > 0.
    """

    type: Literal["sphere"]
    center: Vec3
    radius: PosFloat


Obstacle = Annotated[BoxObstacle | SphereObstacle, Field(discriminator="type")]


class Environment(_Model):
    """What surrounds the robot.

    Attributes
    ----------
    obstacles : list of BoxObstacle or SphereObstacle
        Checked against the cables by ``cdpr workspace --criterion interference_free``
        and the preflight; drawn in the MuJoCo export.
    """

    obstacles: list[Obstacle] = []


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
    disturbances: list[Disturbance] = []
    noise: Noise | None = None
    sensing: Sensing | None = None
    workspace: WorkspaceSpec | None = None
    environment: Environment | None = None
    seed: Annotated[Int, Field(ge=0, le=MAX_SEED)] = 0

    @model_validator(mode="after")
    def _consistent(self) -> Scenario:
        problems = problems_of(self) + simulation_problems(self) + workspace_problems(self)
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
    cx, sx = math.cos(phi_x), math.sin(phi_x)
    cy, sy = math.cos(phi_y), math.sin(phi_y)
    cz, sz = math.cos(phi_z), math.sin(phi_z)
    return [
        [cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
        [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
        [-sy, cy * sx, cy * cx],
    ]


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
    need = get_allocator(allocator.method).n_cables
    if need is not None and robot.n_cables != need:
        return [(("allocator", "method"),
                 f"{allocator.method} works only with {need} cables (a 2-D null space), "
                 f"the robot has {robot.n_cables}")]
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
    sim_model = scenario.simulation.model
    cables = scenario.robot.cable_model.type
    if sim_model == "paper" and cables == "ideal":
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


def _negative_tension(tension: Tension) -> list[Problem]:
    """Negative lower bounds: a cable can pull but not push, so ``min`` must be >= 0 N."""
    value = tension.min
    why = "must be >= 0 N: a cable can pull but not push"
    if isinstance(value, list):
        return [(("tension", "min", i), f"{why}, got {v:g} N") for i, v in enumerate(value)
                if v < 0]
    return [(("tension", "min"), f"{why}, got {value:g} N")] if value < 0 else []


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


def problems_of(scenario: Scenario) -> list[Problem]:
    """All cross-section problems of a scenario (cables at the initial pose, circles, options,
    robot features the plant does not model)."""
    return cross_problems(scenario.robot, scenario.initial, scenario.trajectory,
                          scenario.allocator) + plant_support_problems(scenario)
