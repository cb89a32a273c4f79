"""``cdpr sweep`` against hostile or unlucky input: folders of user files, cases that
``run`` refuses, sizes beyond memory, terminal escapes, tampered manifests."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"


def _sweep(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", "sweep", *args],
                          capture_output=True, text=True, timeout=600, cwd=cwd)


def _clean_refusal(r: subprocess.CompletedProcess[str], words: str) -> None:
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert words in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr


def test_overwrite_keeps_a_folder_that_holds_no_sweep(tmp_path: Path) -> None:
    folder = tmp_path / "mine"
    (folder / "cases").mkdir(parents=True)
    (folder / "cases" / "notes.txt").write_text("mine")
    (folder / "report").mkdir()
    (folder / "summary.csv").write_text("my,own,table\n")
    r = _sweep(str(CASE1), "-p", "seed=0,1", "-o", str(folder), "--overwrite", cwd=tmp_path)
    _clean_refusal(r, "holds no sweep")
    assert (folder / "cases" / "notes.txt").read_text() == "mine"
    assert (folder / "summary.csv").read_text() == "my,own,table\n"
    assert (folder / "report").is_dir()


@pytest.mark.parametrize("params, words", [
    (("-p", "simulation.dt=0.001,1e-7"), "case 1 (simulation.dt=1e-07)"),
    (("-p", "simulation.substeps=1,8", "--set", "robot.cable_model={type: elastic}",
      "--set", "robot.winches={}"), "simulation.substeps: 1 RK4 substeps are too few"),
])
def test_a_case_run_would_refuse_is_refused_before_starting(params: tuple[str, ...],
                                                            words: str,
                                                            tmp_path: Path) -> None:
    r = _sweep(str(CASE1), *params, "-o", "out", cwd=tmp_path)
    _clean_refusal(r, "would be refused by cdpr run")
    assert words in r.stderr
    assert not (tmp_path / "out").exists()


def test_max_cases_beyond_memory_is_refused_at_once(tmp_path: Path) -> None:
    spec = tmp_path / "big.yaml"
    spec.write_text(f"schema_version: 1\nname: big\nbase: {CASE1}\nrandom:\n  n: 1000000000\n"
                    "  robot.platform.mass: {uniform: [7.0, 13.0]}\n")
    t0 = time.perf_counter()
    r = _sweep(str(spec), "--max-cases", "2000000000", "--dry-run", cwd=tmp_path)
    _clean_refusal(r, "of memory")
    assert time.perf_counter() - t0 < 60  # nothing was expanded


def test_swept_strings_print_no_terminal_escapes(tmp_path: Path) -> None:
    spec = tmp_path / "esc.yaml"
    spec.write_text(f"schema_version: 1\nname: esc\nbase: {CASE1}\ngrid:\n"
                    '  description: ["\\e]0;pwned\\a\\e[2J", "plain"]\n')
    r = _sweep(str(spec), "--dry-run", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "\x1b" not in r.stdout and "\x07" not in r.stdout
    assert "\\x1b]0;pwned\\x07\\x1b[2J" in r.stdout


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished two-case sweep (short runs)."""
    where = tmp_path_factory.mktemp("sweep")
    r = _sweep(str(CASE1), "-p", "seed=0,1", "--set", "simulation.duration=0.05", "-o", "sw",
               "-j", "1", "--no-report", "--store", "metrics", cwd=where)
    assert r.returncode == 0, r.stderr
    return where / "sw"


def test_a_tampered_summary_prints_no_terminal_escapes(swept: Path, tmp_path: Path) -> None:
    folder = tmp_path / "sw"
    folder.mkdir()
    for f in swept.iterdir():
        if f.is_file():
            (folder / f.name).write_bytes(f.read_bytes())
    lines = (folder / "summary.csv").read_text().splitlines()
    cols = lines[0].split(",")
    row = lines[1].split(",")
    row[cols.index("seed")] = "\x1b[2J0"  # the grid key: printed as the group's label
    bad_group = lines[2].split(",")
    bad_group[cols.index("group")] = "x" * 5000  # dropped, not a crash
    (folder / "summary.csv").write_text("\n".join([lines[0], ",".join(row),
                                                   ",".join(bad_group)]) + "\n")
    r = _sweep("report", str(folder), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "\x1b" not in r.stdout and "seed=\\x1b[2J0" in r.stdout


@pytest.mark.parametrize("tamper", [
    lambda m: "{not json",
    lambda m: json.dumps({**m, "n_cases": "many"}),
    lambda m: json.dumps({k: v for k, v in m.items() if k != "columns"}),
    lambda m: json.dumps({**m, "columns": [1, 2]}),
    lambda m: json.dumps([m]),
])
def test_a_tampered_manifest_is_a_clear_error(swept: Path, tmp_path: Path, tamper) -> None:
    folder = tmp_path / "sw"
    folder.mkdir()
    for f in swept.iterdir():
        if f.is_file():
            (folder / f.name).write_bytes(f.read_bytes())
    man = json.loads((folder / "sweep.json").read_text())
    (folder / "sweep.json").write_text(tamper(man))
    for args in (("report", str(folder)),
                 (str(CASE1), "-p", "seed=0,1", "--set", "simulation.duration=0.05", "-o",
                  str(folder), "--resume", "-j", "1", "--no-report", "--store", "metrics")):
        r = _sweep(*args, cwd=tmp_path)
        _clean_refusal(r, "sweep.json")
