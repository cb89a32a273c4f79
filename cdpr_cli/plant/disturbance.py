"""External disturbance wrenches ``H = [F; M]`` (N, N m, world frame).

Terms are summed; each is active for ``start <= t < stop``:

- ``sine``: ``amplitude * sin(2 pi frequency t + phase)``
- ``step``: ``value`` for ``t >= at``
- ``constant``: ``value``
- ``random``: ``std * n_k`` with ``n_k`` standard normal, drawn once per control
  period from a seeded generator (the caller passes the draws in).

The controller sees none of it; the plant holds ``H(t_k)`` over ``[t_k, t_k+1)``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdpr_cli.jit import NO_REFCOUNTS

if TYPE_CHECKING:
    from cdpr_cli.scenario.models import Scenario

FloatArray = NDArray[np.float64]

SINE, STEP, CONSTANT, RANDOM = 0, 1, 2, 3
_KINDS = {"sine": SINE, "step": STEP, "constant": CONSTANT, "random": RANDOM}
# columns: kind, start, stop, vector (6), frequency (Hz), phase (rad), at (s), random index
N_COLUMNS = 13


def disturbance_table(disturbances: list[dict[str, object]]) -> FloatArray:
    """Table (D, 13) of the compiled kernel from disturbance dicts as in a scenario."""
    rows = np.zeros((len(disturbances), N_COLUMNS))
    n_random = 0
    for row, term in zip(rows, disturbances, strict=True):
        kind = _KINDS[str(term["type"])]
        row[0] = kind
        row[1] = float(term.get("start", 0.0) or 0.0)  # type: ignore[arg-type]
        stop = term.get("stop")
        row[2] = np.inf if stop is None else float(stop)  # type: ignore[arg-type]
        vec = {SINE: "amplitude", STEP: "value", CONSTANT: "value", RANDOM: "std"}[kind]
        row[3:9] = np.asarray(term[vec], dtype=np.float64)
        if kind == SINE:
            row[9] = float(term["frequency"])  # type: ignore[arg-type]
            row[10] = float(term.get("phase", 0.0))  # type: ignore[arg-type]
        elif kind == STEP:
            row[11] = float(term["at"])  # type: ignore[arg-type]
        elif kind == RANDOM:
            row[12] = n_random
            n_random += 1
    return rows


def n_random_terms(table: FloatArray) -> int:
    """Number of ``random`` terms (each needs 6 standard normals per control period)."""
    return int(np.sum(table[:, 0] == RANDOM))


@numba.njit(cache=True, **NO_REFCOUNTS)
def disturbance_into(table: FloatArray, t: float, normals: FloatArray, out: FloatArray) -> None:
    """Sum of the terms at ``t`` (s) into ``out`` (6,); ``normals`` (R, 6): this period's draws."""
    for i in range(6):
        out[i] = 0.0
    for d in range(table.shape[0]):
        row = table[d]
        if t < row[1] or t >= row[2]:
            continue
        kind = int(row[0])
        if kind == SINE:
            f = np.sin(2.0 * np.pi * row[9] * t + row[10])
            for i in range(6):
                out[i] += row[3 + i] * f
        elif kind == STEP:
            if t >= row[11]:
                for i in range(6):
                    out[i] += row[3 + i]
        elif kind == CONSTANT:
            for i in range(6):
                out[i] += row[3 + i]
        else:
            r = int(row[12])
            for i in range(6):
                out[i] += row[3 + i] * normals[r, i]


@numba.njit(cache=True)
def _many(table: FloatArray, times: FloatArray) -> FloatArray:
    out = np.zeros((times.shape[0], 6))
    zeros = np.zeros((max(1, table.shape[0]), 6))
    for k in range(times.shape[0]):
        disturbance_into(table, times[k], zeros, out[k])
    return out


def deterministic_wrench(scenario: Scenario, times: ArrayLike) -> FloatArray:
    """The scenario's disturbance wrench (N, 6) at ``times`` (s) without the random terms."""
    table = disturbance_table([d.model_dump() for d in scenario.disturbances])
    t = np.ascontiguousarray(np.atleast_1d(np.asarray(times, dtype=np.float64)))
    return _many(table, t)
