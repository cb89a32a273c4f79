"""Shared fixtures: the paper's robot (case 1) as arrays, scenario paths."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="session")
def case1_path() -> Path:
    return SCENARIOS / "case1.yaml"


@pytest.fixture(scope="session")
def case2_path() -> Path:
    return SCENARIOS / "case2.yaml"


@pytest.fixture(scope="session")
def robot() -> dict[str, np.ndarray]:
    """Base points (world, m) and platform points (platform frame, m) of case 1."""
    from cdpr_cli.model.robot import robot_arrays
    from cdpr_cli.scenario.loader import load_scenario

    return robot_arrays(load_scenario(SCENARIOS / "case1.yaml").model)


@pytest.fixture(scope="session")
def cogiro() -> dict[str, np.ndarray]:
    """The CoGiRo preset (scenarios/cogiro.yaml) as arrays, like ``robot``."""
    from cdpr_cli.model.robot import robot_arrays
    from cdpr_cli.scenario.loader import load_scenario

    return robot_arrays(load_scenario(SCENARIOS / "cogiro.yaml").model)
