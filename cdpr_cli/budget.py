"""Resource estimates of a run or a workspace map, checked before anything starts.

A scenario that validates can still ask for more than a machine has: ``dt: 1e-9``
plans 2*10^10 samples (12.8 TB of results), 100,000 cables need ~800 GB of allocator
scratch, a workspace map of 30 cables evaluates C(30, 5) = 142,506 facets per pose.
These functions estimate samples, disk, memory and time from the scenario alone
(no numpy, nothing allocated) and :func:`check_budget` refuses what exceeds the stated
limits unless the caller passes ``allow_large`` (the ``--allow-large`` flag).

The byte counts follow the layouts of :mod:`cdpr_cli.io.writer` (per-sample series)
and :mod:`cdpr_cli.sim.loop` / :mod:`cdpr_cli.allocation.bvls` (chunk buffers and
scratch); the time model of the workspace kernel was measured on the development VM
(docs/hardening.md).
"""

from __future__ import annotations

import errno
import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from cdpr_cli.errors import CdprError

if TYPE_CHECKING:
    from cdpr_cli.scenario.models import Scenario

GiB = 1 << 30

MAX_RUN_FILE_BYTES = 10 * GiB
"""Largest results file a run may plan without ``--allow-large`` (case 1 writes 12.8 MB)."""

MAX_MEMORY_BYTES = 4 * GiB
"""Largest memory a run or map may plan without ``--allow-large`` (case 1 needs ~0.2 GB)."""

MAX_PLANT_STEPS = 1_000_000_000
"""Most RK4 steps (samples x substeps) without ``--allow-large``: 5x10^4 - 10^5 steps/s
for 8 cables on the development VM make 10^9 steps 3-6 hours."""

MAX_CABLES = 1_000
"""Most cables a run may have without ``--allow-large``: the allocators' scratch grows as
m^2 and their work per step as m^3 (1,000 cables: 88 MB of scratch, seconds per step)."""

MAX_RUN_SECONDS = 4 * 3600.0
"""Longest estimated run without ``--allow-large`` (see :func:`step_seconds`)."""

MAX_MAP_SECONDS = 600.0
"""Longest estimated workspace-map computation without ``--allow-large``."""

WARN_MAP_SECONDS = 30.0
"""A map estimated to take longer is announced on stderr before it starts."""

BASE_MEMORY_BYTES = 250 * (1 << 20)
"""Python with numpy, h5py and the compiled kernels loaded (~210 MB measured)."""

CHUNK_ROWS = 10_000
"""Samples per chunk of the run loop (``cdpr_cli.sim.runner.DEFAULT_CHUNK``)."""

SOLVE_TIME_BYTES = 8 * 2202
"""Bytes of the solve-time histogram (``cdpr_cli.sim.runner.SolveTimeQuantiles``): memory
independent of run length."""


class ResourceLimitError(CdprError):
    """A run or map would exceed a stated limit; ``--allow-large`` lifts it.

    Attributes
    ----------
    reasons : list of str
        One sentence per limit exceeded.
    """

    def __init__(self, what: str, reasons: list[str], flag: str = "--allow-large") -> None:
        self.reasons = reasons
        super().__init__(f"{what} refused: " + "; ".join(reasons)
                         + f" (pass {flag} to run it anyway)")


@dataclass(frozen=True)
class RunEstimate:
    """What a run will need.

    Attributes
    ----------
    samples : int
        ``round(duration / dt) + 1``.
    plant_steps : int
        RK4 steps, samples x substeps.
    cables : int
        m.
    file_bytes : int
        Size of the results file, B (series plus ~64 kB of metadata).
    seconds : float
        Estimated computing time, s (:func:`step_seconds`).
    memory_bytes : int
        Peak resident memory, B: interpreter and kernels, chunk buffers and noise
        draws, allocator scratch and the solve-time histogram.
    """

    samples: int
    plant_steps: int
    cables: int
    file_bytes: int
    memory_bytes: int
    seconds: float = 0.0


