"""What surrounds the robot: obstacles for the interference checks.

Part of the scenario schema (:mod:`cdpr_cli.scenario.models`); only ``math`` is used,
never numpy: ``cdpr validate`` must stay fast.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator
from pydantic_core import PydanticCustomError

from cdpr_cli.scenario.fields import PosFloat, Vec3, _fmt, _Model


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

    obstacles: list[Obstacle] = []  # noqa: RUF012
