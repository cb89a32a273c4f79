"""The golden cases: every bundled scenario and every family on case 1, with the digests
of their full series and a decimated copy (``tests/golden.json``).

``python tests/golden.py`` rewrites ``tests/golden.json`` from the current code. Do that
only when a change of results is intended, and say why in the commit.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
GOLDEN = Path(__file__).with_name("golden.json")
DECIMATED = 41
"""Samples kept of every series for the 1e-12 comparison (evenly spaced, both ends)."""

SHORT = "simulation.duration=2"
ELASTIC = ["robot.cable_model={type: elastic}", "robot.winches={}", "simulation.substeps=4"]
ALLOCATORS = ("bvls", "nullspace", "pinv", "qp", "improved_closed_form", "puncture",
              "polygon", "optimally_safe", "min_max")


UNTIMED = frozenset({"solve_time"})
"""Series that measure wall time, not results: left out."""


def cases() -> dict[str, tuple[str, list[str]]]:
    """Case name -> (scenario path relative to ``scenarios/``, ``--set`` overrides)."""
    out: dict[str, tuple[str, list[str]]] = {}
    for path in sorted(SCENARIOS.glob("*.yaml")) + sorted((SCENARIOS / "robots").glob("*.yaml")):
        rel = str(path.relative_to(SCENARIOS))
        out[rel.removesuffix(".yaml")] = (rel, [])
    for method in ALLOCATORS:
        out[f"case1/{method}"] = ("case1.yaml", [SHORT, f"allocator.method={method}"])
    out["case1/rigid_body"] = ("case1.yaml", ["simulation.model=rigid_body"])
    out["case1/elastic"] = ("case1.yaml", [SHORT, *ELASTIC])
    out["case1/encoders"] = ("case1.yaml", ["sensing={type: encoders}"])
    out["case1/ctc"] = ("case1.yaml", ["controller={type: ctc, natural_frequency: 10}"])
    out["case1/model_error"] = ("case1.yaml", [
        "controller.model_error={mass_scale: 1.2, inertia_scale: 0.8, "
        "com_offset: [0.002, 0, -0.004], anchor_std: 0.002}", "seed=7"])
    # a larger error diverges after 0.3 s: the divergence path is kept too
    out["case1/model_error_diverged"] = ("case1.yaml", [
        "controller.model_error={mass_scale: 1.3, inertia_scale: 0.8, "
        "com_offset: [0.01, 0, -0.02], anchor_std: 0.005}", "seed=7"])
    out["case1/max_rate"] = ("case1.yaml", ["allocator={method: bvls, max_rate: 200}"])
    return out


def simulate_case(rel: str, overrides: list[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Run one case in memory: (summary fields, series by name)."""
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.sim.runner import simulate_in_memory

    summary, arrays = simulate_in_memory(load_scenario(SCENARIOS / rel, overrides).model)
    info = {"status": summary.status, "n_samples": int(summary.n_samples)}
    return info, {k: np.ascontiguousarray(v) for k, v in arrays.items() if k not in UNTIMED}


def digest(a: np.ndarray) -> str:
    """SHA-256 of the array's dtype, shape and bytes."""
    h = hashlib.sha256(f"{a.dtype.str}{a.shape}".encode())
    h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def decimate(a: np.ndarray) -> list[Any]:
    """``DECIMATED`` evenly spaced samples along the first axis, as nested lists."""
    if a.ndim == 0 or a.shape[0] == 0:
        return np.asarray(a).tolist()  # type: ignore[no-any-return]
    idx = np.unique(np.linspace(0, a.shape[0] - 1, DECIMATED).round().astype(int))
    return a[idx].tolist()  # type: ignore[no-any-return]


def record() -> dict[str, Any]:
    """The golden record of every case from the current code."""
    out: dict[str, Any] = {}
    for name, (rel, overrides) in cases().items():
        info, arrays = simulate_case(rel, overrides)
        out[name] = {"info": info,
                     "digest": {k: digest(v) for k, v in sorted(arrays.items())},
                     "decimated": {k: decimate(v) for k, v in sorted(arrays.items())}}
        print(f"{name}: {info}", flush=True)
    return out


if __name__ == "__main__":
    GOLDEN.write_text(json.dumps(record(), sort_keys=True) + "\n")
    print(f"wrote {GOLDEN}")
