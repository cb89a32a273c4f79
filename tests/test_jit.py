"""``cdpr_cli.jit.call``: a kernel called by its address, from a fresh compile and from the
disk cache of another process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numba
import numpy as np
import pytest

from cdpr_cli.jit import call

KERNEL = '''
import numba

@numba.njit(cache=True)
def scale_into(x, k, out):
    if k < 0.0:
        raise ValueError("negative gain")
    for i in range(x.shape[0]):
        out[i] = k * x[i]
    return x.shape[0]
'''

CALLER = '''
import numba
from cdpr_cli.jit import call
from kernel_mod import scale_into

@numba.njit(cache=True)
def twice(x, k, out):
    n = call(scale_into, x, k, out)
    for i in range(n):
        out[i] *= 2.0
    return n
'''

RUN = '''
import json, sys
import numpy as np
import caller_mod
out = np.zeros(3)
try:
    n = caller_mod.twice(np.array([1.0, 2.0, 3.0]), float(sys.argv[1]), out)
    error = ""
except ValueError as exc:
    n, error = -1, str(exc)
sig = caller_mod.twice.signatures[0]
library = caller_mod.twice.overloads[sig].library
defined = [] if caller_mod.twice.stats.cache_hits else [
    f.name for f in library.get_defined_functions()]
print(json.dumps({"n": n, "out": out.tolist(), "error": error,
                  "hits": sum(caller_mod.twice.stats.cache_hits.values()),
                  "kernel_linked": any("scale_into" in name for name in defined)}))
'''


def _run(folder: Path, gain: float) -> dict[str, object]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(folder / "cache"),
           "PYTHONPATH": os.pathsep.join([str(folder), *sys.path])}
    r = subprocess.run([sys.executable, str(folder / "run.py"), str(gain)], env=env,
                       capture_output=True, text=True, timeout=600, check=True)
    return dict(json.loads(r.stdout.strip().splitlines()[-1]))


@pytest.mark.slow
def test_a_cached_caller_binds_its_kernel_in_the_next_process(tmp_path: Path) -> None:
    (tmp_path / "kernel_mod.py").write_text(textwrap.dedent(KERNEL))
    (tmp_path / "caller_mod.py").write_text(textwrap.dedent(CALLER))
    (tmp_path / "run.py").write_text(textwrap.dedent(RUN))
    first = _run(tmp_path, 0.5)
    # the caller's code only calls the kernel: the kernel's code is not linked into it
    assert first == {"n": 3, "out": [1.0, 2.0, 3.0], "error": "", "hits": 0,
                     "kernel_linked": False}
    # a new process reads the caller from numba's cache, binds the kernel, same answer
    second = _run(tmp_path, 0.5)
    assert second["hits"] == 1 and second["out"] == [1.0, 2.0, 3.0]
    # an exception raised in the kernel reaches the caller's caller
    third = _run(tmp_path, -1.0)
    assert third["hits"] == 1 and third["n"] == -1 and third["error"] == "negative gain"


@numba.njit
def _apply(f, x):
    return f(x)


@numba.njit
def _square(x):
    return x * x


@numba.njit
def _through_call(x):
    return call(_apply, _square, x), call(_square, x)


def test_a_kernel_taking_a_function_is_linked_and_still_right() -> None:
    # a function-typed argument means this process's function object: linked, not by address
    assert _through_call(3.0) == (9.0, 9.0)
    assert np.isclose(_through_call(0.5)[0], 0.25)
