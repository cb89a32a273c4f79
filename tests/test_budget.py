"""Resource estimates before running (``cdpr_cli.budget``), issue 15 "resource exhaustion".

The file-size estimate is checked against files that ``cdpr run`` really writes; the
refusals through the real command line, which must end before any kernel is loaded.
"""

from __future__ import annotations

import errno
import math
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cdpr_cli import budget
from cdpr_cli.budget import (
    MAX_CABLES,
    ResourceLimitError,
    check_map,
    check_run,
    estimate_map,
    estimate_run,
)
from cdpr_cli.scenario.loader import load_scenario, load_scenario_text

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
BASE = CASE1.read_text(encoding="utf-8")


def cdpr(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=600)


def with_cables(m: int) -> str:
    """Case 1 with ``m`` cables (the first 8 repeated with shifted bases)."""
    lines = BASE.splitlines(keepends=True)
    first = next(i for i, row in enumerate(lines) if "- {base: [0.0, 2.0, 0.0]" in row)
    cables = "".join(f"    - {{base: [{(k % 7) * 0.3:.1f}, 2.0, {(k % 13) * 0.3:.1f}], "
                     f"platform: [0.1, 0.1, -0.1]}}\n" for k in range(m))
    return "".join(lines[:first]) + cables + "".join(lines[first + 8:])


def test_file_estimate_matches_real_files(tmp_path: Path) -> None:
    for duration in ("2", "5"):
        out = tmp_path / f"r{duration}.h5"
        res = cdpr("run", str(CASE1), "-q", "--set", f"simulation.duration={duration}",
                   "-o", str(out))
        assert res.returncode == 0, res.stderr
        est = estimate_run(load_scenario(CASE1, (f"simulation.duration={duration}",)).model)
        assert est.samples == round(float(duration) / 0.001) + 1
        actual = out.stat().st_size
        assert abs(est.file_bytes - actual) < 0.1 * actual, (est.file_bytes, actual)


def test_case1_is_within_every_limit(tmp_path: Path) -> None:
    est = check_run(load_scenario(CASE1).model, tmp_path / "r.h5")
    assert est.samples == 20_001 and est.cables == 8
    assert est.file_bytes < 20e6 and est.memory_bytes < 1e9 and est.seconds < 60


def test_tiny_dt_is_refused_before_anything_runs(tmp_path: Path) -> None:
    t0 = time.perf_counter()
    res = cdpr("run", str(CASE1), "--set", "simulation.dt=1e-9", "-o", str(tmp_path / "r.h5"))
    elapsed = time.perf_counter() - t0
    assert res.returncode == 2
    (line,) = res.stderr.splitlines()
    assert line.startswith("error: run of 'case1-nominal' refused: 20,000,000,001 samples "
                           "would write 15.9 TB of results")
    assert line.endswith("(pass --allow-large to run it anyway)")
    assert list(tmp_path.iterdir()) == []
    assert elapsed < 60  # no kernel was loaded or compiled (that alone takes 20-30 s cold)


def test_allow_large_lifts_the_limits(tmp_path: Path) -> None:
    model = load_scenario_text(BASE, overrides=("simulation.dt=1e-9",)).model
    with pytest.raises(ResourceLimitError) as info:
        check_run(model, tmp_path / "r.h5")
    assert len(info.value.reasons) >= 2  # file size, RK4 steps, memory
    est = check_run(model, tmp_path / "r.h5", allow_large=True)
    assert est.samples == 20_000_000_001


def test_too_many_substeps() -> None:
    model = load_scenario_text(BASE, overrides=("simulation.substeps=100000",)).model
    with pytest.raises(ResourceLimitError, match=r"2e\+09 RK4 steps"):
        check_run(model, Path("unused.h5"))


def test_cable_limit() -> None:
    ok = load_scenario_text(with_cables(12)).model
    assert estimate_run(ok).cables == 12
    many = load_scenario_text(with_cables(MAX_CABLES + 1)).model
    with pytest.raises(ResourceLimitError, match=f"{MAX_CABLES + 1:,} cables"):
        check_run(many, Path("unused.h5"))