def step_seconds(m: int) -> tuple[float, float]:
    """Time of one control step (controller and allocator) and of one RK4 step, s.

    Measured on the development VM: ~10 us per control step with 8 cables and
    ~70 ms with 1,000 (the allocators' factorisations grow as m^3); an RK4 step
    ~1 us per 8 cables.
    """
    return 1e-5 + 7e-11 * m**3, 1e-6 * max(1.0, m / 8)


def sample_bytes(m: int, cable_series: int = 0, encoders: bool = False) -> int:
    """Bytes one sample takes in the results file (see ``cdpr_cli.io.writer.SERIES``):
    10 series of 6 float64, the angular velocity (3), 4 of m float64 (tensions requested
    and applied, cable lengths and rates), time, residual, solve time (float64), status
    (int64) and feasible (bool); the cable model adds ``cable_series`` of m (its
    registry entry's: elastic cables 4, rest lengths, drum angles, rates, torques;
    catenary cables 1, rest lengths), encoder sensing m lengths and an FK status."""
    floats = 10 * 6 + 3 + 4 * m + 3 + cable_series * m + (m + 1 if encoders else 0)
    return 8 * floats + 8 + 1


def estimate_run(scenario: Scenario) -> RunEstimate:
    """Samples, RK4 steps, file size and memory of running ``scenario``."""
    m = len(scenario.robot.cables)
    samples = round(scenario.duration / scenario.simulation.dt) + 1
    steps = samples * scenario.simulation.substeps
    n_random = sum(1 for d in scenario.disturbances if d.type == "random")
    rows = min(CHUNK_ROWS, samples)
    from cdpr_cli.plant.registry import get_cable_model
    from cdpr_cli.sensing.registry import get_sensing

    sensing = get_sensing(scenario.sensing.type) if scenario.sensing else None
    per_sample = sample_bytes(m, len(get_cable_model(scenario.robot.cable_model.type).series),
                              sensing is not None and sensing.records_lengths)
    chunk = rows * (per_sample + 8 * (6 * max(n_random, 1) + 12 + m))  # buffers + noise
    n = max(m, 6)
    scratch = 8 * (11 * n * n + 20 * n)  # bvls + lsq work: 11 n x n matrices, vectors
    delay = scenario.sensing.delay if scenario.sensing is not None else 0
    rings = 8 * (delay + 1) * (m + 12)  # the sensing delay buffers (lengths, pose, rate)
    memory = BASE_MEMORY_BYTES + chunk + scratch + SOLVE_TIME_BYTES + rings
    control, rk4 = step_seconds(m)
    return RunEstimate(samples, steps, m, samples * per_sample + 65_536, memory,
                       samples * control + steps * rk4)


def human_bytes(n: float) -> str:
    """``12.8 MB``, ``12.8 TB``: decimal units, 3 significant digits."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1000 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1000
    return f"{n:.3g} PB"  # pragma: no cover


def free_bytes(path: Path) -> int | None:
    """Free space for an unprivileged user on the filesystem of ``path`` (or of its
    nearest existing parent), B; None if it cannot be told."""
    p = Path(os.path.abspath(path))
    while not p.exists() and p != p.parent:
        p = p.parent
    try:
        return shutil.disk_usage(p).free
    except OSError:
        return None


def available_memory() -> int | None:
    """``MemAvailable`` of /proc/meminfo, B; None where there is no such file."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def run_limits(est: RunEstimate) -> list[str]:
    """The limits ``est`` exceeds, one sentence each (empty: within every limit)."""
    reasons = []
    if est.file_bytes > MAX_RUN_FILE_BYTES:
        reasons.append(f"{est.samples:,} samples would write {human_bytes(est.file_bytes)} of "
                       f"results, more than {human_bytes(MAX_RUN_FILE_BYTES)}; use a larger "
                       "simulation.dt or a shorter duration")
    if est.plant_steps > MAX_PLANT_STEPS:
        reasons.append(f"{est.plant_steps:.3g} RK4 steps (samples x substeps), more than "
                       f"{MAX_PLANT_STEPS:.0e} (hours of computing)")
    if est.seconds > MAX_RUN_SECONDS:
        reasons.append(f"it would take about {est.seconds / 3600:.3g} h, more than "
                       f"{MAX_RUN_SECONDS / 3600:.0f} h")
    if est.cables > MAX_CABLES:
        reasons.append(f"{est.cables:,} cables, more than {MAX_CABLES:,}")
    mem_limit = MAX_MEMORY_BYTES
    avail = available_memory()
    if avail is not None:
        mem_limit = min(mem_limit, avail)
    if est.memory_bytes > mem_limit:
        reasons.append(f"it needs about {human_bytes(est.memory_bytes)} of memory, more than "
                       f"{human_bytes(mem_limit)}"
                       + (" (available now)" if mem_limit == avail else ""))
    return reasons


