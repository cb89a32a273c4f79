"""Expand a sweep into cases, give each its seed, and validate every one before any runs.

Order: grid point ``g`` (row-major over the grid keys), draw ``r``, repetition ``s``;
``index = (g * n_draws + r) * reps + s``. Draws and repetitions are the same for every
grid point (common random numbers: grid points are compared on the same samples and
seeds, which takes the sampling noise out of their differences).

Randomness: ``SeedSequence(seed).spawn(2)`` gives a draws stream (spawned again, one
child per random parameter) and a seeds stream whose child ``r * reps + s`` gives the
scenario seed of draw ``r``, repetition ``s`` (63 bits of its state). Nothing depends on
the engine, the number of workers or the order in which cases finish.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from cdpr_cli.errors import CdprError, Issue, ScenarioError
from cdpr_cli.study.spec import SweepSpec

MAX_CASES = 100_000
"""Cases a sweep may have unless raised explicitly (``--max-cases``): validating 100,000
cases takes minutes and their summary alone is ~50 MB."""

BYTES_PER_ROW = 600
"""Summary size per case, CSV plus HDF5 (measured: ~450-550 B for case 2)."""

FILE_OVERHEAD = 40_000
"""Bytes of a results file besides its series (scenario text, robot, metrics, HDF5 headers)."""


class SweepTooLargeError(CdprError):
    """A sweep would exceed a stated limit (cases, disk)."""


@dataclass(frozen=True)
class Case:
    """One run of a sweep.

    Attributes
    ----------
    index : int
        Position in the sweep (the summary's ``index``).
    group, draw, rep : int
        Grid point, random draw and repetition.
    seed : int or None
        Scenario seed set by ``seeds:``; ``None`` keeps the scenario's.
    values : tuple of (key, value)
        The swept values (grid then random), as given or drawn.
    overrides : tuple of str
        ``key=JSON`` overrides applied to the base scenario, in order: ``set``,
        ``--set``, grid, random, seed.
    """

    index: int
    group: int
    draw: int
    rep: int
    seed: int | None
    values: tuple[tuple[str, Any], ...]
    overrides: tuple[str, ...]


def parse_base(text: str, file: str) -> Any:
    """The base scenario's YAML as plain data (parsed once per sweep: parsing costs ~20 ms,
    applying overrides to a copy and validating ~1 ms)."""
    from cdpr_cli.scenario.loader import parse_yaml

    data, _, issues = parse_yaml(text, file)
    return None if issues else data


def build_scenario(text: str, file: str, data: Any, overrides: Sequence[str]) -> Any:
    """A case's validated ``LoadedScenario``: overrides applied to a copy of the parsed
    base; on any problem, the full loader gives the positioned issues.

    Raises
    ------
    ScenarioError
        From :func:`~cdpr_cli.scenario.loader.load_scenario_text`.
    """
    import copy

    from pydantic import ValidationError

    from cdpr_cli.scenario.loader import LoadedScenario, _apply_overrides, load_scenario_text
    from cdpr_cli.scenario.models import Scenario

    if data is not None:
        new, _, issues = _apply_overrides(copy.deepcopy(data), overrides)
        if not issues:
            try:
                model = Scenario.model_validate(new)
            except ValidationError:
                pass
            else:
                return LoadedScenario(path=file, text=text, model=model,
                                      overrides=tuple(overrides))
    return load_scenario_text(text, file, overrides)


def _yaml_value(value: Any) -> str:
    """A value as override text; JSON is YAML, and floats keep every digit (repr)."""
    return json.dumps(value)


def draws(spec: SweepSpec) -> tuple[list[list[Any]], list[int | None]]:
    """The random draws (one list per parameter, ``n_draws`` long) and the child seeds.

    Returns
    -------
    values : list of list
        ``values[p][r]``: draw ``r`` of random parameter ``p``.
    seeds : list of int or None
        ``seeds[r * reps + s]``; ``[None]`` when ``seeds:`` is not given.
    """
    import numpy as np

    draw_ss, seed_ss = np.random.SeedSequence(spec.seed).spawn(2)
    values = [r.distribution.sample(np.random.default_rng(ss), spec.n_draws)
              for r, ss in zip(spec.random, draw_ss.spawn(max(len(spec.random), 1)),
                               strict=False)]
    if spec.seeds is None:
        return values, [None]
    children = seed_ss.spawn(spec.n_draws * spec.seeds)
    return values, [int(c.generate_state(1, np.uint64)[0] >> np.uint64(1)) for c in children]


def expand(spec: SweepSpec) -> list[Case]:
    """Every case of the sweep, in index order (see the module docstring)."""
    values, seeds = draws(spec)
    reps = spec.seeds or 1
    fixed = [f"{f.key}={_yaml_value(f.values[0])}" for f in spec.fixed]
    fixed += list(spec.cli_set)
    cases = []
    grid_points = list(itertools.product(*(g.values for g in spec.grid)))
    for g, point in enumerate(grid_points):
        gv = [(s.key, v) for s, v in zip(spec.grid, point, strict=True)]
        for r in range(spec.n_draws):
            rv = [(s.key, values[p][r]) for p, s in enumerate(spec.random)]
            for s in range(reps):
                seed = seeds[r * reps + s] if spec.seeds is not None else None
                ov = [*fixed, *(f"{k}={_yaml_value(v)}" for k, v in (*gv, *rv))]
                if seed is not None:
                    ov.append(f"seed={seed}")
                cases.append(Case((g * spec.n_draws + r) * reps + s, g, r, s, seed,
                                  (*gv, *rv), tuple(ov)))
    return cases


PLAN_BYTES_PER_CASE = 32_000
"""Peak memory of planning one case (its overrides and validated scenario), B: measured
31 kB per case over 2,000 cases of case 2 (tracemalloc)."""


def check_size(spec: SweepSpec, max_cases: int = MAX_CASES) -> None:
    """Refuse a sweep with more than ``max_cases`` cases, or whose planning would need
    more memory than the machine has (whatever ``--max-cases`` says), before expanding
    it."""
    if spec.n_cases > max_cases:
        raise SweepTooLargeError(
            f"the sweep has {spec.n_cases:,} cases (grid {spec.n_grid} x draws {spec.n_draws}"
            f" x seeds {spec.seeds or 1}), more than the limit of {max_cases:,}; "
            "raise it with --max-cases N if that is what you want")
    from cdpr_cli.budget import BASE_MEMORY_BYTES, available_memory, human_bytes

    need = BASE_MEMORY_BYTES + spec.n_cases * PLAN_BYTES_PER_CASE
    avail = available_memory()
    if avail is not None and need > avail:
        raise SweepTooLargeError(
            f"the sweep has {spec.n_cases:,} cases: validating them needs about "
            f"{human_bytes(need)} of memory, more than the {human_bytes(avail)} available; "
            "split it into smaller sweeps")


def check_runnable(cases: Sequence[Case], models: Sequence[Any]) -> None:
    """Refuse the sweep when ``cdpr run`` would refuse one of its cases before its loop:
    the resource limits of :func:`cdpr_cli.budget.run_limits` and the kernel inputs
    (elastic substeps, allocator and cable count, ...), before any case starts.

    Raises
    ------
    SweepTooLargeError
        Naming the first cases refused (at most 3) and why.
    """
    from cdpr_cli.budget import estimate_run, run_limits
    from cdpr_cli.sim.runner import build_setup_of

    refused: list[str] = []
    count = 0
    for case, model in zip(cases, models, strict=True):
        reasons = run_limits(estimate_run(model))
        if not reasons:
            try:
                build_setup_of(model)
            except ScenarioError as exc:
                reasons = [f"{i.path}: {i.message}" for i in exc.issues]
        if reasons:
            count += 1
            if len(refused) < 3:
                what = ", ".join(case.overrides) or "the base scenario"
                refused.append(f"case {case.index} ({what}): {'; '.join(reasons)}")
    if refused:
        raise SweepTooLargeError(
            f"{count:,} of {len(cases):,} cases would be refused by cdpr run: "
            + " | ".join(refused) + ("" if count <= 3 else " | ..."))


def validate_cases(spec: SweepSpec, base_text: str, cases: Sequence[Case]) -> list[Any]:
    """Validate every case's scenario; return their models (``Scenario``), in order.

    Problems that come from a swept value are reported at that value in the sweep file
    (or at ``--param``), once, with the first case they occur in.

    Raises
    ------
    ScenarioError
        Every problem of every case.
    """
    from cdpr_cli.scenario.loader import SET_FILE

    origin: dict[str, tuple[str, int, int]] = {}
    for f in spec.fixed:
        origin[f"{f.key}={_yaml_value(f.values[0])}"] = f.origin[0]
    for g in spec.grid:
        for v, o in zip(g.values, g.origin, strict=True):
            origin[f"{g.key}={_yaml_value(v)}"] = o
    random_origin = {r.key: r.origin[0] for r in spec.random}
    base_file = str(spec.base)
    issues: dict[tuple[str, int, int, str, str], Issue] = {}
    models = []
    data = parse_base(base_text, base_file)
    for case in cases:
        try:
            models.append(build_scenario(base_text, base_file, data, case.overrides).model)
        except ScenarioError as exc:
            models.append(None)
            for issue in exc.issues:
                fixed = _relocate(issue, origin, random_origin, case, SET_FILE)
                issues.setdefault((fixed.file, fixed.line, fixed.col, fixed.path,
                                   fixed.message.split(" (case ")[0]), fixed)
    if issues:
        raise ScenarioError(issues.values())
    return models


def _relocate(issue: Issue, origin: dict[str, tuple[str, int, int]],
              random_origin: dict[str, tuple[str, int, int]], case: Case,
              set_file: str) -> Issue:
    """Point an issue raised by an override at the sweep-file value it came from."""
    if issue.file != set_file:
        return issue
    text = issue.message
    marker = " (from --set "
    if marker not in text:
        return issue
    message, _, rest = text.partition(marker)
    override = rest[:-1] if rest.endswith(")") else rest
    key = override.partition("=")[0]
    where = origin.get(override) or random_origin.get(key)
    values = dict(case.values)
    if where is None:
        if key == "seed":
            return Issue(issue.file, 0, 0, issue.path, f"{message} (the child seed of case "
                                                        f"{case.index})")
        return Issue(issue.file, 0, 0, issue.path, f"{message} (from --set {override})")
    shown = values.get(key, override.partition("=")[2])
    suffix = f" (case {case.index}: {key} = {shown!r})" if key in random_origin else ""
    return Issue(where[0], where[1], where[2], issue.path, message + suffix)


def cases_digest(base_text: str, cases: Sequence[Case]) -> str:
    """SHA-256 of the base text and every case's overrides: what makes a sweep the same."""
    h = hashlib.sha256(base_text.encode())
    for c in cases:
        h.update(b"\0" + "\n".join(c.overrides).encode())
    return h.hexdigest()


def bytes_per_sample(n_cables: int) -> int:
    """Bytes one sample takes in a results file (the ``SERIES`` datasets, uncompressed)."""
    from cdpr_cli.io.writer import SERIES

    widths = {"time": 1, "residual": 1, "status": 1, "solve_time": 1,
              "tension_requested": n_cables, "tension_applied": n_cables}
    return sum(8 * widths.get(name, 6) for name in SERIES) + 1  # + allocation/feasible


def disk_estimate(spec: SweepSpec, models: Sequence[Any]) -> int:
    """Bytes the sweep will write: the summary, plus each case's file unless ``metrics``."""
    from cdpr_cli.sim.runner import n_samples

    total = BYTES_PER_ROW * len(models)
    if spec.store == "metrics":
        return total
    for m in models:
        n = n_samples(m)
        if spec.store == "decimated":
            n = math.ceil(n / spec.stride)
        total += n * bytes_per_sample(len(m.robot.cables)) + FILE_OVERHEAD
    return total
