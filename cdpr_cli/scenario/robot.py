"""The robot of a scenario: frame, platform, cables and pulleys, cable model, winches,
tension bounds.

Part of the scenario schema (:mod:`cdpr_cli.scenario.models`); only ``math`` is used,
never numpy: ``cdpr validate`` must stay fast.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated, Any, Literal

from pydantic import (
    BeforeValidator,
    Discriminator,
    Field,
    Tag,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from cdpr_cli.model.motion import MotionPattern, pattern
from cdpr_cli.scenario.fields import (
    ComVec3,
    DampingFloat,
    EAFloat,
    Float,
    Mat3,
    NonNegFloat,
    PosFloat,
    PosVec3,
    Problem,
    Vec3,
    _fmt,
    _Model,
    _raise_problems,
)

# --- robot -------------------------------------------------------------------------------------


def _motion_shorthand(value: Any) -> Any:
    """``motion: 3T`` is ``motion: {type: 3T}``."""
    return {"type": value} if isinstance(value, str) else value


class Motion(_Model):
    """The platform's motion pattern (:mod:`cdpr_cli.model.motion`).

    YAML also accepts the name alone (``motion: 3T``).

    Attributes
    ----------
    type : {"3R3T", "3T", "2T", "1R2T", "3R"}
        ``3R3T`` (default): the 6-DOF pose ``[x, y, z, phi_x, phi_y, phi_z]``;
        ``3T``: a point mass in space ``[x, y, z]``; ``2T``: a point mass in a plane;
        ``1R2T``: a planar rigid body (two translations and the rotation about the
        plane's normal); ``3R``: a spherical mechanism ``[phi_x, phi_y, phi_z]`` about
        a fixed centre.
    plane : {"xy", "xz", "yz"} or None
        The plane of ``2T`` and ``1R2T`` (required there, refused elsewhere). The free
        coordinates are the plane's two axes, then for ``1R2T`` the angle about its
        normal: xy ``[x, y, phi_z]``, xz ``[x, z, phi_y]``, yz ``[y, z, phi_x]``.
    offset : float
        Planar patterns: the plane's position along its normal, m (xy: ``z = offset``).
    center : Vec3
        ``3R``: the fixed centre of rotation (where the platform origin stays), m.
    """

    type: Literal["3R3T", "3T", "2T", "1R2T", "3R"] = "3R3T"
    plane: Literal["xy", "xz", "yz"] | None = None
    offset: Float = 0.0
    center: Vec3 = (0.0, 0.0, 0.0)

    @model_validator(mode="after")
    def _resolvable(self) -> Motion:
        try:
            self.pattern()
        except ValueError as exc:
            raise PydanticCustomError("motion_plane", "{message}",
                                      {"message": str(exc)}) from None
        return self

    def pattern(self) -> MotionPattern:
        """The pattern in index form."""
        return pattern(self.type, self.plane or "", self.offset, self.center)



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
        ``[Txx, Tyy, Tzz]`` or a full symmetric positive-definite matrix, whose
        principal moments are a real body's (each at most the sum of the other two)
        and differ by at most 1e9 times. Exactly one of ``size`` and ``inertia`` is given.
    com : Vec3 or None
        Centre of mass in the platform frame, m, each coordinate within +-1e3; None (the
        default) is the platform origin. Gravity then has a moment about the origin, and
        the dynamics, the controller's model and the workspace's required wrench account
        for it.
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
    com: ComVec3 | None = None

    @model_validator(mode="after")
    def _one_of(self) -> Platform:
        if (self.size is None) == (self.inertia is None):
            raise PydanticCustomError(
                "platform_inertia", "give exactly one of `size` (box p, q, r in m) and `inertia`"
            )
        matrix = self._matrix()
        if matrix is not None:
            _check_spd(matrix)
        elif self.inertia is not None:
            _check_principal_moments([float(v) for v in self.inertia])  # type: ignore[arg-type]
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
    _check_principal_moments(_sym3_eigenvalues(m))


MAX_INERTIA_CONDITION = 1e9
"""Largest ratio of the principal moments of inertia: beyond it the platform's mass
matrix is numerically singular (a near-singular matrix divided by zero in the loop)."""


def _sym3_eigenvalues(m: Sequence[Sequence[float]]) -> tuple[float, float, float]:
    """Eigenvalues of a symmetric 3x3 matrix, ascending (the trigonometric closed form;
    no numpy, so that ``cdpr validate --no-preflight`` stays light)."""
    a, b, c = float(m[0][0]), float(m[1][1]), float(m[2][2])
    d, e, f = float(m[0][1]), float(m[0][2]), float(m[1][2])
    scale = max(abs(a), abs(b), abs(c), abs(d), abs(e), abs(f)) or 1.0
    a, b, c, d, e, f = (v / scale for v in (a, b, c, d, e, f))  # no overflow in the cubes
    p1 = d * d + e * e + f * f
    q = (a + b + c) / 3.0
    if p1 == 0.0:
        return tuple(sorted(v * scale for v in (a, b, c)))  # type: ignore[return-value]
    p2 = (a - q) ** 2 + (b - q) ** 2 + (c - q) ** 2 + 2.0 * p1
    p = math.sqrt(p2 / 6.0)
    B = [[(a - q) / p, d / p, e / p], [d / p, (b - q) / p, f / p], [e / p, f / p, (c - q) / p]]
    detB = (B[0][0] * (B[1][1] * B[2][2] - B[1][2] * B[2][1])
            - B[0][1] * (B[1][0] * B[2][2] - B[1][2] * B[2][0])
            + B[0][2] * (B[1][0] * B[2][1] - B[1][1] * B[2][0]))
    phi = math.acos(max(-1.0, min(1.0, detB / 2.0))) / 3.0
    hi = q + 2.0 * p * math.cos(phi)
    lo = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    mid = 3.0 * q - hi - lo
    return (lo * scale, mid * scale, hi * scale)


def _check_principal_moments(moments: Sequence[float]) -> None:
    """Raise unless the principal moments (kg m^2) are those of a real body: each at most
    the sum of the other two (the triangle inequality, up to 1e-9), and their ratio at
    most :data:`MAX_INERTIA_CONDITION`."""
    lo, mid, hi = sorted(moments)
    if lo + mid < hi * (1.0 - 1e-9):
        raise PydanticCustomError(
            "inertia_physical", "principal moments of inertia {moments} kg m^2 are not a "
            "rigid body's: the largest exceeds the sum of the other two",
            {"moments": _fmt((lo, mid, hi))})
    if hi > MAX_INERTIA_CONDITION * lo:
        raise PydanticCustomError(
            "inertia_condition", "principal moments of inertia {moments} kg m^2 differ by "
            "more than {limit:.0e} times: the mass matrix is numerically singular",
            {"moments": _fmt((lo, mid, hi)), "limit": MAX_INERTIA_CONDITION})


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
        ``robot.cable_model`` (elastic cables; catenary cables take ``EA``).
    pulley : Pulley or None
        A swivel pulley at the exit; None is the ideal cable from ``base``.
    """

    base: Vec3
    platform: Vec3
    EA: EAFloat | None = None
    damping: DampingFloat | None = None
    pulley: Pulley | None = None


class CableModel(_Model):
    """How cables behave (see :mod:`cdpr_cli.plant.elastic`, :mod:`cdpr_cli.plant.catenary`).

    Attributes
    ----------
    type : {"ideal", "elastic", "catenary"}
        ``ideal``: massless, inextensible, tension-only (the paper). ``elastic``: a
        tension-only spring-damper on a winch, ``tau = max(0, (EA/L0)(L - L0) +
        (c/L0)(L_dot - L0_dot))``. ``catenary``: a heavy elastic cable hanging in its
        vertical plane (Irvine's elastic catenary, :mod:`cdpr_cli.model.catenary`),
        quasi-static, its unstrained length set by an ideal winch every control period
        (:mod:`cdpr_cli.plant.catenary`).
    EA : float
        Axial stiffness, N, 1 to 1e12. Default 3.11e6 N: 6 mm Dyneema at E = 110 GPa (IPAnema's
        cable, WireX ``config/robots/IPAnema.wcrfx``), ``110e9 * pi * 0.003^2``.
    damping : float
        c, N s (``c / L0`` in N s/m), 0 to 1e9. Default 300 N s: no measured value was found
        (cable-models reference); 300 N s is ~2 % of critical damping of a 10 kg
        platform on one 2 m cable of the default EA. Elastic cables only.
    mass_per_length : float or None
        Linear mass of the unstrained cable, kg/m, 0 to 1e3; required with ``catenary``
        cables, refused with the others. For 6 mm Dyneema (the cable of the default EA)
        0.0276 kg/m is DSM's fibre density 975 kg/m^3 times the solid 6 mm section, an
        upper bound of a braid.
    """

    type: Literal["ideal", "elastic", "catenary"] = "ideal"
    EA: EAFloat = 3.11e6
    damping: DampingFloat = 300.0
    mass_per_length: Annotated[Float, Field(ge=0.0, le=1e3)] | None = None


DEFAULT_LOOP_DAMPING = 0.7071067811865476
"""1/sqrt(2): the cascaded tension loop's default damping ratio."""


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
        r, m, 1e-3 to 10.
    inertia : float
        J, kg m^2, 1e-9 to 1e6.
    viscous_friction : float
        N m s/rad, 0 to 1e6.
    coulomb_friction : float
        N m, 0 to 1e6, smoothed as ``tanh(theta_dot / coulomb_smoothing)``.
    coulomb_smoothing : float
        rad/s, 1e-9 to 1e3 (default 0.01: 1 mm/s of cable at r = 0.1 m).
    torque_max : float
        N m, > 0 and <= 1e9.
    speed_max : float
        Cable speed limit, m/s, > 0 and <= 1e3 (the drum's is ``speed_max / r``). Enforced
        at every RK4 stage: the drum speed can pass it by less than one substep's speed
        change (measured 4e-4 of the limit; docs/plant-models.md).
    tension_kp : float
        Proportional gain of the tension loop, 1, 0 to 1e6.
    tension_kd : float or None
        Tension-rate gain, s, 0 to 1e3; ``None``: damping ratio 0.7 at the initial rest
        lengths.
    locked : bool
        Brakes on: the drums do not turn (L0 constant).
    tension_loop : {"pd", "cascaded"}
        The drive's tension law. ``pd``: ``T = r (tau_d + k_p (tau_d - tau) - k_d
        tau_dot)`` with the gains above. ``cascaded``: an outer tension loop commanding the
        drum speed and an inner speed loop with the measured cable torque compensated
        (:func:`cdpr_cli.plant.elastic.cascaded_torque`), its gains derived from EA, the
        drum's inertia and radius and the current rest length so that every cable's
        tension error has the poles of ``s^2 + 2 zeta w_c s + w_c^2``.
    bandwidth : float or None
        ``cascaded`` only: w_c, rad/s, > 0; ``None``: 4 times the platform's fastest mode
        on its cables at the initial pose (the loop then adds at most 1/16 of the
        platform's mass or inertia in any direction; see docs/plant-models.md).
    damping_ratio : float
        ``cascaded`` only: zeta, > 0; default 1/sqrt(2) (the fastest second-order response
        without resonance peak, 4 % overshoot).
    """

    drum_radius: Annotated[Float, Field(ge=1e-3, le=10.0)] = 0.1
    inertia: Annotated[Float, Field(ge=1e-9, le=1e6)] = 0.01374
    viscous_friction: Annotated[Float, Field(ge=0.0, le=1e6)] = 0.05
    coulomb_friction: Annotated[Float, Field(ge=0.0, le=1e6)] = 0.1
    coulomb_smoothing: Annotated[Float, Field(ge=1e-9, le=1e3)] = 0.01
    torque_max: Annotated[Float, Field(gt=0.0, le=1e9)] = 72.0
    speed_max: Annotated[Float, Field(gt=0.0, le=1e3)] = 2.0
    tension_kp: Annotated[Float, Field(ge=0.0, le=1e6)] = 1.0
    tension_kd: Annotated[Float, Field(ge=0.0, le=1e3)] | None = None
    locked: bool = False
    tension_loop: Literal["pd", "cascaded"] = "pd"
    bandwidth: Annotated[Float, Field(gt=0.0, le=1e7)] | None = None
    damping_ratio: Annotated[Float, Field(gt=0.0, le=100.0)] = DEFAULT_LOOP_DAMPING

    @model_validator(mode="after")
    def _loop_gains(self) -> Winches:
        if self.tension_loop == "cascaded" and (self.tension_kp != 1.0
                                                or self.tension_kd is not None):
            raise PydanticCustomError(
                "winch_loop", "tension_kp and tension_kd set the `pd` loop; the `cascaded` "
                "loop derives its gains (set bandwidth and damping_ratio instead)", {})
        if self.tension_loop == "pd" and (self.bandwidth is not None
                                          or self.damping_ratio != DEFAULT_LOOP_DAMPING):
            raise PydanticCustomError(
                "winch_loop", "bandwidth and damping_ratio apply to `tension_loop: cascaded`",
                {})
        return self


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
        At least as many as the motion pattern's degrees of freedom (6 by default).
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
    motion : Motion
        The motion pattern (default ``3R3T``, the 6-DOF pose); with another pattern the
        pose, velocity, line targets, controller gains, noise and workspace boxes of the
        scenario have one entry per free coordinate (``docs/motion.md``).
    """

    frame: Annotated[Box | None, BeforeValidator(_frame_box)] = None
    platform: Platform
    cables: list[Cable]
    tension: Tension
    cable_model: CableModel = CableModel()
    winches: Winches | None = None
    cable_diameter: NonNegFloat = 0.0
    motion: Annotated[Motion, BeforeValidator(_motion_shorthand)] = Motion()

    @field_validator("cables")
    @classmethod
    def _enough(cls, cables: list[Cable]) -> list[Cable]:
        if not cables:
            raise PydanticCustomError("too_few_cables", "a robot needs at least one cable")
        return cables

    @model_validator(mode="before")
    @classmethod
    def _enough_for_motion(cls, data: Any) -> Any:
        # before the fields: with too few cables the other checks would only add noise
        if not isinstance(data, dict) or not isinstance(data.get("cables"), list):
            return data
        try:
            motion = Motion.model_validate(_motion_shorthand(data.get("motion", {})))
        except ValueError:
            return data
        p, m = motion.pattern(), len(data["cables"])
        if 0 < m < p.n:
            what = ("a 6-DOF platform" if p.is_spatial
                    else f"motion {p.label} ({p.n} DOF: {', '.join(p.names)})")
            _raise_problems([(("cables",),
                              f"{what} needs at least {p.n} cables, got {m}: with fewer cables "
                              "than degrees of freedom the robot is under-constrained (the "
                              "cables cannot hold it in every direction, gravity must do part "
                              "of the work), and controlling such a robot is not what cdpr "
                              "simulates")])
        return data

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
        from cdpr_cli.plant.registry import get_cable_model

        elastic = get_cable_model(self.cable_model.type).has_winches
        if elastic and self.winches is None:
            problems.append((("winches",), "elastic cables need `winches` (drum_radius, "
                             "inertia, ...; `{}` takes the documented defaults)"))
        if not elastic and self.winches is not None:
            problems.append((("winches",), "winches are only used with elastic cables "
                             "(cable_model: {type: elastic})"))
        catenary = get_cable_model(self.cable_model.type).sags
        if catenary and self.cable_model.mass_per_length is None:
            problems.append((("cable_model", "mass_per_length"),
                             "catenary cables need their linear mass `mass_per_length` "
                             "(kg/m)"))
        if not catenary and self.cable_model.mass_per_length is not None:
            problems.append((("cable_model", "mass_per_length"),
                             "mass_per_length is only used with catenary cables "
                             "(cable_model: {type: catenary})"))
        if not elastic:
            for i, cable in enumerate(self.cables):
                for key in ("damping",) if catenary else ("EA", "damping"):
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




def _negative_tension(tension: Tension) -> list[Problem]:
    """Negative lower bounds: a cable can pull but not push, so ``min`` must be >= 0 N."""
    value = tension.min
    why = "must be >= 0 N: a cable can pull but not push"
    if isinstance(value, list):
        return [(("tension", "min", i), f"{why}, got {v:g} N") for i, v in enumerate(value)
                if v < 0]
    return [(("tension", "min"), f"{why}, got {value:g} N")] if value < 0 else []
