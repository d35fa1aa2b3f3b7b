"""Campbell diagrams and dataset order analysis on synthetic signals with known answers.

* ``order_analysis`` of a synthetic two-speed dataset returns the orders it was built
  from exactly (the DFT of a sampled finite harmonic series over whole periods is exact),
  phase referred to θ = 0 even when the record starts elsewhere (as ``vengine run``
  writes it: 2160.56°, 2161.56°, …).
* ``campbell_from_steady`` puts each order k of a speed n at f = k n / 60.
* ``campbell_from_run_up`` of a chirp whose instantaneous frequency is k n(t)/60 over a
  linear speed ramp, plus a fixed-frequency "resonance", puts each window's order peak on
  the k-order line at the window's mean speed within one frequency bin, and the fixed
  component on its frequency line.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from vengine.analysis.campbell import (
    campbell_from_run_up,
    campbell_from_steady,
    order_lines,
    resonance_speeds,
)
from vengine.analysis.orders import order_analysis, order_cuts
from vengine.errors import VengineInputError


def _steady(parts_by_speed: dict[float, dict[float, tuple[float, float]]], step=1.0,
            start=2160.0 + 5.0 / 9.0, cycle=720.0, unit="rad/s") -> xr.Dataset:
    ca = start + step * np.arange(int(round(cycle / step)))
    speeds = sorted(parts_by_speed)
    data = np.empty((len(speeds), 1, ca.size))
    th = np.radians(ca)
    for i, n in enumerate(speeds):
        data[i, 0] = 100.0 + sum(a * np.cos(k * th + p)
                                 for k, (a, p) in parts_by_speed[n].items())
    return xr.Dataset(
        {"crankshaft_pulley_angular_velocity": (("speed", "crankshaft", "crank_angle"), data,
                                                {"units": unit})},
        coords={"speed": speeds, "crankshaft": ["crankshaft"], "crank_angle": ca},
        attrs={"cycle_deg": cycle})


PARTS = {1200.0: {0.5: (0.2, 0.3), 3.0: (1.0, -1.0), 6.0: (2.0, 0.5)},
         2200.0: {1.5: (0.4, 2.0), 4.5: (3.0, -2.5), 6.0: (0.7, 1.0)}}


def test_order_analysis_two_speeds_exact():
    ds = _steady(PARTS)
    oa = order_analysis(ds, "crankshaft_pulley_angular_velocity", max_order=12)
    assert oa.amplitude.dims == ("speed", "order")
    assert np.allclose(np.diff(oa.order.values), 0.5)  # half orders, four-stroke
    for n, parts in PARTS.items():
        amp = oa.amplitude.sel(speed=n)
        ph = oa.phase.sel(speed=n)
        assert float(amp.sel(order=0.0)) == pytest.approx(100.0, rel=1e-12)
        for k, (a, p) in parts.items():
            assert float(amp.sel(order=k)) == pytest.approx(a, rel=1e-10)
            assert np.angle(np.exp(1j * (float(ph.sel(order=k)) - p))) == pytest.approx(
                0.0, abs=1e-10)
        others = [k for k in amp.order.values if k not in parts and k > 0]
        assert float(amp.sel(order=others).max()) < 1e-10
    cuts = order_cuts(ds, "crankshaft_pulley_angular_velocity", [4.5, 6.0])
    assert cuts.dims == ("order", "speed")
    assert cuts.sel(order=6.0).values == pytest.approx([2.0, 0.7], rel=1e-10)


def test_two_stroke_whole_orders_and_refusals():
    ds = _steady({1500.0: {1.0: (1.0, 0.0), 3.0: (0.5, 0.0)}}, cycle=360.0)
    oa = order_analysis(ds, "crankshaft_pulley_angular_velocity", max_order=6)
    assert np.allclose(oa.order.values, np.arange(7.0))
    with pytest.raises(VengineInputError, match="order = 1.5 is not resolved"):
        order_cuts(ds, "crankshaft_pulley_angular_velocity", [1.5])
    with pytest.raises(VengineInputError, match=r"order = 200 is beyond the Nyquist limit 180"):
        order_cuts(ds, "crankshaft_pulley_angular_velocity", [200.0])


def test_campbell_from_steady_puts_orders_at_k_n_over_60():
    ds = _steady(PARTS)
    c = campbell_from_steady(ds, "crankshaft_pulley_angular_velocity", max_order=12, df=1.0)
    assert c.attrs["reference"] == 5e-7 and "dB re 5e-07 rad/s" in c.attrs["long_name"]
    for n, parts in PARTS.items():
        row = c.sel(speed=n)
        found = row.frequency.values[np.isfinite(row.values) & (row.values > 0)]
        expected = sorted(round(k * n / 60.0) for k in parts)
        assert sorted(np.round(found)) == expected
        for k, (a, _) in parts.items():
            assert float(row.sel(frequency=k * n / 60.0, method="nearest")) == pytest.approx(
                20 * np.log10(a / 5e-7), abs=1e-9)


def _run_up(n0=1000.0, n1=2600.0, duration=4.0, fs=4000.0, k=6.0, f_res=255.0):
    t = np.arange(0.0, duration, 1.0 / fs)
    # speed n(t) = n0 + (n1 − n0) t/T [rpm]; θ = 6 ∫ n dt [deg] (1 rpm = 6 deg/s)
    theta_deg = 6.0 * (n0 * t + 0.5 * (n1 - n0) / duration * t**2)
    # order k: phase k θ (rad) → instantaneous frequency k n/60
    x = 2.0 * np.cos(k * np.radians(theta_deg)) + 0.8 * np.sin(2 * np.pi * f_res * t)
    ds = xr.Dataset({"crankshaft_pulley_angular_velocity": (
        ("speed", "crankshaft", "crank_angle"), x[None, None, :], {"units": "rad/s"})},
        coords={"speed": [0.5 * (n0 + n1)], "crankshaft": ["crankshaft"],
                "crank_angle": theta_deg, "time": (("speed", "crank_angle"), t[None, :])},
        attrs={"cycle_deg": 720.0})
    return ds


def test_campbell_of_a_chirp_puts_energy_on_the_order_line():
    k, f_res = 6.0, 255.0
    ds = _run_up(k=k, f_res=f_res)
    c = campbell_from_run_up(ds, "crankshaft_pulley_angular_velocity", window_s=0.1,
                             overlap=0.5, f_max=400.0)
    bin_hz = c.attrs["bin_width_hz"]
    assert bin_hz == pytest.approx(10.0)
    f = c.frequency.values
    lines = order_lines([k], c.speed.values).sel(order=k).values
    n_checked = 0
    for i, n in enumerate(c.speed.values):
        level = c.values[i]
        f_order = lines[i]
        if abs(f_order - f_res) < 5 * bin_hz or f_order > f[-1] - 2 * bin_hz:
            continue  # the two components share bins here
        near_order = np.abs(f - f_order) < 3 * bin_hz
        j = np.flatnonzero(near_order)[np.argmax(level[near_order])]
        assert abs(f[j] - f_order) <= bin_hz, (n, f[j], f_order)
        near_res = np.abs(f - f_res) < 3 * bin_hz
        jr = np.flatnonzero(near_res)[np.argmax(level[near_res])]
        assert abs(f[jr] - f_res) <= bin_hz
        # global peak is the order (amplitude 2 vs 0.8); its level within 1.5 dB of 2.0
        assert abs(f[np.nanargmax(level)] - f_order) <= bin_hz
        assert np.nanmax(level) == pytest.approx(20 * np.log10(2.0 / 5e-7), abs=1.5)
        n_checked += 1
    assert n_checked > 40
    # window speeds: mean of the ramp within each window
    assert c.speed.values[0] == pytest.approx(1000.0 + 1600.0 * 0.05 / 4.0, rel=1e-3)
    # the resonance crossing of the 6th order with 255 Hz: 2550 rpm
    assert float(resonance_speeds([k], [f_res]).squeeze()) == pytest.approx(2550.0)
