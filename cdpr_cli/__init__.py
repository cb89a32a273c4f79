"""cdpr: simulation and control of cable-driven parallel robots.

The package is laid out one concept per folder:

- ``scenario/``  validated YAML scenario files (pydantic models, loader with positions)
- ``model/``     geometry (wrench matrix) and rigid-body dynamics of the platform
- ``trajectory`` reference paths with exact derivatives
- ``control``    sliding-mode control law
- ``allocation/`` tension distribution, one module per allocator, name-keyed registry
- ``sim/``       integrator, closed-loop runner, sweeps
- ``io/``        HDF5 results (streamed), CSV export
- ``report/``    ME/RMSE tables and figures
- ``workspace/`` wrench-feasible workspace and capacity margin
- ``cli/``       the ``cdpr`` command: parses, calls, reports

Importing the package is cheap: the numeric stack loads only when used.
"""

import hashlib as _hashlib
import os as _os
from pathlib import Path as _Path

__version__ = "0.1.0"

__all__ = ["__version__", "compile_times", "kernels_cached", "record_compile_time"]


def _kernel_cache_dir() -> str:
    """Folder of numba's compiled-kernel cache, keyed by a hash of the package sources.

    numba checks only the source file of the function it loads, not the files
    of the kernels that function calls, so an edited callee could run stale from
    the cache; a folder per source version rules that out (about 2 ms).
    """
    digest = _hashlib.sha1(__version__.encode())
    for path in sorted(_Path(__file__).parent.rglob("*.py")):
        text = path.read_bytes()
        if b"numba" in text:  # only kernel modules matter
            digest.update(path.name.encode() + text)
    base = _os.environ.get("XDG_CACHE_HOME") or _os.path.join(_os.path.expanduser("~"), ".cache")
    return _os.path.join(base, "cdpr", f"numba-{digest.hexdigest()[:16]}")


# set before any module imports numba; a user's own NUMBA_CACHE_DIR wins
_os.environ.setdefault("NUMBA_CACHE_DIR", _kernel_cache_dir())


def kernels_cached(*stems: str) -> bool:
    """Whether numba's cache holds the kernels ``stems`` (e.g. ``"loop.run_chunk"``).

    A kernel is cached once its index file ``<module>.<function>-<line>.py311.nbi``
    exists under ``NUMBA_CACHE_DIR``; a cached kernel loads in about a second, an
    uncached one compiles in tens of seconds.
    """
    root = _Path(_os.environ["NUMBA_CACHE_DIR"])
    return all(next(root.rglob(f"{stem}-*.nbi"), None) is not None for stem in stems)


def _times_file() -> _Path:
    return _Path(_os.environ["NUMBA_CACHE_DIR"]).parent / "compile-times.json"


def compile_times() -> dict[str, float]:
    """The last compile time (s) of each kind of kernel on this machine, by kind."""
    import json

    try:
        data = json.loads(_times_file().read_text())
    except (OSError, ValueError):
        return {}
    return {str(k): float(v) for k, v in data.items()
            if isinstance(v, (int, float)) and v == v and 0 <= v < 1e6}


def record_compile_time(kind: str, seconds: float) -> None:
    """Remember that compiling ``kind`` took ``seconds`` here (best effort, atomic)."""
    import json
    import tempfile

    times = {**compile_times(), kind: round(float(seconds), 1)}
    path = _times_file()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with _os.fdopen(fd, "w") as fh:
            json.dump(times, fh)
        _os.replace(tmp, path)
    except OSError:
        pass  # an estimate is a courtesy; a read-only cache folder is not an error
