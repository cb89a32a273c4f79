"""The initial state and the reference trajectory (lines, circles, holds).

Part of the scenario schema (:mod:`cdpr_cli.scenario.models`); only ``math`` is used,
never numpy: ``cdpr validate`` must stay fast.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BeforeValidator,
    Field,
    field_validator,
)
from pydantic_core import PydanticCustomError

from cdpr_cli.scenario.fields import (
    ZERO6,
    Float,
    PosFloat,
    Vec3,
    Vec6,
    _describe,
    _Model,
)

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
