"""``cdpr compare`` and ``cdpr export`` through the command line.

Most cases run in-process (typer's CliRunner, stdout and stderr apart); the
"no traceback" and "cheap import" checks run a real subprocess.
"""

from __future__ import annotations

import base64
import csv
import io
import json
import re
import subprocess
import sys
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from cdpr_cli.cli.app import app
from cdpr_cli.report.figures import FIGURES

try:
    from test_io_reader import write_synthetic_results
except ImportError:  # tests/ imported as a package
    from tests.test_io_reader import write_synthetic_results

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"


def cdpr(*args: str) -> object:
    result = CliRunner().invoke(app, [str(a) for a in args], catch_exceptions=False)
    return result


def cdpr_process(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=300)


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, object]:
    """``cdpr compare scenarios/case1.yaml --allocators bvls,nullspace`` on a 2 s path."""
    out = tmp_path_factory.mktemp("compare") / "case1"
    result = cdpr("compare", CASE1, "--allocators", "bvls,nullspace",
                  "--set", "simulation.duration=2", "-o", out)
    return out, result


def test_scenario_mode_runs_every_allocator_and_writes_the_report(
        report: tuple[Path, object]) -> None:
    out, result = report
    assert result.exit_code == 0, result.stderr  # type: ignore[attr-defined]
    stdout: str = result.stdout  # type: ignore[attr-defined]
    stderr: str = result.stderr  # type: ignore[attr-defined]
    assert stdout.startswith("| Run | Variable | ME | RMSE |")
    assert "**case1-nominal/bvls**" in stdout and "**case1-nominal/nullspace**" in stdout
    assert "running [1/2] case1-nominal with bvls" in stderr
    assert "report:" in stderr
    for name in ("case1-nominal-bvls.h5", "case1-nominal-nullspace.h5", "report.md",
                 "report.html", "metrics.csv", "metrics.json"):
        assert (out / name).is_file(), name
    for spec in FIGURES:
        assert (out / f"{spec.name}.png").stat().st_size > 10_000
        assert (out / f"{spec.name}.svg").read_bytes().startswith(b"<?xml")


def test_html_is_self_contained_and_holds_every_figure(report: tuple[Path, object]) -> None:
    out, _ = report
    page = (out / "report.html").read_text(encoding="utf-8")
    images = re.findall(r'<figure id="([a-z_0-9]+)"><img alt="[^"]*" '
                        r'src="data:image/png;base64,([A-Za-z0-9+/=]+)">', page)
    assert [name for name, _ in images] == [spec.name for spec in FIGURES]
    for name, data in images:
        assert base64.b64decode(data) == (out / f"{name}.png").read_bytes()
    # nothing fetched from outside (script bodies hold plotly.js's source, whose strings
    # are not fetched: tests/test_report_viewer.py records every request in Chromium)
    markup = re.sub(r"<script[^>]*>.*?</script>", "", page, flags=re.S)
    assert not re.search(r'(src|href)="(https?:)?//', markup)
    assert "<link" not in page
    assert not re.search(r"<script[^>]*\ssrc=", page)  # the viewer's scripts are inline
    assert "case1-nominal/bvls" in page and 'class="num best"' in page
    md = (out / "report.md").read_text(encoding="utf-8")
    for spec in FIGURES:
        assert f"]({spec.name}.png)" in md
    assert "| Run | Variable | ME | RMSE |" in md


def test_metrics_files_match_the_results_files(report: tuple[Path, object]) -> None:
    out, _ = report
    rows = list(csv.DictReader(io.StringIO((out / "metrics.csv").read_text())))
    doc = json.loads((out / "metrics.json").read_text())
    assert [r["allocator"] for r in rows] == ["bvls", "nullspace"]
    for row, entry in zip(rows, doc["runs"], strict=True):
        with h5py.File(row["path"]) as f:
            me, rmse = f["metrics/me"][()].tolist(), f["metrics/rmse"][()].tolist()
            assert [float(row[f"me_{v} [{u}]"]) for v, u in zip(
                ("x", "y", "z", "phi_x", "phi_y", "phi_z"), ("m",) * 3 + ("rad",) * 3,
                strict=True)] == me
            assert list(entry["rmse"].values()) == rmse
            assert int(row["infeasible_steps"]) == int(f["metrics/infeasible_steps"][()])
            assert f.attrs["allocator"] == row["allocator"]


