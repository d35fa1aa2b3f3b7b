"""``vengine report``: PNG figures and a self-contained HTML page of a results file."""

from __future__ import annotations

from pathlib import Path

import typer

from vengine.cli.common import user_errors


def report_speed(text: str | None) -> float | None:
    """``--speed`` of the report as rpm (e.g. "2200rpm" or "2200")."""
    if text is None:
        return None
    from vengine.units import rpm, to_si

    t = text.strip()
    try:
        return float(t)
    except ValueError:
        return rpm(to_si(t, "rad/s", "--speed"))


@user_errors
def report(
    results: Path = typer.Argument(..., help="Results file (NetCDF) from `vengine run`."),
    out: Path = typer.Option(Path("report"), "--out", help="Output folder (report.html, "
                             "PNG figures, report.json)."),
    model: Path | None = typer.Option(None, "--model", help="Engine model file the results "
                                      "came from (default: the one recorded in the results, "
                                      "if it exists); its hash must match."),
    no_model: bool = typer.Option(False, "--no-model", help="Do not read the model (no "
                                  "model table, balancing or natural frequencies)."),
    speed: str | None = typer.Option(None, help="Speed of the crank-angle plots, e.g. "
                                     "2200rpm (default: the highest speed without error)."),
    modes: bool = typer.Option(True, "--modes/--no-modes", help="Compute the model's linear "
                               "modes (model table, Campbell diagram)."),
    png: bool = typer.Option(True, "--png/--no-png", help="Write the PNG figures too."),
) -> None:
    """Write an HTML report (plotly, works offline) and PNG figures of a results file."""
    from vengine.report.build import build_report

    rep = build_report(results, out, model_path=model, use_model=not no_model,
                       speed_rpm=report_speed(speed), modes=modes, png=png)
    typer.echo(f"report: {rep.html} ({len(rep.pngs)} PNG figures, sections "
               f"{', '.join(rep.sections)}) in {rep.seconds:.1f} s")
    for sid, why in rep.skipped.items():
        typer.echo(f"  section {sid} not shown: {why}", err=True)
