"""Tests of cdpr_cli.report.figures: what is drawn (lines, labels, units), not pixels."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cdpr_cli.io.reader import RunResults, read_results
from cdpr_cli.report import figures as F

try:
    from test_io_reader import real_case1_runs, write_synthetic_results
except ImportError:  # tests/ imported as a package
    from tests.test_io_reader import real_case1_runs, write_synthetic_results

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> list[RunResults]:
    folder = tmp_path_factory.mktemp("figs")
    a = write_synthetic_results(folder / "a.h5", allocator="bvls", error_scale=1e-4)
    b = write_synthetic_results(folder / "b.h5", allocator="nullspace", error_scale=3e-4)
    return [read_results(a), read_results(b)]


@pytest.fixture(scope="module")
def real(tmp_path_factory: pytest.TempPathFactory) -> list[RunResults]:
    paths = real_case1_runs(tmp_path_factory)
    return [read_results(paths["bvls"]), read_results(paths["nullspace"])]


def _labels(ax: object) -> list[str]:
    return [ln.get_label() for ln in ax.lines if not ln.get_label().startswith("_")]  # type: ignore[attr-defined]


def _legend(fig: object) -> list[str]:
    legends = list(fig.legends) + [a.get_legend() for a in fig.axes if a.get_legend()]  # type: ignore[attr-defined]
    return [t.get_text() for lg in legends for t in lg.get_texts()]


@pytest.mark.parametrize(
    ("build", "units", "names"),
    [
        (F.translational_tracking, ["$x$ [m]", "$y$ [m]", "$z$ [m]"], (0, 1, 2)),
        (F.rotational_tracking, [r"$\phi_x$ [rad]", r"$\phi_y$ [rad]", r"$\phi_z$ [rad]"],
         (3, 4, 5)),
    ],
)
def test_tracking_figures(runs: list[RunResults], build: object, units: list[str],
                          names: tuple[int, ...]) -> None:
    fig = build(runs)  # type: ignore[operator]
    assert [a.get_ylabel() for a in fig.axes] == units
    assert fig.axes[-1].get_xlabel() == "t [s]"
    assert _legend(fig) == ["reference", "bvls", "nullspace",
                            "shaded: the stretch the inset magnifies"]
    for ax, j in zip(fig.axes, names, strict=True):
        assert _labels(ax) == ["bvls", "nullspace", "reference"]
        ref_line = ax.lines[2]
        assert ref_line.get_color() == "black" and ref_line.get_linestyle() == "--"
        # the reference drawn is the file's
        np.testing.assert_allclose(ref_line.get_ydata(), runs[0].reference_pose[:, j])
        (inset,) = ax.child_axes
        assert len(inset.lines) == 1 + len(runs)  # zero line and one deviation per run
        assert inset.get_ylabel().endswith(units[j - names[0]][-5:].strip())
        # the inset covers the largest deviation of any run
        worst = max(runs, key=lambda r: float(np.abs(r.error[:, j]).max()))
        k = int(np.argmax(np.abs(worst.error[:, j])))
        lo, hi = inset.get_xlim()
        assert lo <= worst.time[k] <= hi
        assert max(abs(v) for v in inset.get_ylim()) >= abs(float(worst.error[k, j]))


def test_inset_shows_micrometre_errors_of_a_real_run(real: list[RunResults]) -> None:
    fig = F.translational_tracking(real)
    inset = fig.axes[2].child_axes[0]
    lo, hi = inset.get_ylim()
    me = max(float(r.metrics["me"][2]) for r in real)
    assert hi - lo < 10 * me  # zoomed to the deviation, not to the 1.5 m motion


def test_path_3d(runs: list[RunResults]) -> None:
    fig = F.path_3d(runs)
    (ax,) = fig.axes
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x [m]", "y [m]", "z [m]")
    assert _labels(ax) == ["bvls", "nullspace", "reference"]
    assert {"start", "end"} <= set(_legend(fig))


def test_tracking_error_is_log_per_dof(runs: list[RunResults]) -> None:
    fig = F.tracking_error(runs)
    assert len(fig.axes) == 6
    assert all(ax.get_yscale() == "log" for ax in fig.axes)
    assert [ax.get_ylabel() for ax in fig.axes[:2]] == ["$|e_x|$ [m]", r"$|e_{\phi_x}|$ [rad]"]
    assert all(_labels(ax) == ["bvls", "nullspace"] for ax in fig.axes)
    assert _legend(fig) == ["bvls", "nullspace"]


def test_tracking_error_of_an_exactly_zero_dof_is_not_log(real: list[RunResults]) -> None:
    fig = F.tracking_error(real)  # y stays exactly on the reference in case 1
    y_axis = fig.axes[2]  # row-major 3 x 2 grid: x, phi_x, y, ...
    assert y_axis.get_ylabel() == "$|e_y|$ [m]"
    if all(np.all(r.error[:, 1] == 0) for r in real):
        assert y_axis.get_yscale() == "linear"
        assert any("zero" in t.get_text() for t in y_axis.texts)


def test_cable_tensions_draw_bounds_and_requests(runs: list[RunResults]) -> None:
    fig = F.cable_tensions(runs)
    axes = [a for a in fig.axes if a.get_visible()]
    assert len(axes) == 8
    assert [a.get_title(loc="left") for a in axes] == [f"cable {i}" for i in range(1, 9)]
    assert axes[0].get_ylabel() == "τ [N]" and axes[-1].get_xlabel() == "t [s]"
    for ax in axes:
        bounds = sorted(float(ln.get_ydata()[0]) for ln in ax.lines if ln.get_linestyle() == "-.")
        assert bounds == [0.0, 200.0]
        assert _labels(ax)[:2] == ["bvls", "nullspace"]
    # the synthetic nullspace run requests a negative tension on cable 3 only
    assert "nullspace requested" in _labels(axes[2])
    assert "nullspace requested" not in _labels(axes[0])
    assert "tension bounds" in _legend(fig)


def test_allocation_figures(runs: list[RunResults]) -> None:
    res = F.allocation_residual(runs)
    (ax,) = res.axes
    assert ax.get_yscale() == "log" and ax.get_ylabel() == "‖W τ − U‖ [N]"
    assert _labels(ax) == ["bvls", "nullspace", "tolerance 10⁻⁶(1 + ‖U‖)"]
    timing = F.allocation_time(runs)
    left, right = timing.axes
    assert left.get_ylabel() == "allocation time per step [µs]"
    assert right.get_xlabel() == "allocation time per step [µs]" and right.get_xscale() == "log"
    # median (solid) and p99 (dashed) of each run, from the file's metrics
    medians = sorted(ln.get_xdata()[0] for ln in right.lines if ln.get_linestyle() == "-")
    assert medians == pytest.approx(sorted(r.metrics["solve_time_median"] * 1e6 for r in runs))


def test_one_colour_per_run_in_every_figure(runs: list[RunResults]) -> None:
    figs = F.make_figures(runs)
    assert list(figs) == [spec.name for spec in F.FIGURES]
    for name, fig in figs.items():
        for ax in fig.axes:
            for line in ax.lines:
                label = line.get_label()
                for k, run_name in enumerate(("bvls", "nullspace")):
                    if label == run_name or label.startswith(f"{run_name} "):
                        assert line.get_color() == F.run_colour(k), (name, label)


def test_renders_are_byte_identical(runs: list[RunResults]) -> None:
    for build in (F.translational_tracking, F.path_3d):
        first, second = build(runs), build(runs)
        assert F.render(first, "png") == F.render(second, "png")
        svg = F.render(first, "svg")
        assert svg == F.render(second, "svg")
        assert b"<dc:date>" not in svg
        assert F.render(first, "png")[:8] == b"\x89PNG\r\n\x1a\n"


def test_save_figure_writes_png_and_svg(runs: list[RunResults], tmp_path: Path) -> None:
    paths = F.save_figure(F.allocation_residual(runs), tmp_path / "res")
    assert [p.name for p in paths] == ["res.png", "res.svg"]
    assert all(p.stat().st_size > 1000 for p in paths)
    with pytest.raises(ValueError, match="unsupported"):
        F.render(F.allocation_residual(runs), "gif")


def test_decimate_keeps_extremes() -> None:
    t = np.linspace(0.0, 1.0, 100_001)
    y = np.sin(40 * t)
    y[12_345] = 5.0
    tt, yy = F.decimate(t, y, max_points=2000)
    assert tt.size <= 2100 and yy.max() == 5.0 and yy.min() == y.min()
    assert tt[0] == 0.0 and tt[-1] == 1.0 and np.all(np.diff(tt) > 0)
    short_t, _ = F.decimate(t[:10], y[:10])
    assert short_t.size == 10


def test_no_pyplot_and_user_style_is_ignored(tmp_path: Path) -> None:
    a = write_synthetic_results(tmp_path / "a.h5")
    code = (
        "import sys, matplotlib as mpl\n"
        "mpl.rcParams['lines.linewidth'] = 9; mpl.rcParams['axes.grid'] = False\n"
        "from cdpr_cli.io.reader import read_results\n"
        "from cdpr_cli.report import figures as F\n"
        f"fig = F.translational_tracking([read_results({str(a)!r})])\n"
        "F.render(fig, 'png')\n"
        "assert 'matplotlib.pyplot' not in sys.modules\n"
        "assert fig.axes[0].lines[0].get_linewidth() == 1.3\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, env={"MPLBACKEND": "", "PATH": ""}, timeout=120)
    assert out.stdout.strip() == "ok", out.stderr


def test_identical_runs_say_so_in_the_legend(tmp_path: Path) -> None:
    """Two runs equal bit for bit (as BVLS and QP on case 3): the one drawn on top is
    labelled "qp = bvls", since it hides the other; different runs are not."""
    import shutil

    import h5py

    from cdpr_cli.io.reader import read_results
    from cdpr_cli.report import figures

    a = write_synthetic_results(tmp_path / "a.h5", n=201)
    b = tmp_path / "b.h5"
    shutil.copy(a, b)
    with h5py.File(b, "r+") as f:
        f.attrs["allocator"] = "qp"
    c = write_synthetic_results(tmp_path / "c.h5", allocator="nullspace", n=201)
    runs = [read_results(p) for p in (a, b, c)]
    for make in (figures.tracking_error, figures.cable_tensions, figures.path_3d):
        fig = make(runs)
        texts = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
        texts += [t.get_text() for ax in fig.axes if ax.get_legend()
                  for t in ax.get_legend().get_texts()]
        assert any(t.startswith("qp = bvls") for t in texts), (make.__name__, texts)
        assert not any("nullspace =" in t for t in texts), texts


def test_the_shaded_inset_stretch_is_in_the_legend(tmp_path: Path) -> None:
    from cdpr_cli.report import figures

    a = write_synthetic_results(tmp_path / "a.h5", n=401)
    fig = figures.translational_tracking([read_results(a)])
    texts = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    spans = [p for ax in fig.axes for p in ax.patches if p.get_label().startswith("shaded")]
    assert spans and "shaded: the stretch the inset magnifies" in texts, texts
