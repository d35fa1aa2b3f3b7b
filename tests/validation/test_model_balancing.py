"""Balancing from the engine model (vengine.analysis.balancing.model_balancing).

1. Closed forms through the model route: an inline-4 TOML model has the free
   second-order force ``4 A2 m_rec r ω²`` along the cylinder axis (+y) and no first
   order (Taylor, *The Internal-Combustion Engine in Theory and Practice*, vol. 2, ch. 8:
   inline-4 with throws 0/180/180/0; A2 the exact second Fourier coefficient of the
   piston acceleration, ``vengine.engine.kinematics.exact_harmonics``); the inline-6
   example has no free first or second order force or moment from its pistons and rods
   (mirror-symmetric 0/240/120/120/240/0 crank).
2. **Balancing from the model equals the mount reactions of a rigid-body run.** An
   inline-3 (throws 0/240/120: free 1st and 2nd order *moments*, no forces from pistons
   and rods) with a deliberately unbalanced crank (counterweights on webs 1 and 2 only)
   runs on a rigid crank (rigid-body modes only), very stiff bearings and mounts, at
   imposed speed and constant gas pressure (approach of tests/validation/test_free_forces.py).
   The block then hardly moves and the mount forces and moments on it are minus the free
   force and moment of the crank train, phase included. The model route must give the
   same phasors, per order and axis, with the crankshaft's own unbalance
   (``include_crankshaft=True``, from its FE mass matrix; it reaches the mounts since
   the crankshaft component has centrifugal terms in its rotating frame).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from vengine.analysis.balancing import model_balancing, to_balancing_frame, to_engine_frame
from vengine.engine.kinematics import CrankSlider as Kin
from vengine.engine.kinematics import exact_harmonics
from vengine.model.engine import load_engine

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "inline6"
RPM = 2200.0
OMEGA = RPM * math.pi / 30.0
M_P, M_R, L_ROD, A_ROD, R_CRANK = 2.4, 2.6, 0.205, 0.062, 0.0565  # the example's values
M_REC = M_P + M_R * A_ROD / L_ROD  # two-mass split (vengine.engine.conrod)
F1 = M_REC * R_CRANK * OMEGA**2


def _crank_toml(throws: list[int], counterweights: str = "") -> str:
    text = (EXAMPLE / "crankshaft.toml").read_text()
    text = re.sub(r"\[\[counterweights\]\].*?(?=\n\[)", counterweights, text, flags=re.S)
    text = re.sub(r"throws = \d+", f"throws = {len(throws)}", text)
    return re.sub(r"throw_angles = \[[^\]]*\]", f"throw_angles = {throws}", text)


def _engine_toml(n: int, firing: list[int], k: float = 1e10) -> str:
    stiff = f"[{k:g}, {k:g}, {k:g}, 1e8, 1e8, 1e8]"
    mounts = "".join(
        f"\n[[block.mounts]]\nposition = [{x}, 0.0, {z}]\nstiffness = {stiff}\n"
        "damping = [2e4, 2e4, 2e4, 0, 0, 0]\n" for x in (0.1, 0.9) for z in (-0.3, 0.3))
    return f"""
