"""``vengine balance``: free forces of the model by order, JSON and polar plot."""

from __future__ import annotations

import json
import math

from typer.testing import CliRunner

from vengine.cli.main import app

runner = CliRunner()
EXAMPLE = "examples/inline6/engine.toml"


def test_balance_json_inline6_and_plot(tmp_path):
    png = tmp_path / "bal.png"
    r = runner.invoke(app, ["balance", EXAMPLE, "--speed", "2200rpm", "--orders", "1,2,6",
                            "--json", "--plot", str(png)])
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    rows = {row["order"]: row for row in out["orders"]}
    # scale: one cylinder's first-order reciprocating force m r ω² (piston 2.4 kg + ~1/3
    # of the 2.6 kg rod, r = 56.5 mm; examples/inline6/engine.toml)
    scale = 3.2 * 0.0565 * (2200 * math.pi / 30) ** 2
    for k in (1.0, 2.0):  # inline-6: first and second order free forces and moments vanish
        assert rows[k]["force_peak_N"] < 1e-9 * scale
        assert rows[k]["moment_peak_Nm"] < 1e-9 * scale
    assert rows[6.0]["force_peak_N"] > 1e-6 * scale  # 6th order: 6 A6 m r ω², small, not 0
    assert png.stat().st_size > 5000


def test_balance_bad_orders_is_a_one_line_error():
    r = runner.invoke(app, ["balance", EXAMPLE, "--orders", "1,-2"])
    assert r.exit_code == 2
    assert "--orders" in r.output and "positive" in r.output
