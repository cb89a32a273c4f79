"""The controller's belief about the robot: the model and parameters SMC computes with.

The plant (the truth) is built from the scenario as given; the controller's copy uses
``controller.model`` (default: the plant's ``simulation.model``) and, with
``controller.model_error``, scaled mass and inertia, a believed centre-of-mass offset
and base points perturbed by a seeded Gaussian.

The anchor errors come from ``numpy.random.SeedSequence(seed, spawn_key=(ANCHOR_STREAM,))``:
a stream of its own, so they do not change the disturbance and noise streams of the
run (children 0-2 of ``SeedSequence(seed)``) and are the same for every allocator.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from cdpr_cli.plant.base import Plant
    from cdpr_cli.scenario.models import Scenario

ANCHOR_STREAM = 9001  # spawn key of the anchor-error stream (far from the loop's 0, 1, 2)


def anchor_errors(seed: int, m: int, std: float) -> NDArray[np.float64]:
    """Believed minus true base points (m, 3), m, world frame: ``std * N(0, 1)``."""
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(ANCHOR_STREAM,)))
    return std * rng.standard_normal((m, 3))


def controller_plant(scenario: Scenario, plant: Plant,
                     model: int) -> tuple[Plant, NDArray[np.float64]]:
    """The controller's :class:`~cdpr_cli.plant.base.Plant` and believed centre of
    mass (3,) (platform frame, m) for ``scenario``: the true one (``robot.platform.com``)
    plus ``controller.model_error.com_offset``.

    Parameters
    ----------
    scenario : Scenario
    plant : Plant
        The simulated (true) robot.
    model : int
        The code of the controller's dynamics model (:mod:`cdpr_cli.plant.registry`).
    """
    belief = plant._replace(model=model)
    err = scenario.controller.model_error
    if err is None:
        return belief, plant.com.copy()
    inertia = plant.inertia * err.inertia_scale
    base = plant.base + anchor_errors(scenario.seed, plant.base.shape[0], err.anchor_std)
    belief = belief._replace(mass=plant.mass * err.mass_scale, inertia=inertia,
                             inertia_inv=np.linalg.inv(inertia).astype(np.float64), base=base)
    return belief, plant.com + np.array(err.com_offset, dtype=float)
