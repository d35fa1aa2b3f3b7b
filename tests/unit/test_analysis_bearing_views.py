"""Bearing views on a synthetic bearing dataset with a known load and orbit."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from vengine.analysis.bearing_views import min_film, orbit, polar_load
from vengine.errors import VengineInputError

C = 40e-6  # radial clearance [m]


def bearing_dataset() -> xr.Dataset:
    ca = np.arange(0.0, 720.0, 2.0)
    th = np.radians(ca)
    eps = 0.5 + 0.3 * np.cos(th)
    ang = th  # line of centres turns with the crank
    ey, ez = C * eps * np.cos(ang), C * eps * np.sin(ang)
    fy, fz = 1e4 * np.cos(th), 2e4 * np.sin(th)
    h = C * (1 - eps)

    def v(x):
        return (("speed", "bearing", "crank_angle"), np.stack([x, 2 * x])[None])

    return xr.Dataset(
        {"bearing_force_y": v(fy), "bearing_force_z": v(fz),
         "bearing_eccentricity_y": v(ey), "bearing_eccentricity_z": v(ez),
         "bearing_eccentricity": (("speed", "bearing", "crank_angle"),
                                  np.stack([eps, eps])[None]),
         "bearing_min_film_thickness": v(h),
         "bearing_min_film_angle": v(np.degrees(ang + np.pi) % 360)},
        coords={"speed": [2200.0], "bearing": ["main_bearing_1", "main_bearing_2"],
                "crank_angle": ca}, attrs={"cycle_deg": 720.0})


def test_polar_load_is_minus_the_film_force_and_rotates():
    ds = bearing_dataset()
    load = polar_load(ds, "main_bearing_1")
    th = np.radians(load.crank_angle.values)
    assert np.allclose(load.force_y, -1e4 * np.cos(th))
    assert np.allclose(load.magnitude, np.hypot(1e4 * np.cos(th), 2e4 * np.sin(th)))
    j = polar_load(ds, "main_bearing_1", on="journal", rotate_by=np.pi / 2)
    # a frame turned by +90°: the old +z axis is the new +y
    assert np.allclose(j.force_y, 2e4 * np.sin(th))
    assert np.allclose(j.force_z, -1e4 * np.cos(th))
    with pytest.raises(VengineInputError, match="bearing = 'nope'"):
        polar_load(ds, "nope")


def test_orbit_recovers_the_clearance():
    ds = bearing_dataset()
    o = orbit(ds, "main_bearing_2")  # eccentricities twice as large, ε the same
    assert o.attrs["clearance"] == pytest.approx(2 * C, rel=1e-12)
    o1 = orbit(ds, "main_bearing_1")
    assert o1.attrs["clearance"] == pytest.approx(C, rel=1e-12)
    assert np.allclose(np.hypot(o1.y, o1.z), 0.5 + 0.3 * np.cos(np.radians(o1.crank_angle)))


def test_min_film_finds_the_smallest_and_its_angle():
    f = min_film(bearing_dataset(), "main_bearing_1")
    assert f.attrs["min_thickness"] == pytest.approx(C * 0.2)
    assert f.attrs["at_crank_angle"] in (0.0, 360.0)
    assert f.attrs["angle_at_min"] == pytest.approx(180.0)


def test_views_need_bearing_channels():
    ds = bearing_dataset().drop_vars(["bearing_force_y"])
    with pytest.raises(VengineInputError, match="no bearing_force_y"):
        polar_load(ds, "main_bearing_1")
