"""Campbell (waterfall) diagrams: level over (speed, frequency) in dB re a reference.

Level of an amplitude ``A`` (the peak of a harmonic component, as in
:mod:`vengine.analysis.orders`)::

    L = 20 log10(A / A_ref)   [dB re A_ref]

Default references by unit (``DEFAULT_REFERENCES``):

* velocity 5e-8 m/s — seeds 000 §3.3, 002 §3, 004 §5 (crankcase surface velocity);
* torque 1e-5 N·m — seed 004 §6.4 (injection pump gear torque);
* angular velocity 5e-7 rad/s — **our choice** (no paper gives one): the seeds'
  5e-8 m/s at a 0.1 m radius, so that a pulley's angular velocity level equals the level
  of its rim's surface velocity at 100 mm (seed 004 Fig. 3 shows pulley surface
  velocities with the 5e-8 m/s reference); angular acceleration 5e-7 rad/s² likewise;
* ISO 1683:2015 preferred references for the rest: acceleration 1e-6 m/s², force 1e-6 N,
  displacement 1e-12 m; pressure 2e-5 Pa (sound pressure); angle 1e-6 rad (ours).

Two routes:

* :func:`campbell_from_steady` — steady-state cycles at several speeds: each order
  ``k`` lands at ``f = k n / 60`` (n in rpm) and is binned on a common frequency grid
  (empty bins NaN: a "dot" Campbell diagram);
* :func:`campbell_from_run_up` — one run-up: Hann-windowed short-time spectra of the
  time record (windows of ``window_s``, overlap ``overlap``), each placed at the mean
  speed of its window, ``n̄ = 60/(2π) · Δθ/Δt`` from the crank angle.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
import xarray as xr
from scipy import signal

from vengine.analysis.orders import _cycle_deg, order_analysis, select_channel
from vengine.errors import VengineInputError, check_range

DEFAULT_REFERENCES: dict[str, float] = {
    "m/s": 5e-8,
    "N m": 1e-5,
    "rad/s": 5e-7,
    "rad/s^2": 5e-7,
    "m/s^2": 1e-6,
    "N": 1e-6,
    "m": 1e-12,
    "Pa": 2e-5,
    "rad": 1e-6,
}


def default_reference(unit: str) -> float:
    """Reference amplitude for dB levels of a quantity in ``unit`` (see module text)."""
    u = unit.strip().replace("·", " ").replace("*", " ")
    if u in ("N.m", "Nm"):
        u = "N m"
    if u not in DEFAULT_REFERENCES:
        raise VengineInputError(f"unit = {unit!r} has no default dB reference; give "
                                f"reference= explicitly (defaults exist for "
                                f"{', '.join(DEFAULT_REFERENCES)})")
    return DEFAULT_REFERENCES[u]


def to_db(amplitude: np.ndarray, reference: float) -> np.ndarray:
    """L = 20 log10(A / A_ref); zero amplitude gives −inf → NaN (nothing to show)."""
    check_range("reference", reference, 0.0, low_open=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        level = 20.0 * np.log10(np.abs(amplitude) / reference)
    return np.where(np.isfinite(level), level, np.nan)


def _level_attrs(variable: str, unit: str, reference: float, kind: str) -> dict:
    return {"units": "dB", "reference": float(reference), "reference_units": unit,
            "variable": variable, "kind": kind,
            "long_name": f"level of {variable} [dB re {reference:g} {unit}]"}


def campbell_from_steady(ds: xr.Dataset, variable: str, instance: str | None = None,
                         reference: float | None = None, max_order: float = 24.0,
                         df: float | None = None, cycles: int = 1) -> xr.DataArray:
    """Campbell diagram of steady-state speeds: dims ``(speed, frequency)``, dB re ref.

    The order amplitudes A_k of each speed (:func:`order_analysis`, orders > 0 up to
    ``max_order``) are placed at ``f = k n/60`` on a grid of step ``df`` (default: the
    order spacing at the lowest speed, ``Δk n_min/60``); a bin holding no order is NaN,
    two orders in one bin keep the larger. ``attrs['reference']`` holds the reference.
    """
    da = select_channel(ds, variable, instance)
    if set(da.dims) != {"speed", "crank_angle"}:
        raise VengineInputError(f"variable = {variable!r} has several instances "
                                f"({[d for d in da.dims if d not in ('speed', 'crank_angle')]})"
                                "; give instance=")
    unit = str(da.attrs.get("units", ""))
    ref = default_reference(unit) if reference is None else check_range(
        "reference", reference, 0.0, low_open=True)
    oa = order_analysis(ds, variable, instance, max_order=max_order, cycles=cycles)
    amp = oa.amplitude.isel(order=slice(1, None))
    orders = amp.order.values
    speeds = np.asarray(amp.speed.values, dtype=float)
    if np.any(~(speeds > 0)):
        raise VengineInputError(f"speed coordinate {speeds} rpm: speeds must be > 0")
    spacing = orders[0] if orders.size else 0.5
    step = spacing * speeds.min() / 60.0 if df is None else check_range(
        "df [Hz]", df, 0.0, low_open=True)
    f_max = orders.max() * speeds.max() / 60.0
    freqs = np.arange(0.0, f_max + step, step)
    level = np.full((speeds.size, freqs.size), np.nan)
    db = to_db(amp.values, ref)
    for i, n in enumerate(speeds):
        j = np.rint(orders * n / 60.0 / step).astype(int)
        for jj, val in zip(j, db[i], strict=True):
            if np.isfinite(val) and (np.isnan(level[i, jj]) or val > level[i, jj]):
                level[i, jj] = val
    return xr.DataArray(
        level, dims=("speed", "frequency"),
        coords={"speed": amp.speed, "frequency": xr.Variable(
            "frequency", freqs, {"units": "Hz", "long_name": "frequency"})},
        attrs=_level_attrs(variable, unit, ref, "steady"))


def _uniform(t: np.ndarray, x: np.ndarray, a: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Resample (t, x, angle) on a uniform time grid if needed (linear interpolation)."""
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise VengineInputError("time: samples must be strictly increasing")
    h = float(np.median(dt))
    if np.max(np.abs(dt - h)) <= 1e-6 * h:
        return t, x, a, h
    tu = np.arange(t[0], t[-1] + 0.5 * h, h)
    tu = tu[tu <= t[-1]]
    return tu, np.interp(tu, t, x), np.interp(tu, t, a), h


