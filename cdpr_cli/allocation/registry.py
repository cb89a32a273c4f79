"""Name-keyed registry of tension allocators.

Each entry names the options model (cheap to import, used by scenario
validation) and the module implementing it (imported only when used). A bad name
raises :class:`~cdpr_cli.errors.UnknownNameError` listing the valid ones.
"""

from __future__ import annotations

from dataclasses import dataclass

from cdpr_cli.allocation.options import (
    BvlsOptions,
    NullspaceOptions,
    PinvOptions,
    QpOptions,
    _Options,
)
from cdpr_cli.errors import UnknownNameError


@dataclass(frozen=True)
class AllocatorSpec:
    """What the registry knows of one allocator.

    Attributes
    ----------
    name : str
        Key used in scenario files and on the command line.
    code : int
        Integer tag used by the compiled simulation kernels.
    options : type
        Pydantic model of its options.
    enforces_bounds : bool
        Whether its requested tensions always lie within ``[min, max]``.
    compiled : bool
        Whether it runs inside the compiled closed loop (else it is a Python-level call).
    summary : str
        One line for help texts.
    """

    name: str
    code: int
    options: type[_Options]
    enforces_bounds: bool
    compiled: bool
    summary: str


ALLOCATORS: dict[str, AllocatorSpec] = {
    spec.name: spec
    for spec in (
        AllocatorSpec(
            "bvls", 0, BvlsOptions, True, True,
            "bounded-variable least squares (Stark & Parker), minimiser nearest `reference`",
        ),
        AllocatorSpec(
            "nullspace", 1, NullspaceOptions, False, True,
            "tau_ref + W+ (U - W tau_ref), the paper's SMC-NSM baseline; bounds not enforced",
        ),
        AllocatorSpec("pinv", 2, PinvOptions, False, True, "W+ U; bounds not enforced"),
        AllocatorSpec(
            "qp", 3, QpOptions, True, False,
            "min ||tau - reference||^2 s.t. W tau = U and bounds, via qpsolvers (slow path)",
        ),
    )
}


def get_allocator(name: str) -> AllocatorSpec:
    """Return the registry entry of ``name`` or raise UnknownNameError listing the valid names."""
    try:
        return ALLOCATORS[name]
    except KeyError:
        raise UnknownNameError("allocator", name, list(ALLOCATORS)) from None


def allocator_names() -> list[str]:
    """Names of all registered allocators, in registry order."""
    return list(ALLOCATORS)
