"""``vengine balance``: free inertia forces and moments of a model by order (no time run)."""

from __future__ import annotations

from pathlib import Path

import typer

from vengine.cli.common import print_json, user_errors


def _orders(text: str) -> list[float]:
    from vengine.errors import VengineInputError

    try:
        ks = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise VengineInputError(f"--orders = {text!r}: expected a comma list of orders, "
                                "e.g. 1,2,4,6") from None
    if not ks or any(k <= 0 for k in ks):
        raise VengineInputError(f"--orders = {text!r}: allowed positive orders")
    return ks


@user_errors
def balance(
    model: Path = typer.Argument(..., help="Engine model file (TOML)."),
    speed: str | None = typer.Option(None, help="Crank speed, e.g. 2200rpm (default: the "
                                               "model's run.speed)."),
    orders: str = typer.Option("1,2,4,6", help="Orders, comma separated."),
    crankshaft: bool = typer.Option(True, "--crankshaft/--no-crankshaft", help="Include the "
                                    "crank's own unbalance (from its FE mass matrix)."),
    json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    plot: Path | None = typer.Option(None, "--plot", help="Write a polar plot (PNG)."),
) -> None:
    """Free forces and moments of the reciprocating and rotating masses, by order, in the
    engine frame (x along the crank axis), from the model alone."""
    import numpy as np

    from vengine.analysis.balancing import model_balancing
    from vengine.engine.balancing import peak_magnitude
    from vengine.model.engine import load_engine
    from vengine.units import rpm, to_si

    m = load_engine(model)
    omega = m.run.speed if speed is None else to_si(speed, "rad/s", "--speed")
    res = model_balancing(m, omega, orders=_orders(orders), include_crankshaft=crankshaft)
    if plot is not None:
        from vengine.io import atomic_path
        from vengine.report.figures import balancing_polar_figure

        fig = balancing_polar_figure(res, title=f"{m.name}: free forces and moments at "
                                                f"{rpm(omega):.0f} rpm")
        with atomic_path(plot) as tmp:
            fig.savefig(tmp, format="png", dpi=120)
    rows = []
    for k in res.orders:
        f, mo = res.at(k)
        rows.append({"order": k, "force_peak_N": peak_magnitude(f),
                     "moment_peak_Nm": peak_magnitude(mo),
                     "force_amplitude_N": np.abs(f), "moment_amplitude_Nm": np.abs(mo)})
    if json:
        print_json({"model": m.name, "speed_rpm": rpm(omega),
                    "reference_point_m": list(res.reference), "orders": rows})
        return
    typer.echo(f"{m.name}: free inertia forces and moments at {rpm(omega):.0f} rpm "
               f"(engine frame, moments about {tuple(round(v, 4) for v in res.reference)} m)")
    typer.echo(f"{'order':>6} {'force peak [N]':>16} {'moment peak [N m]':>18}")
    for r in rows:
        typer.echo(f"{r['order']:>6g} {r['force_peak_N']:>16.4g} {r['moment_peak_Nm']:>18.4g}")
    if plot is not None:
        typer.echo(f"polar plot: {plot}")
