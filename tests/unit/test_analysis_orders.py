"""Order analysis of results datasets: selection, windows and clear errors."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from vengine.analysis.orders import half_peak_to_peak_vs_speed, last_cycles, order_analysis
from vengine.errors import VengineInputError


def _ds(n_inst=2, cycles=2.0):
    ca = np.arange(0.0, 720.0 * cycles, 2.0)
    x = np.stack([np.cos(3 * np.radians(ca)) * (i + 1) for i in range(n_inst)])[None]
    return xr.Dataset({"cylinder_torque": (("speed", "cylinder", "crank_angle"), x,
                                           {"units": "N m"})},
                      coords={"speed": [1000.0],
                              "cylinder": [f"cylinder_{i + 1}" for i in range(n_inst)],
                              "crank_angle": ca}, attrs={"cycle_deg": 720.0})


def test_instances_kept_or_selected():
    ds = _ds()
    oa = order_analysis(ds, "cylinder_torque", max_order=6)
    assert oa.amplitude.dims == ("speed", "cylinder", "order")
    assert oa.amplitude.sel(cylinder="cylinder_2", order=3.0).item() == pytest.approx(2.0)
    one = order_analysis(ds, "cylinder_torque", instance="cylinder_1", max_order=6, cycles=2)
    assert one.amplitude.dims == ("speed", "order")
    assert np.allclose(np.diff(one.order.values), 0.25)  # two cycles: quarter orders
    assert half_peak_to_peak_vs_speed(ds, "cylinder_torque", "cylinder_2").item() == \
        pytest.approx(2.0)


def test_errors_name_the_field():
    ds = _ds()
    with pytest.raises(VengineInputError, match="instance = 'cylinder_9'"):
        order_analysis(ds, "cylinder_torque", instance="cylinder_9")
    with pytest.raises(VengineInputError, match="variable = 'nope'"):
        order_analysis(ds, "nope")
    with pytest.raises(VengineInputError, match="max_order = 500 is beyond the Nyquist limit 90"):
        order_analysis(ds, "cylinder_torque", max_order=500)
    with pytest.raises(VengineInputError, match="cycles = 3"):
        order_analysis(ds, "cylinder_torque", cycles=3)
    with pytest.raises(VengineInputError, match="equal crank-angle steps"):
        last_cycles(np.array([0.0, 1.0, 3.0, 4.0, 5.0]), np.ones(5), 720.0)
