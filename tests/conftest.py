"""Shared fixtures: the paper's robot (case 1) as arrays, scenario paths."""

from __future__ import annotations

import os
import signal
import tempfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

# The kernel cache (and every child `cdpr` the tests start) goes under the temporary
# folder, not the home folder: tests write nowhere else. It is kept between sessions
# (still keyed by the package's sources, see cdpr_cli._kernel_cache_dir) so that the
# quick loop does not recompile; a user's own NUMBA_CACHE_DIR or XDG_CACHE_HOME wins.
if "NUMBA_CACHE_DIR" not in os.environ and "XDG_CACHE_HOME" not in os.environ:
    os.environ["XDG_CACHE_HOME"] = os.path.join(tempfile.gettempdir(),
                                                f"cdpr-tests-{os.getuid()}")

# pytest-xdist's workers ignore SIGINT, and a child process inherits an ignored signal: the
# tests that press Ctrl-C on a child `cdpr` need Python's own handler back in the worker.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    try:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    except ValueError:  # not the main thread: nothing to restore here
        pass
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
