"""Matplotlib figures of the analyses (Agg canvas, no pyplot state).

Every function builds a :class:`matplotlib.figure.Figure` directly (``Figure()``, never
``pyplot``), so nothing leaks between calls or threads; save with ``fig.savefig(path)``.
Inputs are the outputs of :mod:`vengine.analysis` (orders, campbell, balancing,
bearing_views) or a results dataset.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from vengine.analysis.balancing import BalanceResult
from vengine.analysis.campbell import natural_frequencies as _nat_freqs
from vengine.analysis.orders import select_channel
from vengine.errors import VengineInputError
from vengine.units import rpm


def _figure(size: tuple[float, float] = (8.0, 5.0)) -> Figure:
    return Figure(figsize=size, layout="constrained")


def campbell_figure(campbell_da: xr.DataArray, order_lines: Iterable[float] = (),
                    natural_frequencies: Iterable[object] = (),
                    title: str | None = None, vmin: float | None = None,
                    vmax: float | None = None) -> Figure:
    """Campbell diagram: speed [rpm] × frequency [Hz], colour = level [dB re ref].

    Run-up data (``attrs['kind'] == 'run_up'``) as a colour map; steady speeds as dots
    at ``k n/60``. ``order_lines``: orders drawn as rays ``f = k n/60``;
    ``natural_frequencies``: horizontal lines (numbers or modes with ``frequency_hz``).
    """
    if set(campbell_da.dims) != {"speed", "frequency"}:
        raise VengineInputError(f"campbell_da dims {campbell_da.dims}; expected (speed, "
                                "frequency)")
    da = campbell_da.transpose("speed", "frequency")
    ref = da.attrs.get("reference")
    unit = da.attrs.get("reference_units", "")
    label = f"level [dB re {ref:g} {unit}]" if ref is not None else "level [dB]"
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    n = np.asarray(da.speed.values, dtype=float)
    f = np.asarray(da.frequency.values, dtype=float)
    z = np.asarray(da.values, dtype=float)
    if da.attrs.get("kind") == "steady":
        ii, jj = np.nonzero(np.isfinite(z))
        art = ax.scatter(n[ii], f[jj], c=z[ii, jj], s=18, cmap="viridis", vmin=vmin, vmax=vmax)
    else:
        order = np.argsort(n)
        art = ax.pcolormesh(n[order], f, z[order].T, shading="nearest", cmap="viridis",
                            vmin=vmin, vmax=vmax)
    fig.colorbar(art, ax=ax, label=label)
    lo, hi = float(np.nanmin(n)), float(np.nanmax(n))
    span = np.array([0.0, 1.05 * hi] if lo == hi else [lo, hi])
    for k in order_lines:
        ax.plot(span, k * span / 60.0, color="w", lw=0.8, ls="--")
        ax.annotate(f"{k:g}", (span[1], k * span[1] / 60.0), color="k", fontsize=7,
                    xytext=(2, 0), textcoords="offset points", annotation_clip=False)
    for fn in _freqs(natural_frequencies):
        ax.axhline(fn, color="r", lw=0.8, ls=":")
        ax.annotate(f"{fn:.0f} Hz", (span[0], fn), color="r", fontsize=7,
                    xytext=(2, 2), textcoords="offset points")
    ax.set_xlabel("engine speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_ylim(0.0, float(f.max()))
    ax.set_title(title or f"Campbell diagram: {da.attrs.get('variable', '')}")
    return fig


def _freqs(values: Iterable[object]) -> np.ndarray:
    vals = list(values)
    return _nat_freqs(vals) if vals else np.zeros(0)


def order_cuts_figure(cuts: xr.DataArray, title: str | None = None,
                      log: bool = False) -> Figure:
    """Order cuts: amplitude of each order vs speed (``cuts`` from :func:`order_cuts`)."""
    if "order" not in cuts.dims or "speed" not in cuts.dims:
        raise VengineInputError(f"cuts dims {cuts.dims}; expected (order, speed)")
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    n = np.asarray(cuts.speed.values, dtype=float)
    marker = "o" if n.size < 30 else None
    for k in cuts.order.values:
        ax.plot(n, np.asarray(cuts.sel(order=k).values, dtype=float), marker=marker,
                label=f"order {k:g}")
    unit = cuts.attrs.get("units", "")
    ax.set_xlabel("engine speed [rpm]")
    ax.set_ylabel(f"amplitude [{unit}]")
    if log:
        ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.set_title(title or f"order cuts: {cuts.attrs.get('variable', '')}")
    return fig


def balancing_polar_figure(result: BalanceResult, title: str | None = None) -> Figure:
    """Free force and moment phasors by order (polar: |component|, phase) in the engine
    frame; one marker per order and axis (y, z for forces; y, z for moments)."""
    fig = _figure((10.0, 5.0))
    axes = [fig.add_subplot(1, 2, i + 1, projection="polar") for i in range(2)]
    markers = {"x": "s", "y": "o", "z": "^"}
    # rounding noise (1e-12 N m where a layout cancels) is not drawn
    tiny = 1e-9 * max(float(np.abs(result.force).max(initial=0.0)),
                      float(np.abs(result.moment).max(initial=0.0)))
    for ax, vec, what in ((axes[0], result.force, "free force [N]"),
                          (axes[1], result.moment, "free moment [N m]")):
        for i, k in enumerate(result.orders):
            for j, axis in enumerate("xyz"):
                v = complex(vec[i, j])
                if abs(v) <= tiny:
                    continue
                ax.plot([0.0, np.angle(v)], [0.0, abs(v)], lw=1.0, color=f"C{i % 10}")
                ax.plot([np.angle(v)], [abs(v)], markers[axis], color=f"C{i % 10}",
                        label=f"order {k:g}, {axis}")
        ax.set_title(what)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(-0.15, -0.2))
    fig.suptitle(title or f"balancing at {rpm(result.omega):.0f} rpm "
                 "(phasor Re(v e^{ikθ}), engine frame)")
    return fig


def polar_load_figure(load: xr.Dataset, title: str | None = None) -> Figure:
    """Polar load diagram: the load vector's tip over the cycle (from :func:`polar_load`),
    in the (y, z) plane, kN."""
    fig = _figure((6.0, 6.0))
    ax = fig.add_subplot(1, 1, 1)
    fy, fz = load.force_y.values / 1e3, load.force_z.values / 1e3
    ax.plot(fy, fz, lw=1.0)
    sc = ax.scatter(fy, fz, c=load.crank_angle.values, s=4, cmap="twilight")
    fig.colorbar(sc, ax=ax, label="crank angle [deg]")
    ax.plot([0], [0], "k+")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("F_y [kN]")
    ax.set_ylabel("F_z [kN]")
    ax.grid(True, alpha=0.3)
    ax.set_title(title or f"polar load diagram: {load.attrs.get('bearing', '')} "
                 f"(load on the {load.attrs.get('on', 'shell')})")
    return fig


def orbit_figure(orb: xr.Dataset, title: str | None = None) -> Figure:
    """Journal orbit e/c in the clearance circle (from :func:`orbit`)."""
    fig = _figure((6.0, 6.0))
    ax = fig.add_subplot(1, 1, 1)
    t = np.linspace(0.0, 2.0 * np.pi, 361)
    ax.plot(np.cos(t), np.sin(t), "k", lw=0.8, label="clearance circle")
    ax.plot(orb.y.values, orb.z.values, lw=1.0, label="journal centre")
    ax.set_aspect("equal")
    ax.set_xlim(-1.05, 1.05)
    ax.set_ylim(-1.05, 1.05)
    ax.set_xlabel("e_y / c")
    ax.set_ylabel("e_z / c")
    ax.legend(fontsize=8)
    ax.set_title(title or f"orbit: {orb.attrs.get('bearing', '')} "
                 f"(c = {orb.attrs.get('clearance', float('nan')) * 1e6:.1f} µm)")
    return fig


def min_film_figure(film: xr.Dataset, title: str | None = None) -> Figure:
    """Minimum film thickness [µm] vs crank angle and its angle in the shell."""
    fig = _figure((8.0, 6.0))
    ax = fig.add_subplot(2, 1, 1)
    a = film.crank_angle.values
    ax.plot(a, film.thickness.values * 1e6)
    ax.plot([film.attrs["at_crank_angle"]], [film.attrs["min_thickness"] * 1e6], "rv",
            label=f"min {film.attrs['min_thickness'] * 1e6:.2f} µm at "
                  f"{film.attrs['at_crank_angle'] % 720:.0f}°")
    ax.set_ylabel("min film thickness [µm]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax2 = fig.add_subplot(2, 1, 2, sharex=ax)
    if "angle" in film:
        ax2.plot(a, film.angle.values, ".", ms=2)
    ax2.set_ylabel("angle of min film [deg]")
    ax2.set_xlabel("crank angle [deg]")
    ax2.grid(True, alpha=0.3)
    ax.set_title(title or f"minimum film: {film.attrs.get('bearing', '')}")
    return fig


def trace_figure(ds: xr.Dataset, variable: str, instances: Sequence[str] | None = None,
                 speed: float | None = None, title: str | None = None) -> Figure:
    """A channel vs crank angle, one line per instance (and per speed if ``speed`` None)."""
    da = select_channel(ds, variable, None)
    if speed is not None:
        speeds = np.asarray(da.speed.values, dtype=float)
        if not np.any(np.isclose(speeds, speed)):
            raise VengineInputError(f"speed = {speed:g} rpm; allowed {speeds.tolist()}")
        da = da.sel(speed=speeds[np.isclose(speeds, speed)][0:1])
    inst = [d for d in da.dims if d not in ("speed", "crank_angle")]
    fig = _figure((9.0, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    a = np.asarray(ds.crank_angle.values, dtype=float)
    for n in da.speed.values:
        row = da.sel(speed=n)
        if inst:
            names = [str(v) for v in row[inst[0]].values]
            for name in instances or names:
                if name not in names:
                    raise VengineInputError(f"instances: {name!r} is not a {inst[0]}; "
                                            f"allowed {', '.join(names)}")
                ax.plot(a, row.sel({inst[0]: name}).values, lw=0.9,
                        label=f"{name}, {float(n):g} rpm")
        else:
            ax.plot(a, row.values, lw=0.9, label=f"{float(n):g} rpm")
    ax.set_xlabel("crank angle [deg]")
    ax.set_ylabel(f"{variable} [{da.attrs.get('units', '')}]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title or da.attrs.get("long_name", variable))
    return fig
