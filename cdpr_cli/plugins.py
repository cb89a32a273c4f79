"""Users' own methods in the compiled loop: plugins found through entry points.

An installed package declares, in its ``pyproject.toml``::

    [project.entry-points."cdpr.allocators"]
    my_method = "my_package.module:function"

    [project.entry-points."cdpr.controllers"]
    my_controller = "my_package.module:function"

and a scenario names the method (``allocator: {method: my_method}``,
``controller: {type: my_controller, params: [...]}``). Scenario files never name an import
path: installed code is trusted, scenario files are not.

Signatures (every argument a float64 NumPy array, C-contiguous; the function must be
``numba.njit``-compiled, ``cache=True`` recommended):

- allocator ``f(W, U, lo, hi, ref, out) -> int``: ``W`` (n, m) the wrench matrix (one row
  per DOF, one column per cable; N and N m per N of tension), ``U`` (n,) the wanted wrench
  (N, N m), ``lo``/``hi``/``ref`` (m,) the tension bounds and the reference tension (N);
  write the tensions (N) into ``out`` (m,) and return status bits of
  :mod:`cdpr_cli.allocation.status`: 0 when the wrench is met within the bounds,
  ``STATUS_RESIDUAL`` (1) when it is missed, ``STATUS_OUT_OF_BOUNDS`` (4) when a tension
  leaves ``[lo, hi]`` (the loop clips it), ``STATUS_SINGULAR`` (16) for a rank-deficient W.
- controller ``f(pose, vel, ref_pose, ref_vel, ref_acc, params, a_out) -> None``: the
  measured pose (m, rad) and its rate, the reference and its first two derivatives, the
  scenario's ``controller.params`` (k,); write the commanded pose acceleration
  (m/s^2, rad/s^2) into ``a_out`` (n,). The wrench ``U = A a + Q(Xd) Xd - P`` is then
  computed with the controller's model, as for the built-in controllers.

A plugin that fails to load, is not compiled, has the wrong signature or raises is a
:class:`~cdpr_cli.errors.PluginError` naming the plugin and its package.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from cdpr_cli.errors import PluginError

GROUPS = ("cdpr.allocators", "cdpr.controllers")


@dataclass(frozen=True)
class Plugin:
    """One loaded entry point.

    Attributes
    ----------
    name : str
        Its entry-point name (what scenarios write).
    package : str
        The distribution that installed it.
    obj : object
        The loaded (compiled) function.
    ref : str
        Its ``"module:attribute"``.
    summary : str
        The first line of its docstring.
    """

    name: str
    package: str
    obj: Any
    ref: str
    summary: str


def _package(ep: Any) -> str:
    dist = getattr(ep, "dist", None)
    return f"{dist.name} {dist.version}" if dist is not None else "unknown package"


def discover(group: str) -> list[Plugin]:
    """Every plugin of entry-point ``group``, loaded; PluginError for one that cannot be."""
    from importlib.metadata import entry_points

    found = []
    for ep in sorted(entry_points(group=group), key=lambda e: e.name):
        package = _package(ep)
        try:
            obj = ep.load()
        except Exception as exc:
            raise PluginError(ep.name, package,
                              f"failed to load {ep.value}: {type(exc).__name__}: {exc}") from None
        if not (hasattr(obj, "py_func") and hasattr(obj, "signatures")):
            raise PluginError(ep.name, package, f"{ep.value} is not a numba.njit-compiled "
                              "function (decorate it with @numba.njit)")
        doc = (obj.py_func.__doc__ or "").strip().splitlines()
        found.append(Plugin(ep.name, package, obj, ep.value,
                            doc[0] if doc else f"plugin from {package}"))
    return found


def check_allocator(spec: Any, m: int, n: int = 6) -> None:
    """Call an allocator plugin once on a small problem; PluginError when it cannot run."""
    import numpy as np

    W = np.zeros((n, m))
    W[:, :n] = np.eye(n)
    _call(spec, lambda: spec.user(W, np.zeros(n), np.zeros(m), np.ones(m), np.zeros(m),
                                  np.zeros(m)), int)


def check_controller(spec: Any, params: Any, n: int = 6) -> None:
    """Call a controller plugin once; PluginError when it cannot run."""
    import numpy as np

    z = np.zeros(n)
    _call(spec, lambda: spec.user(z, z, z, z, z, np.asarray(params, dtype=np.float64),
                                  np.zeros(n)), type(None))


def _call(spec: Any, call: Any, returns: type) -> None:
    try:
        out = call()
    except Exception as exc:
        first = str(exc).strip().splitlines()
        raise PluginError(spec.name, spec.plugin or "?", "wrong signature or failed on a test "
                          f"problem: {type(exc).__name__}: {first[0] if first else ''}"
                          " (see cdpr_cli.plugins for the signature)") from None
    if returns is int and not isinstance(out, (int,)) and not hasattr(out, "__index__"):
        raise PluginError(spec.name, spec.plugin or "?",
                          f"must return int status bits, returned {type(out).__name__}")
