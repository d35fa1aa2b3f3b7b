"""Engine model: what the engine is, the operating case and the run settings.

A model file is TOML (example: ``examples/inline6/engine.toml``); quantities may carry
units (``"108 mm"``), bare numbers are SI. :func:`load_engine` validates the whole file
and reports every problem with the file, the field, the value and what is allowed.
"""

from __future__ import annotations

import hashlib
import tomllib
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    model_validator,
)

from vengine.errors import VengineInputError
from vengine.model.quantities import (
    Angle,
    Damping,
    Frequency,
    Inertia,
    InertiaOrZero,
    Length,
    Mass,
    Offset,
    Power,
    Pressure,
    Ratio,
    Speed,
    Stiffness,
    Temperature,
    TorsionalStiffness,
    Viscosity,
)


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Cylinders(_Frozen):
    count: int = Field(ge=1, le=24)
    strokes: Literal[2, 4] = 4
    bore: Length
    stroke: Length
    conrod_length: Length
    pin_offset: Offset = 0.0
    layout: Literal["inline", "V", "opposed"] = "inline"
    bank_angles: list[Angle] | None = None  # per cylinder, from +y towards +z
    firing_order: list[int]

    @model_validator(mode="after")
    def _check(self) -> Cylinders:
        r = 0.5 * self.stroke
        if self.conrod_length <= r + abs(self.pin_offset):
            raise ValueError(
                f"conrod_length = {self.conrod_length:g} m must exceed the crank radius plus "
                f"|pin_offset| = {r + abs(self.pin_offset):g} m"
            )
        if sorted(self.firing_order) != list(range(1, self.count + 1)):
            raise ValueError(
                f"firing_order = {self.firing_order} is not a permutation of 1..{self.count}"
            )
        if self.bank_angles is not None and len(self.bank_angles) != self.count:
            raise ValueError(f"bank_angles has {len(self.bank_angles)} values for "
                             f"{self.count} cylinders")
        return self


class Crankshaft(_Frozen):
    geometry: str  # crankshaft TOML for the beam builder (relative to the model file)
    modes: int = Field(default=24, ge=0, le=400)  # Craig–Bampton fixed-interface modes
    max_frequency: Frequency = 3000.0  # modes of the reduced body kept in the run
    damping_ratio: Ratio = 0.02
    reference_node: str = "flywheel"
    pulley_node: str = "pulley"
    gear_node: str = "gear_crank"


class Conrod(_Frozen):
    mass: Mass
    cg_from_big_end: Length
    inertia: InertiaOrZero  # about the CG, ⟂ crank plane


class Piston(_Frozen):
    mass: Mass  # piston, rings and pin


class LinearBearings(_Frozen):
    model: Literal["linear"] = "linear"
    stiffness: Stiffness
    damping: Damping = 0.0
    thrust_bearing: int = Field(default=4, ge=1)  # main bearing that locates the crank axially
    axial_stiffness: Stiffness = 2.0e8


class Oil(_Frozen):
    """Viscosity at the oil temperature: given directly, or from two points by the
    Vogel equation η = A exp(B/(T − C)) with C = 95 K (ASTM D341-class practice for
    engine oils; the two points fix A and B)."""

    viscosity: Viscosity | None = None
    temperature: Temperature | None = None
    viscosity_40C: Viscosity | None = None
    viscosity_100C: Viscosity | None = None

    @model_validator(mode="after")
    def _check(self) -> Oil:
        direct = self.viscosity is not None
        table = None not in (self.temperature, self.viscosity_40C, self.viscosity_100C)
        if direct == table:
            raise ValueError("give either viscosity, or temperature with viscosity_40C and "
                             "viscosity_100C")
        return self

    def eta(self) -> float:
        if self.viscosity is not None:
            return self.viscosity
        c = 95.0
        t1, t2 = 313.15, 373.15
        b = np.log(self.viscosity_40C / self.viscosity_100C) / (1 / (t1 - c) - 1 / (t2 - c))
        a = self.viscosity_40C / np.exp(b / (t1 - c))
        return float(a * np.exp(b / (self.temperature - c)))


class HydrodynamicBearings(_Frozen):
    model: Literal["hydrodynamic"] = "hydrodynamic"
    diameter: Length
    width: Length
    clearance: Length  # radial
    oil: Oil
    database: str | None = None  # HDF5 database; built on demand (cached) when absent


class HydrodynamicMainBearings(HydrodynamicBearings):
    """HD main bearings; the films carry no axial load, so one main bearing may locate the
    crank axially (thrust washers, a linear axial spring-damper)."""

    thrust_bearing: int | None = Field(default=None, ge=1)  # None: the crank floats axially
    axial_stiffness: Stiffness = 2.0e8
    axial_damping: Damping = 0.0


class Damper(_Frozen):
    ring_inertia: Inertia
    static_stiffness: TorsionalStiffness
    members: int = Field(default=4, ge=1, le=6)
    stiffness_ratio: tuple[Ratio, Ratio] = (1.25, 1.57)  # dynamic/static at f_min, f_max
    loss_factor: tuple[Ratio, Ratio] = (0.20, 0.20)
    fit_band: tuple[float, float] = (50.0, 300.0)  # Hz


class FrontEnd(_Frozen):
    inertia: Inertia  # lumped gear train + camshaft, reduced to crank speed
    mesh_stiffness: TorsionalStiffness  # about the crank axis
    damping_ratio: Ratio = 0.3  # ξ_R of seed 004 (errata 13)


