"""The preflight's wrench-feasibility check costs C(m, 5) facets per sample: with many
cables ``validate`` must still end in seconds (thinned or skipped, and saying so), and
Ctrl-C must stop it."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"


def _many_cables(tmp_path: Path, m: int) -> Path:
    """case1 with m cables: its 8 repeated, moved by up to a few cm so none coincide."""
    doc = yaml.safe_load(CASE1.read_text(encoding="utf-8"))
    rng = np.random.default_rng(m)
    eight = doc["robot"]["cables"]
    doc["robot"]["cables"] = [
        {"base": [float(v) + 0.01 * rng.normal() for v in eight[i % 8]["base"]],
         "platform": [float(v) + 0.001 * rng.normal() for v in eight[i % 8]["platform"]]}
        for i in range(m)]
    path = tmp_path / f"m{m}.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


def _validate(path: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", "validate", str(path), *args],
                          capture_output=True, text=True, timeout=600, cwd=path.parent)


def test_1000_cables_skip_the_check_and_say_so(tmp_path: Path) -> None:
    path = _many_cables(tmp_path, 1000)
    t0 = time.perf_counter()
    r = _validate(path)
    assert time.perf_counter() - t0 < 120
    assert r.returncode == 0, r.stderr
    assert "wrench feasibility not checked: 1000 cables make C(1000, 5)" in r.stderr


def test_30_cables_thin_the_samples(tmp_path: Path) -> None:
    """Tensions of at most 1 N cannot hold 98 N: every checked sample is infeasible, and
    far fewer than the path's 20,001 samples are checked."""
    path = _many_cables(tmp_path, 30)
    r = _validate(path, "--set", "robot.tension.max=1")
    assert r.returncode == 0, r.stderr
    found = re.search(r"not wrench-feasible at (\d+) of (\d+) checked samples", r.stderr)
    assert found is not None, r.stderr
    assert found[1] == found[2] and 2 <= int(found[2]) < 1000


def test_ctrl_c_stops_the_preflight(tmp_path: Path) -> None:
    path = _many_cables(tmp_path, 30)
    proc = subprocess.Popen([sys.executable, "-m", "cdpr_cli", "validate", str(path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path)
    assert proc.stdout is not None
    assert proc.stdout.readline().endswith(": ok (case1-nominal, 30 cables, 20 s)\n")
    time.sleep(1.0)  # inside the preflight
    proc.send_signal(signal.SIGINT)
    t0 = time.perf_counter()
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert time.perf_counter() - t0 < 10  # a slice lasts about 0.5 s
    assert "Traceback" not in err
