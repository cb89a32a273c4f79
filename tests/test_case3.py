"""scenarios/case3.yaml: the tension bounds bind. BVLS stays within [0, 200] N and keeps
tracking; the null-space method's requests leave the bounds, are clipped, and it loses
the orientation. The reference path is wrench-feasible at every sample (so this is the
allocator's doing, not an impossible task)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cdpr_cli.scenario.loader import load_scenario
from cdpr_cli.sim.runner import simulate_in_memory
from cdpr_cli.workspace.path import check_path

CASE3 = Path(__file__).resolve().parents[1] / "scenarios" / "case3.yaml"


def test_reference_path_is_wrench_feasible() -> None:
    check = check_path(load_scenario(CASE3).model)
    assert np.all(check.margin >= 0.0)
    assert check.margin.min() > 1.0  # N: measured 2.9 N at t = 12 s, not on the boundary


@pytest.mark.parametrize("overrides", [[], ["seed=1"], ["simulation.model=rigid_body"]],
                         ids=["seed0", "seed1", "rigid_body"])
@pytest.mark.slow
def test_bvls_within_bounds_nullspace_clipped(overrides: list[str]) -> None:
    """Bounds (measured, seed 0): BVLS 0 requests out of bounds, 0 missed wrenches,
    rotation ME 4.4e-5 rad; null space 1932 clipped samples, rotation ME 0.23 rad. We
    require BVLS clean with ME < 1e-3 rad and the null space clipped on > 1000 samples
    with ME > 0.05 rad (> 50x BVLS)."""
    sc = load_scenario(CASE3, overrides).model
    bs, ba = simulate_in_memory(sc, allocator="bvls")
    ns, na = simulate_in_memory(sc, allocator="nullspace")
    assert bs.status == ns.status == "complete"
    assert bs.metrics["bound_violations"] == 0 and bs.metrics["infeasible_steps"] == 0
    assert bs.metrics["wrench_missed_steps"] == 0 and bs.metrics["clipped_steps"] == 0
    assert ba["tension_requested"].min() >= 0.0 and ba["tension_requested"].max() <= 200.0
    assert bs.metrics["me"][3:].max() < 1e-3
    assert ns.metrics["bound_violations"] > 1000 and ns.metrics["clipped_steps"] > 1000
    req = na["tension_requested"]
    assert req.min() < -10.0 and req.max() > 210.0
    assert ns.metrics["me"][3:].max() > 0.05
