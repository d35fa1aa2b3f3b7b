"""Order (harmonic) analysis of a steady-state engine cycle.

A channel sampled at equal crank-angle steps over whole engine cycles is expanded in
engine orders ``k`` (cycles per crankshaft revolution): half orders for a four-stroke
(the cycle is two revolutions), whole orders for a two-stroke. With N samples over R
revolutions, the DFT bin ``j`` is order ``j/R``::

    x(θ) = a0 + Σ_k A_k cos(k θ + φ_k)

``A_k`` is the amplitude (half the peak-to-peak of that harmonic — the papers' "half
peak-to-peak" measure of a single order). Orders above the Nyquist limit of the step are
refused.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import xarray as xr

from vengine.errors import VengineInputError


@dataclass(frozen=True)
class OrderSpectrum:
    orders: np.ndarray  # engine orders (per revolution)
    amplitude: np.ndarray
    phase: np.ndarray  # [rad], x = Σ A cos(k θ + φ)
    mean: float

    def at(self, order: float) -> tuple[float, float]:
        """(amplitude, phase) of one order (must be on the grid of the analysis)."""
        i = np.flatnonzero(np.isclose(self.orders, order))
        if i.size == 0:
            raise VengineInputError(
                f"order = {order:g} is not resolved: this analysis has orders "
                f"{self.orders[1]:g}, {self.orders[2]:g}, … up to {self.orders[-1]:g}")
        return float(self.amplitude[i[0]]), float(self.phase[i[0]])


def order_spectrum(signal: np.ndarray, revolutions: float, max_order: float | None = None
                   ) -> OrderSpectrum:
    """Orders of ``signal`` sampled at equal steps over ``revolutions`` crank revolutions
    (whole cycles: 2 per cycle for a four-stroke, the last sample not repeating the
    first)."""
    x = np.asarray(signal, dtype=float)
    n = x.size
    if n < 4 or x.ndim != 1:
        raise VengineInputError(f"signal: need a 1-D series of >= 4 samples, got {x.shape}")
    c = np.fft.rfft(x) / n
    orders = np.arange(c.size) / revolutions
    amp = 2.0 * np.abs(c)
    amp[0] = abs(c[0].real)
    if n % 2 == 0:
        amp[-1] = abs(c[-1].real)
    nyquist = orders[-1]
    if max_order is not None:
        if max_order > nyquist:
            raise VengineInputError(
                f"max_order = {max_order:g} is beyond the Nyquist limit {nyquist:g} of "
                f"{n} samples over {revolutions:g} revolutions")
        keep = orders <= max_order + 1e-9
        orders, amp, c = orders[keep], amp[keep], c[keep]
    return OrderSpectrum(orders, amp, np.angle(c), float(c[0].real))


def half_peak_to_peak(signal: np.ndarray) -> float:
    """Half the peak-to-peak of the whole signal (all orders together)."""
    x = np.asarray(signal, dtype=float)
    return 0.5 * float(x.max() - x.min())


# --------------------------------------------------------------------------------------
# Results datasets (layout of docs/results.md): order analysis over (speed, order)
# --------------------------------------------------------------------------------------

_TOL_DEG = 1e-6


def _cycle_deg(ds: xr.Dataset) -> float:
    c = float(ds.attrs.get("cycle_deg", 720.0))
    if c not in (360.0, 720.0):
        raise VengineInputError(f"dataset attribute cycle_deg = {c:g}; allowed 360 or 720")
    return c


def select_channel(ds: xr.Dataset, variable: str, instance: str | None = None) -> xr.DataArray:
    """``ds[variable]`` with its instance dimension selected.

    ``instance=None`` drops an instance dimension of length 1 and keeps a longer one (the
    result then has it as an extra dimension); a name selects that instance.
    """
    if variable not in ds.data_vars:
        have = sorted(v for v in ds.data_vars if "crank_angle" in ds[v].dims)
        raise VengineInputError(f"variable = {variable!r} is not in the dataset; channels "
                                f"present: {', '.join(have)}")
    da = ds[variable]
    if "crank_angle" not in da.dims:
        raise VengineInputError(f"variable = {variable!r} has no crank_angle dimension "
                                f"(dims {da.dims})")
    inst = [d for d in da.dims if d not in ("speed", "crank_angle")]
    if instance is not None:
        if not inst:
            raise VengineInputError(f"instance = {instance!r}: {variable} has no instance "
                                    "dimension")
        names = [str(v) for v in da[inst[0]].values]
        if instance not in names:
            raise VengineInputError(f"instance = {instance!r} is not a {inst[0]} of "
                                    f"{variable}; allowed: {', '.join(names)}")
        da = da.sel({inst[0]: instance}, drop=True)
    elif inst and da.sizes[inst[0]] == 1:
        da = da.isel({inst[0]: 0}, drop=True)
    if "speed" not in da.dims:
        da = da.expand_dims(speed=[float(ds.speed)] if "speed" in ds.coords else [np.nan])
    return da


def last_cycles(angle_deg: np.ndarray, values: np.ndarray, cycle_deg: float,
                cycles: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The last ``cycles`` whole cycles of a uniformly stepped, NaN-free record.

    Returns ``(angle_deg, values)`` of the ``N = cycles · cycle_deg / Δθ`` last samples.
    Raises if the step is not uniform, not a whole fraction of the cycle, or the record is
    shorter than the cycles asked for.
    """
    ok = np.isfinite(values) & np.isfinite(angle_deg)
    a, x = angle_deg[ok], values[ok]
    if a.size < 4:
        raise VengineInputError(f"record has {a.size} valid samples; need >= 4")
    steps = np.diff(a)
    step = float(np.median(steps))
    if step <= 0 or np.max(np.abs(steps - step)) > 1e-6 * max(step, 1.0):
        raise VengineInputError("crank_angle: order analysis needs equal crank-angle steps "
                                f"(steps from {steps.min():g} to {steps.max():g} deg)")
    per_cycle = cycle_deg / step
    n_cyc = int(round(per_cycle))
    if abs(per_cycle - n_cyc) > 1e-6:
        raise VengineInputError(f"crank-angle step {step:g} deg does not divide the cycle "
                                f"{cycle_deg:g} deg into whole samples")
    n = n_cyc * int(cycles)
    if cycles < 1 or n > a.size:
        held = a.size * step / cycle_deg
        raise VengineInputError(f"cycles = {cycles}: the record holds {held:.2f} cycles of "
                                f"{cycle_deg:g} deg; allowed 1…{a.size // n_cyc}")
    return a[-n:], x[-n:]


