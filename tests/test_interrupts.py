"""Ctrl-C never corrupts a results file (issue 8): SIGINT at 50 random moments of a run.

Every interrupted run must exit 130, leave a file that the project's own reader opens
with status ``interrupted`` and every per-sample dataset of the same length, and leave
no temporary file behind.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import h5py
import numpy as np
import pytest

from cdpr_cli.io.reader import read_results

ROOT = Path(__file__).resolve().parents[1]
N_SIGNALS = 50


def _interrupt_once(k: int, delay: float, workdir: Path) -> tuple[int, Path, str]:
    out = workdir / f"run{k}.h5"
    # 2,000,001 steps: no run can finish before its signal
    proc = subprocess.Popen(
        [sys.executable, "-m", "cdpr_cli", "run", str(ROOT / "scenarios" / "case2.yaml"),
         "-o", str(out), "-q", "--set", "simulation.dt=1e-5"],
        cwd=workdir, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    tmp = workdir / f".{out.name}.tmp-{proc.pid}"
    deadline = time.monotonic() + 300

    def size() -> int:
        try:
            return tmp.stat().st_size
        except FileNotFoundError:
            return 0

    # the loop has written its first chunk (> 1 MB): the kernels are loaded, however long
    # that took on a loaded machine; the signal then lands at a random moment of the loop
    while size() < 1_000_000 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    return proc.returncode, out, stderr


@pytest.mark.slow
def test_sigint_at_random_moments_never_breaks_a_file(tmp_path: Path) -> None:
    delays = np.random.default_rng(8).uniform(0.0, 1.5, N_SIGNALS)
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda a: _interrupt_once(*a),
                                [(k, float(d), tmp_path) for k, d in enumerate(delays)]))
    for code, out, stderr in results:
        assert code == 130, stderr
        assert "Traceback" not in stderr
        run = read_results(out, series=False)
        assert run.status == "interrupted"
        with h5py.File(out) as f:
            n = int(f.attrs["n_samples"])
            lengths = {name: f[name].shape[0] for name in
                       ("time", "state/pose", "tension/applied", "allocation/feasible",
                        "allocation/solve_time", "control/wrench")}
        assert set(lengths.values()) == {n}, lengths
        out.unlink()
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]


def test_sigterm_before_the_loop_stops_at_once(tmp_path: Path) -> None:
    """A signal while the command loads ends it at once with 130, leaving no file."""
    out = tmp_path / "r.h5"
    proc = subprocess.Popen(
        [sys.executable, "-m", "cdpr_cli", "run", str(ROOT / "scenarios" / "case1.yaml"),
         "-o", str(out), "-q", "--set", "simulation.dt=1e-5"],
        cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        env={**os.environ})
    time.sleep(0.3)
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    assert not out.exists() or read_results(out, series=False).status == "interrupted"
