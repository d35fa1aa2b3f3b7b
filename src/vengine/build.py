"""Model → components → one system (the assembler of the virtual engine).

:func:`build_engine` reads the crankshaft geometry, reduces it (Craig–Bampton), calibrates
the gas model, fits the damper, and returns the components wired together. The solver
gets only the assembled :class:`vengine.system.assembly.System`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vengine.components.block import Mount, RigidBlock
from vengine.components.conrod import ConrodPiston
from vengine.components.coupled_inertia import CoupledInertia
from vengine.components.crank_slider import CrankSlider, CylinderGeometry
from vengine.components.crankshaft import FlexibleCrankshaft
from vengine.components.journal_spring import JournalSpring
from vengine.components.kinematics import Rotation, SpeedProgram
from vengine.errors import VengineInputError
from vengine.model.engine import EngineModel
from vengine.system.assembly import System


@dataclass
class EngineSystem:
    """The assembled engine and the handles that results and analyses need."""

    model: EngineModel
    system: System
    crank: FlexibleCrankshaft
    rotation: Rotation
    cylinders: list[CrankSlider | ConrodPiston]
    bearings: list[Any]
    damper: CoupledInertia | None
    front_end: CoupledInertia | None
    kinds: dict[str, str] = field(default_factory=dict)  # component name -> kind
    info: dict[str, Any] = field(default_factory=dict)
    block: RigidBlock | None = None
    mounts: list[Mount] = field(default_factory=list)
    big_end_bearings: list[Any] = field(default_factory=list)  # HD big ends, if modelled


def reduce_crankshaft(model: EngineModel):
    """Build the crankshaft FE model and reduce it with its connection nodes as interface."""
    from vengine.flex.api import reduce_model
    from vengine.flex.craig_bampton import CBSettings
    from vengine.flex.loader import load_model

    cs = model.crankshaft
    fe = load_model(model.path(cs.geometry))
    n = model.cylinders.count
    pins = [f"crank_pin_{i}" for i in range(1, n + 1)]
    mains = sorted((k for k in fe.node_sets if k.startswith("main_journal_")),
                   key=lambda k: int(k.rsplit("_", 1)[1]))
    missing = [k for k in pins if k not in fe.node_sets]
    if missing:
        raise VengineInputError(f"{model.source}: crankshaft {cs.geometry} has no node set "
                                f"{missing[0]!r} ({n} cylinders need crank_pin_1..{n})")
    ends = [cs.pulley_node, cs.gear_node, cs.reference_node]
    for k in ends:
        if k not in fe.node_sets:
            raise VengineInputError(f"{model.source}: crankshaft node set {k!r} not found")
    names = ends + mains + pins
    body = reduce_model(fe, names, CBSettings(n_modes=cs.modes, remove_rigid=False))
    nodes = {k: int(fe.node_sets[k][0]) for k in names}
    return body, nodes, mains, pins


def gas_pressure(model: EngineModel):
    """Cylinder pressure p(φ) [Pa], φ after firing TDC [rad], at the run speed."""
    from vengine.engine.gas import PressureTable, WiebeCycle, calibrate, cycle_angle, to_table
    from vengine.engine.kinematics import CrankSlider as Kin

    g, c = model.gas, model.cylinders
    om = model.run.speed
    if g.model == "table":
        table = PressureTable.from_csv(model.path(g.file), strokes=c.strokes)
        info = {"source": g.file}
    else:
        cyc = WiebeCycle(bore=c.bore, geometry=Kin.from_stroke(c.stroke, c.conrod_length),
                         compression_ratio=g.compression_ratio, strokes=c.strokes,
                         p_intake=g.intake_pressure, T_intake=g.intake_temperature,
                         p_exhaust=g.exhaust_pressure, soc=g.start_of_combustion,
                         duration=g.combustion_duration)
        if g.imep is not None:
            cyc = calibrate(cyc, imep_target=g.imep)
        else:
            cyc = calibrate(cyc, brake_power=g.brake_power, omega=om, n_cylinders=c.count,
                            mechanical_efficiency=g.mechanical_efficiency)
        table = to_table({om: cyc})
        from vengine.engine.gas import indicated_work

        w_i = indicated_work(cyc) * c.count  # per cycle, all cylinders
        info = {"fuel_energy_J": cyc.fuel_energy,
                "indicated_torque": w_i / cycle_angle(c.strokes),
                "brake_torque": w_i / cycle_angle(c.strokes) * g.mechanical_efficiency}
    a_ext, p_ext = table.extended()
    a0, cyc = float(a_ext[0]), float(table.cycle)
    rows: dict[float, np.ndarray] = {}

    def pressure(phi: float, omega: float = om) -> float:
        """The table at speed ω (rows between table speeds cached), periodic in φ."""
        key = round(float(omega), 3)
        row = rows.get(key)
        if row is None:
            i, w = _speed_row(table, key)
            row = (1.0 - w) * p_ext[i] + w * p_ext[min(i + 1, table.speeds.size - 1)]
            if len(rows) < 4096:
                rows[key] = row
        return float(np.interp(a0 + (phi - a0) % cyc, a_ext, row))

    return pressure, table, info


def _speed_row(table, omega: float) -> tuple[int, float]:
    from vengine.engine.gas_table import _speed_weights

    return _speed_weights(table.speeds, float(omega))


def fit_damper(model: EngineModel):
    from vengine.damper.fit import fit_maxwell
    from vengine.damper.target import target_from_static

    d = model.damper
    f0, f1 = d.fit_band
    target = target_from_static(d.static_stiffness, tuple(d.stiffness_ratio),
                                tuple(d.loss_factor), f0, f1)
    return fit_maxwell(target, n_members=d.members, f_min=f0, f_max=f1)


def build_engine(model: EngineModel, rotation: Rotation | None = None) -> EngineSystem:
    """Components of ``model`` wired into one system (imposed flywheel speed)."""
    free = model.run.mode == "governor"
    rot = None if free else (rotation or SpeedProgram(model.run.speed))
    body, nodes, mains, pins = reduce_crankshaft(model)
    cs = model.crankshaft
    crank = FlexibleCrankshaft("crankshaft", body, rot, nodes[cs.reference_node],
                               cs.max_frequency, cs.damping_ratio,
                               initial_speed=model.run.speed)
    crank.named_nodes = {"pulley": nodes[cs.pulley_node], "flywheel": nodes[cs.reference_node]}
    kinds = {"crankshaft": "crankshaft"}
    comps: list[Any] = [crank]
    block = None
    if model.block is not None:
        bm = model.block
        block = RigidBlock("block", bm.mass, bm.cg, bm.inertia)
        comps.append(block)
        kinds["block"] = "block"

    def shell(node_id: int):
        """Block port at a crank node's rest position (None: ground)."""
        return None if block is None else block.point(crank._coords[node_id])
    cyl = model.cylinders
    geo = CylinderGeometry(bore=cyl.bore, conrod_length=cyl.conrod_length,
                           conrod_cg=model.conrod.cg_from_big_end,
                           conrod_mass=model.conrod.mass,
                           conrod_inertia=model.conrod.inertia,
                           piston_mass=model.piston.mass, pin_offset=cyl.pin_offset)
    pin_xyz = np.array([crank._coords[nodes[p]] for p in pins])
    throws = np.arctan2(pin_xyz[:, 2], pin_xyz[:, 1])
    banks = np.zeros(cyl.count) if cyl.bank_angles is None else np.array(cyl.bank_angles)
    from dataclasses import replace as _replace

    from vengine.engine.gas import firing_angles_from_throws

    firing = firing_angles_from_throws(cyl.firing_order, throws, cyl.strokes, banks)
    pressure, table, gas_info = gas_pressure(model)
    cylinders = []
    big_ends: list[Any] = []
    for i, p in enumerate(pins):
        at = None if block is None else block.point((crank._coords[nodes[p]][0], 0.0, 0.0))
        g_i = _replace(geo, axis_angle=float(banks[i]))
        if model.big_end_bearings is None:
            c = CrankSlider(f"cylinder_{i + 1}", crank.node(nodes[p]), g_i, pressure,
                            float(firing[i]), block=at)
        else:  # con-rod with its own states on an HD big-end bearing
            c = ConrodPiston(f"cylinder_{i + 1}", crank.node(nodes[p]), g_i, pressure,
                             float(firing[i]), block=at)
            be = _big_end_bearing(model, f"big_end_bearing_{i + 1}", crank.node(nodes[p]),
                                  c.big_end)
            big_ends.append(be)
            kinds[be.name] = "journal_bearing"
        cylinders.append(c)
        kinds[c.name] = "crank_slider"
    comps += cylinders
    comps += big_ends
    bearings = []
    mb = model.main_bearings
    for i, m in enumerate(mains):
        if mb.model == "linear":
            axial = mb.axial_stiffness if i + 1 == mb.thrust_bearing else 0.0
            b = JournalSpring(f"main_bearing_{i + 1}", crank.node(nodes[m]), mb.stiffness,
                              mb.damping, axial, shell=shell(nodes[m]))
        else:
            b = _hydrodynamic_bearing(model, f"main_bearing_{i + 1}", crank.node(nodes[m]),
                                      shell(nodes[m]))
            if getattr(mb, "thrust_bearing", None) == i + 1:  # axial location of the crank
                from vengine.components.journal_bearing import ThrustBearing

                comps.append(ThrustBearing("thrust_bearing", crank.node(nodes[m]),
                                           mb.axial_stiffness, mb.axial_damping,
                                           shell=shell(nodes[m])))
        bearings.append(b)
        kinds[b.name] = "journal_bearing"
    comps += bearings
    damper = front = None
    info: dict[str, Any] = {"firing_angles_deg": np.degrees(firing).tolist(), **gas_info,
                            "crank_modes_hz": crank.frequencies_hz.tolist()}
    if model.damper is not None:
        fit = fit_damper(model)
        damper = CoupledInertia("damper", crank.node(nodes[cs.pulley_node]),
                                model.damper.ring_inertia, fit.k_T0, 0.0, fit.k_T, fit.b_T)
        comps.append(damper)
        kinds["damper"] = "damper"
        info["damper_fit"] = {"k_T0": fit.k_T0, "k_T": list(fit.k_T), "b_T": list(fit.b_T),
                              "max_error_stiffness": fit.max_rel_error_stiffness,
                              "max_error_loss_factor": fit.max_rel_error_loss_factor}
    if model.front_end is not None:
        fe = model.front_end
        i_crank = float(body.rigid_mass[3, 3])
        i_red = i_crank * fe.inertia / (i_crank + fe.inertia)
        c0 = 2.0 * np.sqrt(fe.mesh_stiffness / i_red) * i_red * fe.damping_ratio  # errata 13
        front = CoupledInertia("front_end", crank.node(nodes[cs.gear_node]), fe.inertia,
                               fe.mesh_stiffness, c0)
        comps.append(front)
        kinds["front_end"] = "front_end"
    mounts = []
    if block is not None:
        for i, mt in enumerate(model.block.mounts):
            mo = Mount(f"mount_{i + 1}", block.point(mt.position), mt.stiffness, mt.damping,
                       mt.rotation)
            mounts.append(mo)
            kinds[mo.name] = "mount"
        comps += mounts
    if free:
        from vengine.components.flywheel_load import FlywheelLoad

        inertia = crank.J_axis + sum(c.J for c in (damper, front) if c is not None)
        speed = model.run.speed
        # no friction model yet: the load absorbs the indicated torque (minus what the
        # damper and modal damping dissipate); start the governor there
        torque0 = gas_info.get("indicated_torque", 0.0)
        load = FlywheelLoad("load", crank, lambda t: speed, torque0, inertia,
                            model.run.governor_bandwidth)
        comps.append(load)
        kinds["load"] = "load"
    system = System(comps)
    return EngineSystem(model, system, crank, rot, cylinders, bearings, damper, front, kinds,
                        info, block, mounts, big_ends)


