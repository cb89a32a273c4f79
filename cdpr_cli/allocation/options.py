"""Options of each allocator, as pydantic models (no numeric imports: validation stays fast).

A scenario's ``allocator:`` section is ``{method: NAME, **options}``; the options
are validated against the model registered for ``NAME`` in
:mod:`cdpr_cli.allocation.registry`.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, FiniteFloat

TensionSpec = FiniteFloat | list[FiniteFloat]
"""A tension in N: one value for every cable, or one per cable."""


class _Options(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class BvlsOptions(_Options):
    """Options of ``bvls``.

    Attributes
    ----------
    reference : float or list of float
        Tension (N) the returned minimiser is nearest to, among all minimisers of
        ``||W tau - U||``; 0 gives the minimum-norm minimiser.
    max_iter : int
        Cap on active-set iterations of each phase; a problem that hits it is flagged.
    """

    reference: TensionSpec = 0.0
    max_iter: int = Field(default=100, ge=1)


class NullspaceOptions(_Options):
    """Options of ``nullspace`` (the paper's SMC-NSM baseline).

    Attributes
    ----------
    reference : float, list of float or None
        ``tau_ref`` of ``tau = tau_ref + W+ (U - W tau_ref)`` in N; ``None`` is the
        mid-range ``(min + max) / 2`` of the bounds.
    """

    reference: TensionSpec | None = None


class PinvOptions(_Options):
    """``pinv`` has no options: ``tau = W+ U``."""


class QpOptions(_Options):
    """Options of ``qp``: ``min ||tau - reference||^2`` s.t. ``W tau = U``, bounds.

    Attributes
    ----------
    reference : float or list of float
        Tension (N) the solution is nearest to; 0 gives the minimum-norm tension.
    solver : str
        A qpsolvers backend name (``daqp`` default, ``osqp``, ...).
    """

    reference: TensionSpec = 0.0
    solver: str = "daqp"