def test_comparison_is_redone_from_the_files(report: tuple[Path, object]) -> None:
    out, first = report
    again = cdpr("compare", out / "case1-nominal-bvls.h5", out / "case1-nominal-nullspace.h5")
    assert again.exit_code == 0  # type: ignore[attr-defined]
    assert again.stdout == first.stdout  # type: ignore[attr-defined]
    as_json = cdpr("compare", out / "case1-nominal-bvls.h5", out / "case1-nominal-nullspace.h5",
                   "--format", "json")
    assert json.loads(as_json.stdout) == json.loads((out / "metrics.json").read_text())  # type: ignore[attr-defined]


@pytest.mark.parametrize("fmt", ["csv", "latex"])
def test_other_formats(report: tuple[Path, object], fmt: str) -> None:
    out, _ = report
    result = cdpr("compare", out / "case1-nominal-bvls.h5", out / "case1-nominal-nullspace.h5",
                  "-f", fmt)
    assert result.exit_code == 0  # type: ignore[attr-defined]
    text: str = result.stdout  # type: ignore[attr-defined]
    if fmt == "csv":
        assert text == (out / "metrics.csv").read_text()
    else:
        assert text.startswith(r"\begin{tabular}{llrr}") and r"\bottomrule" in text


def test_mismatched_runs_are_refused(report: tuple[Path, object], tmp_path: Path) -> None:
    out, _ = report
    other = write_synthetic_results(tmp_path / "coarse.h5", dt=0.01, n=201)
    result = cdpr("compare", out / "case1-nominal-bvls.h5", other)
    assert result.exit_code == 2  # type: ignore[attr-defined]
    assert result.stdout == ""  # type: ignore[attr-defined]
    assert "runs cannot be compared" in result.stderr  # type: ignore[attr-defined]
    assert "time step differs" in result.stderr  # type: ignore[attr-defined]
    assert "dt = 0.001 s" in result.stderr and "dt = 0.01 s" in result.stderr  # type: ignore[attr-defined]


def test_different_reference_is_refused_in_a_subprocess(tmp_path: Path) -> None:
    a = write_synthetic_results(tmp_path / "a.h5")
    b = write_synthetic_results(tmp_path / "b.h5", allocator="pinv", reference_offset=0.1)
    proc = cdpr_process("compare", str(a), str(b))
    assert proc.returncode == 2
    assert "reference path differs" in proc.stderr and "Traceback" not in proc.stderr


def _text(p: Path) -> None:
    p.write_text("not a results file\n")


def _truncated(p: Path) -> None:
    good = write_synthetic_results(p.with_name("good.h5"), n=201)
    p.write_bytes(good.read_bytes()[:3000])


def _foreign(p: Path) -> None:
    with h5py.File(p, "w") as f:
        f.create_dataset("x", data=[1, 2, 3])


def _partial(p: Path) -> None:
    write_synthetic_results(p, n=201, truncate={"tension/applied": 100})