def prepare_databases(model: EngineModel) -> int:
    """Build (once, cached) the bearing databases ``model`` will ask for: the main and
    big-end bearings that are hydrodynamic and name no database file. Returns how many
    width ratios were checked. A sweep calls this in its driver, so that the build runs
    in parallel there rather than once in every worker."""
    from vengine.components.journal_bearing import cached_database

    ratios = set()
    mb = model.main_bearings
    if getattr(mb, "model", None) == "hydrodynamic" and not mb.database:
        ratios.add(mb.width / mb.diameter)
    be = model.big_end_bearings
    if be is not None and not be.database:
        ratios.add(be.width / be.diameter)
    for r in sorted(ratios):
        cached_database(r)
    return len(ratios)


def _big_end_bearing(model: EngineModel, name: str, pin, shell):
    """HD big-end bearing: crank pin node in the con-rod's big-end bore (``shell``: the
    :class:`~vengine.components.conrod.BigEnd` port); database file or cached build."""
    from vengine.bearing.database import load_database
    from vengine.components.journal_bearing import JournalBearing, cached_database

    be = model.big_end_bearings
    tables = (load_database(model.path(be.database)) if be.database else
              cached_database(be.width / be.diameter))
    return JournalBearing.from_tables(name, pin, tables, be.diameter, be.width,
                                      be.clearance, be.oil.eta(), shell=shell)


def _hydrodynamic_bearing(model: EngineModel, name: str, node, shell=None):
    """HD main bearing: crank journal node in the block (``shell``: the block port at the
    journal's rest position) or in a fixed bore (``shell=None``)."""
    from vengine.components.journal_bearing import hydrodynamic_main_bearing

    return hydrodynamic_main_bearing(model, name, node, shell=shell)