def check_run(scenario: Scenario, output: Path, allow_large: bool = False) -> RunEstimate:
    """Estimate a run and refuse it when it exceeds the limits or the free disk space.

    Raises
    ------
    ResourceLimitError
        Beyond :data:`MAX_RUN_FILE_BYTES`, :data:`MAX_PLANT_STEPS`, :data:`MAX_CABLES`
        or the memory limit, unless ``allow_large``.
    OSError
        ``ENOSPC`` naming the output folder when the results cannot fit on its disk
        (unless ``allow_large``): the run would fail at the end otherwise.
    """
    est = estimate_run(scenario)
    if allow_large:
        return est
    reasons = run_limits(est)
    if reasons:
        raise ResourceLimitError(f"run of {scenario.name!r}", reasons)
    free = free_bytes(output.parent)
    if free is not None and est.file_bytes > free:
        raise OSError(errno.ENOSPC, f"not enough free space: the results need about "
                      f"{human_bytes(est.file_bytes)}, {human_bytes(free)} are free "
                      "(--allow-large runs anyway)", os.fspath(output.parent))
    return est


@dataclass(frozen=True)
class MapEstimate:
    """What a workspace map will need.

    Attributes
    ----------
    poses : int
        Positions x orientations.
    facets : int
        C(m, 5): the five-column subsets whose facets are checked at every pose.
    seconds : float
        Estimated single-thread time, s.
    memory_bytes : int
        Peak memory, B: the interpreter, the subset tables (built as Python lists,
        ~300 B per subset) and the margin/feasible arrays (~11 B per pose).
    """

    poses: int
    facets: int
    seconds: float
    memory_bytes: int


def facet_seconds(m: int) -> float:
    """Time of one facet at one pose, s (measured, 1 thread): 40 ns up to 8 cables (the
    kernel's closed forms), then ~80 ns per cable (generalised cross products)."""
    return 40e-9 if m <= 8 else 80e-9 * m


def estimate_map(m: int, poses: int) -> MapEstimate:
    """Time and memory of a capacity-margin map of ``poses`` poses with ``m`` cables."""
    facets = math.comb(m, 5)
    seconds = poses * facets * facet_seconds(m)
    memory = BASE_MEMORY_BYTES + 300 * facets + 11 * poses
    return MapEstimate(poses, facets, seconds, memory)


def check_map(m: int, poses: int, allow_large: bool = False) -> MapEstimate:
    """Refuse a map beyond :data:`MAX_MAP_SECONDS` or the memory limit unless ``allow_large``."""
    est = estimate_map(m, poses)
    if allow_large:
        return est
    reasons = []
    if est.seconds > MAX_MAP_SECONDS:
        reasons.append(f"{poses:,} poses x C({m}, 5) = {est.facets:,} facets would take about "
                       f"{est.seconds:.3g} s, more than {MAX_MAP_SECONDS:.0f} s; use a coarser "
                       "resolution or fewer cables")
    mem_limit = MAX_MEMORY_BYTES
    avail = available_memory()
    if avail is not None:
        mem_limit = min(mem_limit, avail)
    if est.memory_bytes > mem_limit:
        reasons.append(f"it needs about {human_bytes(est.memory_bytes)} of memory, more than "
                       f"{human_bytes(mem_limit)}")
    if reasons:
        raise ResourceLimitError("workspace map", reasons)
    return est
