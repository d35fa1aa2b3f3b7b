"""Hydrodynamic slide bearing as a connector between a pin port and a shell (ground or
a second port): main bearings (crank journal node against the block) now, big-end
bearings (crank pin against the con-rod) later with the same class.

Ports
-----
A port (:class:`Port`) is anything with the interface of
:class:`~vengine.components.crankshaft.CrankNode`:

* ``pose(t, y, ẏ)`` → ``(z, ż, z̈, …)``: translation and small rotation ``z = (p, ρ)``
  (6,) in the ENGINE frame, with rate and acceleration (only the first three items are
  used here);
* ``apply_wrench(t, y, ẏ, w, D_pos, D_vel, D_acc, F, Jy, Jyd)``: force and moment
  ``w = (f, m)`` on the port's body, with its 6×6 derivatives with respect to the port's
  own pose, pose rate and pose acceleration;
* ``angle(t, y, ẏ)`` → absolute rotation about x, its rate and acceleration.

Contract used for the Jacobian of the spin: the port's angular rate about x depends on
the states only through the pose rate ``ρ̇_x`` (``∂ω/∂ρ̇_x = 1``). For a
:class:`CrankNode` this is exact: ``ω = Ω(t) + R_x·w`` and ``ρ̇_x = R_x·w`` (R(θ) leaves
the x component alone and ``(x̂ × ρ)_x = 0``), so the elastic torsion rate of the
journal enters the Jacobian. A rigid test journal with imposed spin satisfies it
trivially (ρ_x ≡ 0, ω = Ω(t)).

With a shell port (two bodies), the cross terms — forces on the pin rows from the shell
states and vice versa — cannot go through ``apply_wrench`` (it only knows its own pose).
Both ports then also need their global maps (:class:`PortMaps`): a port may provide
``pose_maps(t, y, ẏ)``; for a :class:`CrankNode` they are built here from ``pose``.

Frames and mapping
------------------
Bearing frame (:mod:`vengine.bearing.impedance`): ``x_b = y``, ``y_b = z``,
``z_b = x`` (engine axes; right-handed, the bearing axis is the crank axis). With the
relative pose ``Δz = z_pin − z_shell`` (zero shell pose for ground):

* eccentricity ``e = (Δp_y, Δp_z) − centre`` (``centre``: bore centre offset in the
  shell, engine (y, z), default 0 for a journal node on the crank axis);
* slope of the pin axis: the small rotation turns x̂ into ``x̂ + ρ × x̂ =
  (1, ρ_z, −ρ_y)``, so ``s = (Δρ_z, −Δρ_y)``;
* ``ω_pin`` = the pin port's ``angle()`` rate, ``ω_shell`` = the shell port's (0 for
  ground). The impedance uses ``ω̄ = ω_pin + ω_shell − 2β̇`` with the line-of-centres
  rate β̇ in the same (engine-fixed) frame; the database bearing has no groove (cyclic
  film), so an engine-fixed bearing frame is exact also for a rotating shell.

Loads back: the impedance returns ``(Fx, Fy)`` and the first axial moment
``(Mx, My) = ∫ z f dz`` on the pin, conjugate to ``s``. On the pin, engine frame:
``f = (0, Fx, Fy)``; ``δW = Mx δρ_z − My δρ_y`` gives ``m = (0, −My, Mx)``. The shell
gets ``(−f, −m)`` at its port (the moment ``e × f`` of the µm offset between pin and
shell centres is neglected: relative size |e|/B ≲ 10⁻³).

Jacobian: chain rule from the impedance Jacobian (4×10) through the constant maps
pose → bearing state (:data:`S_POS`, :data:`S_VEL`) and (F, M) → wrench
(:data:`W_MAP`). The film has no inertia (``D_acc = 0``).

Outputs (per bearing, SI)
-------------------------
``force_y``, ``force_z``, ``moment_y``, ``moment_z``: load on the pin (journal), engine
frame; ``eccentricity`` ε = |e|/c; ``eccentricity_y``, ``eccentricity_z``: e (journal
orbit) [m]; ``tilt_y``, ``tilt_z``: relative pin rotation Δρ_y, Δρ_z [rad];
``min_film_thickness`` [m] (exact rigid geometry, at an edge when tilted);
``min_film_angle`` [deg, 0–360]: direction of e/|e| measured from +y toward +z;
``contact_force``: magnitude of the contact part of the force [N].

Failure
-------
The impedance is finite for every finite state (saturated tables beyond the grid, contact
penalty for ε ≥ 1). A non-finite load at finite input (a NaN in the tables or the
parameters), or an eccentricity beyond ``max_eccentricity`` (default 4: the pin centre
three clearances deep in the shell, where the rigid contact geometry means nothing — a
diverged run or a contact model far too soft), raises :class:`BearingFailure`, a
:class:`~vengine.solver.generalized_alpha.SolverFailure` whose message names the
bearing, the time and the state. It is raised from inside the residual, so (limits) it
carries an empty trajectory — the integrator does not yet attach its partial trajectory
to failures raised by components — and a Newton iterate that overshoots past
``max_eccentricity`` is not retried with a smaller step (``None`` disables the guard).
Non-finite input (from another component) is passed on as NaN, so the integrator's own
step control and reporting handle it.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from vengine.bearing.contact import DEFAULT_CONTACT_PRESSURE
from vengine.bearing.database import (
    DatabaseGrid,
    build_database,
    load_database,
    save_database,
    tables_for,
)
from vengine.bearing.impedance import (
    N_WORK,
    O_CONTACT,
    O_EPS,
    O_HMIN,
    O_JAC,
    OUT_SIZE,
    P_C,
    BearingImpedance,
    evaluate_ws,
)
from vengine.bearing.reynolds import ReynoldsSettings
from vengine.bearing.tables import BearingTables
from vengine.components._kernels import (
    journal_bearings_assemble,
    journal_bearings_film,
    subtract_product,
)
from vengine.components.crankshaft import CrankNode
from vengine.errors import VengineInputError
from vengine.solver.generalized_alpha import SolverFailure, Trajectory
from vengine.system.component import Layout

# bearing state (ex, ey, ėx, ėy, sx, sy, ṡx, ṡy, ω_pin, ω_shell) from the relative pose
S_POS = np.zeros((10, 6))
S_POS[0, 1] = S_POS[1, 2] = S_POS[4, 5] = 1.0
S_POS[5, 4] = -1.0
S_VEL = np.zeros((10, 6))  # from the relative pose rate (spin rows excluded)
S_VEL[2, 1] = S_VEL[3, 2] = S_VEL[6, 5] = 1.0
S_VEL[7, 4] = -1.0
E_SPIN_PIN = np.zeros((10, 6))  # ∂ω_pin/∂ρ̇_x,pin = 1 (port contract)
E_SPIN_PIN[8, 3] = 1.0
E_SPIN_SHELL = np.zeros((10, 6))
E_SPIN_SHELL[9, 3] = 1.0
# wrench on the pin (f, m), engine frame, from (Fx, Fy, Mx, My) of the bearing frame
W_MAP = np.zeros((6, 4))
W_MAP[1, 0] = W_MAP[2, 1] = W_MAP[5, 2] = 1.0
W_MAP[4, 3] = -1.0
_ZERO6 = np.zeros((6, 6))


@runtime_checkable
class Port(Protocol):
    """Pose/wrench/angle interface of a body point (see the module docstring)."""

    def pose(self, t: float, y: np.ndarray, ydot: np.ndarray) -> tuple: ...

    def apply_wrench(self, t: float, y: np.ndarray, ydot: np.ndarray, wrench: np.ndarray,
                     D_pos: np.ndarray, D_vel: np.ndarray, D_acc: np.ndarray,
                     F: np.ndarray, Jy: np.ndarray, Jyd: np.ndarray) -> None: ...

    def angle(self, t: float, y: np.ndarray, ydot: np.ndarray
              ) -> tuple[float, float, float]: ...


@dataclass(frozen=True)
class PortMaps:
    """Global maps of a port: the pose depends on ``y[cols]`` (and ``ẏ[cols]``) with
    ``∂z/∂y = dz_dy``, ``∂ż/∂y = dzd_dy``, ``∂ż/∂ẏ = dzd_dyd`` (6×k each); a wrench ``w``
    on the port adds ``F[rows] −= G @ w``."""

    cols: np.ndarray
    dz_dy: np.ndarray
    dzd_dy: np.ndarray
    dzd_dyd: np.ndarray
    rows: np.ndarray
    G: np.ndarray


def port_maps(port: Port, t: float, y: np.ndarray, ydot: np.ndarray) -> PortMaps:
    """:class:`PortMaps` of ``port``: its own ``pose_maps`` or, for a CrankNode, from
    its ``pose`` (columns q and w of the crank, generalised force ``Zqᵀ w`` on rows w)."""
    own = getattr(port, "pose_maps", None)
    if own is not None:
        return own(t, y, ydot)
    if isinstance(port, CrankNode):
        c = port.crank
        _, _, _, Zq, Zd_q, _, _ = port.pose(t, y, ydot)
        zero = np.zeros_like(Zq)
        return PortMaps(np.concatenate([c.iq, c.iw]), np.hstack([Zq, zero]),
                        np.hstack([Zd_q, Zq]), zero.repeat(2, axis=1), np.asarray(c.iw),
                        Zq.T)
    raise VengineInputError(
        f"port {port!r} has no pose_maps(); a two-port bearing needs them for its "
        "cross-coupling Jacobian")


class BearingFailure(SolverFailure):
    """Numerical failure inside a bearing (message names the bearing and the state)."""


class JournalBearing:
    """Database-driven hydrodynamic bearing between a pin port and a shell (module doc).

    ``shell=None``: the shell is fixed (ground) with its bore centre at ``centre``
    (engine y, z). Otherwise the shell is a second :class:`Port` (block body, con-rod big
    end) and ``centre`` is the bore centre relative to the shell port's position.
    """

    state_names: tuple[str, ...] = ()

    def __init__(self, name: str, pin: Port, impedance: BearingImpedance,
                 shell: Port | None = None, centre: Sequence[float] = (0.0, 0.0),
                 max_eccentricity: float | None = 4.0):
        if not isinstance(pin, Port) or (shell is not None and not isinstance(shell, Port)):
            raise VengineInputError(f"bearing {name!r}: pin and shell must offer pose(), "
                                    "apply_wrench() and angle()")
        if max_eccentricity is not None and not max_eccentricity > 1.0:
            raise VengineInputError(f"bearing {name!r}: max_eccentricity = "
                                    f"{max_eccentricity!r} must be > 1 (or None)")
        self.name, self.pin, self.shell, self.impedance = name, pin, shell, impedance
        self.centre = np.array([float(centre[0]), float(centre[1])])
        self.max_eccentricity = max_eccentricity
        self._state = np.zeros(10)
        self._out = np.zeros(OUT_SIZE)
        self._work = np.zeros(N_WORK)

    @classmethod
    def from_tables(cls, name: str, pin: Port, tables: Sequence[BearingTables],
                    diameter: float, width: float, clearance: float, viscosity: float,
                    shell: Port | None = None, centre: Sequence[float] = (0.0, 0.0),
                    contact_threshold: float | None = None,
                    contact_pressure: float = DEFAULT_CONTACT_PRESSURE,
                    max_eccentricity: float | None = 4.0) -> JournalBearing:
        """Bearing from database tables (the B/D is picked or interpolated)."""
        t = tables_for(tables, width / diameter)
        imp = BearingImpedance(t, diameter, width, clearance, viscosity, contact_threshold,
                               contact_pressure)
        return cls(name, pin, imp, shell, centre, max_eccentricity)

    # --- Component interface ---------------------------------------------------------
    def bind(self, layout: Layout) -> None:
        self._group = None  # set by a JournalBearingBatch built for this layout

    def initial_state(self) -> np.ndarray:
        return np.zeros(0)

    @property
    def batch_key(self):
        """Bearings on a crank node of an imposed frame, in the ground, a block point or a
        con-rod big end, are evaluated by :class:`JournalBearingBatch`; others on their
        own."""
        return "journal_bearing" if _shell_kind(self) is not None else None

    @classmethod
    def batch(cls, members):
        return JournalBearingBatch.build(members)

    def _evaluate(self, t: float, y: np.ndarray, ydot: np.ndarray) -> np.ndarray:
        """Bearing state in ``self._state`` and kernel output (OUT_SIZE,)."""
        pose = self.pin.pose(t, y, ydot)
        self._pin_pose = pose
        zp, zdp = pose[0], pose[1]
        wp = self.pin.angle(t, y, ydot)[1]
        if self.shell is None:
            dz, dzd, ws = zp, zdp, 0.0
        else:
            zs, zds = self.shell.pose(t, y, ydot)[:2]
            dz, dzd, ws = zp - zs, zdp - zds, self.shell.angle(t, y, ydot)[1]
        x = self._state
        x[:] = S_POS @ dz + S_VEL @ dzd
        x[0:2] -= self.centre
        x[8], x[9] = wp, ws
        out = self._out
        if not np.all(np.isfinite(x)):
            out[:] = np.nan
            return out
        evaluate_ws(*self.impedance.arrays, x, out, self._work)
        c = self.impedance.arrays[-1][P_C]
        eps = math.hypot(x[0], x[1]) / c
        if not np.all(np.isfinite(out)) or (self.max_eccentricity is not None
                                            and eps > self.max_eccentricity):
            why = ("non-finite film load" if not np.all(np.isfinite(out)) else
                   f"eccentricity {eps:.3g} beyond max_eccentricity = {self.max_eccentricity:g}")
            raise BearingFailure(
                f"bearing {self.name!r}: {why} at t = {t:.6g} s (e = ({x[0]:.4g}, {x[1]:.4g}) "
                f"m, ė = ({x[2]:.4g}, {x[3]:.4g}) m/s, s = ({x[4]:.4g}, {x[5]:.4g}), "
                f"ω_pin = {x[8]:.6g}, ω_shell = {x[9]:.6g} rad/s)", Trajectory())
        return out

    def residual(self, t, y, ydot, F, Jy, Jyd) -> None:
        out = self._evaluate(t, y, ydot)
        w = W_MAP @ out[0:4]
        J = out[O_JAC:O_JAC + 40].reshape(4, 10)
        WJ = W_MAP @ J
        D_pos = WJ @ S_POS  # ∂w_pin/∂z_pin (= −∂w_pin/∂z_shell)
        D_vel = WJ @ (S_VEL + E_SPIN_PIN)  # ∂w_pin/∂ż_pin
        self.pin.apply_wrench(t, y, ydot, w, D_pos, D_vel, _ZERO6, F, Jy, Jyd)
        if self.shell is None:
            return
        Ds_pos = -D_pos  # ∂w_pin/∂z_shell
        Ds_vel = WJ @ (E_SPIN_SHELL - S_VEL)  # ∂w_pin/∂ż_shell
        self.shell.apply_wrench(t, y, ydot, -w, -Ds_pos, -Ds_vel, _ZERO6, F, Jy, Jyd)
        mp = (_crank_node_maps(self.pin, self._pin_pose) if isinstance(self.pin, CrankNode)
              else port_maps(self.pin, t, y, ydot))
        ms = port_maps(self.shell, t, y, ydot)
        _cross(mp, ms, Ds_pos, Ds_vel, Jy, Jyd)  # pin rows, shell columns
        _cross(ms, mp, -D_pos, -D_vel, Jy, Jyd)  # shell rows, pin columns

    def outputs(self, t, y, ydot) -> dict[str, float]:
        group = getattr(self, "_group", None)
        film = None if group is None else group.film(self, t, y, ydot)
        if film is None:
            out = self._evaluate(t, y, ydot)
            x = self._state
        else:  # the group kernel's first pass for this member (same state and film load)
            x, out = film
        w = W_MAP @ out[0:4]
        ey, ez = x[0], x[1]
        return {
            "force_y": float(w[1]), "force_z": float(w[2]),
            "moment_y": float(w[4]), "moment_z": float(w[5]),
            "eccentricity": float(out[O_EPS]),
            "min_film_thickness": float(out[O_HMIN]),
            "min_film_angle": float(math.degrees(math.atan2(ez, ey)) % 360.0),
            "eccentricity_y": float(ey), "eccentricity_z": float(ez),
            "tilt_y": float(-x[5]), "tilt_z": float(x[4]),
            "contact_force": float(math.hypot(out[O_CONTACT], out[O_CONTACT + 1])),
        }


def _shell_kind(b: JournalBearing) -> int | None:
    """0 ground, 1 block point, 2 con-rod big end (the group kernel's shells), None: the
    bearing is not for the kernel (pin not a crank node of an imposed frame, other
    shell)."""
    from vengine.components.block import BlockPoint
    from vengine.components.conrod import BigEnd

    if type(b.pin) is not CrankNode or b.pin.crank.free:
        return None
    if b.shell is None:
        return 0
    return {BlockPoint: 1, BigEnd: 2}.get(type(b.shell))


class JournalBearingBatch:
    """Hydrodynamic bearings on the crank nodes of one crank (imposed frame) in two
    compiled passes (:func:`vengine.components._kernels.journal_bearings_film` per set of
    database tables, then :func:`~vengine.components._kernels.journal_bearings_assemble`
    for all): the terms of the members' :meth:`JournalBearing.residual` (equal to
    rounding). Where a member's state or film load fails, nothing of the group is added
    and every member evaluates on its own (which reports the failure, or adds NaN, as
    before)."""

    def __init__(self, members):
        self.members = ms = tuple(members)
        c = self.crank = ms[0].pin.crank
        M, n = len(ms), c.n
        i64 = np.int64
        self.ciq = np.asarray(c.iq, dtype=i64)
        self.ciw = np.asarray(c.iw, dtype=i64)
        self.X0 = np.ascontiguousarray([b.pin.x0 for b in ms], dtype=float)
        self.T = np.ascontiguousarray([b.pin.T for b in ms], dtype=float)
        self.ROT = np.ascontiguousarray([b.pin.Rot for b in ms], dtype=float)
        self.RX = np.ascontiguousarray([b.pin.Rx for b in ms], dtype=float)
        self.KIND = np.array([_shell_kind(b) for b in ms], dtype=i64)
        self.SQ = np.zeros((M, 6), dtype=i64)
        self.SW = np.zeros((M, 6), dtype=i64)
        self.NS = np.zeros(M, dtype=i64)
        self.ZSC = np.zeros((M, 6, 6))
        self.REST = np.zeros((M, 6))
        self.ROD = np.zeros((M, 9))
        for m, b in enumerate(ms):
            if self.KIND[m] == 1:
                blk = b.shell.block
                self.SQ[m], self.SW[m], self.NS[m] = blk.iq, blk.iw, 6
                self.ZSC[m], self.REST[m] = b.shell.Z, b.shell._rest
            elif self.KIND[m] == 2:
                r = b.shell.rod
                self.SQ[m, :2], self.SW[m, :2], self.NS[m] = r.iq, r.iv, 2
                self.ROD[m] = np.concatenate([r.ec, r.en, [r.x_axial, r.g.conrod_length,
                                                           r.g.pin_offset]])
        self.CEN = np.ascontiguousarray([b.centre for b in ms], dtype=float)
        self.PARAMS = np.ascontiguousarray([b.impedance.arrays[-1] for b in ms], dtype=float)
        self.MAXE = np.array([-1.0 if b.max_eccentricity is None else b.max_eccentricity
                              for b in ms], dtype=float)
        self.STATE = np.zeros((M, 10))
        self.OUT = np.zeros((M, OUT_SIZE))
        self.work = np.zeros(N_WORK)
        self.ZP = np.zeros((M, 6, n))
        self.ZDP = np.zeros((M, 6, n))
        self.ZS = np.zeros((M, 6, 6))
        self.ZDS = np.zeros((M, 6, 6))
        self.NPSI = np.zeros((M, 3))
        # members with equal database tables (the mains, the big ends): one pass each
        passes: list[tuple[tuple, list[int]]] = []
        for m, b in enumerate(ms):
            arrays = tuple(b.impedance.arrays[:-1])
            for tabs, idx in passes:
                if all(a is c or (a.shape == c.shape and np.array_equal(a, c))
                       for a, c in zip(arrays, tabs, strict=True)):
                    idx.append(m)
                    break
            else:
                passes.append((arrays, [m]))
        self._passes = [(tabs, np.asarray(idx, dtype=i64)) for tabs, idx in passes]
        self._single = {}  # member → (its tables, [its index]) for outputs
        for tabs, idx in self._passes:
            for m in idx:
                self._single[int(m)] = (tabs, np.array([m], dtype=i64))
        for b in ms:
            b._group = self
        self._index = {id(b): m for m, b in enumerate(ms)}

    def film(self, member, t, y, ydot):
        """(bearing state, film output) of one member by the group's first pass (for its
        outputs), or None where it fails (the member's own evaluation reports it)."""
        if JournalBearing._evaluate is not _EVALUATE:
            return None
        m = self._index[id(member)]
        tabs, idx = self._single[m]
        th, om, al = self.crank.frame(t, y, ydot)
        if journal_bearings_film(
                float(th), float(om), float(al), y, ydot, self.ciq, self.ciw, idx, self.X0,
                self.T, self.ROT, self.RX, self.KIND, self.SQ, self.SW, self.ZSC, self.REST,
                self.ROD, self.CEN, *tabs, self.PARAMS, self.MAXE, self.STATE, self.OUT,
                self.work, self.ZP, self.ZDP, self.ZS, self.ZDS, self.NPSI) >= 0:
            return None
        return self.STATE[m].copy(), self.OUT[m].copy()

    @classmethod
    def build(cls, members):
        crank = members[0].pin.crank
        if not _twinned(members) or any(b.pin.crank is not crank for b in members):
            return None
        blocks = {id(b.shell.block) for b in members if _shell_kind(b) == 1}
        if len(blocks) > 1:  # the kernel stacks the crank–block terms of one block
            return None
        return cls(members)

    def residual(self, t, y, ydot, F, Jy, Jyd) -> None:
        if JournalBearing.residual is not _TWIN:  # replaced after the build (tests)
            for b in self.members:
                b.residual(t, y, ydot, F, Jy, Jyd)
            return
        th, om, al = self.crank.frame(t, y, ydot)
        th, om, al = float(th), float(om), float(al)
        for arrays, idx in self._passes:
            failed = journal_bearings_film(
                th, om, al, y, ydot, self.ciq, self.ciw, idx, self.X0, self.T, self.ROT,
                self.RX, self.KIND, self.SQ, self.SW, self.ZSC, self.REST, self.ROD,
                self.CEN, *arrays, self.PARAMS, self.MAXE, self.STATE, self.OUT, self.work,
                self.ZP, self.ZDP, self.ZS, self.ZDS, self.NPSI)
            if failed >= 0:  # reported (or NaN added) as the members do
                for b in self.members:
                    b.residual(t, y, ydot, F, Jy, Jyd)
                return
        journal_bearings_assemble(self.ciq, self.ciw, self.KIND, self.SQ, self.SW, self.NS,
                                  self.OUT, self.ZP, self.ZDP, self.ZS, self.ZDS, self.NPSI,
                                  F, Jy)


_TWIN = JournalBearing.residual
_EVALUATE = JournalBearing._evaluate


def _twinned(members) -> bool:
    """Plain :class:`JournalBearing` members with their own, unpatched residual."""
    return JournalBearing.residual is _TWIN and all(
        type(b) is JournalBearing and "residual" not in vars(b) for b in members)


class ThrustBearing:
    """Axial location of the crank for hydrodynamic main bearings (the thrust washers of
    one main bearing): a linear spring-damper along the crank axis between a journal
    port and its shell (ground, or a block port at the journal's rest position), force on
    the journal ``f_x = −k Δp_x − c Δṗ_x``, ``−f_x`` on the shell. The film bearings carry
    no axial load; without this the crank floats axially (±50 µm in a cycle of the
    inline-6 example). End play and washer films are not modelled (the same linear
    stand-in as the axial part of the linear main bearings). No output channels (the
    results schema has no thrust-bearing kind yet); :meth:`axial` gives ``force_x`` [N]
    and ``displacement_x`` [m] (journal relative to its shell)."""

    state_names: tuple[str, ...] = ()

    def __init__(self, name: str, pin: Port, stiffness: float, damping: float = 0.0,
                 shell: Port | None = None):
        if not (stiffness > 0.0 and damping >= 0.0):
            raise VengineInputError(f"thrust bearing {name!r}: stiffness = {stiffness!r} "
                                    f"must be > 0 and damping = {damping!r} >= 0")
        self.name, self.pin, self.shell = name, pin, shell
        self.k, self.c = float(stiffness), float(damping)
        self._D_pos = np.zeros((6, 6))
        self._D_pos[0, 0] = -self.k
        self._D_vel = np.zeros((6, 6))
        self._D_vel[0, 0] = -self.c
        self._x0 = float(np.asarray(pin.x0)[0]) if shell is None else 0.0

    def bind(self, layout: Layout) -> None:
        pass

    def initial_state(self) -> np.ndarray:
        return np.zeros(0)

    def _relative(self, t, y, ydot) -> tuple[float, float]:
        pose = self.pin.pose(t, y, ydot)
        self._pin_pose = pose
        dx, dxd = float(pose[0][0]) - self._x0, float(pose[1][0])
        if self.shell is not None:
            zs, zds = self.shell.pose(t, y, ydot)[:2]
            dx, dxd = dx - float(zs[0]), dxd - float(zds[0])
        return dx, dxd

    def residual(self, t, y, ydot, F, Jy, Jyd) -> None:
        dx, dxd = self._relative(t, y, ydot)
        w = np.zeros(6)
        w[0] = -self.k * dx - self.c * dxd
        D_pos, D_vel = self._D_pos, self._D_vel
        self.pin.apply_wrench(t, y, ydot, w, D_pos, D_vel, _ZERO6, F, Jy, Jyd)
        if self.shell is None:
            return
        self.shell.apply_wrench(t, y, ydot, -w, D_pos, D_vel, _ZERO6, F, Jy, Jyd)
        mp = (_crank_node_maps(self.pin, self._pin_pose) if isinstance(self.pin, CrankNode)
              else port_maps(self.pin, t, y, ydot))
        ms = port_maps(self.shell, t, y, ydot)
        _cross(mp, ms, -D_pos, -D_vel, Jy, Jyd)  # pin rows, shell columns
        _cross(ms, mp, -D_pos, -D_vel, Jy, Jyd)  # shell rows, pin columns

    def outputs(self, t, y, ydot) -> dict[str, float]:
        return {}

    def axial(self, t, y, ydot) -> dict[str, float]:
        dx, dxd = self._relative(t, y, ydot)
        return {"force_x": -self.k * dx - self.c * dxd, "displacement_x": dx}


def cached_database(width_ratio: float, grid: DatabaseGrid | None = None,
                    settings: ReynoldsSettings | None = None,
                    folder: str | os.PathLike[str] | None = None) -> list[BearingTables]:
    """Tables for ``width_ratio`` built on demand and cached on disk (checksummed HDF5,
    re-read through :func:`load_database`) under ``folder`` (default
    ``$VENGINE_CACHE`` or ``~/.cache/vengine``), keyed by B/D, grid and settings.
    Default grid: :meth:`DatabaseGrid.engine` (tilt γ to 0.9, δ to 0.4); a build takes
    ~40 s per B/D on 2 cores."""
    grid = grid or DatabaseGrid.engine()
    s = (settings or ReynoldsSettings()).validate()
    key = json.dumps([round(float(width_ratio), 12), asdict(grid), asdict(s)], sort_keys=True)
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    root = Path(folder or os.environ.get("VENGINE_CACHE", Path.home() / ".cache" / "vengine"))
    path = root / "bearings" / f"bd_{width_ratio:.4f}_{digest}.h5"
    if not path.is_file():
        import sys
        import time

        print(f"vengine: building the bearing database for B/D = {width_ratio:.4f} "
              f"(once; cached as {path})", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        save_database(path, build_database([float(width_ratio)], grid, s))
        print(f"vengine: bearing database built in {time.perf_counter() - t0:.0f} s",
              file=sys.stderr, flush=True)
    return load_database(path)


def hydrodynamic_main_bearing(model, name: str, node: CrankNode,
                              shell: Port | None = None) -> JournalBearing:
    """Main bearing of an engine model (``model.main_bearings`` hydrodynamic: geometry,
    oil, database file or a cached database built on demand) on a crank journal node.
    ``shell``: the block port at the journal's rest position (None: ground), bore centred
    on the crank axis."""
    mb = model.main_bearings
    ratio = mb.width / mb.diameter
    tables = (load_database(model.path(mb.database)) if mb.database else
              cached_database(ratio))
    return JournalBearing.from_tables(name, node, tables, mb.diameter, mb.width,
                                      mb.clearance, mb.oil.eta(), shell=shell)


def _crank_node_maps(node: CrankNode, pose: tuple) -> PortMaps:
    """:func:`port_maps` of a CrankNode from a pose already evaluated at this state."""
    c = node.crank
    Zq, Zd_q = pose[3], pose[4]
    n = Zq.shape[1]
    dz, dzd = np.zeros((6, 2 * n)), np.empty((6, 2 * n))
    dz[:, :n] = Zq
    dzd[:, :n], dzd[:, n:] = Zd_q, Zq
    cols = getattr(node, "_jb_cols", None)
    if cols is None:
        cols = node._jb_cols = np.concatenate([c.iq, c.iw]).astype(np.int64)
        node._jb_rows = np.asarray(c.iw, dtype=np.int64)
    return PortMaps(cols, dz, dzd, None, node._jb_rows, np.ascontiguousarray(Zq.T))


def _cross(rows: PortMaps, cols: PortMaps, D_pos: np.ndarray, D_vel: np.ndarray,
           Jy: np.ndarray, Jyd: np.ndarray) -> None:
    """Jacobian of the wrench on the ``rows`` port through the pose of the ``cols`` port
    (``dzd_dyd = None``: zero)."""
    G = np.ascontiguousarray(rows.G)
    rr = np.asarray(rows.rows, dtype=np.int64)
    cc = np.asarray(cols.cols, dtype=np.int64)
    subtract_product(Jy, rr, cc, G,
                     np.ascontiguousarray(D_pos @ cols.dz_dy + D_vel @ cols.dzd_dy))
    if cols.dzd_dyd is not None and np.any(cols.dzd_dyd):
        subtract_product(Jyd, rr, cc, G, np.ascontiguousarray(D_vel @ cols.dzd_dyd))