@pytest.mark.parametrize(
    ("make", "reason"),
    [
        (_text, "not an HDF5 file"),
        (_truncated, "HDF5"),
        (_foreign, "not a cdpr-results file"),
        (_partial, "partial results file"),
        (None, "no such file"),
    ],
)
def test_bad_files_exit_2_without_traceback(tmp_path: Path, make: object, reason: str) -> None:
    bad = tmp_path / "bad.h5"
    if make is not None:
        make(bad)  # type: ignore[operator]
    good = write_synthetic_results(tmp_path / "ok.h5", n=201)
    proc = cdpr_process("compare", str(good), str(bad))
    assert proc.returncode == 2, proc.stderr
    assert reason in proc.stderr and str(bad) in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_every_bad_file_is_reported(tmp_path: Path) -> None:
    _text(tmp_path / "a.h5")
    _foreign(tmp_path / "b.h5")
    result = cdpr("compare", tmp_path / "a.h5", tmp_path / "b.h5")
    assert result.exit_code == 2  # type: ignore[attr-defined]
    assert "a.h5: not an HDF5" in result.stderr and "b.h5: not a cdpr-results" in result.stderr  # type: ignore[attr-defined]
    assert "2 of 2 input file(s)" in result.stderr  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--allocators", "bvls"], "--allocators runs a scenario"),
        (["--set", "seed=1"], "--set applies to a scenario file"),
        (["--format", "xlsx"], "unknown table format 'xlsx'"),
    ],
)
def test_bad_options_with_results_files(tmp_path: Path, args: list[str], message: str) -> None:
    good = write_synthetic_results(tmp_path / "ok.h5", n=201)
    result = cdpr("compare", good, *args)
    assert result.exit_code == 2  # type: ignore[attr-defined]
    assert message in result.stderr  # type: ignore[attr-defined]


def test_bad_scenario_inputs(tmp_path: Path) -> None:
    result = cdpr("compare", CASE1, "--allocators", "bvls,magic", "-o", tmp_path / "r")
    assert result.exit_code == 2  # type: ignore[attr-defined]
    assert "unknown allocator 'magic'; available: bvls, improved_closed_form" in result.stderr  # type: ignore[attr-defined]
    assert not (tmp_path / "r").exists()  # nothing ran
    two = cdpr("compare", CASE1, CASE1)
    assert two.exit_code == 2 and "exactly one scenario file" in two.stderr  # type: ignore[attr-defined]
    missing = cdpr("compare", tmp_path / "none.yaml", "-o", tmp_path / "r")
    assert missing.exit_code == 2 and "no such file" in missing.stderr  # type: ignore[attr-defined]


@pytest.mark.slow
def test_all_allocators(tmp_path: Path) -> None:
    """``--allocators all`` runs every registered method that works with the robot."""
    from cdpr_cli.allocation.registry import allocator_names

    out = tmp_path / "all"
    result = cdpr("compare", CASE1, "--allocators", "all", "--set", "simulation.duration=0.05",
                  "--format", "csv", "-o", out)
    assert result.exit_code == 0, result.stderr  # type: ignore[attr-defined]
    for name in allocator_names():  # the case 1 robot has 8 cables: polygon included
        assert (out / f"case1-nominal-{name}.h5").is_file(), name
        assert f"case1-nominal/{name}" in result.stdout  # type: ignore[attr-defined]


def test_diverged_run_is_compared_and_flagged(tmp_path: Path) -> None:
    a = write_synthetic_results(tmp_path / "a.h5", n=201)
    d = write_synthetic_results(tmp_path / "d.h5", allocator="pinv", n=80, n_planned=201,
                                status="diverged")
    result = cdpr("compare", a, d)
    assert result.exit_code == 0  # type: ignore[attr-defined]
    assert "**case1-nominal/pinv** †" in result.stdout  # type: ignore[attr-defined]
    assert "warning: case1-nominal/pinv diverged at t = 0.790 s" in result.stderr  # type: ignore[attr-defined]


# -- export ---------------------------------------------------------------------------
def test_export_csv_to_stdout_and_json_to_file(report: tuple[Path, object],
                                               tmp_path: Path) -> None:
    out, _ = report
    h5 = out / "case1-nominal-bvls.h5"
    result = cdpr("export", h5, "--format", "csv")
    assert result.exit_code == 0  # type: ignore[attr-defined]
    rows = list(csv.reader(io.StringIO(result.stdout)))  # type: ignore[attr-defined]
    assert rows[0][:2] == ["t [s]", "x [m]"] and len(rows) == 2002
    with h5py.File(h5) as f:
        assert [float(r[1]) for r in rows[1:]] == f["state/pose"][:, 0].tolist()
    target = tmp_path / "sub" / "case1.json"
    result = cdpr("export", h5, "-f", "json", "-o", target)
    assert result.exit_code == 0 and "2001 samples" in result.stderr  # type: ignore[attr-defined]
    doc = json.loads(target.read_text())
    assert doc["run"]["allocator"] == "bvls" and len(doc["data"]["t"]) == 2001
    assert not list(target.parent.glob(".*tmp*"))


