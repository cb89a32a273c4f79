"""Sweep reports: group table, failure rates, figures from a sweep with a diverging group."""

from __future__ import annotations

from pathlib import Path

from cdpr_cli.study.report import (
    failure_figure,
    figures,
    group_table,
    paired_differences,
    write_report,
)
from cdpr_cli.study.runner import execute, plan
from cdpr_cli.study.spec import load_sweep
from cdpr_cli.study.summary import read_summary


def test_paired_differences(case2_path: Path) -> None:
    man = {"name": "p", "grid": ["allocator.method"], "random": [], "n_cases": 5}

    def row(i: int, g: int, draw: int, status: str, rmse: float) -> dict[str, str]:
        r = {"index": str(i), "group": str(g), "draw": str(draw), "rep": "0",
             "allocator.method": "ab"[g], "status": status}
        r.update({f"rmse_{d}": str(rmse) for d in ("x", "y", "z", "phi_x", "phi_y", "phi_z")})
        return r

    rows = [row(0, 0, 0, "complete", 2.0), row(1, 0, 1, "complete", 4.0),
            row(2, 1, 0, "complete", 3.0), row(3, 1, 1, "complete", 3.0),
            row(4, 1, 2, "complete", 9.0)]  # draw 2 has no partner in group 0
    ((label, per_dof),) = paired_differences(man, rows)
    assert label == "method=b" and per_dof[0] == [0.5, -0.25] and per_dof[5] == [0.5, -0.25]


def test_report_of_a_sweep_with_failures(case2_path: Path, tmp_path: Path) -> None:
    sweep = tmp_path / "s.yaml"
    sweep.write_text(f"""schema_version: 1
name: rep
base: {case2_path}
set: {{simulation.duration: 0.5}}
grid:
  robot.platform.mass: [10, 1000]    # 1000 kg on 8 x 200 N cables falls: diverged
random:
  n: 3
  disturbances.0.amplitude.0: {{uniform: [0, 4]}}
""")
    execute(plan(load_sweep(sweep)), tmp_path / "out", jobs=1)
    man, rows = read_summary(tmp_path / "out")
    assert man["grid"] == ["robot.platform.mass"]
    assert man["random"] == ["disturbances.0.amplitude.0"]
    table = group_table(man, rows)
    assert "| mass=10 | 3 | 0 |" in table and "| mass=1000 | 3 | 3 | - |" in table
    figs = figures(man, rows)
    assert [n for n, _, _ in figs] == ["rmse_box", "me_box", "paired",
                                     "rmse_vs_disturbances-0-amplitude-0", "failures"]
    # the swept key's axis carries its unit (a disturbance force, N)
    assert figs[3][2].axes[0].get_xlabel() == "disturbances.0.amplitude.0 [N]"
    # the failure bars: 0 for mass=10, 1 (all diverged) for mass=1000
    ax = failure_figure(man, rows).axes[0]
    heights = [p.get_height() for p in ax.patches]
    assert heights[:2] == [0.0, 1.0] and heights[2:] == [0.0, 0.0]
    # the box plot has one box per group with complete cases (mass=1000 has none)
    box_ax = figs[0][2].axes[0]
    assert [t.get_text() for t in box_ax.get_xticklabels()] == ["mass=10"]
    page = write_report(tmp_path / "out")
    text = page.read_text()
    assert text.count("data:image/png;base64,") == 5
    assert "3 of 6" not in text and "6 of 6 cases" in text
    assert sorted(p.name for p in page.parent.glob("*.png")) == [
        "failures.png", "me_box.png", "paired.png", "rmse_box.png",
        "rmse_vs_disturbances-0-amplitude-0.png"]
