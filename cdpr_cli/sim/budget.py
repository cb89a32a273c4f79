"""The checks ``cdpr run`` makes before its loop, made by ``cdpr validate`` too: the
resource limits of :mod:`cdpr_cli.budget` and the kernels' setup (elastic substeps,
allocator and cable count, sensing, controller), located in the scenario file."""

from __future__ import annotations

from typing import TYPE_CHECKING

from cdpr_cli.budget import RunEstimate, estimate_run, run_limits

if TYPE_CHECKING:
    from cdpr_cli.errors import Issue
    from cdpr_cli.scenario.loader import LoadedScenario


def located(loaded: LoadedScenario, issues: list[Issue]) -> list[Issue]:
    """``issues`` raised about ``loaded.model`` (file = the scenario's name, 0:0) moved to
    ``loaded``'s file, at the line and column of the field each names."""
    from cdpr_cli.errors import Issue

    out = []
    for issue in issues:
        if issue.line == 0 and issue.file in (loaded.model.name, loaded.path):
            keys: list[str | int] = [int(k) if k.isdigit() else k
                                     for k in issue.path.split(".") if k]
            at = loaded.issue(keys, issue.message)
            issue = Issue(at.file, at.line, at.col, issue.path, issue.message)
        out.append(issue)
    return out


def check_before_loop(loaded: LoadedScenario, allocator: str | None = None,
                      allow_large: bool = False, setup: bool = True) -> RunEstimate:
    """Every check ``cdpr run`` makes on a scenario before its loop starts, without an
    output: the resource limits of :func:`run_limits` (unless ``allow_large``) and the
    kernel inputs built by :func:`cdpr_cli.sim.runner.build_setup` (elastic substeps,
    allocator and cable count, sensing, controller; skipped when ``setup`` is False,
    which keeps numpy unimported). ``cdpr validate`` calls it, so a file it passes is
    one ``cdpr run`` starts; ``run`` reports the same issues at the same positions.

    Raises
    ------
    ScenarioError
        Every problem found, each at its field's ``FILE:LINE:COL`` in ``loaded``.
    """
    from cdpr_cli.errors import ScenarioError

    est = estimate_run(loaded.model)
    issues = []
    if not allow_large:
        issues += [loaded.issue(("simulation",), f"cdpr run would refuse it: {reason} "
                                "(--allow-large runs it anyway)")
                   for reason in run_limits(est)]
    if setup and not issues:  # the setup allocates what the limits bound
        from cdpr_cli.sim.runner import build_setup_of

        try:
            build_setup_of(loaded.model, allocator)
        except ScenarioError as exc:
            issues += located(loaded, exc.issues)
    if issues:
        raise ScenarioError(issues)
    return est
