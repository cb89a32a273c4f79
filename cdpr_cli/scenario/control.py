"""The controller (built-in or plugin) and the tension allocator of a scenario.

Part of the scenario schema (:mod:`cdpr_cli.scenario.models`); only ``math`` is used,
never numpy: ``cdpr validate`` must stay fast.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    Discriminator,
    Field,
    FiniteFloat,
    Tag,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from cdpr_cli.allocation.options import _Options
from cdpr_cli.allocation.registry import allocator_names, get_allocator
from cdpr_cli.errors import UnknownNameError
from cdpr_cli.scenario.fields import (
    NonNegFloat,
    PosFloat,
    PosVec6,
    Vec3,
    _describe,
    _Model,
    _raise_problems,
)

# --- controller, allocator, simulation ---------------------------------------------------------


def _registered(get: Any, code: str, name: str) -> str:
    """``name`` if the registry getter ``get`` knows it, else a located validation error."""
    try:
        get(name)
    except UnknownNameError as exc:
        raise PydanticCustomError(code, "{msg}", {"msg": str(exc)}) from None
    return name


def _plant_model(name: str) -> str:
    from cdpr_cli.plant.registry import get_plant

    return _registered(get_plant, "unknown_model", name)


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


def _qp_solver(name: str) -> str:
    if name not in ("daqp", "osqp"):
        raise PydanticCustomError("unknown_solver", "unknown QP solver {name!r}; one of daqp, "
                                  "osqp", {"name": name})
    return name


class MpcController(_Model):
    """Linear time-varying MPC over the platform dynamics (:mod:`cdpr_cli.controllers.mpc`):
    the tensions are the decision variables, their bounds (and the allocator's
    ``max_rate``) hard constraints; the allocator is not used.

    Attributes
    ----------
    horizon : int
        N, control periods predicted, 1 to 100.
    position_weight : float or Vec6
        Qp, weight of the squared pose error at each predicted period (1/m^2, 1/rad^2), > 0.
    velocity_weight : float or Vec6
        Qv, weight of the squared rate error (s^2/m^2, s^2/rad^2), >= 0.
    acceleration_weight : float or Vec6
        Ra, weight of the squared predicted error acceleration at each period (s^4/m^2,
        s^4/rad^2), >= 0. When > 0 the last period is weighted by the LQR cost-to-go of
        (Qp, Qv, Ra), so the unconstrained MPC is that LQR: per axis, roughly
        ``e_dd = -sqrt(Qp/Ra) e - sqrt(Qv/Ra + 2 sqrt(Qp/Ra)) e_dot``. 0: no acceleration
        or terminal weight, the cost is the tracking error over the horizon alone (a
        high-gain loop, not robust to rate limits or delay).
    tension_weight : float
        lam, weight of ``|tau - tau_ref|^2`` (1/N^2), >= 0; ``tau_ref`` is the allocator's
        reference tension.
    solver : {"daqp", "osqp"}
        qpsolvers backend.
    model, model_error
        As for :class:`SmcController`: the mass and inertia the prediction uses (the paper's
        model form).
    """

    type: Literal["mpc"]
    horizon: Annotated[int, Field(ge=1, le=100)] = 10
    # an LQR with Ra = 1: Qp = w^4, Qv = 2 w^2 place each axis's closed-loop poles at
    # critical damping, w = 50 rad/s (docs/sensing-control.md: twice the CTC baseline's
    # 24.5 rad/s, and 1/20 of the 1 kHz control rate, so that a 1 ms sensor delay costs
    # 0.05 rad of phase)
    position_weight: PosScalarOr6 = 6.25e6
    velocity_weight: NonNegFloat | PosVec6 = 5.0e3
    acceleration_weight: NonNegFloat | PosVec6 = 1.0
    tension_weight: NonNegFloat = 0.0
    solver: Annotated[str, AfterValidator(_qp_solver)] = "daqp"
    model: Annotated[str, AfterValidator(_plant_model)] | None = None
    model_error: ModelError | None = None


def _plugin_controller(name: str) -> str:
    from cdpr_cli.controllers.registry import get_controller

    return _registered(get_controller, "unknown_controller", name)


class PluginController(_Model):
    """A controller installed by a plugin (entry-point group ``cdpr.controllers``,
    :mod:`cdpr_cli.plugins`).

    Attributes
    ----------
    type : str
        The plugin's entry-point name.
    params : list of float
        Handed to the plugin's function as ``params`` (its units are the plugin's).
    model, model_error
        As for :class:`SmcController`: the model and parameters U is computed with.
    """

    type: Annotated[str, AfterValidator(_plugin_controller)]
    params: list[FiniteFloat] = Field(default_factory=list, max_length=1000)
    model: Annotated[str, AfterValidator(_plant_model)] | None = None
    model_error: ModelError | None = None


def _controller_tag(value: Any) -> str:
    from cdpr_cli.controllers.registry import CONTROLLERS

    kind = value.get("type") if isinstance(value, dict) else getattr(value, "type", None)
    return kind if kind in CONTROLLERS.builtins() else "plugin"


Controller = Annotated[
    Annotated[SmcController, Tag("smc")] | Annotated[CtcController, Tag("ctc")]
    | Annotated[NoController, Tag("none")] | Annotated[MpcController, Tag("mpc")]
    | Annotated[PluginController, Tag("plugin")],
    Discriminator(_controller_tag),
]
"""The controller, chosen by its ``type`` (:mod:`cdpr_cli.controllers.registry`); a type
that is not built in must name an installed plugin."""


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
