"""Rotating-frame terms of the flexible crankshaft (issue 4) against closed forms.

(a) Jeffcott rotor seen from the rotating frame: a disc (mass m, polar J_p, diametral
    J_d) at mid-span of a light shaft on two stiff radial bearings, the shaft spinning at
    a constant Ω (dynamometer mode). By symmetry the disc's translation and tilt
    decouple.
    * Translation (no gyroscopic moment): rotating-frame equations
      ``m ẍ − 2mΩ ẏ + (k − mΩ²) x = 0`` (and y), whose roots are exactly
      ``ω = ω_n ± Ω`` (Genta, *Dynamics of Rotating Systems*, Springer 2005, §2.3 and
      §3.3: a Jeffcott rotor's whirl at ω_n in the inertial frame is seen at ω_n ∓ Ω
      from the rotating frame). Needs the spin softening −mΩ² and Coriolis 2mΩ together.
    * Tilt: inertial-frame whirl ``J_d ω² ∓ J_p Ω ω − k_t = 0`` (Genta 2005, §4.4, rigid
      disc with gyroscopic moment on a massless shaft; Lalanne & Ferraris, *Rotordynamics
      Prediction in Engineering*, 2nd ed. 1998, ch. 2), forward
      ``ω_F = (J_pΩ + √(J_p²Ω² + 4 J_d k_t)) / (2 J_d)``, backward ω_B with −J_pΩ; seen
      from the rotating frame at ``|ω_F − Ω|`` and ``ω_B + Ω``. Needs the polar-inertia
      terms of :class:`vengine.flex.body.RotationIntegrals`.
    ω_n and k_t are the model's own Ω = 0 values (so the check is of the Ω terms); they
    are also compared with the Euler–Bernoulli closed forms 48EI/L³ and 12EI/L (within
    1 %: the model is a Timoshenko beam).
(b) Centrifugal load: an unbalanced, nearly rigid rotor — a counterweight-like lump with
    its centre of gravity at radius e on an axis node, plus a radial arm (beam of mass m_a from the
    axis to radius e, like a crank web) — on stiff bearings at constant Ω. In a run the
    sum of the bearing reactions is the closed form ``(m e + m_a e/2) Ω²`` (the rotating
    unbalance); with the rotating-frame terms off it is zero (the unbalance is not
    carried anywhere else).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vengine.components.crankshaft import FlexibleCrankshaft
from vengine.components.journal_spring import JournalSpring
from vengine.components.kinematics import SpeedProgram
from vengine.flex.api import reduce_model
from vengine.flex.chain import Chain
from vengine.flex.craig_bampton import CBSettings
from vengine.flex.frame import Material
from vengine.flex.lumped import disc_inertia
from vengine.flex.section import annulus, rectangle
from vengine.flex.shaft import build_shaft
from vengine.solver.generalized_alpha import SolverSettings, integrate
from vengine.system.assembly import System

E, L, D = 2.1e11, 0.6, 0.03
M_DISC, J_P, J_D = 10.0, 0.06, 0.05  # J_p ≠ 2 J_d: a thin disc has no splitting
# in the rotating frame (its gyroscopic matrix there is Ω (J_p − 2 J_d))
K_BEARING = 1e12


def _jeffcott_body():
    data = {"part": {"name": "jeffcott"},
            "material": {"E": E, "nu": 0.3, "rho": 1.0},  # shaft mass 4e-4 kg vs 10 kg
            "segments": [{"length": L, "diameter": D, "elements": 8}],
            "discs": [{"name": "disc", "position": L / 2, "mass": M_DISC, "polar": J_P,
                       "diametral": J_D}]}
    fe = build_shaft(data)
    body = reduce_model(fe, ["start", "end", "disc"], CBSettings(n_modes=6,
                                                                 remove_rigid=False))
    return body, {k: fe.node_sets[k][0] for k in ("start", "end", "disc")}


def _rotating_frequencies(body, nodes, omega):
    """Natural frequencies (rad/s) of the linearised system in the rotating frame:
    eigenvalues of ``Jyd ẏ + Jy y = 0`` of the assembled system at constant Ω."""
    crank = FlexibleCrankshaft("rotor", body, SpeedProgram(omega), nodes["start"], 1e9,
                               0.0, initial_speed=omega)
    bear = [JournalSpring(f"b{i}", crank.node(nodes[k]), K_BEARING, 0.0,
                          K_BEARING if k == "start" else 0.0)
            for i, k in enumerate(("start", "end"))]
    s = System([crank, *bear])
    y = s.initial_state()
    _, Jy, Jyd = (a.copy() for a in s.evaluate(0.0, y, np.zeros_like(y)))
    # Jyd = diag(I, M̃) is well conditioned: reduce to a standard eigenproblem (QZ on the
    # pencil (−Jy, Jyd) loses the low frequencies next to the 1e12 N/m bearing rows)
    lam = np.linalg.eigvals(np.linalg.solve(Jyd, -Jy))
    w = np.abs(lam.imag)
    return np.sort(w[w > 1.0])


def _near(w, target):
    return w[np.argmin(np.abs(w - target))]


def test_jeffcott_whirl_in_the_rotating_frame():
    body, nodes = _jeffcott_body()
    EI = E * math.pi * D**4 / 64
    w0 = _rotating_frequencies(body, nodes, 0.0)
    wn_cf = math.sqrt(48 * EI / L**3 / M_DISC)  # Euler–Bernoulli, central mass
    wt_cf = math.sqrt(12 * EI / L / J_D)  # central moment on a simply supported beam
    wn, wt = _near(w0, wn_cf), _near(w0, wt_cf)
    assert wn == pytest.approx(wn_cf, rel=1e-2)
    assert wt == pytest.approx(wt_cf, rel=1e-2)
    kt = J_D * wt**2
    for omega in (150.0, 300.0):
        w = _rotating_frequencies(body, nodes, omega)
        # translation: ω_n ± Ω exactly
        for target in (wn + omega, wn - omega):
            assert _near(w, target) == pytest.approx(target, rel=1e-6)
        # tilt with gyroscopic moment; 1e-5: the shaft's own mass (4e-5 of the disc's,
        # ~2e-4 of the tilt inertia) has centrifugal/gyroscopic terms the closed form lacks
        # (measured 1.6e-6 at 300 rad/s, the same with 16 elements or 1e13 N/m bearings)
        root = math.sqrt((J_P * omega) ** 2 + 4 * J_D * kt)
        wf, wb = (J_P * omega + root) / (2 * J_D), (-J_P * omega + root) / (2 * J_D)
        f_fwd, f_bwd = _near(w, abs(wf - omega)), _near(w, wb + omega)
        assert f_fwd == pytest.approx(abs(wf - omega), rel=1e-5)
        assert f_bwd == pytest.approx(wb + omega, rel=1e-5)
        # the splitting itself (Ω (2 J_d − J_p)/J_d to first order) to 1e-3 of its size
        split = (wb + omega) - abs(wf - omega)
        assert split > 0.1 * omega
        assert f_bwd - f_fwd == pytest.approx(split, rel=1e-3)


M_CW, E_CW = 2.0, 0.05  # lump (counterweight-like) at radius e on an axis node
ARM_T, ARM_B, RHO = 0.02, 0.04, 7850.0  # radial arm section and density
OMEGA_B = 100.0


def _unbalanced_rotor():
    ch = Chain()
    sec = annulus(0.1, 0.0, 0.3, "shaft")
    a = ch.node((0.0, 0.0, 0.0))
    mid = ch.line(a, (0.15, 0, 0), 4, sec, (0, 1, 0))
    b = ch.line(mid, (0.3, 0, 0), 4, sec, (0, 1, 0))
    # the lump: CG at (0, 0, e) from the axis node (off the node: its offset carries it)
    J = disc_inertia(np.array([1.0, 0, 0]), 1e-3, 5e-4)
    ch.mass(mid, M_CW, (0.0, 0.0, E_CW), J, "counterweight")
    # radial arm from the axis node to radius e along +z, 4 elements
    ch.line(mid, (0.15, 0.0, E_CW), 4, rectangle(ARM_T, ARM_B, 0.3, "arm"), (1, 0, 0))
    ch.name("a", a)
    ch.name("b", b)
    ch.name("mid", mid)
    # 1000× steel's modulus: the rotor's own deflection δ adds an unbalance ∫δ dm Ω² that
    # the closed form lacks (9e-5 of it with steel; ~1e-7 here)
    fe = ch.model("unbalanced", Material(E=2.1e14, nu=0.3, rho=RHO))
    # the shaft itself must not carry an unbalance: its mass is on the axis
    body = reduce_model(fe, ["a", "b", "mid"], CBSettings(n_modes=8, remove_rigid=False))
    return body, {k: fe.node_sets[k][0] for k in ("a", "b", "mid")}


@pytest.mark.parametrize("terms", [True, False])
def test_centrifugal_load_on_the_bearings(terms):
    body, nodes = _unbalanced_rotor()
    k, c = 1e11, 2e5
    crank = FlexibleCrankshaft("rotor", body, SpeedProgram(OMEGA_B), nodes["a"], 1e9, 0.3,
                               initial_speed=OMEGA_B, rotating_frame_terms=terms)
    bear = [JournalSpring(f"b{i}", crank.node(nodes[n]), k, c, k if n == "a" else 0.0)
            for i, n in enumerate(("a", "b"))]
    s = System([crank, *bear])
    h = math.radians(1.0) / OMEGA_B
    tr = integrate(s, s.initial_state(), 0.0, h, 720, SolverSettings(rho_inf=0.6))
    t, y, yd = tr.arrays()
    out = s.outputs(t[-1], y[-1], yd[-1])
    f = np.array([sum(out[f"b{i}.force_{a}"] for i in range(2)) for a in "yz"])
    m_arm = RHO * ARM_T * ARM_B * E_CW
    closed = (M_CW * E_CW + m_arm * E_CW / 2) * OMEGA_B**2  # rotating unbalance m e Ω²
    if not terms:
        assert np.linalg.norm(f) < 1e-6 * closed
        return
    # direction: the unbalance is along +z of the body, at angle Ω t in the engine frame
    th = OMEGA_B * t[-1]
    u = np.array([-math.sin(th), math.cos(th)])  # R(θ) ẑ in the (y, z) plane
    # the bearings pull the rotor inwards: their reaction on it is −m e Ω² along u
    assert np.linalg.norm(f) == pytest.approx(closed, rel=1e-5)
    assert float(f @ u) == pytest.approx(-closed, rel=1e-5)
