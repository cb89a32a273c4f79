"""Name-keyed registry of sensing models (``sensing.type`` in a scenario; no ``sensing:``
block is ``state``).

Each kernel replaces the state measurement of a control period by what the sensors give
(:func:`cdpr_cli.sensing.kernels.state_kernel` has the family's signature). A bad name
raises :class:`~cdpr_cli.errors.UnknownNameError` listing the valid ones. Importing this
module imports no numeric code.
"""

from __future__ import annotations

from dataclasses import dataclass

from cdpr_cli.registry import Entry, Registry


@dataclass(frozen=True)
class SensingSpec(Entry):
    """A sensing model (fields of :class:`~cdpr_cli.registry.Entry`).

    Attributes
    ----------
    records_lengths : bool
        Whether it measures cable lengths (the results file then has ``sensing/*``).
    records_covariance : bool
        Whether it estimates a covariance (``sensing/covariance``).
    models_sag : bool
        Whether it works with catenary cables (``robot.cable_model: catenary``).
    """

    records_lengths: bool = False
    records_covariance: bool = False
    models_sag: bool = True


_S = "cdpr_cli.sensing.kernels:"

SENSING: Registry[SensingSpec] = Registry("sensing", [
    SensingSpec("state", "the true state plus the noise block's noise, optionally delayed",
                kernel=_S + "state_kernel", setup=_S + "sensing_setup"),
    SensingSpec("encoders", "cable-length encoders (resolution, noise, offsets, delay) "
                "through forward kinematics", kernel=_S + "encoders_kernel",
                setup=_S + "sensing_setup", records_lengths=True),
    SensingSpec("ekf", "cable-length encoders (as `encoders`) through an extended Kalman "
                "filter on the platform model: pose and velocity with covariance",
                kernel="cdpr_cli.sensing.ekf:kernel", setup=_S + "sensing_setup",
                records_lengths=True, records_covariance=True, models_sag=False),
])


def get_sensing(name: str) -> SensingSpec:
    """The sensing model ``name``, or UnknownNameError listing the valid names."""
    return SENSING.get(name)