def _spectrum_at(angle_deg: np.ndarray, x: np.ndarray, revolutions: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Complex order coefficients ĉ_k (x = Re Σ ĉ_k e^{ikθ}, θ the absolute crank angle)
    and their orders; the DFT phase is shifted from the first sample to θ = 0."""
    n = x.size
    c = np.fft.rfft(x) / n
    orders = np.arange(c.size) / revolutions
    c = c * np.exp(-1j * orders * np.radians(angle_deg[0]))
    c[1:] *= 2.0
    if n % 2 == 0:
        c[-1] *= 0.5
    return orders, c


def nyquist_order(ds: xr.Dataset) -> float:
    """Highest order resolved by the crank-angle step: 180° / Δθ (per revolution)."""
    ca = np.asarray(ds.crank_angle.values, dtype=float)
    if ca.size < 2:
        raise VengineInputError("crank_angle: need >= 2 samples")
    return 180.0 / float(np.median(np.diff(ca)))


def order_analysis(ds: xr.Dataset, variable: str, instance: str | None = None,
                   max_order: float | None = None, cycles: int = 1) -> xr.Dataset:
    """Orders of a steady-state channel at each speed: ``amplitude`` and ``phase``.

    Over the last ``cycles`` whole cycles (``cycle_deg``: 720 → half orders, 360 → whole
    orders) the DFT gives ``x(θ) = a_0 + Σ_k A_k cos(k θ + φ_k)``, θ the crank angle of the
    dataset (0 at cylinder 1's firing TDC). ``amplitude`` A_k (the mean a_0 at order 0) has
    the channel's unit, ``phase`` φ_k is in rad. Dims ``(speed, order)`` (plus the instance
    dimension when ``instance`` is None and there are several).
    """
    cycle = _cycle_deg(ds)
    da = select_channel(ds, variable, instance)
    nyq = nyquist_order(ds)
    if max_order is not None and max_order > nyq + 1e-9:
        raise VengineInputError(f"max_order = {max_order:g} is beyond the Nyquist limit "
                                f"{nyq:g} of the crank-angle step")
    da = da.transpose("speed", ..., "crank_angle")
    ca = np.asarray(ds.crank_angle.values, dtype=float)
    rev = cycles * cycle / 360.0
    flat = da.values.reshape(-1, ca.size)
    spectra = []
    for row in flat:
        if not np.any(np.isfinite(row)):
            spectra.append(None)
            continue
        a, x = last_cycles(ca, row, cycle, cycles)
        spectra.append(_spectrum_at(a, x, rev))
    good = [s for s in spectra if s is not None]
    if not good:
        raise VengineInputError(f"variable = {variable!r} holds no finite samples")
    orders = min((s[0] for s in good), key=len)
    if max_order is not None:
        orders = orders[orders <= max_order + 1e-9]
    coef = np.full((flat.shape[0], orders.size), np.nan + 0j)
    for i, s in enumerate(spectra):
        if s is not None:
            coef[i] = s[1][: orders.size]
    shape = (*da.shape[:-1], orders.size)
    coef = coef.reshape(shape)
    dims = (*da.dims[:-1], "order")
    coords = {d: da[d] for d in da.dims[:-1]}
    coords["order"] = xr.Variable("order", orders, {"units": "1", "long_name":
                                  "engine order (per crankshaft revolution)"})
    amp = np.abs(coef)
    amp[..., 0] = coef[..., 0].real  # the mean keeps its sign
    units = da.attrs.get("units", "")
    out = xr.Dataset(
        {"amplitude": (dims, amp, {"units": units, "long_name":
                                   f"order amplitude of {variable} (half peak-to-peak)"}),
         "phase": (dims, np.angle(coef), {"units": "rad", "long_name":
                                          "phase φ_k of A_k cos(kθ + φ_k)"})},
        coords=coords,
        attrs={"variable": variable, "instance": "" if instance is None else instance,
               "cycle_deg": cycle, "cycles": int(cycles), "nyquist_order": nyq},
    )
    return out


def order_cuts(ds: xr.Dataset, variable: str, orders: Sequence[float],
               instance: str | None = None, cycles: int = 1) -> xr.DataArray:
    """Amplitude of chosen orders vs speed, dims ``(order, speed)`` (an order cut).

    An order beyond the Nyquist limit of the crank-angle step, or off the order grid of
    the cycle (e.g. 2.25, or 1.5 on a two-stroke), is refused naming the order.
    """
    ks = np.atleast_1d(np.asarray(orders, dtype=float))
    if ks.size == 0:
        raise VengineInputError("orders: give at least one order")
    nyq = nyquist_order(ds)
    for k in ks:
        if k < 0 or k > nyq + 1e-9:
            raise VengineInputError(f"order = {k:g} is beyond the Nyquist limit {nyq:g} of "
                                    f"the crank-angle step (allowed 0…{nyq:g})")
    cycle = _cycle_deg(ds)
    res = 360.0 / (cycles * cycle)
    for k in ks:
        if abs(k / res - round(k / res)) > 1e-9:
            raise VengineInputError(f"order = {k:g} is not resolved by {cycles} cycle(s) of "
                                    f"{cycle:g} deg: orders are multiples of {res:g}")
    oa = order_analysis(ds, variable, instance, max_order=float(ks.max()), cycles=cycles)
    amp = oa.amplitude.sel(order=ks, method="nearest")
    amp = amp.assign_coords(order=ks).transpose("order", "speed", ...)
    amp.attrs = {**oa.amplitude.attrs, "variable": variable}
    return amp


def half_peak_to_peak_vs_speed(ds: xr.Dataset, variable: str, instance: str | None = None,
                               cycles: int = 1) -> xr.DataArray:
    """Half the peak-to-peak over the last whole cycle(s) at each speed (all orders)."""
    cycle = _cycle_deg(ds)
    da = select_channel(ds, variable, instance).transpose("speed", ..., "crank_angle")
    ca = np.asarray(ds.crank_angle.values, dtype=float)
    flat = da.values.reshape(-1, ca.size)
    out = np.full(flat.shape[0], np.nan)
    for i, row in enumerate(flat):
        if np.any(np.isfinite(row)):
            out[i] = half_peak_to_peak(last_cycles(ca, row, cycle, cycles)[1])
    return xr.DataArray(out.reshape(da.shape[:-1]), dims=da.dims[:-1],
                        coords={d: da[d] for d in da.dims[:-1]},
                        attrs={"units": da.attrs.get("units", ""),
                               "long_name": f"half peak-to-peak of {variable}"})
