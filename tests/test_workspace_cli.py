"""``cdpr workspace``: flags, HDF5 layout, plots, ``--path``, bad input (exit 2, positions)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from cdpr_cli.cli.app import app

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
COGIRO = ROOT / "scenarios" / "cogiro.yaml"
ISSUE_LINE = re.compile(r"^(?:error: )?(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): "
                        r"(?P<path>[\w.]+): (?P<msg>.+)$")


def run(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(app, ["workspace", *args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return result.exit_code, result.stdout, result.stderr


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_map_layout_and_summary(tmp_path: Path) -> None:
    out = tmp_path / "ws.h5"
    code, stdout, stderr = run(str(CASE1), "--resolution", "0.2", "-o", str(out),
                               "--orientations", "0,0,0;0,0,0.2;0,0,-0.2",
                               "--wrench-box", "2,2,2,0.2,0.2,0.2")
    assert code == 0, stderr
    assert "feasible volume:" in stdout and "m^3" in stdout
    assert re.search(r"margin \[N\].*min -?\d.*median -?\d.*max -?\d", stdout)
    assert [p.name for p in tmp_path.iterdir()] == ["ws.h5"]  # no temporary file left
    with h5py.File(out, "r") as f:
        assert f.attrs["format"] == "cdpr-workspace"
        assert f.attrs["format_version"] == 1
        assert f.attrs["cdpr_version"]
        nx, ny, nz = (f[f"axes/{a}"].shape[0] for a in "xyz")
        assert (nx, ny, nz) == (10, 10, 20)
        np.testing.assert_allclose(f["axes/x"][:], np.arange(10) * 0.2 + 0.1)
        assert f["orientations"].shape == (3, 3)
        np.testing.assert_allclose(f["orientations"][2], [0, 0, -0.2])
        assert f["wrench_set"].shape == (64, 6)
        np.testing.assert_allclose(f["wrench_set"].attrs["centre"], [0, 0, 98.0, 0, 0, 0])
        assert f["feasible"].shape == (3, nx, ny, nz) and f["feasible"].dtype == bool
        assert f["feasible_all"].shape == (nx, ny, nz)
        assert f["margin"].dtype == np.float64
        assert f["margin"].attrs["units"].startswith("N (moment rows divided by L")
        margin, feasible = f["margin"][:], f["feasible"][:]
        assert np.array_equal(feasible, margin >= 0)
        assert np.array_equal(f["feasible_all"][:], feasible.all(axis=0))
        assert f["scenario"][()].decode() == CASE1.read_text(encoding="utf-8")
        s = f["summary"].attrs
        assert s["feasible_volume"] == pytest.approx(s["n_feasible"] * 0.2**3)
        assert s["feasible_fraction"] == pytest.approx(f["feasible_all"][:].mean())
        worst = margin.min(axis=0)
        assert s["margin_min"] == worst.min() and s["margin_max"] == worst.max()
        assert s["margin_median"] == pytest.approx(np.median(worst))

        def every(group: h5py.Group) -> list[h5py.Dataset]:
            items: list[h5py.Dataset] = []
            group.visititems(lambda _, obj: items.append(obj)
                             if isinstance(obj, h5py.Dataset) else None)
            return items

        missing = [d.name for d in every(f) if "units" not in d.attrs]
        assert missing == []
    # more orientations can only shrink the region; the wrench box too
    code, _, _ = run(str(CASE1), "--resolution", "0.2", "-o", str(tmp_path / "b.h5"))
    assert code == 0
    with h5py.File(out, "r") as a, h5py.File(tmp_path / "b.h5", "r") as b:
        assert not np.any(a["feasible_all"][:] & ~b["feasible_all"][:])
        assert a["summary"].attrs["n_feasible"] < b["summary"].attrs["n_feasible"]


def test_default_output_bounds_and_closure(tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = run(str(CASE1), "--resolution", "0.25", "--bounds",
                               "0.5,0.5,1,1.5,1.5,3", "--criterion", "wrench_closure")
    assert code == 0, stderr
    out = tmp_path / "results" / "ws-case1-nominal.h5"
    assert out.exists()
    assert "bounds from --bounds" in stdout
    with h5py.File(out, "r") as f:
        assert f.attrs["criterion"] == "wrench_closure"
        np.testing.assert_allclose(f["axes/x"][:], [0.625, 0.875, 1.125, 1.375])
        assert f["margin"].attrs["units"].startswith("1 ")
        # case 1 is fully constrained (cables below and above): closure everywhere inside
        assert f["feasible_all"][:].all()


def test_section_and_set_override(tmp_path: Path) -> None:
    text = CASE1.read_text(encoding="utf-8") + (
        "workspace:\n  resolution: 0.5\n  orientations: [[0, 0, 0], [0.1, 0, 0]]\n")
    path = write(tmp_path, "s.yaml", text)
    code, _, stderr = run(str(path), "-o", str(tmp_path / "a.h5"))
    assert code == 0, stderr
    with h5py.File(tmp_path / "a.h5", "r") as f:
        assert f["margin"].shape == (2, 4, 4, 8)
    # a flag overrides the section, --set too
    code, _, stderr = run(str(path), "-o", str(tmp_path / "b.h5"), "--resolution", "1",
                          "--set", "workspace.orientations=[[0,0,0]]")
    assert code == 0, stderr
    with h5py.File(tmp_path / "b.h5", "r") as f:
        assert f["margin"].shape == (1, 2, 2, 4)


@pytest.mark.parametrize(("args", "file", "path", "words"), [
    (["--resolution", "-1"], "--resolution", "workspace.resolution", "> 0"),
    (["--resolution", "abc"], "--resolution", "workspace.resolution", "numbers"),
    (["--bounds", "1,2,3"], "--bounds", "workspace.bounds", "6 comma-separated"),
    (["--bounds", "0,0,0,1,1,-1"], "--bounds", "workspace.bounds", "below max"),
    (["--orientations", "0,0;0,0,1"], "--orientations", "workspace.orientations", "3 comma"),
    (["--wrench-box", "1,1,1,1,1,-1"], "--wrench-box", "workspace.wrench_box", ">= 0"),
    (["--criterion", "closure"], "--criterion", "workspace.criterion", "wrench_closure"),
    (["--jobs", "0"], "--jobs", "jobs", ">= 1"),
    (["--resolution", "0.0001"], "--resolution", "workspace.resolution", "limit"),
    (["--set", "workspace.resolution=-2"], "--set", "workspace.resolution", "> 0"),
    (["--set", "workspace.criterion=x"], "--set", "workspace.criterion", "wrench_feasible"),
])
def test_bad_flags_exit_2(tmp_path: Path, args: list[str], file: str, path: str,
                          words: str) -> None:
    code, stdout, stderr = run(str(CASE1), "-o", str(tmp_path / "x.h5"), *args)
    assert code == 2
    assert stdout == ""
    m = ISSUE_LINE.match(stderr.splitlines()[0])
    assert m, stderr
    assert (m["file"], m["path"]) == (file, path)
    assert words in m["msg"]
    assert "Traceback" not in stderr
    assert not (tmp_path / "x.h5").exists()


def test_bad_sections_have_file_line_col(tmp_path: Path) -> None:
    text = CASE1.read_text(encoding="utf-8") + "workspace:\n  resolution: -0.1\n  colour: red\n"
    path = write(tmp_path, "bad.yaml", text)
    code, stdout, stderr = run(str(path))
    assert code == 2 and stdout == ""
    lines = [ISSUE_LINE.match(line) for line in stderr.splitlines()]
    got = [(m["file"], int(m["line"]), m["path"]) for m in lines if m]
    n = len(text.splitlines())
    assert (str(path), n - 1, "workspace.resolution") in got
    assert (str(path), n, "workspace.colour") in got
    # no frame and no bounds: the error points at the robot section
    text = CASE1.read_text(encoding="utf-8").replace("  frame: [2.0, 2.0, 4.0]", "")
    path = write(tmp_path, "noframe.yaml", text)
    code, _, stderr = run(str(path))
    assert code == 2
    m = ISSUE_LINE.match(stderr.splitlines()[0])
    assert m, stderr
    robot_line = text.splitlines().index("robot:") + 1
    assert (m["file"], int(m["line"]), m["path"]) == (str(path), robot_line, "robot.frame")
    assert "--bounds" in m["msg"]
    code, _, stderr = run(str(path), "--bounds", "0,0,0,2,2,4", "--resolution", "0.5",
                          "-o", str(tmp_path / "nf.h5"))
    assert code == 0, stderr
    code, _, stderr = run(str(tmp_path / "missing.yaml"))
    assert code == 2 and "no such file" in stderr


def test_path_feasible_on_case1_and_infeasible_when_heavy(tmp_path: Path) -> None:
    out = tmp_path / "p.h5"
    code, stdout, stderr = run(str(CASE1), "--path", "--resolution", "0.5", "-o", str(out))
    assert code == 0, stderr
    assert "path: 20,001 samples, feasible at every sample" in stdout
    with h5py.File(out, "r") as f:
        t = f["path/time"][:]
        assert t.shape == (20001,) and t[1] == pytest.approx(0.001)
        U = f["path/wrench"][:]
        np.testing.assert_allclose(U[0], [0, 0, 98.0, 0, 0, 0], atol=1e-12)  # at rest
        assert f["path/margin"].attrs["units"].startswith("N")
        assert f["path"].attrs["feasible"]
        assert f["path"].attrs["min_margin"] == pytest.approx(f["path/margin"][:].min())
    # 40 kg cannot be held with 200 N cables on the whole circle (first at t = 9.185 s)
    code, stdout, stderr = run(str(CASE1), "--path", "--resolution", "0.5", "-o", str(out),
                               "--set", "robot.platform.mass=40")
    assert code == 1, stderr
    m = re.search(r"INFEASIBLE at [\d,]+ samples, first at t = ([\d.]+) s; min margin "
                  r"(-[\d.e+-]+) N at t = ([\d.]+) s", stdout)
    assert m, stdout
    with h5py.File(out, "r") as f:
        first = float(m[1])
        assert first == pytest.approx(9.185)
        feas = f["path/feasible"][:]
        assert f["path/time"][np.argmin(feas)] == pytest.approx(first, abs=1e-6)
        assert not f["path"].attrs["feasible"]


def test_path_check_agrees_with_lp() -> None:
    from cdpr_cli.model.geometry import wrench_matrices
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.workspace import oracle
    from cdpr_cli.workspace.path import check_path
    from cdpr_cli.workspace.robot import WorkspaceRobot

    for over in ((), ("robot.platform.mass=25",)):
        sc = load_scenario(ROOT / "scenarios" / "case2.yaml", over).model
        rob = WorkspaceRobot.from_scenario(sc)
        chk = check_path(sc, rob)
        idx = np.arange(0, chk.time.size, 97)
        Ws = wrench_matrices(chk.pose[idx], rob.base, rob.platform)
        lp = np.array([oracle.lp_feasible(W, u, rob.tension_min, rob.tension_max)
                       for W, u in zip(Ws, chk.wrench[idx], strict=True)])
        outside = np.abs(chk.margin[idx]) > chk.tolerance
        assert not np.any(chk.feasible[idx] & ~lp)
        assert np.array_equal(chk.feasible[idx][outside], lp[outside])
    # U = A Xdd + Q Xd - P - H: case 2's disturbances enter with a minus sign
    from cdpr_cli.plant.disturbance import deterministic_wrench

    H = deterministic_wrench(sc, chk.time[:3])
    assert np.any(H != 0)
    static = -np.array([0, 0, -9.8 * 25, 0, 0, 0])
    np.testing.assert_allclose(chk.wrench[0], static - H[0], atol=1e-9)


def test_plots_are_written_and_reproducible(tmp_path: Path) -> None:
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.workspace.grid import build_grid, compute_map
    from cdpr_cli.workspace.path import check_path
    from cdpr_cli.workspace.plots import path_figure, save_figure, slices_figure, write_plots
    from cdpr_cli.workspace.robot import WorkspaceRobot

    sc = load_scenario(CASE1).model
    rob = WorkspaceRobot.from_scenario(sc)
    wmap = compute_map(rob, build_grid((0, 0, 0), (2, 2, 4), 0.2), [(0, 0, 0)])
    chk = check_path(sc, rob)
    frame = ((0, 0, 0), (2, 2, 4))
    files = write_plots(tmp_path / "a", wmap, rob, frame=frame, path_check=chk, title="t")
    assert sorted(p.name for p in files) == [
        "feasible_3d.png", "path.png", "slices_x.png", "slices_y.png", "slices_z.png"]
    assert all(p.stat().st_size > 10_000 for p in files)
    # byte-identical output, PNG and SVG
    for name, make in (("z", lambda: slices_figure(wmap, rob, "z")),
                       ("path", lambda: path_figure(chk, rob, frame))):
        a = save_figure(make(), tmp_path / f"{name}-1", ("png", "svg"))
        b = save_figure(make(), tmp_path / f"{name}-2", ("png", "svg"))
        for pa, pb in zip(a, b, strict=True):
            assert pa.read_bytes() == pb.read_bytes(), pa.name
    code, _, stderr = run(str(CASE1), "--resolution", "0.4", "-o", str(tmp_path / "c.h5"),
                          "--plots", str(tmp_path / "c"))
    assert code == 0, stderr
    assert sorted(p.name for p in (tmp_path / "c").iterdir()) == [
        "feasible_3d.png", "slices_x.png", "slices_y.png", "slices_z.png"]


def test_command_module_imports_no_heavy_packages() -> None:
    code = ("import sys, cdpr_cli.cli.workspace, cdpr_cli.workspace; "
            "print(sorted(m for m in ('numba', 'h5py', 'matplotlib', 'scipy') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=True)
    assert out.stdout.strip() == "[]"


def test_real_command_line_has_no_traceback(tmp_path: Path) -> None:
    out = subprocess.run([sys.executable, "-m", "cdpr_cli", "workspace", str(CASE1),
                          "--bounds", "0,0,0"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    assert out.stderr.startswith("error: --bounds:0:0: workspace.bounds:")
    assert "Traceback" not in out.stderr
    out = subprocess.run([sys.executable, "-m", "cdpr_cli", "workspace", str(COGIRO),
                          "--resolution", "1", "--jobs", "2", "-o", str(tmp_path / "g.h5")],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "workspace of cogiro" in out.stdout
