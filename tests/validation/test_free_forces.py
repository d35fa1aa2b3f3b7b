"""Free inertia forces of the crank train through a rigid block on very stiff mounts.

Rigid crankshaft (the example's beam model without counterweights, so that the crank
itself is balanced, reduced to its rigid-body modes: ``max_frequency = 1 Hz`` keeps only
them — translations and tilts on the bearings, the spin is the imposed frame), main
bearings and mounts very stiff, crank speed
imposed, gas pressure constant. Then the block hardly moves and the sum of the mount
forces is the free (shaking) force of the crank train: pistons and con-rods through the
liners, the crank through the main bearings. Checked by order (Fourier over the last
cycle) against the closed forms of :mod:`vengine.engine.balancing` (exact harmonics),
with the con-rod split exactly as its CG kinematics give: reciprocating
``m_p + m_r a/l``, rotating ``m_r (1 − a/l)``.

* inline-6 (throws 0/240/120/120/240/0): 1st and 2nd order force zero;
* inline-4 (throws 0/180/180/0, 5 journals): free 2nd order force ``4 A2 m r ω²`` along
  the cylinder axis (y), 1st order zero;
* a constant cylinder pressure adds no force on the block (gas on the head and on the
  piston cancel inside the engine).

Levels reached (2200 rpm, 2° steps, bearings and mounts 1e10 N/m): inline-6 1st and
2nd order ~1e-11 of one cylinder's first-order force ``m r ω²`` (rounding); inline-4
2nd order 2.4e-3 above ``4 A2 m r ω²``, 6e-4 after extrapolating to rigid bearings and
mounts (the difference scales with 1/k), 1st order ~1e-10; a constant 40 bar against
1 bar changes the mount force sum by ~4e-4 of one piston's gas force. What is left
beyond rounding is the compliance of the springs (it scales with 1/k): the crank and the
block move by µm on 1e10 N/m springs, and their own inertia forces on that motion add a
few N to the reactions.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from vengine.build import build_engine
from vengine.engine.balancing import free_forces, inline_engine
from vengine.engine.kinematics import CrankSlider as Kin
from vengine.engine.kinematics import exact_harmonics, series_coefficients
from vengine.model.engine import load_engine
from vengine.run import run_steady
from vengine.solver.generalized_alpha import SolverSettings

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "inline6"
RPM = 2200.0
OMEGA = RPM * 2.0 * math.pi / 60.0
M_P, M_R, L_ROD, A_ROD = 2.4, 2.6, 0.205, 0.062
R_CRANK = 0.0565
M_REC = M_P + M_R * A_ROD / L_ROD
M_ROT = M_R * (1.0 - A_ROD / L_ROD)
F1 = M_REC * R_CRANK * OMEGA**2  # first-order force amplitude of one cylinder


def _crank_toml(throws: list[int]) -> str:
    text = (EXAMPLE / "crankshaft.toml").read_text()
    text = re.sub(r"\[\[counterweights\]\].*?(?=\n\[)", "", text, flags=re.S)
    text = re.sub(r"throws = \d+", f"throws = {len(throws)}", text)
    return re.sub(r"throw_angles = \[[^\]]*\]", f"throw_angles = {throws}", text)


def _engine_toml(n: int, firing: list[int], pressure_bar: float, k: float = 1e10) -> str:
    stiff = f"[{k:g}, {k:g}, {k:g}, 1e8, 1e8, 1e8]"
    damp = "[2e4, 2e4, 2e4, 0, 0, 0]"
    mounts = "".join(
        f"\n[[block.mounts]]\nposition = [{x}, 0.0, {z}]\nstiffness = {stiff}\n"
        f"damping = {damp}\n" for x in (0.1, 0.9) for z in (-0.3, 0.3))
    return f"""
name = "free-force test"
[cylinders]
count = {n}
bore = "108 mm"
stroke = "113 mm"
conrod_length = "205 mm"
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


def _run(tmp: Path, throws: list[int], firing: list[int], pressure_bar: float = 1.0,
         cycles: int = 2, k: float = 1e10):
    tmp.mkdir(parents=True, exist_ok=True)
    (tmp / "crankshaft.toml").write_text(_crank_toml(throws))
    (tmp / "engine.toml").write_text(_engine_toml(len(throws), firing, pressure_bar, k))
    rows = "\n".join(f"{a}, {pressure_bar}" for a in range(-360, 360, 30))
    (tmp / "p.csv").write_text(f"crank_angle [deg], {RPM} rpm [bar]\n{rows}\n")
    engine = build_engine(load_engine(tmp / "engine.toml"))
    # stiff springs: an absolute Newton tolerance of 1e-12 is below the rounding of
    # 1e10 N/m × positions of O(1 m); 1e-10 is still far below the motions (~1e-7 m)
    res = run_steady(engine, cycles=cycles, tolerance=1e-12, min_cycles=cycles,
                     solver=SolverSettings(rho_inf=0.6, atol=1e-10))
    ch = res.channels
    f = sum(np.stack([ch[f"{m.name}.force_{a}"] for a in "xyz"], axis=1)
            for m in engine.mounts)
    a_block = np.stack([ch[f"block.acceleration_{a}"] for a in "xyz"], axis=1)
    return res.crank_angle_deg, f, engine.block.mass * a_block


