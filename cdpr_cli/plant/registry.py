"""Name-keyed registries of the plant's two families: the platform dynamics
(``simulation.model``, ``controller.model``) and the cable models
(``robot.cable_model.type``).

A dynamics model's kernel advances the platform by one control period; a cable model may
replace that step (elastic cables integrate the platform and the winches together) and
records its own series. Kernels share one signature each (``paper:kernel``,
``elastic:step_kernel``, ``step:record_ideal``) and are passed to the closed loop as
arguments, so only the models a run uses are compiled. A bad name raises
:class:`~cdpr_cli.errors.UnknownNameError` listing the valid ones. Importing this module
imports no numeric code.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from cdpr_cli.registry import Entry, Registry

PAPER = 0
RIGID_BODY = 1
IDEAL, ELASTIC, CATENARY = 0, 1, 2


@dataclass(frozen=True)
class PlantSpec(Entry):
    """A dynamics model (fields of :class:`~cdpr_cli.registry.Entry`).

    Attributes
    ----------
    code : int
        The tag the :class:`~cdpr_cli.plant.base.Plant` tuple carries, read by the
        controller's model wrench and by the elastic step.
    models_offsets : bool
        Whether a centre of mass off the platform origin and swivel pulleys are modelled.
    work : str
        ``"module:function"`` making the step's scratch space for ``m`` cables.
    pattern_kernel : str
        ``"module:function"`` of the step on a motion pattern other than ``3R3T``
        (:mod:`cdpr_cli.plant.restricted`).
    spherical_kernel : str
        The step on a pattern with three free rotations (``3R``), when it differs from
        ``pattern_kernel``.
    pattern_com_kernel : str
        The step on a pattern with the centre of mass off the platform origin (empty:
        not modelled; only models with ``models_offsets`` need it).
    point_kernel, planar_kernel : str
        The step on a pattern that frees no rotation (``3T``, ``2T``) and on one that
        frees one rotation (``1R2T``), when they differ from ``pattern_kernel``: the
        platform translates, or turns about a fixed axis, and the model's restricted
        dynamics is computed on the free rows only (:mod:`cdpr_cli.plant.fixed_axis`).
    """

    code: int = PAPER
    models_offsets: bool = True
    work: str = "cdpr_cli.plant.base:make_rk4_work"
    pattern_kernel: str = "cdpr_cli.plant.restricted:kernel"
    spherical_kernel: str = ""
    pattern_com_kernel: str = ""
    point_kernel: str = "cdpr_cli.plant.fixed_axis:point_kernel"
    planar_kernel: str = "cdpr_cli.plant.fixed_axis:planar_kernel"


@dataclass(frozen=True)
class CableModelSpec(Entry):
    """A cable model (fields of :class:`~cdpr_cli.registry.Entry`).

    Attributes
    ----------
    code : int
        The tag of :class:`~cdpr_cli.plant.elastic.Cables`.
    step : str
        ``"module:function"`` of a plant step that replaces the dynamics model's
        (empty: the dynamics model's step, the cables only transmit the tensions).
    record : str
        ``"module:function"`` recording the cable series of a sample.
    needs_substeps : bool
        Whether ``simulation.substeps`` must resolve the cables' own modes.
    applied_is_request : bool
        Whether the applied tension is the (clipped) request; False when the cables make
        their own tension (elastic: from their stretch).
    has_winches : bool
        Whether the robot's ``winches`` are simulated (and their series recorded).
    models_offsets : bool
        Whether a centre of mass off the platform origin and swivel pulleys are modelled.
    sags : bool
        Whether the cables hang in catenaries (the encoders then count unstrained length
        and their forward kinematics is the catenary's).
    series : tuple of str
        The per-cable series it records beyond the ideal cables' (names of
        :data:`cdpr_cli.io.writer.SERIES`; elastic: rest lengths, drum angles, rates,
        torques; catenary: rest lengths): what the results file holds and the run-size
        estimate of :mod:`cdpr_cli.budget` counts.
    work : str
        ``"module:function"`` making the scratch space of its ``step`` (empty: the
        dynamics model's).
    pattern_step, pattern_record : str
        The ``step`` and ``record`` of a cable model that replaces the plant step, on a
        motion pattern other than ``3R3T`` (:mod:`cdpr_cli.plant.restricted`); empty
        ``pattern_step`` with a ``step``: not modelled on n DOF (refused by the scenario).
    """

    code: int = IDEAL
    step: str = ""
    record: str = ""
    needs_substeps: bool = False
    applied_is_request: bool = True
    has_winches: bool = False
    models_offsets: bool = True
    sags: bool = False
    series: tuple[str, ...] = ()
    work: str = ""
    pattern_step: str = ""
    pattern_record: str = ""

    @property
    def on_patterns(self) -> bool:
        """Whether the model runs on a motion pattern other than ``3R3T``."""
        return not self.step or bool(self.pattern_step)


_P = "cdpr_cli.plant."

PLANTS: Registry[PlantSpec] = Registry("model", [
    PlantSpec("paper", "the paper's eq. (2)/(7): Euler-angle rates taken as the angular "
              "velocity, constant body inertia", kernel=_P + "paper:kernel", code=PAPER,
              pattern_com_kernel=_P + "restricted:com_kernel"),
    PlantSpec("rigid_body", "exact Newton-Euler: omega = E(phi) phi_dot, world inertia "
              "R T R^T, gyroscopic term, unit quaternion inside the integrator",
              kernel=_P + "rigid_body:kernel", code=RIGID_BODY, models_offsets=False,
              work=_P + "rigid_body:make_work",
              spherical_kernel=_P + "restricted:rigid_kernel"),
])

CABLE_MODELS: Registry[CableModelSpec] = Registry("cable model", [
    CableModelSpec("ideal", "inextensible massless cables: the applied tension is the "
                   "request, clipped to [0, max]", setup=_P + "cables:build_cables",
                   record=_P + "step:record_ideal", code=IDEAL),
    CableModelSpec("elastic", "axially elastic cables on winches with a tension loop "
                   "(cable_model: elastic, winches: ...)", setup=_P + "cables:build_cables",
                   step=_P + "elastic:step_kernel", record=_P + "elastic:record_kernel",
                   code=ELASTIC, needs_substeps=True, applied_is_request=False,
                   has_winches=True, models_offsets=False,
                   series=("rest_length", "winch_angle", "winch_speed", "winch_torque"),
                   work=_P + "elastic:make_work",
                   pattern_step=_P + "restricted:elastic_kernel",
                   pattern_record=_P + "restricted:elastic_record"),
    CableModelSpec("catenary", "heavy elastic cables hanging in their vertical planes "
                   "(Irvine's elastic catenary), quasi-static, unstrained lengths set by ideal "
                   "winches every control period (cable_model: {type: catenary, "
                   "mass_per_length: ...})", setup=_P + "cables:build_cables",
                   step=_P + "catenary:step_kernel", record=_P + "catenary:record_kernel",
                   code=CATENARY, needs_substeps=True, applied_is_request=False,
                   models_offsets=False, sags=True, series=("rest_length",),
                   work=_P + "catenary:make_work"),
])


def get_plant(name: str) -> PlantSpec:
    """Return the registry entry of ``name`` or raise UnknownNameError listing the valid names."""
    return PLANTS.get(name)


def plant_names() -> list[str]:
    """Names of all registered models, in registry order."""
    return PLANTS.names()


def get_cable_model(name: str) -> CableModelSpec:
    """The cable model ``name``, or UnknownNameError listing the valid names."""
    return CABLE_MODELS.get(name)


def step_kernel(plant_code: int, cable_code: int) -> Any:
    """The plant-step kernel for a dynamics model and a cable model, by their codes."""
    from cdpr_cli.registry import resolve

    cable = next(c for c in CABLE_MODELS if c.code == cable_code)
    if cable.step:
        return resolve(cable.step)
    return next(p for p in PLANTS if p.code == plant_code).load_kernel()


def make_work(plant_code: int, cable_code: int, m: int) -> Any:
    """The scratch space of the plant step of a dynamics model and a cable model, by their
    codes, for ``m`` cables."""
    from cdpr_cli.registry import resolve

    cable = next(c for c in CABLE_MODELS if c.code == cable_code)
    work = cable.work or next(p for p in PLANTS if p.code == plant_code).work
    return resolve(work)(m)