def campbell_from_run_up(ds: xr.Dataset, variable: str, instance: str | None = None,
                         window_s: float = 0.1, overlap: float = 0.5,
                         reference: float | None = None, f_max: float | None = None,
                         speed_index: int = 0, detrend: str = "linear") -> xr.DataArray:
    """Short-time spectra of a run-up: dims ``(speed, frequency)``, dB re the reference.

    The record (``time`` coordinate; resampled to a uniform step if it is not one) is cut
    into windows of ``window_s`` seconds overlapping by ``overlap`` (0 ≤ overlap < 1). In
    each window the trend is removed (``detrend``: "linear" — the ramp of a speed
    channel —, "constant" or "none"), a Hann window ``w`` applied and the amplitude of a
    sinusoid is ``A = 2 |Σ w x e^{−i2πft}| / Σ w`` (bin width ``1/window_s``). Each window is
    put at its mean speed ``n̄ = (θ_end − θ_start)/(t_end − t_start) · 60/360`` [rpm] (θ in
    deg); the window centre time is the ``time`` coordinate along ``speed``.
    """
    check_range("window_s", window_s, 0.0, low_open=True)
    check_range("overlap", overlap, 0.0, 1.0, high_open=True)
    if detrend not in ("linear", "constant", "none"):
        raise VengineInputError(f"detrend = {detrend!r}; allowed 'linear', 'constant', "
                                "'none'")
    da = select_channel(ds, variable, instance)
    if set(da.dims) != {"speed", "crank_angle"}:
        raise VengineInputError(f"variable = {variable!r} has several instances; give "
                                "instance=")
    unit = str(da.attrs.get("units", ""))
    ref = default_reference(unit) if reference is None else check_range(
        "reference", reference, 0.0, low_open=True)
    if "time" not in ds.coords:
        raise VengineInputError("dataset has no time coordinate: a run-up Campbell needs it")
    x = np.asarray(da.isel(speed=speed_index).values, dtype=float)
    t = np.asarray(ds.time.isel(speed=speed_index).values, dtype=float)
    a = np.asarray(ds.crank_angle.values, dtype=float)
    ok = np.isfinite(x) & np.isfinite(t)
    t, x, a, h = _uniform(t[ok], x[ok], a[ok])
    n_win = int(round(window_s / h))
    if n_win < 8 or n_win > x.size:
        raise VengineInputError(f"window_s = {window_s:g} s holds {n_win} samples of "
                                f"{h:.3g} s; allowed 8…{x.size} samples "
                                f"({8 * h:.3g}…{x.size * h:.3g} s)")
    hop = max(1, int(round(n_win * (1.0 - overlap))))
    starts = np.arange(0, x.size - n_win + 1, hop)
    w = np.hanning(n_win + 2)[1:-1]  # strictly positive Hann of n_win points
    freqs = np.fft.rfftfreq(n_win, h)
    keep = freqs <= (f_max if f_max is not None else freqs[-1]) + 1e-12
    amp = np.empty((starts.size, int(keep.sum())))
    speeds = np.empty(starts.size)
    centre = np.empty(starts.size)
    for i, s in enumerate(starts):
        seg = x[s:s + n_win]
        if detrend != "none":
            seg = signal.detrend(seg, type=detrend)
        spec = 2.0 * np.abs(np.fft.rfft(seg * w)) / w.sum()
        amp[i] = spec[keep]
        speeds[i] = (a[s + n_win - 1] - a[s]) / (t[s + n_win - 1] - t[s]) / 6.0
        centre[i] = 0.5 * (t[s] + t[s + n_win - 1])
    attrs = _level_attrs(variable, unit, ref, "run_up")
    attrs.update(window_s=float(n_win * h), overlap=float(overlap),
                 bin_width_hz=float(1.0 / (n_win * h)))
    return xr.DataArray(
        to_db(amp, ref), dims=("speed", "frequency"),
        coords={"speed": xr.Variable("speed", speeds, {"units": "rpm",
                                                       "long_name": "mean speed of window"}),
                "time": xr.Variable("speed", centre, {"units": "s",
                                                      "long_name": "window centre time"}),
                "frequency": xr.Variable("frequency", freqs[keep],
                                         {"units": "Hz", "long_name": "frequency"})},
        attrs=attrs)


