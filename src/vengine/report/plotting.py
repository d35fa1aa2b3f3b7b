"""A small neutral plot description rendered both ways: matplotlib (PNG) and plotly (HTML).

The report's own line and bar plots are described once as a :class:`Plot` (x/y arrays,
labels, units already converted for display) and drawn by :func:`to_matplotlib` for the
PNG files and by :func:`to_plotly` for the interactive page, so both show the same data.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from matplotlib.figure import Figure

Kind = Literal["line", "bar", "markers"]


@dataclass(frozen=True)
class Trace:
    x: np.ndarray
    y: np.ndarray
    name: str = ""
    kind: Kind = "line"
    dash: bool = False


@dataclass(frozen=True)
class Plot:
    title: str
    xlabel: str
    ylabel: str
    traces: Sequence[Trace] = field(default_factory=tuple)
    log_y: bool = False
    hlines: Sequence[tuple[float, str]] = field(default_factory=tuple)  # (y, label)


def _finite(t: Trace) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(t.x, dtype=float)
    y = np.asarray(t.y, dtype=float)
    return x, y


def to_matplotlib(plot: Plot, size: tuple[float, float] = (9.0, 4.5)) -> Figure:
    """The plot as a matplotlib Figure (Agg, no pyplot state)."""
    fig = Figure(figsize=size, layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    nbars = sum(1 for t in plot.traces if t.kind == "bar")
    ibar = 0
    for i, t in enumerate(plot.traces):
        x, y = _finite(t)
        if t.kind == "bar":
            dx = float(np.min(np.diff(x))) if x.size > 1 else 1.0
            w = 0.8 * dx / max(nbars, 1)
            ax.bar(x + (ibar - 0.5 * (nbars - 1)) * w, y, width=w, label=t.name or None,
                   color=f"C{i % 10}")
            ibar += 1
        elif t.kind == "markers":
            ax.plot(x, y, "o", ms=4, label=t.name or None, color=f"C{i % 10}")
        else:
            ax.plot(x, y, lw=0.9, ls="--" if t.dash else "-", label=t.name or None,
                    color=f"C{i % 10}")
    for y, label in plot.hlines:
        ax.axhline(y, color="k", lw=0.8, ls=":")
        if label:
            ax.annotate(label, (0.0, y), xycoords=("axes fraction", "data"), fontsize=7,
                        xytext=(2, 2), textcoords="offset points")
    if plot.log_y:
        ax.set_yscale("log")
    ax.set_xlabel(plot.xlabel)
    ax.set_ylabel(plot.ylabel)
    ax.set_title(plot.title)
    ax.grid(True, alpha=0.3)
    if any(t.name for t in plot.traces):
        ax.legend(fontsize=7, ncol=2 if len(plot.traces) > 6 else 1)
    return fig


def _list(a: np.ndarray) -> list[float | None]:
    """Plotly-friendly values: NaN/inf become None (gaps), 6 significant digits."""
    out: list[float | None] = []
    for v in np.asarray(a, dtype=float).ravel():
        out.append(float(f"{v:.6g}") if np.isfinite(v) else None)
    return out


def layout(title: str, xlabel: str, ylabel: str, log_y: bool = False, **extra) -> dict:
    """Common plotly layout of the report's figures."""
    return dict(title=dict(text=title, font=dict(size=14)), template="plotly_white",
                height=430, margin=dict(l=70, r=20, t=50, b=55),
                xaxis=dict(title=dict(text=xlabel)),
                yaxis=dict(title=dict(text=ylabel), type="log" if log_y else "linear"),
                legend=dict(font=dict(size=10)), **extra)


def to_plotly(plot: Plot):
    """The plot as a plotly ``go.Figure``."""
    import plotly.graph_objects as go

    fig = go.Figure()
    for t in plot.traces:
        x, y = _finite(t)
        if t.kind == "bar":
            fig.add_trace(go.Bar(x=_list(x), y=_list(y), name=t.name))
        else:
            fig.add_trace(go.Scatter(
                x=_list(x), y=_list(y), name=t.name,
                mode="markers" if t.kind == "markers" else "lines",
                line=dict(width=1.3, dash="dash" if t.dash else "solid")))
    for y, label in plot.hlines:
        fig.add_hline(y=y, line=dict(color="black", width=1, dash="dot"),
                      annotation_text=label, annotation_position="top left")
    fig.update_layout(**layout(plot.title, plot.xlabel, plot.ylabel, plot.log_y,
                               showlegend=any(t.name for t in plot.traces),
                               barmode="group"))
    return fig


def plotly_values(a: np.ndarray) -> list[float | None]:
    """Public form of the value conversion (NaN → None) for hand-made plotly figures."""
    return _list(a)
