"""Tension allocation: turn a wrench U (6,) into m bounded cable tensions.

``allocate(method, W, U, tension_min, tension_max, **options)`` solves one problem,
``allocate_batch`` many; allocators are looked up by name in
:mod:`cdpr_cli.allocation.registry`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from cdpr_cli.allocation.registry import ALLOCATORS, AllocatorSpec, allocator_names, get_allocator

if TYPE_CHECKING:
    from cdpr_cli.allocation.batch import BatchResult

__all__ = [
    "ALLOCATORS",
    "AllocatorSpec",
    "allocate",
    "allocate_batch",
    "allocator_names",
    "get_allocator",
]


def allocate_batch(method: str, W: Any, U: Any, tension_min: Any, tension_max: Any,
                   **options: Any) -> BatchResult:
    """Allocate K problems at once; see :func:`cdpr_cli.allocation.batch.allocate_batch`."""
    from cdpr_cli.allocation.batch import allocate_batch as _impl

    return _impl(method, W, U, tension_min, tension_max, **options)


def allocate(method: str, W: Any, U: Any, tension_min: Any, tension_max: Any,
             **options: Any) -> BatchResult:
    """Allocate one problem (W of shape (6, m), U of shape (6,)); a batch of one."""
    import numpy as np

    return allocate_batch(method, np.asarray(W)[None], np.asarray(U)[None], tension_min,
                          tension_max, **options)
