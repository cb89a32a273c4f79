"""Options of each allocator, as pydantic models (no numeric imports: validation stays fast).

A scenario's ``allocator:`` section is ``{method: NAME, **options}``; the options
are validated against the model registered for ``NAME`` in
:mod:`cdpr_cli.allocation.registry`.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Field, FiniteFloat, PositiveFloat

TensionSpec = FiniteFloat | list[FiniteFloat]
"""A tension in N: one value for every cable, or one per cable."""


class _Options(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    mid_range_reference: ClassVar[bool] = False
    """Whether ``reference: None`` means the mid-range ``(min + max) / 2`` (else 0)."""


RateLimit = PositiveFloat | None
"""``max_rate`` (N/s): each step's bounds become ``[max(min, tau_prev - rate dt),
min(max, tau_prev + rate dt)]`` around the previous step's tension; ``None``: no limit."""


class BvlsOptions(_Options):
    """Options of ``bvls``.

    Attributes
    ----------
    reference : float or list of float
        Tension (N) the returned minimiser is nearest to, among all minimisers of
        ``||W tau - U||``; 0 gives the minimum-norm minimiser.
    max_iter : int
        Cap on active-set iterations of each phase; a problem that hits it is flagged.
    max_rate : float or None
        Tension-rate limit, N/s: each step's bounds narrow to ``tau_prev -+ max_rate dt``
        (real winches cannot jump); None is no limit.
    """

    reference: TensionSpec = 0.0
    max_iter: int = Field(default=100, ge=1)
    max_rate: RateLimit = None


class NullspaceOptions(_Options):
    """Options of ``nullspace`` (the paper's SMC-NSM baseline).

    Attributes
    ----------
    reference : float, list of float or None
        ``tau_ref`` of ``tau = tau_ref + W+ (U - W tau_ref)`` in N; ``None`` is the
        mid-range ``(min + max) / 2`` of the bounds.
    """

    reference: TensionSpec | None = None
    mid_range_reference: ClassVar[bool] = True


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
    max_rate : float or None
        Tension-rate limit, N/s: each step's bounds narrow to ``tau_prev -+ max_rate dt``
        (real winches cannot jump); None is no limit.
    """

    reference: TensionSpec = 0.0
    solver: str = "daqp"
    max_rate: RateLimit = None


class ImprovedClosedFormOptions(_Options):
    """Options of ``improved_closed_form`` (Pott, Bruckmann & Mikelsons 2009).

    Attributes
    ----------
    reference : float, list of float or None
        ``tau_m`` of the closed form, N; ``None`` is the mid-range of the bounds.
    """

    reference: TensionSpec | None = None
    mid_range_reference: ClassVar[bool] = True


class PunctureOptions(_Options):
    """Options of ``puncture`` (Mueller, Reichert & Bruckmann 2015).

    Attributes
    ----------
    reference : float, list of float or None
        ``tau_m`` of the closed-form end point, N; ``None`` is the mid-range.
    """

    reference: TensionSpec | None = None
    mid_range_reference: ClassVar[bool] = True


class PolygonOptions(_Options):
    """Options of ``polygon`` (Gouttefarde et al. 2015; robots of 8 cables only).

    Attributes
    ----------
    objective : {"norm2", "norm1", "centroid"}
        ``norm2``: nearest ``reference``; ``norm1``: least sum of tensions;
        ``centroid``: the feasible polygon's area centroid.
    reference : float or list of float
        Tension (N) ``norm2`` is nearest to (and the fallback's reference); 0: minimum norm.
    max_iter : int
        Iteration cap of the bounded least-squares fallback (empty polygon).
    max_rate : float or None
        Tension-rate limit, N/s.
    """

    objective: Literal["norm2", "norm1", "centroid"] = "norm2"
    reference: TensionSpec = 0.0
    max_iter: int = Field(default=100, ge=1)
    max_rate: RateLimit = None


class OptimallySafeOptions(_Options):
    """Options of ``optimally_safe`` (the LP of Borgstrom et al. 2009, HiGHS).

    Attributes
    ----------
    max_iter : int
        Iteration cap of the bounded least-squares fallback (no feasible tension).
    """

    max_iter: int = Field(default=100, ge=1)


class MinMaxOptions(_Options):
    """Options of ``min_max`` (the LP of Gosselin & Grenier 2011, HiGHS).

    Attributes
    ----------
    max_iter : int
        Iteration cap of the bounded least-squares fallback (no feasible tension).
    """

    max_iter: int = Field(default=100, ge=1)


class PluginOptions(_Options):
    """Options of an allocator installed by a plugin (``cdpr.allocators`` entry point).

    Attributes
    ----------
    reference : float, list of float or None
        The reference tension ``ref`` handed to the plugin's function, N; ``None`` is the
        mid-range ``(min + max) / 2`` of the bounds.
    max_rate : float or None
        Tension-rate limit, N/s, applied around the plugin as around the built-ins.
    """

    reference: TensionSpec | None = None
    max_rate: RateLimit = None
    mid_range_reference: ClassVar[bool] = True
