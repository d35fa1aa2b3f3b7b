"""Figures and reports (matplotlib, plotly). Physics never imports this package.

``build_report(results_path, out_dir, ...)`` (:mod:`vengine.report.build`) writes PNG
figures and one self-contained HTML page of a results file.
"""

from __future__ import annotations

from typing import Any

__all__ = ["build_report"]


def __getattr__(name: str) -> Any:  # lazy: importing a figure module stays light
    if name == "build_report":
        from vengine.report.build import build_report

        return build_report
    raise AttributeError(f"module 'vengine.report' has no attribute {name!r}")
