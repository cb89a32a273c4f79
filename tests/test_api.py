"""The public Python API, used as a researcher would: ``import cdpr_cli as cdpr`` only.

Every check is against something outside the API: the YAML file, the ``cdpr`` command's
output and files, the HDF5 file read with h5py, the definitions of the metrics. Runs are
short (1 s of case 1, 1,001 samples); everything is written under ``tmp_path``.
"""

from __future__ import annotations

import csv
import io
import json
import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pandas as pd
import pytest
import yaml

import cdpr_cli as cdpr

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
SHORT = {"simulation.duration": 1.0}


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """The ``cdpr`` command, in a fresh interpreter."""
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=600)


@pytest.fixture(scope="module")
def short() -> cdpr.Scenario:
    return cdpr.load("case1").with_(**SHORT)


@pytest.fixture(scope="module")
def mem_run(short: cdpr.Scenario) -> cdpr.Run:
    return cdpr.simulate(short)


# --- import cost ---------------------------------------------------------------------------------


def test_import_is_cheap_and_names_are_there() -> None:
    code = ("import sys, cdpr_cli as cdpr\n"
            "heavy = sorted(m for m in sys.modules if m.split('.')[0] in\n"
            "               ('numpy', 'scipy', 'numba', 'h5py', 'matplotlib', 'pandas'))\n"
            "print('HEAVY', heavy)\n"
            "print('NAMES', all(n in dir(cdpr) for n in [*cdpr.__all__, 'open']))\n"
            "from cdpr_cli import *\n"
            "print('OPEN', open is __builtins__.open if hasattr(__builtins__, 'open') "
            "else open is __builtins__['open'])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=True)
    assert "HEAVY []" in out.stdout and "NAMES True" in out.stdout and "OPEN True" in out.stdout


def test_unknown_attribute_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'simulat'"):
        cdpr.simulat  # noqa: B018


def test_workspace_and_controllers_stay_functions_after_their_subpackages_load() -> None:
    # the subpackages cdpr_cli/workspace/ and cdpr_cli/controllers/ share the names
    code = ("import cdpr_cli as cdpr\n"
            "import cdpr_cli.workspace.grid, cdpr_cli.controllers.registry\n"
            "import cdpr_cli.workspace.grid as g\n"
            "from cdpr_cli.workspace import grid\n"
            "assert g is grid and cdpr_cli.workspace.grid is grid\n"
            "assert callable(cdpr.workspace) and cdpr.workspace.__name__ == 'workspace'\n"
            "assert sorted(cdpr.controllers()) == ['ctc', 'mpc', 'none', 'smc']\n"
            "import inspect; assert 'resolution' in inspect.signature(cdpr.workspace).parameters\n"
            "print('ok')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert out.stdout.strip() == "ok", out.stderr


# --- scenarios -----------------------------------------------------------------------------------


def test_load_reads_the_file_and_bundled_names() -> None:
    raw = yaml.safe_load(CASE1.read_text())
    s = cdpr.load("case1")
    assert s == cdpr.load(CASE1)
    assert s.name == raw["name"]
    assert s.get("robot.platform.mass") == raw["robot"]["platform"]["mass"]
    assert s.get("robot.cables.3.base") == raw["robot"]["cables"][3]["base"]
    assert s.n_cables == len(raw["robot"]["cables"])
    assert s.to_dict()["allocator"]["method"] == raw["allocator"]["method"] == s.allocator


def test_with_returns_a_changed_copy_and_leaves_the_original() -> None:
    s = cdpr.load("case1")
    t = s.with_(**{"robot.platform.mass": 30, "allocator.method": "nullspace"})
    assert t.get("robot.platform.mass") == 30 and t.allocator == "nullspace"
    assert s.get("robot.platform.mass") == 10.0 and s.allocator == "bvls"
    assert t.overrides == ("robot.platform.mass=30", "allocator.method=nullspace")
    assert t.with_(seed=4).get("seed") == 4
    assert t.with_({"robot.cables.0.base": np.array([0.0, 2.0, 0.5])}).get(
        "robot.cables.0.base") == [0.0, 2.0, 0.5]
    with pytest.raises(AttributeError):
        s.name = "other"  # type: ignore[misc]
    with pytest.raises(AttributeError):
        s._loaded = None  # type: ignore[assignment]


def test_scenario_pickles_and_copies() -> None:
    import copy
    import pickle

    s = cdpr.load("case1").with_(seed=3)
    for other in (pickle.loads(pickle.dumps(s)), copy.copy(s), copy.deepcopy(s)):
        assert other == s and other.get("seed") == 3 and other.overrides == ("seed=3",)


@pytest.mark.parametrize("change", [{"robot.platform.mass": -3},
                                    {"simulation.dtt": 0.1},
                                    {"robot.cables.9.base": [0, 0, 0]}])
def test_with_errors_are_the_cli_set_errors(change: dict[str, Any], tmp_path: Path) -> None:
    with pytest.raises(cdpr.ScenarioError) as info:
        cdpr.load("case1").with_(change)
    assert all(i.file == "--set" for i in info.value.issues)
    ((key, value),) = change.items()
    out = cli("run", "case1", "--set", f"{key}={json.dumps(value)}", "-o",
              str(tmp_path / "x.h5"), cwd=tmp_path)
    assert out.returncode == 2
    assert out.stderr == f"error: {info.value}\n"


def test_load_errors_are_the_cli_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(CASE1.read_text().replace("mass: 10.0", "mass: -1.0"))
    with pytest.raises(cdpr.ScenarioError) as info:
        cdpr.load(bad)
    assert info.value.issues[0].line > 0  # a position in the file
    out = cli("validate", "--no-preflight", str(bad), cwd=tmp_path)
    assert f"{info.value}" in out.stderr


# --- simulate / run / open -----------------------------------------------------------------------


def test_simulate_equals_the_cli_results_file(mem_run: cdpr.Run, tmp_path: Path) -> None:
    out = cli("run", "case1", "--set", "simulation.duration=1.0", "-q", "-o",
              str(tmp_path / "cli.h5"), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    with h5py.File(tmp_path / "cli.h5", "r") as f:
        assert mem_run.status == f.attrs["status"] == "complete"
        assert mem_run.n_samples == f.attrs["n_samples"] == 1001
        np.testing.assert_array_equal(mem_run.time, f["time"][()])
        np.testing.assert_array_equal(mem_run.pose, f["state/pose"][()])
        np.testing.assert_array_equal(mem_run.reference, f["reference/pose"][()])
        np.testing.assert_array_equal(mem_run.velocity, f["state/velocity"][()])
        np.testing.assert_array_equal(mem_run.wrench, f["control/wrench"][()])
        np.testing.assert_array_equal(mem_run.tensions.requested, f["tension/requested"][()])
        np.testing.assert_array_equal(mem_run.tensions.applied, f["tension/applied"][()])
        np.testing.assert_array_equal(mem_run.feasible, f["allocation/feasible"][()])
        np.testing.assert_array_equal(mem_run.metrics.rmse, f["metrics/rmse"][()])
        np.testing.assert_array_equal(mem_run.metrics.me, f["metrics/me"][()])
        assert mem_run.metrics.bound_violations == f["metrics/bound_violations"][()]
        np.testing.assert_array_equal(mem_run.tensions.max, f["robot/tension_max"][()])


def test_in_memory_attributes_are_the_files(mem_run: cdpr.Run, tmp_path: Path) -> None:
    out = cli("run", "case1", "--set", "simulation.duration=1.0", "-q", "-o",
              str(tmp_path / "cli.h5"), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    with h5py.File(tmp_path / "cli.h5", "r") as f:
        stored = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    machine = {"created", "versions"}  # when and with which libraries the file was written
    assert set(mem_run.attrs) == set(stored) - machine
    for key, value in mem_run.attrs.items():
        assert value == (stored[key].item() if hasattr(stored[key], "item") else stored[key]), key


def test_every_public_name_is_documented() -> None:
    text = (ROOT / "docs" / "python.md").read_text(encoding="utf-8")
    missing = [n for n in [*cdpr.__all__, "open"]
               if not n.startswith("_") and n != "kernels_cached" and f"`{n}" not in text
               and f"cdpr.{n}" not in text]
    assert not missing
    for name in ("Run", "WorkspaceMap", "Comparison", "Study", "Scenario", "Metrics"):
        cls = getattr(cdpr, name)
        members = [m for m in vars(cls) if not m.startswith("_")]
        assert [m for m in members if not any(f"{c}{m}" in text for c in "` .")] == [], name


def test_metrics_follow_their_definitions(mem_run: cdpr.Run) -> None:
    e = mem_run.pose - mem_run.reference
    np.testing.assert_allclose(mem_run.metrics.rmse, np.sqrt(np.mean(e * e, axis=0)),
                               rtol=1e-12, atol=1e-300)
    np.testing.assert_array_equal(mem_run.metrics.me, np.max(np.abs(e), axis=0))
    np.testing.assert_array_equal(mem_run.error, e)
    t = mem_run.tensions
    assert mem_run.metrics.bound_violations == int(
        np.sum(np.any((t.requested < t.min) | (t.requested > t.max), axis=1)))
    np.testing.assert_allclose(mem_run.time, np.arange(mem_run.n_samples) * mem_run.dt)


def test_to_pandas_equals_the_h5_datasets(short: cdpr.Scenario, tmp_path: Path) -> None:
    run = cdpr.run(short, tmp_path / "r.h5")
    assert run.path == tmp_path / "r.h5"
    df = run.to_pandas()
    with h5py.File(tmp_path / "r.h5", "r") as f:
        np.testing.assert_array_equal(df.index.to_numpy(), f["time"][()])
        for j, name in enumerate(("x", "y", "z", "phi_x", "phi_y", "phi_z")):
            np.testing.assert_array_equal(df[name].to_numpy(), f["state/pose"][:, j])
            np.testing.assert_array_equal(df[f"{name}_ref"].to_numpy(), f["reference/pose"][:, j])
        for i in range(f["tension/applied"].shape[1]):
            np.testing.assert_array_equal(df[f"tau_{i + 1}"].to_numpy(),
                                          f["tension/applied"][:, i])
        np.testing.assert_array_equal(df["solve_time"].to_numpy(), f["allocation/solve_time"][()])
    assert df.attrs["units"]["x"] == "m" and df.attrs["units"]["phi_x"] == "rad"


def test_simulate_and_run_give_the_same_frame(mem_run: cdpr.Run, short: cdpr.Scenario,
                                              tmp_path: Path) -> None:
    from_file = cdpr.open(cdpr.run(short, tmp_path / "r.h5").path or "")
    a, b = mem_run.to_pandas(), from_file.to_pandas()
    assert list(a.columns) == list(b.columns)
    timing = ["solve_time"]  # wall time, machine-dependent
    pd.testing.assert_frame_equal(a.drop(columns=timing), b.drop(columns=timing))
    assert a.attrs["units"] == b.attrs["units"]


def test_simulate_with_allocator_override(short: cdpr.Scenario) -> None:
    run = cdpr.simulate(short, allocator="nullspace")
    assert run.allocator == "nullspace" and run.label == "case1-nominal/nullspace"
    with pytest.raises(cdpr.UnknownNameError, match="unknown allocator 'bogus'; available: "):
        cdpr.simulate(short, allocator="bogus")


def test_ctrl_c_ends_simulate_cleanly() -> None:
    s = cdpr.load("case1").with_(**{"simulation.duration": 60.0})
    calls: list[int] = []

    def interrupt_after_first_chunk(done: int, total: int) -> None:
        calls.append(done)
        if done > 0 and len(calls) == 2:
            os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C, as a notebook's interrupt sends

    before = signal.getsignal(signal.SIGINT)  # Python's default, or a test runner's own
    run = cdpr.simulate(s, progress=interrupt_after_first_chunk)
    assert run.status == "interrupted"
    assert 0 < run.n_samples < run.n_planned == 60_001
    assert run.pose.shape == (run.n_samples, 6) and run.time[-1] < 60.0
    assert signal.getsignal(signal.SIGINT) is before  # restored


def test_ctrl_c_saves_the_run_file(tmp_path: Path) -> None:
    s = cdpr.load("case1").with_(**{"simulation.duration": 60.0})

    def interrupt(done: int, total: int) -> None:
        if done > 0:
            os.kill(os.getpid(), signal.SIGINT)

    run = cdpr.run(s, tmp_path / "long.h5", progress=interrupt)
    assert run.status == "interrupted" and run.path == tmp_path / "long.h5"
    with h5py.File(tmp_path / "long.h5", "r") as f:
        assert f.attrs["status"] == "interrupted"
        assert f["time"].shape == (run.n_samples,)


def test_simulate_outside_the_main_thread(short: cdpr.Scenario,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    import threading

    runs: list[cdpr.Run] = []
    worker = threading.Thread(target=lambda: runs.append(cdpr.simulate(short, progress=True)))
    worker.start()
    worker.join(timeout=300)
    assert runs and runs[0].status == "complete"  # no signal handler there, nothing breaks
    assert "case1-nominal: 1,001/1,001 samples (100 %)" in capsys.readouterr().err


def test_open_errors_are_the_cli_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not hdf5")
    with pytest.raises(cdpr.ResultsFileError) as info:
        cdpr.open(bad)
    out = cli("compare", str(bad), cwd=tmp_path)
    assert out.returncode == 2
    assert out.stderr.splitlines()[0] == f"error: {info.value}"


def test_plots_are_the_report_figures(mem_run: cdpr.Run) -> None:
    from matplotlib.figure import Figure

    for kind in cdpr.Run.PLOT_KINDS:
        fig = mem_run.plot(kind)
        assert isinstance(fig, Figure) and fig.axes
    with pytest.raises(cdpr.UnknownNameError, match="unknown figure 'nope'"):
        mem_run.plot("nope")


def test_repr_html_is_a_summary(mem_run: cdpr.Run) -> None:
    page = mem_run._repr_html_()
    assert "case1-nominal/bvls" in page and "complete" in page and "<table" in page
    assert "in memory" in repr(mem_run)


# --- compare -------------------------------------------------------------------------------------


def test_compare_table_equals_the_cli_metrics_csv(short: cdpr.Scenario, tmp_path: Path) -> None:
    a = str(tmp_path / "a.h5")
    b = str(tmp_path / "b.h5")
    cdpr.run(short, a)
    cdpr.run(short, b, allocator="nullspace")
    out = cli("compare", a, b, "-o", str(tmp_path / "report"), "-q", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    comparison = cdpr.compare([a, b])
    expected = pd.read_csv(tmp_path / "report" / "metrics.csv", index_col="run")
    pd.testing.assert_frame_equal(comparison.table(), expected)
    assert comparison.to_csv() == (tmp_path / "report" / "metrics.csv").read_text()
    assert comparison.to_markdown() == out.stdout
    latex = cli("compare", a, b, "--format", "latex", cwd=tmp_path)
    assert comparison.to_latex() == latex.stdout
    with open(tmp_path / "report" / "metrics.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(comparison.labels) == [r["run"] for r in rows]


def test_compare_in_memory_runs_and_report(mem_run: cdpr.Run, short: cdpr.Scenario,
                                           tmp_path: Path) -> None:
    other = cdpr.simulate(short, allocator="nullspace")
    comparison = cdpr.compare([mem_run, other], labels=["BVLS", "NSM"])
    table = comparison.table()
    assert list(table.index) == ["BVLS", "NSM"]
    assert table.loc["BVLS", "rmse_z [m]"] == mem_run.metrics.rmse[2]
    assert table.loc["NSM", "me_x [m]"] == other.metrics.me[0]
    assert set(comparison.figures()) == set(cdpr.Run.PLOT_KINDS)
    page = comparison.report(tmp_path / "rep")
    assert page.is_file() and (tmp_path / "rep" / "cable_tensions.png").is_file()
    written = pd.read_csv(tmp_path / "rep" / "metrics.csv", index_col="run")
    pd.testing.assert_frame_equal(table, written)


def test_compare_refuses_runs_of_other_paths(mem_run: cdpr.Run) -> None:
    longer = cdpr.simulate(cdpr.load("case1").with_(**{"simulation.duration": 1.5}))
    with pytest.raises(cdpr.IncompatibleRunsError, match="duration differs"):
        cdpr.compare([mem_run, longer])


# --- allocation, kinematics, registries ----------------------------------------------------------


def test_allocate_and_kinematics_match_cdpr_kinematics(tmp_path: Path) -> None:
    pose = [1.0, 1.0, 1.5, 0.0, 0.0, 0.1]
    out = cli("kinematics", str(CASE1), "--pose", ",".join(map(str, pose)), "--format", "json",
              cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    s = cdpr.load(CASE1)
    ik = cdpr.kinematics.ik(s, pose)
    np.testing.assert_array_equal(ik.lengths, data["lengths"])
    np.testing.assert_array_equal(ik.W, data["W"])
    U = np.array(data["gravity_wrench"])
    for name in ("bvls", "nullspace", "pinv"):
        res = cdpr.allocate(name, ik.W, U, 0.0, 200.0)
        np.testing.assert_array_equal(res.tension, data["tensions"][name]["tension"])
        assert bool(res.feasible) == data["tensions"][name]["feasible"]
    batch = cdpr.allocate("bvls", np.stack([ik.W, ik.W]), np.stack([U, U]), 0.0, 200.0)
    assert batch.tension.shape == (2, 8) and batch.feasible.all()
    np.testing.assert_allclose(ik.W @ batch.tension[0], U, atol=1e-9)
    fk = cdpr.kinematics.fk(s, ik.lengths)
    assert fk.converged and fk.residual < 1e-9
    np.testing.assert_allclose(fk.pose, pose, atol=1e-8)


def test_allocate_errors() -> None:
    W = np.zeros((6, 8))
    with pytest.raises(cdpr.UnknownNameError, match="unknown allocator 'bogus'"):
        cdpr.allocate("bogus", W, np.zeros(6), 0, 1)
    with pytest.raises(cdpr.ScenarioError, match=r"allocator\.max_iter"):
        cdpr.allocate("bvls", W, np.zeros(6), 0, 1, max_iter="many")
    with pytest.raises(cdpr.UnsupportedRobotError, match="only with 8 cables"):
        cdpr.allocate("polygon", np.zeros((6, 7)), np.zeros(6), 0, 1)


def test_registries_list_what_the_cli_accepts(tmp_path: Path) -> None:
    out = cli("run", "case1", "--allocator", "bogus", "-o", str(tmp_path / "x.h5"), cwd=tmp_path)
    listed = out.stderr.strip().split("available: ")[1].split(", ")
    assert sorted(cdpr.allocators()) == listed
    assert all(isinstance(v, str) and v for v in cdpr.allocators().values())
    assert set(cdpr.controllers()) == {"smc", "ctc", "none", "mpc"}
    assert set(cdpr.plants()) == {"paper", "rigid_body"}


# --- workspace -----------------------------------------------------------------------------------


def test_workspace_volume_equals_the_cli(tmp_path: Path) -> None:
    out = cli("workspace", str(CASE1), "--resolution", "0.25", "-o", str(tmp_path / "ws.h5"),
              cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    line = next(x for x in out.stdout.splitlines() if x.startswith("feasible volume:"))
    wmap = cdpr.workspace(cdpr.load(CASE1), resolution=0.25)
    assert f"feasible volume: {wmap.volume:.6g} m^3" in line
    df = wmap.to_pandas()
    assert len(df) == wmap.x.size * wmap.y.size * wmap.z.size
    cell = np.prod([np.diff(a[:2])[0] for a in (wmap.x, wmap.y, wmap.z)])
    assert df["feasible"].sum() * cell == pytest.approx(wmap.volume, rel=1e-12)
    with h5py.File(tmp_path / "ws.h5", "r") as f:
        np.testing.assert_array_equal(f["margin"][()], wmap.margin)
        np.testing.assert_array_equal(f["feasible_all"][()], wmap.feasible)
        np.testing.assert_array_equal(f["axes/x"][()], wmap.x)
    saved = wmap.save(tmp_path / "api.h5")
    assert saved.is_file()
    assert wmap.plot("slices").axes and wmap.plot("region").axes


def test_workspace_bounds_and_orientations_equal_the_cli_flags(tmp_path: Path) -> None:
    out = cli("workspace", str(CASE1), "--resolution", "0.2", "--bounds",
              "0.4,0.4,0.5,1.6,1.6,3.5", "--orientations", "0,0,0;0,0,0.2", "-o",
              str(tmp_path / "ws.h5"), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    lower, upper = (0.4, 0.4, 0.5), (1.6, 1.6, 3.5)
    for bounds in ((lower, upper), [*lower, *upper], {"min": lower, "max": upper}):
        wmap = cdpr.workspace("case1", resolution=0.2, bounds=bounds,
                              orientations=[[0, 0, 0], [0, 0, 0.2]])
        assert f"feasible volume: {wmap.volume:.6g} m^3" in out.stdout
        assert wmap.margin.shape[0] == 2 and wmap.x[0] > 0.4 and wmap.z[-1] < 3.5
        with h5py.File(tmp_path / "ws.h5", "r") as f:
            np.testing.assert_array_equal(f["margin"][()], wmap.margin)


def test_workspace_options_are_validated_as_set(tmp_path: Path) -> None:
    with pytest.raises(cdpr.ScenarioError) as info:
        cdpr.workspace("case1", resolution=-1)
    out = cli("workspace", str(CASE1), "--set", "workspace.resolution=-1", "-o",
              str(tmp_path / "ws.h5"), cwd=tmp_path)
    assert out.stderr == f"error: {info.value}\n"


def test_workspace_interference_criterion_equals_the_cli(tmp_path: Path) -> None:
    """The options the command has (criterion joined by +, nodes grid) give the command's
    map; with 6 cm cables the tilted IPAnema 2 fails each constraint somewhere."""
    robot = str(ROOT / "scenarios" / "robots" / "ipanema2.yaml")
    out = cli("workspace", robot, "--criterion", "wrench_feasible+interference_free",
              "--grid", "nodes", "--resolution", "1.0", "--orientations", "0.3,-0.3,0.1",
              "--set", "robot.cable_diameter=0.06", "-o", str(tmp_path / "ws.h5"),
              cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    wmap = cdpr.workspace(cdpr.load(robot).with_(**{"robot.cable_diameter": 0.06}),
                          criterion="wrench_feasible+interference_free", grid="nodes",
                          resolution=1.0, orientations=[[0.3, -0.3, 0.1]])
    assert wmap.criterion == "wrench_feasible+interference_free"
    assert f"feasible volume: {wmap.volume:.6g} m^3" in out.stdout
    with h5py.File(tmp_path / "ws.h5", "r") as f:
        np.testing.assert_array_equal(f["fails"][()], wmap.fails)
        np.testing.assert_array_equal(f["clearance"][()], wmap.clearance)
        np.testing.assert_array_equal(f["axes/x"][()], wmap.x)
    assert wmap.x[0] == -4.0 and wmap.x[-1] == 4.0  # nodes: the bounds included
    for bit in (1, 8):
        assert np.any(wmap.fails & bit)
    assert np.any(wmap.fails == 0)


def test_workspace_path_check() -> None:
    wmap = cdpr.workspace("case1", resolution=0.5, path=True)
    assert wmap.path is not None and wmap.path.all_feasible
    assert wmap.path.margin.shape == wmap.path.time.shape
    assert wmap.plot("path").axes


# --- sweeps --------------------------------------------------------------------------------------


def test_sweep_summary_equals_the_cli_sweep(tmp_path: Path) -> None:
    s = cdpr.load(CASE1).with_(**{"simulation.duration": 0.5})
    study = cdpr.sweep(s, grid={"robot.platform.mass": [10.0, 12.0]}, store="metrics",
                       output=tmp_path / "api")
    out = cli("sweep", str(CASE1), "--set", "simulation.duration=0.5", "-p",
              "robot.platform.mass=10.0,12.0", "--store", "metrics", "-j", "1",
              "-o", str(tmp_path / "cli"), "--no-report", "-q", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "api" / "summary.csv").read_bytes() == \
        (tmp_path / "cli" / "summary.csv").read_bytes()
    summary = study.summary
    expected = pd.read_csv(io.StringIO((tmp_path / "cli" / "summary.csv").read_text()),
                           keep_default_na=False, na_values=[""])
    pd.testing.assert_frame_equal(summary, expected)
    with h5py.File(tmp_path / "api" / "summary.h5", "r") as f:
        np.testing.assert_array_equal(summary["rmse_z"].to_numpy(), f["rmse_z"][()])
    assert list(summary["robot.platform.mass"]) == [10.0, 12.0]
    assert study.done == 2 and study.failed == 0 and not study.interrupted
    assert study.keys == ["robot.platform.mass"]
    assert study.to_markdown() + "\n" == out.stdout  # the table `cdpr sweep` prints
    reopened = cdpr.Study(tmp_path / "cli")  # a folder `cdpr sweep` wrote
    pd.testing.assert_frame_equal(reopened.summary, summary)
    assert reopened.done == 2 and not reopened.interrupted


def test_sweep_full_store_opens_cases(tmp_path: Path) -> None:
    s = cdpr.load(CASE1).with_(**{"simulation.duration": 0.5})
    study = cdpr.sweep(s, grid={"allocator.method": ["bvls", "nullspace"]},
                       output=tmp_path / "full")
    runs = [study.open(i) for i in range(2)]
    assert [r.allocator for r in runs] == ["bvls", "nullspace"]
    assert runs[0].metrics.rmse[2] == study.summary.loc[0, "rmse_z"]
    with pytest.raises(cdpr.ScenarioError):
        cdpr.sweep(s, grid={"robot.platform.mass": [-1.0]}, output=tmp_path / "bad")


# --- typing -------------------------------------------------------------------------------------


@pytest.mark.slow
def test_public_modules_pass_mypy_strict(tmp_path: Path) -> None:
    """``mypy --strict`` on the public modules (the modules they import are analysed for
    the types they export, their own findings not reported); the cache goes to tmp_path."""
    public = [str(ROOT / "cdpr_cli" / name) for name in
              ("__init__.py", "api.py", "results.py", "kinematics.py")]
    r = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--follow-imports=silent",
                        "--cache-dir", str(tmp_path / "mypy"), *public], capture_output=True,
                       text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "Success: no issues found in 4 source files" in r.stdout
