"""The scalar and vector field types of scenario files, their limits, and the base model
(frozen, unknown keys forbidden, every number finite).

Part of the scenario schema (:mod:`cdpr_cli.scenario.models`); only ``math`` is used,
never numpy: ``cdpr validate`` must stay fast.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated, Any, NoReturn

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    FiniteFloat,
    Strict,
)
from pydantic_core import PydanticCustomError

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

# Physical ranges of the elastic cable and winch parameters: generous (the largest
# steel wire ropes have EA ~ 1e9 N, the smallest drums r ~ 1 cm) but far from the
# float limits, so no product of them overflows (EA 1e308 or r 1e-300 did).
MAX_EA = 1e12
"""Largest axial stiffness, N (a 0.1 m steel rod: 2e11 Pa x 7.9e-3 m^2 = 1.6e9 N)."""
EAFloat = Annotated[Float, Field(ge=1.0, le=MAX_EA)]
DampingFloat = Annotated[Float, Field(ge=0.0, le=1e9)]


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
MAX_COM_OFFSET = 1e3
"""Largest coordinate of a centre of mass off the platform origin, m (1e200 overflowed
the gravity moment)."""
ComFloat = Annotated[Float, Field(ge=-MAX_COM_OFFSET, le=MAX_COM_OFFSET)]
ComVec3 = Annotated[tuple[ComFloat, ComFloat, ComFloat], _of_length(3)]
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
