"""Comparison of runs: the ME/RMSE tables, the figures and the report directory.

- :mod:`cdpr_cli.report.tables`   :class:`ComparisonTable` (markdown, csv, json, latex, html)
  and :func:`check_compatible`
- :mod:`cdpr_cli.report.figures`  the paper's Figures 2-7 and allocation diagnostics
  (matplotlib object API, byte-identical PNG/SVG)
- :mod:`cdpr_cli.report.html`     :func:`write_report`: report.md, report.html, metrics, figures

The names below are re-exported lazily: importing this package loads neither numpy
nor matplotlib.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from cdpr_cli.report.figures import make_figures
    from cdpr_cli.report.html import write_report
    from cdpr_cli.report.tables import ComparisonTable, check_compatible

_WHERE = {
    "ComparisonTable": "tables",
    "check_compatible": "tables",
    "make_figures": "figures",
    "write_report": "html",
}

__all__ = ["ComparisonTable", "check_compatible", "make_figures", "write_report"]


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        import importlib

        return getattr(importlib.import_module(f"cdpr_cli.report.{_WHERE[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