def order_lines(orders: Iterable[float], speeds_rpm: Sequence[float] | np.ndarray
                ) -> xr.DataArray:
    """Frequencies of engine orders, ``f = k n / 60`` [Hz], dims ``(order, speed)``."""
    k = np.atleast_1d(np.asarray(list(orders), dtype=float))
    n = np.atleast_1d(np.asarray(speeds_rpm, dtype=float))
    if k.size == 0 or np.any(k <= 0):
        raise VengineInputError(f"orders = {k.tolist()}: give positive orders")
    return xr.DataArray(k[:, None] * n[None, :] / 60.0, dims=("order", "speed"),
                        coords={"order": k, "speed": n},
                        attrs={"units": "Hz", "long_name": "order line k n/60"})


def natural_frequencies(modes: Iterable[object]) -> np.ndarray:
    """Frequencies [Hz] from numbers or objects with ``frequency_hz`` (e.g.
    :func:`vengine.analysis.modes.linear_modes`)."""
    out = [float(getattr(m, "frequency_hz", m)) for m in modes]
    if any(not f > 0 for f in out):
        raise VengineInputError(f"natural frequencies {out}: must be > 0 Hz")
    return np.asarray(out)


def resonance_speeds(orders: Iterable[float], frequencies: Iterable[object]) -> xr.DataArray:
    """Speeds where order k crosses natural frequency f: ``n = 60 f / k`` [rpm]."""
    k = np.atleast_1d(np.asarray(list(orders), dtype=float))
    f = natural_frequencies(frequencies)
    if np.any(k <= 0):
        raise VengineInputError(f"orders = {k.tolist()}: give positive orders")
    return xr.DataArray(60.0 * f[None, :] / k[:, None], dims=("order", "mode_frequency"),
                        coords={"order": k, "mode_frequency": f},
                        attrs={"units": "rpm", "long_name": "resonance speed 60 f/k"})


def cycle_orders(ds: xr.Dataset, max_order: float) -> np.ndarray:
    """The order grid of the dataset's cycle up to ``max_order`` (0.5 steps four-stroke)."""
    step = 360.0 / _cycle_deg(ds)
    return np.arange(step, max_order + 1e-9, step)
