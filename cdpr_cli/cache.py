"""What this machine has compiled: the last compile time of each kind of kernel, kept in
numba's cache folder so that the compile notice can say how long to expect (a folder set
by the user through ``NUMBA_CACHE_DIR`` is the only place written)."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path


def _times_file() -> Path:
    return Path(os.environ["NUMBA_CACHE_DIR"]) / "compile-times.json"


def compile_times() -> dict[str, float]:
    """The last compile time (s) of each kind of kernel on this machine, by kind."""
    try:
        data = json.loads(_times_file().read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict):
        return {}
    return {str(k): float(v) for k, v in data.items()
            if isinstance(v, (int, float)) and v == v and 0 <= v < 1e6}


def record_compile_time(kind: str, seconds: float) -> None:
    """Remember that compiling ``kind`` took ``seconds`` here (best effort, atomic)."""
    times = {**compile_times(), kind: round(float(seconds), 1)}
    path = _times_file()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            json.dump(times, fh)
        os.replace(tmp, path)
    except OSError:
        pass  # an estimate is a courtesy; a read-only cache folder is not an error
