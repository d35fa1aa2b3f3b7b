"""Journal-bearing views of a results dataset: polar load diagram, orbit, minimum film.

Channels (docs/results.md, kind ``journal_bearing``, instance dim ``bearing``):
``bearing_force_y/z`` (film force on the journal, engine frame), ``bearing_eccentricity_y/z``
(journal centre minus shell centre [m]), ``bearing_eccentricity`` (|e|/c),
``bearing_min_film_thickness`` [m] and ``bearing_min_film_angle`` [deg].

* :func:`polar_load` — the load on the shell ``−F_film`` (or the film force on the
  journal) in the (y, z) plane vs crank angle; ``rotate_by`` (rad, scalar or per sample)
  turns it into a rotating frame, ``v' = R(−α) v`` — e.g. the con-rod angle plus the
  cylinder's bank angle for a big-end shell, or the crank angle for a crank pin frame.
* :func:`orbit` — the journal centre relative to the shell centre divided by the radial
  clearance ``c``; ``c`` is recovered from the data as the median of ``|e|/ε`` unless given.
* :func:`min_film` — ``h_min(θ)``, its angle in the shell, and the smallest value over the
  cycle with the crank angle where it occurs.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from vengine.analysis.orders import _cycle_deg, last_cycles
from vengine.errors import VengineInputError


def _need(ds: xr.Dataset, *names: str) -> None:
    missing = [n for n in names if n not in ds.data_vars]
    if missing:
        raise VengineInputError(f"dataset has no {', '.join(missing)}: bearing views need a "
                                "run with hydrodynamic (journal_bearing) bearings")


def _trace(ds: xr.Dataset, variable: str, bearing: str, speed: float | None,
           cycles: int | None) -> tuple[np.ndarray, np.ndarray]:
    da = ds[variable]
    names = [str(b) for b in da.bearing.values]
    if bearing not in names:
        raise VengineInputError(f"bearing = {bearing!r}; allowed: {', '.join(names)}")
    da = da.sel(bearing=bearing)
    speeds = np.asarray(da.speed.values, dtype=float)
    if speed is None:
        if speeds.size != 1:
            raise VengineInputError(f"speed: the dataset has speeds {speeds.tolist()} rpm; "
                                    "give one")
        row = da.isel(speed=0)
    else:
        i = np.flatnonzero(np.isclose(speeds, speed))
        if i.size == 0:
            raise VengineInputError(f"speed = {speed:g} rpm; allowed: {speeds.tolist()}")
        row = da.isel(speed=int(i[0]))
    a = np.asarray(ds.crank_angle.values, dtype=float)
    x = np.asarray(row.values, dtype=float)
    if cycles is None:
        ok = np.isfinite(x)
        return a[ok], x[ok]
    return last_cycles(a, x, _cycle_deg(ds), cycles)


def polar_load(ds: xr.Dataset, bearing: str, speed: float | None = None,
               on: str = "shell", rotate_by: float | np.ndarray | None = None,
               cycles: int | None = 1) -> xr.Dataset:
    """Bearing load ``(F_y, F_z)`` vs crank angle, magnitude and direction.

    ``on="shell"``: load of the journal on the shell, ``−F_film``; ``"journal"``: the film
    force on the journal. Direction ``atan2(F_z, F_y)`` in deg from +y towards +z.
    """
    if on not in ("shell", "journal"):
        raise VengineInputError(f"on = {on!r}; allowed 'shell' or 'journal'")
    _need(ds, "bearing_force_y", "bearing_force_z")
    a, fy = _trace(ds, "bearing_force_y", bearing, speed, cycles)
    _, fz = _trace(ds, "bearing_force_z", bearing, speed, cycles)
    if on == "shell":
        fy, fz = -fy, -fz
    if rotate_by is not None:
        al = np.broadcast_to(np.asarray(rotate_by, dtype=float), fy.shape)
        c, s = np.cos(al), np.sin(al)
        fy, fz = c * fy + s * fz, -s * fy + c * fz
    coords = {"crank_angle": ("crank_angle", a, {"units": "deg"})}
    return xr.Dataset(
        {"force_y": ("crank_angle", fy, {"units": "N"}),
         "force_z": ("crank_angle", fz, {"units": "N"}),
         "magnitude": ("crank_angle", np.hypot(fy, fz), {"units": "N"}),
         "direction": ("crank_angle", np.degrees(np.arctan2(fz, fy)), {"units": "deg"})},
        coords=coords, attrs={"bearing": bearing, "on": on,
                              "rotated": rotate_by is not None})


def orbit(ds: xr.Dataset, bearing: str, speed: float | None = None,
          clearance: float | None = None, cycles: int | None = 1) -> xr.Dataset:
    """Journal orbit: ``e_y/c``, ``e_z/c`` vs crank angle (``c`` the radial clearance)."""
    _need(ds, "bearing_eccentricity_y", "bearing_eccentricity_z")
    a, ey = _trace(ds, "bearing_eccentricity_y", bearing, speed, cycles)
    _, ez = _trace(ds, "bearing_eccentricity_z", bearing, speed, cycles)
    if clearance is None:
        _need(ds, "bearing_eccentricity")
        _, eps = _trace(ds, "bearing_eccentricity", bearing, speed, cycles)
        ok = eps > 1e-6
        if not np.any(ok):
            raise VengineInputError("clearance: cannot be recovered (relative eccentricity is "
                                    "zero throughout); give clearance=")
        clearance = float(np.median(np.hypot(ey, ez)[ok] / eps[ok]))
    elif not clearance > 0:
        raise VengineInputError(f"clearance = {clearance!r}; allowed > 0 m")
    return xr.Dataset(
        {"y": ("crank_angle", ey / clearance, {"units": "1"}),
         "z": ("crank_angle", ez / clearance, {"units": "1"})},
        coords={"crank_angle": ("crank_angle", a, {"units": "deg"})},
        attrs={"bearing": bearing, "clearance": clearance})


def min_film(ds: xr.Dataset, bearing: str, speed: float | None = None,
             cycles: int | None = 1) -> xr.Dataset:
    """``h_min`` [m] and its shell angle [deg] vs crank angle; attrs: the smallest film,
    the crank angle where it occurs and its shell angle there."""
    _need(ds, "bearing_min_film_thickness")
    a, h = _trace(ds, "bearing_min_film_thickness", bearing, speed, cycles)
    data = {"thickness": ("crank_angle", h, {"units": "m"})}
    i = int(np.argmin(h))
    attrs = {"bearing": bearing, "min_thickness": float(h[i]),
             "at_crank_angle": float(a[i])}
    if "bearing_min_film_angle" in ds.data_vars:
        _, ang = _trace(ds, "bearing_min_film_angle", bearing, speed, cycles)
        data["angle"] = ("crank_angle", ang, {"units": "deg"})
        attrs["angle_at_min"] = float(ang[i])
    return xr.Dataset(data, coords={"crank_angle": ("crank_angle", a, {"units": "deg"})},
                      attrs=attrs)
