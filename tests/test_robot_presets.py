"""The robot presets in scenarios/robots/: made by the importer, paths feasible and tracked."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cdpr_cli.model.robot import robot_arrays
from cdpr_cli.scenario.loader import load_scenario, load_scenario_text
from cdpr_cli.sim.runner import simulate_in_memory
from cdpr_cli.workspace.path import check_path

ROOT = Path(__file__).resolve().parents[1]
PRESETS = ROOT / "scenarios" / "robots"
REF = PRESETS / "caspr"  # the CASPR model files the presets were imported from
# preset -> (CASPR folder, CASPR trajectory used or None)
ROBOTS = {"ipanema1": ("IPAnema_1", None), "ipanema2": ("IPAnema_2", "traj_y_up_slow"),
          "cogiro": ("CoGiRo", "long_stable"), "caroca": ("CAROCA", "traj_1")}


@pytest.mark.parametrize("preset", sorted(ROBOTS))
def test_preset_path_is_feasible_and_tracked(preset: str) -> None:
    sc = load_scenario(PRESETS / f"{preset}.yaml").model
    path = check_path(sc)
    assert path.all_feasible, path.summary()
    summary, _ = simulate_in_memory(sc)
    assert summary.status == "complete"
    assert summary.metrics["infeasible_steps"] == 0
    assert summary.metrics["bound_violations"] == 0
    assert np.max(summary.metrics["me"]) < 1e-4


@pytest.mark.parametrize("preset", sorted(ROBOTS))
def test_preset_is_what_the_importer_makes(preset: str) -> None:
    from cdpr_cli.importers.caspr import import_caspr

    folder, traj = ROBOTS[preset]
    d = REF / folder
    kwargs = {} if traj is None else {"trajectories": d / f"{folder}_trajectories.xml",
                                      "trajectory": traj}
    fresh = load_scenario_text(import_caspr(d / f"{folder}_bodies.xml",
                                            d / f"{folder}_cables.xml", **kwargs).text).model
    shipped = load_scenario(PRESETS / f"{preset}.yaml").model
    for key, want in robot_arrays(fresh).items():
        np.testing.assert_array_equal(robot_arrays(shipped)[key], want, err_msg=key)
    assert shipped.robot.frame == fresh.robot.frame
    if traj is not None:
        assert shipped.initial == fresh.initial
        assert shipped.trajectory == fresh.trajectory
