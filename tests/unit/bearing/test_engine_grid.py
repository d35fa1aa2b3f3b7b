"""The tilt range of the engine databases (DatabaseGrid.engine) and its limits."""

from __future__ import annotations

import numpy as np
import pytest

from vengine.bearing.database import DatabaseGrid, build_database
from vengine.bearing.reynolds import ReynoldsSettings
from vengine.errors import VengineInputError


def test_engine_grid_covers_crank_bending_tilt_and_keeps_the_film_open():
    g = DatabaseGrid.engine()
    gam, dlt = np.asarray(g.gamma), np.asarray(g.delta)
    assert gam.max() == pytest.approx(0.9) and dlt.max() == pytest.approx(0.4)
    assert np.allclose(gam, -gam[::-1]) and np.allclose(dlt, -dlt[::-1])  # symmetric
    assert 0.0 in gam and 0.0 in dlt and len(gam) % 2 == 1 and len(dlt) % 2 == 1
    assert np.all(np.diff(gam) > 0) and np.all(np.diff(gam)[len(gam) // 2:] <= 0.15 + 1e-12)
    assert gam.max() ** 2 + dlt.max() ** 2 < 1.0  # |γ cos φ + δ sin φ| < 1 on the grid
    assert g.eps == DatabaseGrid.default().eps


def test_rectangular_tilt_range_and_its_limit():
    g = DatabaseGrid.default(n_gamma=5, n_delta=3, gamma_max=0.9, delta_max=0.4)
    assert max(g.gamma) == pytest.approx(0.9) and max(g.delta) == pytest.approx(0.4)
    with pytest.raises(VengineInputError, match="gamma_max² \\+ delta_max² < 1"):
        DatabaseGrid.default(gamma_max=0.9, delta_max=0.5)
    with pytest.raises(VengineInputError, match="tilt_max"):
        DatabaseGrid.default(tilt_max=0.75)  # square grids keep the old |γ|, |δ| < 1/√2
    bad = DatabaseGrid(eps=(0.0, 0.3, 0.6, 0.9), gamma=(-0.9, 0.0, 0.9), delta=(-0.5, 0, 0.5))
    with pytest.raises(VengineInputError, match="the film closes"):
        build_database([0.4], bad, ReynoldsSettings(n_phi=32, n_z=9), workers=1)


def test_tables_at_large_tilt_are_finite_and_grow_towards_edge_contact():
    """γ = 0.9: the edge film is 10 % of the centre-line minimum; load and moment grow."""
    grid = DatabaseGrid(eps=(0.0, 0.4, 0.7, 0.9), gamma=(-0.9, 0.0, 0.9), delta=(-0.4, 0, 0.4))
    t = build_database([0.37], grid, ReynoldsSettings(n_phi=48, n_z=13), workers=1)[0]
    for p in ("D", "Vp", "Vm"):
        assert np.isfinite(t.tables[p]).all()
    d = t.unscaled("D")
    f0 = np.hypot(d[2, 1, 1, 0], d[2, 1, 1, 1])
    f9 = np.hypot(d[2, 2, 1, 0], d[2, 2, 1, 1])
    assert f9 > 1.2 * f0  # ε = 0.7: the tilted film carries more
    assert abs(d[2, 2, 1, 2]) > 0.1 * f0 and d[2, 1, 1, 2] == pytest.approx(0.0, abs=1e-9)
