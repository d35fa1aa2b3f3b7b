"""The inline-6 example on its spring main bearings (engine.toml) with the hydrodynamic
big-end bearings of engine_hd.toml (con-rods with their own states, components.conrod)
in a time run: 2 cycles at 1° steps.

- the run completes; the big-end films stay open on the centre line (ε < 1) and the
  edge film of the tilted pin (crank bending and the linear main bearings tilt the pins
  by ~6·10⁻⁴ rad against the rigid, untilted big ends) stays within the contact
  threshold band (measured −0.8 µm against h_c = 2.25 µm);
- the peak big-end load is the firing load: the gas force peak less the inertia of the
  masses the big end carries at firing TDC, within 10 %.

Where the loads are read. Generalized-α satisfies the equations at
``(t_n + αf h, y_{n+αf}, ẏ_{n+αm})``; at the step end points the integrated con-rod sits
O(a h²) (≈ 2 µm at 1°, a ≈ 3000 m/s²) off the exactly imposed path of the crank pin —
most of the minimum film — so end-point film loads are off by tens of kN near firing
(measured here: peaks 79–94 kN at end points against 114 kN at the α points and by
hand). The checks read the bearings at the α points. ρ∞ = 0.5, as in engine_hd.toml:
with 0.8 a big end leaving edge contact rings (a 455 kN one-sample spike at an α point
in the HD example; examples/inline6/NOTES.md).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vengine.build import build_engine, gas_pressure
from vengine.model.engine import HydrodynamicBearings, load_engine
from vengine.solver.generalized_alpha import SolverSettings, integrate

EXAMPLE = "examples/inline6/engine.toml"
SETTINGS = SolverSettings(rho_inf=0.5, rtol=1e-6)


def big_end_bearings(model) -> HydrodynamicBearings:
    """The big ends of the HD example (examples/inline6/engine_hd.toml: B = 35 mm on the
    78 mm pins, c = 45 µm radial, 15W-40 at 110 °C ≈ 9.0 mPa s; NOTES.md, "Bearings"),
    which also shares its cached database (B/D 0.449) with tests/validation/
    test_inline6_hd.py."""
    return load_engine(Path(EXAMPLE).with_name("engine_hd.toml")).big_end_bearings


@pytest.fixture(scope="module")
def run():
    base = load_engine(EXAMPLE)
    model = base.model_copy(update={"big_end_bearings": big_end_bearings(base)})
    engine = build_engine(model)
    assert [b.name for b in engine.big_end_bearings] == \
        [f"big_end_bearing_{i}" for i in range(1, 7)]
    assert all(engine.kinds[b.name] == "journal_bearing" for b in engine.big_end_bearings)
    system = engine.system
    n = 720  # 1° steps per cycle
    h = math.radians(1.0) / model.run.speed
    tr = integrate(system, system.initial_state(), 0.0, h, 2 * n, SETTINGS)
    t, y, yd = tr.arrays()
    assert len(t) == 2 * n + 1
    am, af, _ = SETTINGS.coefficients()
    k = slice(n, 2 * n)  # the second cycle
    ta = t[k] + af * h
    ya = y[k] + af * (y[n + 1:] - y[k])
    yda = yd[k] + am * (yd[n + 1:] - yd[k])
    out = {}
    for b in engine.big_end_bearings:
        o = [b.outputs(*p) for p in zip(ta, ya, yda, strict=True)]
        out[b.name] = {key: np.array([x[key] for x in o]) for key in o[0]}
    return model, engine, out, system.outputs(t[-1], y[-1], yd[-1])


def test_big_end_films_stay_open(run):
    model, engine, out, _ = run
    c = model.big_end_bearings.clearance
    h_min = min(float(o["min_film_thickness"].min()) for o in out.values())
    eps_max = max(float(o["eccentricity"].max()) for o in out.values())
    tilt = max(float(np.hypot(o["tilt_y"], o["tilt_z"]).max()) for o in out.values())
    print(f"big-end min film thickness {h_min * 1e6:.2f} µm (edge), max eccentricity "
          f"{eps_max:.3f} (centre film {c * (1 - eps_max) * 1e6:.2f} µm), max pin tilt "
          f"{tilt:.2e} rad")
    assert eps_max < 1.0
    assert h_min > -0.05 * c  # within the contact threshold band (h_c = 0.05 c)
    assert all(np.isfinite(v).all() for o in out.values() for v in o.values())


def test_peak_big_end_load_is_the_firing_load(run):
    """Reference by hand: at firing TDC the gas force p_max·A pushes the rod onto the pin;
    the piston and the small-end share of the rod (m_rec = m_p + m_r a/l, a: big end → CG)
    decelerate with r ω² (1 + λ), and the big-end share m_r (1 − a/l) turns on the crank
    circle with r ω²: both inertia forces point away from the crank and unload the pin
    (a rigid-rod estimate, exact at TDC; the pressure peak is a few degrees after TDC,
    where the inertia is ~1 % smaller)."""
    model, engine, out, last = run
    c = model.cylinders
    r, l, om = 0.5 * c.stroke, c.conrod_length, model.run.speed
    m_r, a, m_p = model.conrod.mass, model.conrod.cg_from_big_end, model.piston.mass
    pressure = gas_pressure(model)[0]
    p_max = max(pressure(phi) for phi in np.radians(np.arange(-60.0, 60.0, 0.05)))
    gas = p_max * math.pi / 4 * c.bore**2
    m_rec, m_rot = m_p + m_r * a / l, m_r * (1.0 - a / l)
    inertia = m_rec * r * om**2 * (1.0 + r / l) + m_rot * r * om**2
    ref = gas - inertia
    peaks = np.array([np.hypot(o["force_y"], o["force_z"]).max() for o in out.values()])
    print(f"peak big-end loads {np.round(peaks / 1e3, 2)} kN; reference {ref / 1e3:.2f} kN "
          f"(gas {gas / 1e3:.2f} kN, inertia {inertia / 1e3:.2f} kN)")
    assert np.all(np.abs(peaks / ref - 1.0) < 0.10)
    # the con-rods report the crank-slider channels (same names as CrankSlider)
    for k in ("pressure", "piston_position", "side_force", "rod_force", "torque",
              "gas_torque", "inertia_torque"):
        assert all(f"cylinder_{i}.{k}" in last for i in range(1, 7))