name = "model balancing test"
[cylinders]
count = {n}
bore = "108 mm"
stroke = "{2 * R_CRANK * 1e3} mm"
conrod_length = "{L_ROD * 1e3} mm"
firing_order = {firing}
[crankshaft]
geometry = "crankshaft.toml"
modes = 2
max_frequency = "1 Hz"
damping_ratio = 0.05
[conrod]
mass = "{M_R} kg"
cg_from_big_end = "{A_ROD * 1e3} mm"
inertia = "0.012 kg*m^2"
[piston]
mass = "{M_P} kg"
[main_bearings]
model = "linear"
stiffness = "{k:g} N/m"
damping = "2e5 N*s/m"
[gas]
model = "table"
file = "p.csv"
[run]
speed = "{RPM} rpm"
step = "2 deg"
rho_inf = 0.6
[block]
mass = 50
inertia = [5, 5, 5, 0, 0, 0]
{mounts}"""


def _write(tmp: Path, throws: list[int], firing: list[int], counterweights: str = ""):
    tmp.mkdir(parents=True, exist_ok=True)
    (tmp / "crankshaft.toml").write_text(_crank_toml(throws, counterweights))
    (tmp / "engine.toml").write_text(_engine_toml(len(throws), firing))
    rows = "\n".join(f"{a}, 1.0" for a in range(-360, 360, 30))
    (tmp / "p.csv").write_text(f"crank_angle [deg], {RPM} rpm [bar]\n{rows}\n")
    return load_engine(tmp / "engine.toml")


def test_frame_mapping_is_a_proper_rotation():
    e = np.eye(3)
    b = to_balancing_frame(e)  # rows: images of x_e, y_e, z_e
    assert np.linalg.det(b) == pytest.approx(1.0)
    assert np.allclose(to_engine_frame(b), e)
    # crank axis x_e ↦ −z_b; the engine's +z_e (90° from +y in the sense of rotation) ↦ +x_b
    assert np.allclose(b[0], [0, 0, -1]) and np.allclose(b[2], [1, 0, 0])


def test_inline4_model_second_order_force(tmp_path):
    model = _write(tmp_path, [0, 180, 180, 0], [1, 3, 4, 2])
    res = model_balancing(model, OMEGA, orders=(0.5, 1, 2, 4))
    a2 = abs(exact_harmonics(Kin(R_CRANK, L_ROD), max_order=4)[2])
    f2, m2 = res.at(2)
    expected = 4.0 * a2 * F1
    print(f"inline-4 model route: |F2_y| = {abs(f2[1]):.3f} N, 4 A2 m r ω² = {expected:.3f} N")
    assert abs(f2[1]) == pytest.approx(expected, rel=1e-12)
    assert abs(f2[0]) < 1e-9 * F1 and abs(f2[2]) < 1e-9 * F1
    # pistons at TDC at θ = 0 → second-order force +4 A2 m r ω² cos 2θ along +y
    assert f2[1].real == pytest.approx(expected, rel=1e-12)
    assert res.moment_peak(2) < 1e-9 * F1  # mirror-symmetric crank: no free moment
    assert res.force_peak(1) < 1e-9 * F1 and res.force_peak(0.5) == 0.0


def test_inline6_example_first_and_second_order_zero():
    model = load_engine(EXAMPLE / "engine.toml")
    res = model_balancing(model, OMEGA, orders=(1, 2, 6))
    for k in (1, 2):
        print(f"inline-6 example order {k}: |F| = {res.force_peak(k):.2e} N, "
              f"|M| = {res.moment_peak(k):.2e} N m (pistons and rods)")
        assert res.force_peak(k) < 1e-9 * F1
        assert res.moment_peak(k) < 1e-9 * F1 * 0.13
    # 6th order of an inline-6: 6 A6 m r ω² along y, A6 of the exact harmonics
    a6 = abs(exact_harmonics(Kin(R_CRANK, L_ROD), max_order=6)[6])
    assert res.force_peak(6) == pytest.approx(6 * a6 * F1, rel=1e-9)


# ----- model route vs mount reactions of a rigid-body run --------------------------------

CW = """[[counterweights]]
webs = [1, 2]
mass = "1.6 kg"
radius = "62 mm"
inertia = "0.0035 kg*m^2"
angle = 180
"""


@pytest.fixture(scope="module")
def inline3_run(tmp_path_factory):
    from vengine.build import build_engine
    from vengine.run import run_steady
    from vengine.solver.generalized_alpha import SolverSettings

    tmp = tmp_path_factory.mktemp("i3")
    model = _write(tmp, [0, 240, 120], [1, 2, 3], CW)
    engine = build_engine(model)
    res = run_steady(engine, cycles=2, tolerance=1e-12, min_cycles=2,
                     solver=SolverSettings(rho_inf=0.6, atol=1e-10))
    ch = res.channels
    bal = model_balancing(model, OMEGA, orders=(1, 2))
    bal_crank = model_balancing(model, OMEGA, orders=(1, 2), include_crankshaft=True)
    ref = np.asarray(bal.reference)
    force = sum(np.stack([ch[f"{m.name}.force_{a}"] for a in "xyz"], axis=1)
                for m in engine.mounts)
    moment = 0.0
    for m, mt in zip(engine.mounts, model.block.mounts, strict=True):
        f = np.stack([ch[f"{m.name}.force_{a}"] for a in "xyz"], axis=1)
        mm = np.stack([ch[f"{m.name}.moment_{a}"] for a in "xyz"], axis=1)
        moment = moment + np.cross(np.asarray(mt.position) - ref, f) + mm
    return res.crank_angle_deg, force, moment, bal, bal_crank


def _phasor(theta_deg, x, k):
    """ĉ_k with x(θ) = Re(ĉ_k e^{ikθ}) over whole revolutions."""
    return 2.0 * np.mean(x * np.exp(-1j * k * np.radians(theta_deg))[:, None], axis=0)


@pytest.mark.parametrize("order", [1, 2])
def test_model_balancing_equals_mount_reactions(inline3_run, order):
    th, force, moment, _, bal = inline3_run
    f_run, m_run = _phasor(th, force, order), _phasor(th, moment, order)
    f_mod, m_mod = bal.at(order)
    f_scale = max(np.abs(f_mod).max(), F1)
    m_scale = max(np.abs(m_mod).max(), F1 * 0.13)
    df = np.abs(f_run + f_mod).max() / f_scale
    dm = np.abs(m_run + m_mod).max() / m_scale
    print(f"order {order}: model F̂ = {np.round(f_mod, 1)} N, run −ΣF_mount = "
          f"{np.round(-f_run, 1)} N; model M̂ = {np.round(m_mod, 1)} N m, run = "
          f"{np.round(-m_run, 1)} N m; rel. diff F {df:.1e}, M {dm:.1e}")
    # 5e-3: the run's residual is the spring compliance through the crankshaft
    # component (no centrifugal terms in its rotating frame: ~m_crank Ω² δ, δ ~ µm on
    # 1e10 N/m) and the block's inertia, measured at 2.4e-3 of the 2nd-order force in
    # test_free_forces.py at the same stiffness; 2° steps resolve orders 1, 2 exactly
    assert df < 5e-3
    assert dm < 5e-3
    # the check has teeth: the free moment of this inline-3 is not small
    assert np.abs(m_mod).max() > 0.3 * F1 * 0.13


def test_crank_unbalance_from_the_fe_mass_matrix(inline3_run):
    """Counterweights of 1.6 kg at 62 mm on webs 1 and 2, opposite throw 1 (at 0°): a
    static unbalance 2 × 1.6 × 0.062 kg m towards −y at θ = 0 (the pins and webs of a
    0/240/120 crank cancel), i.e. F̂ = ω² S (0, −1, +i)."""
    bal_crank = inline3_run[4]
    f1 = bal_crank.by_source["crankshaft"][0][0]
    s = 2 * 1.6 * 0.062 * OMEGA**2
    print(f"crank unbalance: F̂ = {np.round(f1, 1)} N; counterweights alone {s:.1f} N")
    assert f1[1].real == pytest.approx(-s, rel=1e-6) and abs(f1[1].imag) < 1e-6 * s
    assert f1[2] == pytest.approx(-1j * f1[1], rel=1e-12)
