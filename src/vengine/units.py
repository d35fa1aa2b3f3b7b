"""Quantities with units at the edge of the program (CLI, model files).

Everything inside vengine is SI floats. ``to_si("120 mm", "m")`` parses a string with
pint and converts it; a bare number (or a string holding only a number) is taken as SI.
"""

from __future__ import annotations

import math
from functools import lru_cache

import pint

from vengine.errors import VengineInputError


@lru_cache(maxsize=1)
def registry() -> pint.UnitRegistry:
    ureg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    ureg.define("rev = revolution")  # as engine people write it: rev/s, rev/min
    return ureg


RPM_PER_RAD_S = 30.0 / math.pi  # a speed in rad/s times this is the speed in rpm


def rpm(speed_rad_s: float) -> float:
    """A rotation speed in rpm from rad/s (SI inside, rpm where engineers read it)."""
    return float(speed_rad_s) * RPM_PER_RAD_S


def to_si(value: str | float | int, unit: str, name: str = "value") -> float:
    """Convert ``value`` to the SI ``unit`` (e.g. ``"m"``, ``"Pa*s"``, ``"rad/s"``).

    Raises :class:`VengineInputError` naming ``name`` for unparsable text or a unit of
    the wrong dimension.
    """
    if isinstance(value, int | float):
        return float(value)
    text = str(value).strip()
    try:
        return float(text)
    except ValueError:
        pass
    ureg = registry()
    try:
        q = ureg.Quantity(text)
    except Exception as exc:  # pint raises several types for bad text
        raise VengineInputError(f"{name}: cannot read {text!r} as a quantity ({exc})") from None
    target = ureg.Unit(unit)
    if not isinstance(q, pint.Quantity):
        return float(q)
    rate = str(ureg.Quantity(1.0, target).to_root_units().units)
    if rate in ("radian / second", "radian / second ** 2") and not _has_angle(q) \
            and not q.dimensionless:
        # pint takes the radian as dimensionless: it would read "10 Hz" as 10 rad/s, not
        # the 2π·10 rad/s an engineer means by a speed of 10 revolutions per second
        raise VengineInputError(
            f"{name} = {text!r} has no angle unit, expected something convertible to "
            f"{unit}: write the angle, e.g. rpm, rev/s, deg/s or rad/s (Hz is ambiguous "
            "for a rotation speed)")
    try:
        return float(q.to(target).magnitude)
    except pint.DimensionalityError:
        raise VengineInputError(
            f"{name} = {text!r} has units of {q.units:~}, expected something convertible "
            f"to {unit}"
        ) from None


def _has_angle(q: pint.Quantity) -> bool:
    """Whether the quantity's units carry an angle (rad, deg, rev, rpm …)."""
    return "radian" in str(q.to_root_units().units)


def to_si_list(text: str, unit: str, name: str = "value") -> list[float]:
    """Comma-separated list of quantities, each converted with :func:`to_si`."""
    return [to_si(part, unit, name) for part in str(text).split(",") if part.strip()]