def _orders(theta_deg, signal, orders=(1, 2)):
    th = np.radians(theta_deg)
    return {k: 2.0 * np.mean(signal * np.exp(-1j * k * th)[:, None], axis=0) for k in orders}


@pytest.fixture(scope="module")
def inline6(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("i6"), [0, 240, 120, 120, 240, 0],
                [1, 5, 3, 6, 2, 4])


@pytest.fixture(scope="module")
def inline4(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("i4"), [0, 180, 180, 0], [1, 3, 4, 2])


@pytest.fixture(scope="module")
def inline4_soft(tmp_path_factory):
    """Bearings and mounts 1/3 as stiff: the compliance error scales with 1/k."""
    return _run(tmp_path_factory.mktemp("i4s"), [0, 180, 180, 0], [1, 3, 4, 2], k=1e10 / 3)


def test_inline6_first_and_second_order_zero(inline6):
    th, f, _ = inline6
    o = _orders(th, f)
    level = max(np.abs(o[k]).max() for k in (1, 2)) / F1
    print(f"inline-6: |F1|, |F2| of the mount sum / (m r ω²) = "
          f"{np.abs(o[1]).max() / F1:.2e}, {np.abs(o[2]).max() / F1:.2e}")
    assert level < 1e-9
    # the closed form agrees that there is nothing to find
    bal = free_forces(inline_engine([0, 240, 120, 120, 240, 0], 0.13, Kin(R_CRANK, L_ROD),
                                    M_REC, M_ROT), OMEGA, method="exact")
    assert bal.reciprocating[2].force_peak < 1e-9 * F1


def test_inline4_second_order(inline4, inline4_soft):
    th, f, inertia = inline4
    o = _orders(th, f)
    o_soft = _orders(inline4_soft[0], inline4_soft[1])
    g = Kin(R_CRANK, L_ROD)
    A2_exact = abs(exact_harmonics(g, max_order=4)[2])
    A2_series = series_coefficients(g.lam)[2]
    bal = free_forces(inline_engine([0, 180, 180, 0], 0.13, g, M_REC, M_ROT), OMEGA,
                      orders=(1, 2), method="exact")
    expected = bal.reciprocating[2].force_peak
    assert expected == pytest.approx(4 * A2_exact * F1, rel=1e-9)
    got = abs(o[2][1])
    rel = got / expected - 1.0
    # Richardson in the compliance 1/k (error ∝ (ω/ω_n)² ∝ 1/k): rigid-limit value
    rigid = (3.0 * got - abs(o_soft[2][1])) / 2.0
    rel_rigid = rigid / expected - 1.0
    print(f"inline-4: 2nd order |F_y| = {got:.2f} N at k = 1e10 N/m (rel. diff {rel:.2e}), "
          f"{abs(o_soft[2][1]):.2f} N at k/3; rigid limit {rigid:.2f} N (rel. diff "
          f"{rel_rigid:.2e}); closed form 4 A2 m r ω² = "
          f"{expected:.2f} N (series A2: {4 * A2_series * F1:.2f} N); "
          f"1st order {np.abs(o[1]).max() / F1:.2e} m r ω²; x, z of 2nd order "
          f"{abs(o[2][0]):.2e}, {abs(o[2][2]):.2e} N; block inertia 2nd order "
          f"{np.abs(_orders(th, inertia)[2]).max():.2e} N")
    assert abs(rel) < 3e-3
    assert abs(rel_rigid) < 1e-3
    assert np.abs(o[1]).max() < 1e-6 * F1
    assert abs(o[2][0]) < 1e-6 * expected and abs(o[2][2]) < 2e-3 * expected


def test_constant_pressure_gives_no_block_force(inline4, tmp_path):
    th, f0, _ = inline4
    th1, f1, _ = _run(tmp_path, [0, 180, 180, 0], [1, 3, 4, 2], pressure_bar=40.0)
    diff = np.abs(f1 - f0).max()
    print(f"constant 40 bar vs 1 bar: max |ΔΣF_mount| = {diff:.2e} N "
          f"(gas force per piston {39e5 * math.pi / 4 * 0.108**2:.0f} N)")
    assert diff < 1e-3 * 39e5 * math.pi / 4 * 0.108**2