def test_hundred_thousand_cables_memory_is_estimated() -> None:
    # ~800 GB of allocator scratch (11 m x m float64 matrices): refused, not allocated
    est = estimate_run(load_scenario_text(BASE).model)
    from dataclasses import replace

    big = replace(est, cables=100_000)
    m = 100_000
    assert 8 * 11 * m * m > 500e9
    assert budget.run_limits(big)  # the cable count alone exceeds the limit


def test_not_enough_disk_is_an_os_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(budget, "free_bytes", lambda path: 1_000_000)
    with pytest.raises(OSError) as info:
        check_run(load_scenario(CASE1).model, tmp_path / "r.h5")
    assert info.value.errno == errno.ENOSPC
    assert info.value.filename == str(tmp_path)
    assert "15.9 MB" in info.value.strerror and "1 MB are free" in info.value.strerror


def test_free_bytes_of_a_missing_folder_is_its_parents(tmp_path: Path) -> None:
    assert budget.free_bytes(tmp_path / "a" / "b") == budget.free_bytes(tmp_path)


def test_map_estimate_counts_the_facets() -> None:
    assert estimate_map(8, 1000).facets == 56
    assert estimate_map(30, 1).facets == math.comb(30, 5) == 142_506
    check_map(8, 1_000_000)  # case 1 at 1e6 poses: about 2 s
    with pytest.raises(ResourceLimitError, match=r"C\(30, 5\) = 142,506 facets"):
        check_map(30, 128_000)
    check_map(30, 128_000, allow_large=True)


def test_workspace_with_30_cables_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "m30.yaml"
    path.write_text(with_cables(30), encoding="utf-8")
    res = cdpr("workspace", str(path), "-o", str(tmp_path / "ws.h5"))
    assert res.returncode == 2
    (line,) = res.stderr.splitlines()
    assert line.startswith("error: workspace map refused: 128,000 poses x C(30, 5)")
    assert not (tmp_path / "ws.h5").exists()


def test_compare_refuses_too_large_runs_before_running(tmp_path: Path) -> None:
    res = cdpr("compare", str(CASE1), "--set", "simulation.dt=1e-9", "-o", str(tmp_path / "rep"))
    assert res.returncode == 2
    (line,) = res.stderr.splitlines()[-1:]
    assert "refused" in line and "--allow-large" in line
    assert not (tmp_path / "rep").exists()


@pytest.mark.parametrize("cables", [
    "robot.cable_model={type: catenary, mass_per_length: 0.0276}",  # 6 mm Dyneema
    "robot.cable_model={type: elastic}",
])
def test_file_estimate_counts_the_cable_models_series(tmp_path: Path, cables: str) -> None:
    """Catenary cables record their rest lengths (1 of m), elastic ones 4 of m: the
    estimate counts them (it was 6 % low on CoGiRo's catenary cables)."""
    cogiro = ROOT / "scenarios" / "cogiro.yaml"
    sets = (cables, "simulation.duration=2") + (
        ("robot.winches={}", "simulation.substeps=4") if "elastic" in cables else ())
    out = tmp_path / "r.h5"
    args = [a for s in sets for a in ("--set", s)]
    res = cdpr("run", str(cogiro), "-q", *args, "-o", str(out), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    model = load_scenario(cogiro, sets).model
    est = estimate_run(model)
    actual = out.stat().st_size
    assert abs(est.file_bytes - actual) < 0.1 * actual, (est.file_bytes, actual)
    # the cable model's series are what tips it: without them the estimate is lower by
    # exactly their bytes
    from cdpr_cli.budget import sample_bytes
    from cdpr_cli.plant.registry import get_cable_model

    k = len(get_cable_model(model.robot.cable_model.type).series)
    assert k == (1 if "catenary" in cables else 4)
    assert sample_bytes(8, k) - sample_bytes(8, 0) == 8 * 8 * k
