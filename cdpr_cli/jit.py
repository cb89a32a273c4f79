"""How the kernels are compiled.

Every kernel that allocates no array is decorated ``@numba.njit(cache=True,
**NO_REFCOUNTS)``: numba then counts no references to the arrays it holds. Its caller
holds every array it touches, so the counts are not needed, and they cost more than the
arithmetic in the closed loop (an atomic increment and decrement for each array read
from a tuple or bound to an inlined helper). numba refuses to compile such a function
when it allocates (``np.empty``, an array expression), so the rule cannot be broken
silently. ``_nrt`` is numba's own option for this, which it uses for its allocation-free
helpers; it is not in numba's typed signature, hence the mapping.
"""

from __future__ import annotations

from typing import Any, Final

NO_REFCOUNTS: Final[dict[str, Any]] = {"_nrt": False}
"""``numba.njit`` options of an allocation-free kernel: no reference counting."""
