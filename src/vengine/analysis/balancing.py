"""Free forces and moments of an engine model, by order (the balance of the crank train).

:func:`model_balancing` maps an :class:`~vengine.model.engine.EngineModel` onto the
closed-form phasor model of :mod:`vengine.engine.balancing` and returns the phasors in
the **engine frame** of the results (x along the crank axis, y up, angles from +y
towards +z, the crank turning about +x).

Frame mapping. :mod:`vengine.engine.balancing` has z along the crank axis and angles
from +y towards +x. With ``(x_b, y_b, z_b) = (z_e, y_e, −x_e)`` (a proper rotation) its
angles from +y_b towards +x_b are the engine's angles from +y_e towards +z_e, and its
spin +1 is the engine's rotation about +x_e; so throw and bank angles carry over
unchanged, axial positions become ``z_b = −x_e``, and every vector (force, moment)
returns as ``v_e = (−v_b,z, v_b,y, v_b,x)``.

Masses (two-mass con-rod split, :func:`vengine.engine.conrod.two_mass_split`):
reciprocating ``m_p + m_r a/l``, rotating ``m_r (1 − a/l)`` at the crank pin, ``a`` the
big end → CG distance. Throw angles and axial positions come from the crank pins of the
crankshaft geometry (as :func:`vengine.build.build_engine` takes them).

Crankshaft (``include_crankshaft=True``): its own first-order rotating force and moment
from the rigid-body mass properties of its FE mass matrix (webs, pins, counterweights):
with the first moment ``S = Σ m (y, z)`` and products of inertia ``I_xy, I_xz`` (from
``Φ_iᵀ M Φ_j`` of the rigid-body modes, exact for any consistent mass matrix), the
centrifugal force ``F = ω² Σ m r_⊥`` and its moment about ``p`` on the axis,
``M = ω² (0, I_xz + x_p S_z, −I_xy − x_p S_y)``, turn with the crank; as phasors
(``v(θ) = Re(v̂ e^{iθ})``) a crank-fixed vector ``(0, a, b)`` is ``(0, a + ib, b − ia)``.

Order phasors: ``F_k(θ) = Re(F̂_k e^{ikθ})``, θ the crank angle of the results (0 at the
TDC of cylinder 1). These are d'Alembert forces on the frame: with the block held, the
mount forces on the block sum to ``−F̂_k``. Inertia forces repeat every revolution, so
half orders are zero (gas forces are internal and leave no free force).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from vengine.engine import balancing as bal
from vengine.engine.conrod import two_mass_split
from vengine.engine.kinematics import CrankSlider as Kin
from vengine.errors import VengineInputError
from vengine.model.engine import EngineModel

Complex3 = NDArray[np.complex128]


def to_engine_frame(v_b: np.ndarray) -> np.ndarray:
    """Vector(s) of the balancing frame (z along the crank) → engine frame (x along it)."""
    v = np.asarray(v_b)
    return np.stack([-v[..., 2], v[..., 1], v[..., 0]], axis=-1)


def to_balancing_frame(v_e: np.ndarray) -> np.ndarray:
    """Engine frame → balancing frame, ``(x_b, y_b, z_b) = (z_e, y_e, −x_e)``."""
    v = np.asarray(v_e)
    return np.stack([v[..., 2], v[..., 1], -v[..., 0]], axis=-1)


@dataclass(frozen=True)
class BalanceResult:
    """Free force and moment phasors by order in the engine frame at speed ``omega``.

    ``force[i]``, ``moment[i]`` (complex (3,), N and N·m) belong to ``orders[i]``;
    ``by_source`` splits them into "reciprocating", "rotating", "crankshaft".
    """

    omega: float
    orders: tuple[float, ...]
    force: NDArray[np.complex128]  # (n_orders, 3)
    moment: NDArray[np.complex128]  # (n_orders, 3)
    reference: tuple[float, float, float]  # moment reference point, engine frame [m]
    by_source: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    model: bal.BalancingModel | None = None

    def _index(self, order: float) -> int:
        i = np.flatnonzero(np.isclose(self.orders, order))
        if i.size == 0:
            raise VengineInputError(f"order = {order:g} was not computed; orders: "
                                    f"{', '.join(f'{k:g}' for k in self.orders)}")
        return int(i[0])

    def at(self, order: float) -> tuple[Complex3, Complex3]:
        """(F̂, M̂) of one order."""
        i = self._index(order)
        return self.force[i], self.moment[i]

    def force_peak(self, order: float) -> float:
        """max over θ of |F_k(θ)| [N]."""
        return bal.peak_magnitude(self.at(order)[0])

    def moment_peak(self, order: float) -> float:
        """max over θ of |M_k(θ)| [N·m]."""
        return bal.peak_magnitude(self.at(order)[1])

    def to_dataset(self) -> xr.Dataset:
        """Amplitude and phase of each component: dims ``(order, axis)``."""
        coords = {"order": list(self.orders), "axis": ["x", "y", "z"]}
        out = {}
        for name, v, unit in (("force", self.force, "N"), ("moment", self.moment, "N m")):
            out[f"{name}_amplitude"] = xr.DataArray(np.abs(v), dims=("order", "axis"),
                                                    coords=coords, attrs={"units": unit})
            out[f"{name}_phase"] = xr.DataArray(np.angle(v), dims=("order", "axis"),
                                                coords=coords, attrs={"units": "rad"})
        return xr.Dataset(out, attrs={"omega": self.omega,
                                      "reference": list(self.reference)})


def _pins(model: EngineModel) -> tuple[np.ndarray, object]:
    """Crank pin coordinates (engine frame) and the crankshaft FE model."""
    from vengine.flex.loader import load_model

    fe = load_model(model.path(model.crankshaft.geometry))
    n = model.cylinders.count
    xyz = []
    for i in range(1, n + 1):
        key = f"crank_pin_{i}"
        if key not in fe.node_sets:
            raise VengineInputError(f"{model.source}: crankshaft has no node set {key!r}")
        xyz.append(fe.node_coords(np.array(fe.node_sets[key][:1]))[0])
    return np.array(xyz), fe


def balancing_model(model: EngineModel, reference: Sequence[float] | None = None,
                    pins: np.ndarray | None = None) -> bal.BalancingModel:
    """The :class:`vengine.engine.balancing.BalancingModel` of an engine model (one
    crankshaft; ``reference`` in the engine frame, default: on the crank axis at the
    mean axial position of the crank pins)."""
    c = model.cylinders
    if pins is None:
        pins, _ = _pins(model)
    split = two_mass_split(model.conrod.mass, c.conrod_length, model.conrod.cg_from_big_end,
                           model.conrod.inertia)
    m_rec = model.piston.mass + split.m_rec
    geo = Kin(0.5 * c.stroke, c.conrod_length, c.pin_offset)
    throws = np.arctan2(pins[:, 2], pins[:, 1])
    banks = np.zeros(c.count) if c.bank_angles is None else np.asarray(c.bank_angles)
    cyls = tuple(bal.BalancingCylinder(float(throws[i]), geo, m_rec, split.m_rot,
                                       float(banks[i]), float(-pins[i, 0]))
                 for i in range(c.count))
    ref_e = (float(np.mean(pins[:, 0])), 0.0, 0.0) if reference is None else tuple(reference)
    if len(ref_e) != 3:
        raise VengineInputError(f"reference = {reference!r}: give 3 coordinates [m]")
    ref_b = tuple(float(v) for v in to_balancing_frame(np.asarray(ref_e, dtype=float)))
    return bal.BalancingModel(cylinders=cyls, reference=ref_b)


def crankshaft_unbalance(fe, omega: float, reference_x: float) -> tuple[Complex3, Complex3]:
    """First-order force and moment phasors (engine frame) of the crankshaft's own mass
    turning at ω, from its FE mass matrix (module text)."""
    M = fe.M
    nodes = fe.dof_node
    comp = fe.dof_comp
    xyz = fe.node_coords(nodes)
    n = nodes.size

    def mode(t: tuple[float, float, float], r: tuple[float, float, float]) -> np.ndarray:
        """Rigid mode: translation t plus small rotation r (u = t + r × x, θ = r)."""
        rot = np.cross(np.asarray(r, dtype=float), xyz)
        phi = np.zeros(n)
        for j in range(3):
            sel = comp == j + 1
            phi[sel] = t[j] + rot[sel, j]
            phi[comp == j + 4] = r[j]
        return phi

    ty, tz = mode((0, 1, 0), (0, 0, 0)), mode((0, 0, 1), (0, 0, 0))
    rx, ry, rz = (mode((0, 0, 0), (1, 0, 0)), mode((0, 0, 0), (0, 1, 0)),
                  mode((0, 0, 0), (0, 0, 1)))
    mrx = M @ rx
    # rotation about x: u = (0, −z, y): ty·M·rx = −Σ m z, tz·M·rx = Σ m y
    s_y, s_z = float(tz @ mrx), float(-(ty @ mrx))
    i_xy, i_xz = float(ry @ mrx), float(rz @ mrx)  # = −Σ m x y, −Σ m x z
    w2 = float(omega) ** 2
    a, b = s_y, s_z
    force = w2 * np.array([0.0, a + 1j * b, b - 1j * a])
    am, bm = i_xz + reference_x * s_z, -i_xy - reference_x * s_y
    moment = w2 * np.array([0.0, am + 1j * bm, bm - 1j * am])
    return force, moment


def model_balancing(model: EngineModel, speed_rad_s: float,
                    orders: Sequence[float] = (0.5, 1, 1.5, 2, 4, 6),
                    include_crankshaft: bool = False,
                    reference: Sequence[float] | None = None,
                    method: bal.Method = "exact") -> BalanceResult:
    """Free force and moment phasors of ``model`` at ω = ``speed_rad_s`` (engine frame).

    Pistons and con-rods (two-mass split) by :func:`vengine.engine.balancing.free_forces`
    (``method`` "exact": Fourier coefficients of the exact crank-slider, any pin offset);
    with ``include_crankshaft`` the crank's own first-order unbalance is added. Half
    orders are zero. ``reference``: moment reference point [m], engine frame.
    """
    if not speed_rad_s > 0:
        raise VengineInputError(f"speed_rad_s = {speed_rad_s!r}; allowed > 0 rad/s")
    ks = tuple(float(k) for k in orders)
    if not ks or any(k <= 0 for k in ks):
        raise VengineInputError(f"orders = {orders!r}; allowed positive orders")
    whole = sorted({int(round(k)) for k in ks if abs(k - round(k)) < 1e-9})
    pins, fe = _pins(model)
    bm = balancing_model(model, reference, pins)
    ref_e = tuple(float(v) for v in to_engine_frame(bm.ref_point()))
    res = bal.free_forces(bm, speed_rad_s, orders=tuple(whole) or (1,), method=method)
    zeros = np.zeros((len(ks), 3), complex)
    src = {"reciprocating": (zeros.copy(), zeros.copy()),
           "rotating": (zeros.copy(), zeros.copy()),
           "crankshaft": (zeros.copy(), zeros.copy())}
    crank = crankshaft_unbalance(fe, speed_rad_s, ref_e[0]) if include_crankshaft else None
    for i, k in enumerate(ks):
        if abs(k - round(k)) > 1e-9:
            continue
        kk = int(round(k))
        rec = res.reciprocating[kk]
        src["reciprocating"][0][i] = to_engine_frame(rec.force)
        src["reciprocating"][1][i] = to_engine_frame(rec.moment)
        if kk == 1:
            src["rotating"][0][i] = to_engine_frame(res.rotating.force)
            src["rotating"][1][i] = to_engine_frame(res.rotating.moment)
            if crank is not None:
                src["crankshaft"][0][i], src["crankshaft"][1][i] = crank
    force = sum(v[0] for v in src.values())
    moment = sum(v[1] for v in src.values())
    if not include_crankshaft:
        del src["crankshaft"]
    return BalanceResult(float(speed_rad_s), ks, force, moment, ref_e, src, bm)
