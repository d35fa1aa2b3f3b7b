"""Issue-5 NVH checks of the inline-6 example (engine A) in the time domain.

Paper 000 (shared/seeds/000_c657aaa022e8c933.txt):

- §3.3: the engine rolls on its mounts at 66 Hz and the Campbell diagram of the crankcase
  surface velocity shows this resonance at 1300 rpm (3rd order: 66 × 60/3 = 1320 rpm);
- §3.1: in the harmonic analysis of the crankshaft pulley's angular velocity "the sixth
  harmonic order is the most dominant one and a resonance of this order occurs above the
  engine speed range" (rated 2200 rpm) — with the rubber damper.

One coarse sweep (`vengine.sweep.run_sweep`, 2 workers, ≤ 8 cycles per speed, the same
settings as the issue-5 sweep) at the few speeds the checks need. What the model does
and why it departs from §3.1 is in examples/inline6/NOTES.md ("Pulley orders and the
≈180 Hz resonance"): the damper cuts the 6th-order pulley peak 4× (12.7 rad/s at 2400 rpm
without the ring, 3.0 with it) and the crank mode's 6th-order resonance lies above the
range (285 Hz → 2856 rpm), but the ring mode (188 Hz, ζ 0.044, mixed with the flywheel's
wobble modes on the bearing springs at 180-192 Hz) puts a 6th-order peak at ≈1800 rpm,
inside the range. That statement is therefore a strict expected failure.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vengine.analysis.modes import linear_modes
from vengine.analysis.orders import order_analysis, order_cuts
from vengine.build import build_engine
from vengine.model.engine import load_engine
from vengine.results import read_results
from vengine.sweep import run_sweep

ENGINE = Path(__file__).parents[2] / "examples" / "inline6" / "engine.toml"
RATED_RPM = 2200.0  # paper 000 §1 / 004: 125 kW at 2200 rpm, the top of the speed range
ROLL_RPM = 1300.0  # paper 000 §3.3: roll resonance seen at 1300 rpm (66 Hz, 3rd order)
ROLL = (1100.0, 1300.0, 1500.0)
PULLEY_DOMINANT = (1500.0, 1800.0)  # inside the range where the model's 6th dominates
PULLEY_TOP = (1800.0, RATED_RPM, 2400.0, 2600.0)
SPEEDS = sorted({*ROLL, *PULLEY_DOMINANT, *PULLEY_TOP})
PULLEY = "crankshaft_pulley_angular_velocity"
ROLL_CHANNEL = "block_angular_velocity_x"
CLEAR_TORSION = 0.55  # as tests/validation/test_inline6_example.py


@pytest.fixture(scope="module")
def model():
    return load_engine(ENGINE)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("inline6_nvh") / "sweep.nc"
    res = run_sweep(ENGINE, [n * math.pi / 30.0 for n in SPEEDS], out=out, cycles=8,
                    n_workers=2)
    assert not res.failed, [p.error for p in res.failed]
    return read_results(res.path)


def _cut(ds, variable, order, rpm):
    return float(order_cuts(ds, variable, [order]).sel(order=order, speed=rpm))


def _largest_order(ds, rpm):
    oa = order_analysis(ds, PULLEY, max_order=24.0)
    a = oa.amplitude.sel(speed=rpm)
    a = a.where(a.order > 0.25, drop=True)  # the mean (order 0) is the speed, not vibration
    return float(a.order[int(np.argmax(a.values))])


# --- (a) 3rd-order roll resonance near 1300 rpm ------------------------------------------

def test_roll_mode_third_order_speed(model):
    roll = [m for m in linear_modes(build_engine(model), max_frequency_hz=150.0)
            if m.kind == "block" and m.block_motion == "roll"]
    assert len(roll) == 1, roll
    rpm = roll[0].frequency_hz * 60.0 / 3.0
    assert abs(rpm / ROLL_RPM - 1.0) <= 0.05, (roll[0].frequency_hz, rpm)


def test_roll_third_order_cut_peaks_at_1300(sweep):
    cut = {n: _cut(sweep, ROLL_CHANNEL, 3.0, n) for n in ROLL}
    assert cut[1300.0] > cut[1100.0] and cut[1300.0] > cut[1500.0], cut
    # a resonance, not a slope: the peak stands well above both neighbours (sweep of
    # issue 5: 1.02 against 0.31 / 0.35 rad/s)
    assert cut[1300.0] > 2.0 * max(cut[1100.0], cut[1500.0]), cut


# --- (b) 6th order at the pulley ---------------------------------------------------------

def test_crank_mode_sixth_order_resonance_above_rated_speed(model):
    """Linear modes with the damper: the crank mode (2nd clear torsional mode) meets the 6th
    order above rated speed; its response is seen rising at the top of the sweep."""
    modes = linear_modes(build_engine(model), max_frequency_hz=1000.0)
    f = [m.frequency_hz for m in modes
         if m.kind == "torsion" and m.torsion_share >= CLEAR_TORSION]
    assert f[1] * 60.0 / 6.0 > RATED_RPM, f


def test_sixth_order_cut_rises_toward_crank_mode(sweep):
    c = {n: _cut(sweep, PULLEY, 6.0, n) for n in (2400.0, 2600.0)}
    assert c[2600.0] > 1.2 * c[2400.0], c


@pytest.mark.parametrize("rpm", PULLEY_DOMINANT)
def test_sixth_order_dominates_pulley(sweep, rpm):
    assert _largest_order(sweep, rpm) == 6.0


@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "paper 000 §3.1 not reproduced: the model's ring mode (188 Hz, ζ 0.044, mixed with the "
    "flywheel wobble modes on the 1e9 N/m bearing springs at 180-192 Hz) gives a 6th-order "
    "pulley peak at ≈1800 rpm inside the speed range, and the 4.5th order is the largest "
    "at 2200 rpm. With the paper's rubber stiffness and the ±13 % band on the crank mode "
    "(≤ 288 Hz) the ring mode cannot be raised above 6 × 2200/60 = 220 Hz "
    "(examples/inline6/NOTES.md, 'Pulley orders and the ≈180 Hz resonance')"))
def test_sixth_order_resonance_above_speed_range(sweep):
    c = [_cut(sweep, PULLEY, 6.0, n) for n in (1500.0, 1800.0, RATED_RPM)]
    assert c[0] < c[1] < c[2], c  # still rising at rated speed: the peak lies above it
    assert _largest_order(sweep, RATED_RPM) == 6.0