def _units6(lin: str, rot: str, what: str):
    """6 values (3 translational in ``lin``, 3 rotational in ``rot``; numbers or
    quantity strings) → 6×6 diagonal; a 6×6 matrix of bare SI numbers as it is."""
    from vengine.units import to_si

    def parse(v: object) -> list[list[float]]:
        if isinstance(v, list | tuple) and len(v) == 6 and all(
                isinstance(x, int | float | str) and not isinstance(x, bool) for x in v):
            d = [to_si(x, lin if i < 3 else rot, f"{what}[{i}]") for i, x in enumerate(v)]
            a = np.diag(d)
        else:
            try:
                a = np.asarray(v, dtype=float)
            except (TypeError, ValueError):
                raise ValueError(f"{what}: give 6 values ({lin} ×3, {rot} ×3) or a 6×6 "
                                 "matrix of SI numbers") from None
        from vengine.components.block import matrix6

        return matrix6(a, what).tolist()

    return BeforeValidator(parse)


def _inertia3(v: object) -> list[list[float]]:
    from vengine.components.block import inertia_tensor
    from vengine.units import to_si

    if isinstance(v, list | tuple) and len(v) == 6:
        v = [to_si(x, "kg*m^2", f"inertia[{i}]") if isinstance(x, str) else x
             for i, x in enumerate(v)]
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("give 6 numbers (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) or a 3×3 matrix "
                         "[kg m^2]") from None
    return inertia_tensor(a).tolist()


class BlockMount(_Frozen):
    """A mount (bushing) between a block point and the ground."""

    position: tuple[Offset, Offset, Offset]  # engine frame, from the engine origin
    stiffness: Annotated[list[list[float]], _units6("N/m", "N*m/rad", "stiffness")]
    damping: Annotated[list[list[float]], _units6("N*s/m", "N*m*s/rad", "damping")] = \
        Field(default_factory=lambda: np.zeros((6, 6)).tolist())
    rotation: list[list[float]] | None = None  # mount axes as columns (engine frame)


class Block(_Frozen):
    """Rigid engine block on mounts (components.block): mass, CG, inertia about the CG."""

    mass: Mass
    cg: tuple[Offset, Offset, Offset] = (0.0, 0.0, 0.0)
    inertia: Annotated[list[list[float]], BeforeValidator(_inertia3)]
    mounts: list[BlockMount] = Field(min_length=1)


class Gas(_Frozen):
    model: Literal["wiebe", "table"] = "wiebe"
    file: str | None = None  # CSV table (model = "table")
    compression_ratio: float = Field(default=17.8, gt=1.0)
    intake_pressure: Pressure = 2.2e5
    intake_temperature: Temperature = 320.0
    exhaust_pressure: Pressure = 1.9e5
    start_of_combustion: Angle = float(np.radians(-6.0))
    combustion_duration: Angle = float(np.radians(55.0))
    brake_power: Power | None = None  # calibration target at run.speed
    imep: Pressure | None = None
    mechanical_efficiency: float = Field(default=0.87, gt=0.0, le=1.0)

    @model_validator(mode="after")
    def _check(self) -> Gas:
        if self.model == "table" and not self.file:
            raise ValueError("model = 'table' needs file = 'pressure.csv'")
        if self.model == "wiebe" and (self.brake_power is None) == (self.imep is None):
            raise ValueError("the Wiebe generator needs exactly one of brake_power or imep")
        return self


class Run(_Frozen):
    speed: Speed
    mode: Literal["dynamometer", "governor"] = "dynamometer"  # imposed speed, or load+PI
    governor_bandwidth: float = Field(default=1.0, gt=0.0)  # Hz, closed-loop speed control
    cycles: int = Field(default=10, ge=1, le=1000)
    step: Angle = float(np.radians(0.5))  # crank-angle step
    rho_inf: float = Field(default=0.8, ge=0.0, le=1.0)
    steady_tolerance: float = Field(default=1e-3, gt=0.0)
    # channels whose cycle-to-cycle change decides the steady state ("component.channel";
    # empty: all states)
    steady_channels: list[str] = ["crankshaft.pulley_angular_velocity", "crankshaft.twist"]


class EngineModel(_Frozen):
    name: str
    cylinders: Cylinders
    crankshaft: Crankshaft
    conrod: Conrod
    piston: Piston
    main_bearings: LinearBearings | HydrodynamicMainBearings = Field(discriminator="model")
    # HD big-end bearings (con-rods with their own states, components.conrod); absent:
    # each big end is pinned to its crank pin (components.crank_slider)
    big_end_bearings: HydrodynamicBearings | None = None
    damper: Damper | None = None
    front_end: FrontEnd | None = None
    block: Block | None = None
    gas: Gas
    run: Run
    source: str = ""  # path of the model file (set by the loader)
    model_hash: str = ""

    def path(self, relative: str) -> Path:
        return (Path(self.source).parent / relative).resolve()


def _describe(err: dict) -> str:
    loc = ".".join(str(x) for x in err["loc"] if not str(x).startswith("function-after"))
    msg = err["msg"].removeprefix("Value error, ")
    val = err.get("input")
    shown = "" if isinstance(val, dict) else f" = {val!r}"
    return f"field {loc}{shown}: {msg}"


def load_engine(path: str | Path) -> EngineModel:
    """Read and validate an engine model file (TOML); no code in it is ever executed."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise VengineInputError(f"{p}: cannot read the model file ({exc.strerror})") from None
    try:
        data = tomllib.loads(raw.decode())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise VengineInputError(f"{p}: not valid TOML ({exc})") from None
    data = {**data, "source": str(p.resolve()), "model_hash": hashlib.sha256(raw).hexdigest()}
    try:
        return EngineModel.model_validate(data)
    except ValidationError as exc:
        lines = [_describe(e) for e in exc.errors()]
        raise VengineInputError(f"{p}: " + "; ".join(lines)) from None
