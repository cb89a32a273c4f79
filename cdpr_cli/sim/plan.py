"""The run plan: a validated scenario resolved once into what a run needs.

Every family name of the scenario (allocator, controller, the plant's and the controller's
dynamics, cable model, sensing) is looked up in its registry here and nowhere else; the
setup of the kernels, the writer's attributes and the report read the plan, never the raw
names again.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from cdpr_cli.allocation.registry import AllocatorSpec, get_allocator
from cdpr_cli.controllers.registry import ControllerSpec, get_controller
from cdpr_cli.plant.registry import CableModelSpec, PlantSpec, get_cable_model, get_plant
from cdpr_cli.sensing.registry import SensingSpec, get_sensing

if TYPE_CHECKING:
    from types import ModuleType

    from cdpr_cli.compose import Binding
    from cdpr_cli.model.motion import MotionPattern
    from cdpr_cli.scenario.models import Scenario


@dataclass(frozen=True)
class RunPlan:
    """What one run of a scenario is, with every name resolved.

    Attributes
    ----------
    scenario : Scenario
        The validated scenario (immutable).
    allocator : AllocatorSpec
        The allocator used (the scenario's, or an override).
    allocator_options : dict
        Its validated options (an override keeps the scenario's options only when it names
        the same method: options are method-specific).
    controller : ControllerSpec
    dynamics : PlantSpec
        The plant's model (``simulation.model``).
    belief : PlantSpec
        The controller's model (``controller.model``, default the plant's).
    cable_model : CableModelSpec
    sensing : SensingSpec
    n_samples : int
        ``round(duration / dt) + 1``.
    """

    scenario: Scenario
    allocator: AllocatorSpec
    allocator_options: dict[str, Any] = field(hash=False)
    controller: ControllerSpec
    dynamics: PlantSpec
    belief: PlantSpec
    cable_model: CableModelSpec
    sensing: SensingSpec
    n_samples: int

    @property
    def motion(self) -> MotionPattern:
        """The robot's motion pattern (:mod:`cdpr_cli.model.motion`)."""
        return self.scenario.robot.motion.pattern()

    @property
    def method(self) -> str:
        """The allocator's name."""
        return self.allocator.name

    @property
    def configuration(self) -> str:
        """One line naming the compiled configuration (for the compile notice)."""
        motion = "" if self.motion.is_spatial else f"motion {self.motion.label}, "
        return (f"{motion}{self.dynamics.name} plant, {self.cable_model.name} cables, "
                f"{self.sensing.name} sensing, {self.controller.name}, {self.allocator.name}")

    def attrs(self) -> dict[str, Any]:
        """The results file's root attributes that say what was simulated."""
        sc = self.scenario
        return {"seed": sc.seed, "name": sc.name, "allocator": self.method,
                "dt": float(sc.simulation.dt), "model": self.dynamics.name,
                "cable_model": self.cable_model.name, "controller": self.controller.name,
                "sensing": self.sensing.name, **self.motion_attrs()}

    @property
    def com_offset(self) -> bool:
        """Whether the platform's centre of mass is off its origin."""
        com = self.scenario.robot.platform.com
        return com is not None and any(c != 0.0 for c in com)

    def motion_attrs(self) -> dict[str, Any]:
        """``motion`` and ``dof_names`` attributes, only for a pattern other than 3R3T (a
        6-DOF file keeps exactly its former attributes)."""
        p = self.motion
        if p.is_spatial:
            return {}
        return {"motion": p.label, "dof_names": ",".join(p.names)}

    def binding(self) -> Binding:
        """The kernels of this configuration (:mod:`cdpr_cli.compose`)."""
        from cdpr_cli.compose import Binding

        alloc = (self.allocator.kernel if self.allocator.compiled
                 else "cdpr_cli.allocation.compiled:python_level_kernel")
        if not self.motion.is_spatial:  # cdpr_cli.plant.restricted, plant.fixed_axis
            cable, dyn = self.cable_model, self.dynamics
            if cable.step:
                step, record = cable.pattern_step, cable.pattern_record or cable.record
            else:
                rotations = len(self.motion.free_rotations)
                step = (dyn.spherical_kernel if rotations == 3 and dyn.spherical_kernel
                        else dyn.point_kernel if rotations == 0 and dyn.point_kernel
                        else dyn.planar_kernel if rotations == 1 and dyn.planar_kernel
                        else dyn.pattern_kernel)
                if self.com_offset and dyn.pattern_com_kernel:
                    step = dyn.pattern_com_kernel
                record = cable.record
            return Binding(alloc, self.allocator.user_ref, self.controller.kernel,
                           self.controller.user_ref, self.sensing.kernel, step, record,
                           reduced=True)
        return Binding(alloc, self.allocator.user_ref, self.controller.kernel,
                       self.controller.user_ref, self.sensing.kernel,
                       self.cable_model.step or self.dynamics.kernel, self.cable_model.record)

    def compiled(self) -> ModuleType:
        """The configuration's compiled loop: ``run_chunk``, ``control``, ``apply``."""
        from cdpr_cli.compose import module_for
        from cdpr_cli.plugins import check_allocator, check_controller

        if self.allocator.plugin:
            check_allocator(self.allocator, len(self.scenario.robot.cables))
        if self.controller.plugin:
            check_controller(self.controller, getattr(self.scenario.controller, "params", ()))
        return module_for(self.binding())

    def blame(self, exc: Exception) -> Exception:
        """``exc`` as a PluginError when a plugin of this run may have raised it."""
        from cdpr_cli.errors import CdprError, PluginError

        for spec in (self.allocator, self.controller):
            if spec.plugin and not isinstance(exc, CdprError):
                return PluginError(spec.name, spec.plugin,
                                   f"raised during the run: {type(exc).__name__}: {exc}")
        return exc


def build_plan(scenario: Scenario, allocator: str | None = None) -> RunPlan:
    """Resolve ``scenario`` (validated) into its run plan; ``allocator`` overrides the
    scenario's method. Raises UnknownNameError for a name no registry holds."""
    method = allocator or scenario.allocator.method
    spec = get_allocator(method)
    if method == scenario.allocator.method:
        options = scenario.allocator.options_model().model_dump()
    else:
        assert spec.options is not None
        options = spec.options().model_dump()
    ctrl = scenario.controller
    return RunPlan(
        scenario=scenario, allocator=spec, allocator_options=options,
        controller=get_controller(ctrl.type),
        dynamics=get_plant(scenario.simulation.model),
        belief=get_plant(ctrl.model or scenario.simulation.model),
        cable_model=get_cable_model(scenario.robot.cable_model.type),
        sensing=get_sensing(scenario.sensing.type if scenario.sensing else "state"),
        n_samples=round(scenario.duration / scenario.simulation.dt) + 1,
    )
