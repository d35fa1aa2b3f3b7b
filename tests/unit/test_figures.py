"""Each figure builds, has the right axes and labels, and saves a non-empty PNG."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from vengine.analysis.balancing import BalanceResult
from vengine.analysis.bearing_views import min_film, orbit, polar_load
from vengine.analysis.campbell import campbell_from_run_up, campbell_from_steady
from vengine.analysis.orders import order_cuts
from vengine.report import figures

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_analysis_bearing_views import bearing_dataset  # noqa: E402
from test_campbell import PARTS, _run_up, _steady  # noqa: E402


def _png(fig: Figure, tmp_path: Path) -> int:
    p = tmp_path / "f.png"
    fig.savefig(p, dpi=60)
    data = p.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return len(data)


def test_campbell_figures(tmp_path):
    c = campbell_from_steady(_steady(PARTS), "crankshaft_pulley_angular_velocity")
    fig = figures.campbell_figure(c, order_lines=[3, 6], natural_frequencies=[66.0, 210.0])
    ax = fig.axes[0]
    assert ax.get_xlabel() == "engine speed [rpm]" and ax.get_ylabel() == "frequency [Hz]"
    assert fig.axes[1].get_ylabel() == "level [dB re 5e-07 rad/s]"  # colour bar
    assert _png(fig, tmp_path) > 1000
    r = campbell_from_run_up(_run_up(), "crankshaft_pulley_angular_velocity", window_s=0.1)
    fig = figures.campbell_figure(r, order_lines=[6])
    assert "dB re 5e-07 rad/s" in fig.axes[1].get_ylabel()
    assert _png(fig, tmp_path) > 1000


def test_order_cuts_figure(tmp_path):
    cuts = order_cuts(_steady(PARTS), "crankshaft_pulley_angular_velocity", [3, 4.5, 6])
    fig = figures.order_cuts_figure(cuts)
    ax = fig.axes[0]
    assert ax.get_ylabel() == "amplitude [rad/s]" and len(ax.get_lines()) == 3
    assert _png(fig, tmp_path) > 1000


def test_balancing_polar_figure(tmp_path):
    f = np.zeros((2, 3), complex)
    f[1, 1] = 1e3 * np.exp(0.5j)
    m = np.zeros((2, 3), complex)
    m[0, 2] = 200j
    fig = figures.balancing_polar_figure(BalanceResult(230.0, (1.0, 2.0), f, m, (0, 0, 0)))
    assert [a.name for a in fig.axes] == ["polar", "polar"]
    assert fig.axes[0].get_title() == "free force [N]"
    assert _png(fig, tmp_path) > 1000


def test_bearing_figures(tmp_path):
    ds = bearing_dataset()
    fig = figures.polar_load_figure(polar_load(ds, "main_bearing_1"))
    assert fig.axes[0].get_xlabel() == "F_y [kN]"
    assert _png(fig, tmp_path) > 1000
    fig = figures.orbit_figure(orbit(ds, "main_bearing_1"))
    assert "c = 40.0 µm" in fig.axes[0].get_title()
    assert _png(fig, tmp_path) > 1000
    fig = figures.min_film_figure(min_film(ds, "main_bearing_1"))
    assert fig.axes[0].get_ylabel() == "min film thickness [µm]"
    assert _png(fig, tmp_path) > 1000


def test_trace_figure(tmp_path):
    ds = _steady(PARTS)
    fig = figures.trace_figure(ds, "crankshaft_pulley_angular_velocity")
    assert len(fig.axes[0].get_lines()) == 2  # one per speed
    assert fig.axes[0].get_xlabel() == "crank angle [deg]"
    assert _png(fig, tmp_path) > 1000
    with pytest.raises(Exception, match="speed = 999"):
        figures.trace_figure(ds, "crankshaft_pulley_angular_velocity", speed=999.0)


def test_no_pyplot_state():
    assert "matplotlib.pyplot" not in sys.modules or not __import__(
        "matplotlib.pyplot").pyplot.get_fignums()