def test_export_refuses_bad_input(tmp_path: Path) -> None:
    _foreign(tmp_path / "f.h5")
    proc = cdpr_process("export", str(tmp_path / "f.h5"))
    assert proc.returncode == 2 and "not a cdpr-results file" in proc.stderr
    assert "Traceback" not in proc.stderr
    good = write_synthetic_results(tmp_path / "ok.h5", n=11)
    result = cdpr("export", good, "-f", "parquet")
    assert result.exit_code == 2 and "unknown export format 'parquet'" in result.stderr  # type: ignore[attr-defined]


def test_cli_modules_import_no_numeric_stack() -> None:
    code = (
        "import sys\n"
        "import cdpr_cli.cli.compare, cdpr_cli.cli.export, cdpr_cli.io, cdpr_cli.report\n"
        "import cdpr_cli.report.tables, cdpr_cli.io.export\n"
        "heavy = [m for m in ('numpy', 'h5py', 'matplotlib') if m in sys.modules]\n"
        "print(heavy)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=60)
    assert proc.stdout.strip() == "[]", proc.stderr


@pytest.mark.slow
def test_many_cables_aggregate_the_tension_figure(tmp_path: Path) -> None:
    """40 cables: one tension axis per run, not 40 (the figure stays a page high)."""
    import numpy as np
    import yaml
    from PIL import Image

    doc = yaml.safe_load((Path(__file__).resolve().parents[1] / "scenarios" / "case1.yaml")
                         .read_text())
    rng = np.random.default_rng(40)
    eight = doc["robot"]["cables"]
    doc["robot"]["cables"] = [
        {"base": [float(v) + 0.01 * rng.normal() for v in eight[i % 8]["base"]],
         "platform": [float(v) + 0.001 * rng.normal() for v in eight[i % 8]["platform"]]}
        for i in range(40)]
    scenario = tmp_path / "m40.yaml"
    scenario.write_text(yaml.safe_dump(doc))
    r = subprocess.run([sys.executable, "-m", "cdpr_cli", "compare", str(scenario),
                        "--allocators", "bvls,nullspace", "--set", "simulation.duration=0.05",
                        "-o", str(tmp_path / "rep")], capture_output=True, text=True,
                       timeout=600, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    with Image.open(tmp_path / "rep" / "cable_tensions.png") as im:
        width, height = im.size
    assert height < 1.2 * width  # 20 rows of cable axes would be 4x taller than wide


def test_export_format_follows_the_suffix(tmp_path: Path) -> None:
    good = write_synthetic_results(tmp_path / "ok.h5", n=11)
    proc = cdpr_process("export", str(good), "-o", str(tmp_path / "c.json"))
    assert proc.returncode == 0, proc.stderr
    assert json.loads((tmp_path / "c.json").read_text())["data"]["t"][:2] == [0.0, 0.01]
    proc = cdpr_process("export", str(good), "-o", str(tmp_path / "c.CSV"))
    assert proc.returncode == 0, proc.stderr
    assert next(csv.reader(io.StringIO((tmp_path / "c.CSV").read_text())))[0] == "t [s]"
    for name in ("c.xlsx", "c"):
        proc = cdpr_process("export", str(good), "-o", str(tmp_path / name))
        assert proc.returncode == 2 and "csv (.csv), json (.json)" in proc.stderr, proc.stderr
        assert not (tmp_path / name).exists() and "Traceback" not in proc.stderr
    proc = cdpr_process("export", str(good), "-o", str(tmp_path / "d.json"), "-f", "csv")
    assert proc.returncode == 2 and "suffix" in proc.stderr
    proc = cdpr_process("export", str(good), "-o", str(tmp_path / "d.txt"), "-f", "csv")
    assert proc.returncode == 0, proc.stderr
