"""``cdpr run`` through the command line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py


def _cdpr(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def test_run_writes_default_output_and_prints_the_table(case1_path: Path,
                                                        tmp_path: Path) -> None:
    r = _cdpr("run", str(case1_path), "--set", "simulation.duration=1", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "results" / "case1-nominal.h5"
    with h5py.File(out) as f:
        assert f.attrs["status"] == "complete" and f["time"].shape == (1001,)
    for var in ("x (m)", "phi_z (rad)", "ME", "RMSE"):
        assert var in r.stdout
    assert "complete: 1001/1001 samples with bvls" in r.stderr


def test_run_with_allocator_override_and_output(case2_path: Path, tmp_path: Path) -> None:
    r = _cdpr("run", str(case2_path), "--allocator", "nullspace", "-o", "x/nsm.h5", "--set",
              "simulation.duration=0.5", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    with h5py.File(tmp_path / "x" / "nsm.h5") as f:
        assert f.attrs["allocator"] == "nullspace"


def test_bad_allocator_and_bad_file_exit_2_without_traceback(case1_path: Path,
                                                             tmp_path: Path) -> None:
    r = _cdpr("run", str(case1_path), "--allocator", "simplex", cwd=tmp_path)
    assert r.returncode == 2 and "bvls, improved_closed_form, min_max, nullspace" in r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text(case1_path.read_text().replace("mass: 10.0", "mass: -1"))
    r = _cdpr("run", str(bad), cwd=tmp_path)
    assert r.returncode == 2
    assert "robot.platform.mass" in r.stderr and f"{bad}:" in r.stderr
    assert "Traceback" not in r.stderr + r.stdout
    r = _cdpr("run", str(tmp_path / "missing.yaml"), cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert not (tmp_path / "results").exists()


def test_diverged_run_exits_1_and_keeps_the_file(case1_path: Path, tmp_path: Path) -> None:
    r = _cdpr("run", str(case1_path), "--set", "robot.tension.max=5", "-o", "fall.h5",
              cwd=tmp_path)
    assert r.returncode == 1 and "diverged" in r.stderr
    with h5py.File(tmp_path / "fall.h5") as f:
        assert f.attrs["status"] == "diverged"


def test_compile_notice_comes_before_compilation(case1_path: Path, tmp_path: Path) -> None:
    """With an empty kernel cache the notice is on stderr at once, while numba is still
    compiling (the process is still busy seconds later), not after the fact; it says what
    compiles, and a line follows at least every 10 s while it does."""
    import os
    import time

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "empty-cache")}
    proc = subprocess.Popen([sys.executable, "-m", "cdpr_cli", "run", str(case1_path), "-o",
                             "r.h5", "-q", "--set", "simulation.duration=0.1"],
                            cwd=tmp_path, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stderr is not None
        line = proc.stderr.readline()
        seen = time.monotonic()
        # the preflight's path-check kernels compile first, then the simulation's
        assert line.startswith("compiling the path-check kernels ("), line
        assert "no earlier compile on this machine to go by" in line, line
        time.sleep(2.0)
        assert proc.poll() is None  # still compiling: the notice came first
        lines = [proc.stderr.readline() for _ in range(2)]
        assert any(x.startswith("still compiling ") or x.startswith("compiled ")
                   for x in lines), lines
        assert time.monotonic() - seen < 25.0
    finally:
        proc.kill()
        proc.wait()
    assert time.monotonic() - seen >= 2.0
    assert not (tmp_path / "r.h5").exists()


def test_no_notice_when_the_kernels_are_cached(case1_path: Path, tmp_path: Path) -> None:
    r = _cdpr("run", str(case1_path), "-o", "a.h5", "-q", "--set", "simulation.duration=0.1",
              cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = _cdpr("run", str(case1_path), "-o", "b.h5", "-q", "--set", "simulation.duration=0.1",
              cwd=tmp_path)
    assert r.returncode == 0 and "compiling" not in r.stderr, r.stderr


def test_progress_lines_when_stderr_is_not_a_terminal(case1_path: Path, tmp_path: Path) -> None:
    """A run of more than 10 s with stderr to a pipe prints a line at least every 10 s."""
    import re

    r = _cdpr("run", str(case1_path), "--set", "simulation.substeps=60", "--set",
              "simulation.duration=100", "-o", "r.h5", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    loop = float(re.search(r"samples with bvls in ([0-9.]+) s", r.stderr)[1])  # type: ignore[index]
    lines = re.findall(r"case1-nominal: [0-9,]+/100,001 samples \(\d+ %\), \d:\d\d:\d\d left",
                       r.stderr)
    assert len(lines) >= int(loop // 10.5), r.stderr


def test_the_terminal_bar_shows_the_time_left_early(case1_path: Path, tmp_path: Path) -> None:
    """On a terminal (a pty), every bar drawn from the first one on has an ETA."""
    import os
    import pty
    import re

    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "cdpr_cli", "run", str(case1_path),
                             "--set", "simulation.substeps=100", "-o", "r.h5"], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=slave, text=True)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # the child closed its end
            break
        if not data:
            break
        chunks.append(data)
    proc.wait(timeout=600)
    os.close(master)
    text = re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", b"".join(chunks).decode(errors="replace"))
    assert proc.returncode == 0, text
    bars = re.findall(r"(\d+\.\d)%\s+(\S+)", text)
    assert bars, text
    assert all(re.fullmatch(r"\d:\d\d:\d\d", eta) and eta != "-:--:--" for pct, eta in bars
               if float(pct) > 0), bars
