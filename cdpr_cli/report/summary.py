"""The short ME/RMSE table ``cdpr run`` prints at the end of a run."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from cdpr_cli.sim.runner import RunSummary

VARIABLES = (("x", "m"), ("y", "m"), ("z", "m"), ("phi_x", "rad"), ("phi_y", "rad"),
             ("phi_z", "rad"))


def run_table(summary: RunSummary) -> str:
    """Markdown table: one row per DOF with ME and RMSE (as the paper's Table 1), then counts."""
    me, rmse = summary.metrics["me"], summary.metrics["rmse"]
    lines = ["| variable | ME | RMSE |", "|---|---:|---:|"]
    for i, (name, unit) in enumerate(VARIABLES):
        lines.append(f"| {name} ({unit}) | {me[i]:.4e} | {rmse[i]:.4e} |")
    m = summary.metrics
    lines.append("")
    lines.append(
        f"allocator {summary.method}: {m['bound_violations']} bound violations, "
        f"{m['infeasible_steps']} infeasible steps, {m['residual_violations']} residual "
        f"violations, max |dtau| {m['max_tension_step']:.4g} N, allocation "
        f"{m['solve_time_median'] * 1e6:.1f} µs median / {m['solve_time_p99'] * 1e6:.1f} µs p99"
    )
    return "\n".join(lines)
