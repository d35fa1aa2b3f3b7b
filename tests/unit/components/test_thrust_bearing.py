"""Thrust bearing (axial location of a crank on HD main bearings): force law, Jacobian
against central differences on a reduced shaft, to ground and to a rigid block."""

from __future__ import annotations

import numpy as np
import pytest

from vengine.components.block import RigidBlock
from vengine.components.crankshaft import FlexibleCrankshaft
from vengine.components.journal_bearing import ThrustBearing
from vengine.components.kinematics import SpeedProgram
from vengine.errors import VengineInputError
from vengine.flex.api import reduce_model
from vengine.flex.craig_bampton import CBSettings
from vengine.flex.shaft import build_shaft
from vengine.system.assembly import System

K, CD = 2.0e8, 3.0e3


@pytest.fixture(scope="module")
def shaft():
    data = {
        "part": {"name": "shaft"},
        "material": {"E": 2.1e11, "nu": 0.3, "rho": 7850.0},
        "segments": [{"length": 0.3, "diameter": 0.06, "elements": 6}],
        "stations": [{"name": "m1", "position": 0.05}, {"name": "m2", "position": 0.25}],
        "discs": [{"name": "fw", "position": 0.15, "mass": 5.0, "polar": 0.02,
                   "diametral": 0.01}],
    }
    model = build_shaft(data)
    body = reduce_model(model, ["m1", "m2", "fw"], CBSettings(n_modes=6, remove_rigid=False))
    return body, {k: int(model.node_sets[k][0]) for k in ("m1", "m2", "fw")}


def _system(shaft, with_block):
    body, ids = shaft
    crank = FlexibleCrankshaft("crank", body, SpeedProgram(250.0), ids["fw"])
    node = crank.node(ids["m1"])
    comps = [crank]
    shell = None
    if with_block:
        block = RigidBlock("block", 300.0, (0.1, 0.05, 0.0), np.diag([10.0, 20.0, 25.0]))
        comps.append(block)
        shell = block.point(crank._coords[ids["m1"]])
    tb = ThrustBearing("thrust", node, K, CD, shell=shell)
    return System([*comps, tb]), node, tb, shell


def _fd(system, t, y, yd, h):
    n = y.size
    Jy, Jyd = np.zeros((n, n)), np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h[j]
        def f(t_, y_, yd_):  # the system reuses its buffers: copy
            return (system.evaluate(t_, y_, yd_)[0].copy(),)

        Jy[:, j] = (f(t, y + e, yd)[0] - f(t, y - e, yd)[0]) / (2 * h[j])
        Jyd[:, j] = (f(t, y, yd + e)[0] - f(t, y, yd - e)[0]) / (2 * h[j])
    return Jy, Jyd


@pytest.mark.parametrize("with_block", [False, True])
def test_force_and_jacobian(shaft, with_block):
    sys_, node, tb, shell = _system(shaft, with_block)
    rng = np.random.default_rng(3)
    t = 0.004
    y = rng.normal(size=sys_.size) * 1e-5
    yd = rng.normal(size=sys_.size) * 1e-3
    zp, zdp = node.pose(t, y, yd)[:2]
    if shell is None:  # journal against its rest position
        dx, dxd = zp[0] - node.x0[0], zdp[0]
    else:  # against the block point (at the journal's rest position)
        zs, zds = shell.pose(t, y, yd)[:2]
        dx, dxd = zp[0] - zs[0], zdp[0] - zds[0]
    out = tb.axial(t, y, yd)
    assert tb.outputs(t, y, yd) == {}
    assert out["displacement_x"] == pytest.approx(dx, rel=1e-12)
    assert out["force_x"] == pytest.approx(-K * dx - CD * dxd, rel=1e-12)
    _, Jy, Jyd = sys_.evaluate(t, y, yd)
    Jy, Jyd = Jy.copy(), Jyd.copy()
    fy, fyd = _fd(sys_, t, y, yd, np.full(sys_.size, 1e-7))
    for A, Fd in ((Jy, fy), (Jyd, fyd)):
        scale = np.abs(Fd).max(axis=0, keepdims=True) + 1e-300
        assert (np.abs(A - Fd) / np.maximum(scale, 1e-12)).max() < 1e-5


def test_thrust_bearing_rejects_bad_stiffness(shaft):
    body, ids = shaft
    crank = FlexibleCrankshaft("crank", body, SpeedProgram(250.0), ids["fw"])
    with pytest.raises(VengineInputError, match="stiffness"):
        ThrustBearing("t", crank.node(ids["m1"]), 0.0)
