"""Units: the one place where scenario values with units become SI floats.

Every dimensioned value in a scenario file is a string with a unit (``"6.5 km/h"``,
``"41 mm"``, ``"7.6 N/mm^2"``, ``"2 deg"``), parsed with pint. Inside treadsim
everything is SI: m, N, s, rad, Pa.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache

import pint

__all__ = ["Dimension", "LENGTH", "FORCE", "SPEED", "ANGLE", "STIFFNESS_PER_LENGTH",
           "STIFFNESS_PER_AREA", "MODULUS", "SLOWNESS", "FREQUENCY", "ROTATIONAL_STIFFNESS",
           "STIFFNESS", "DAMPING", "CORNERING_STIFFNESS", "DAMPING_PER_AREA", "CURVATURE",
           "ROTATIONAL_DAMPING",
           "ureg", "to_si"]


_NUMBER_FIRST = re.compile(r"^\s*[-+]?(\d|\.\d|inf|nan)", re.IGNORECASE)


@lru_cache(maxsize=1)
def _registry() -> pint.UnitRegistry:
    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


ureg = _registry()


@dataclass(frozen=True)
class Dimension:
    """A physical dimension: its SI unit (for conversion and messages) and an example."""

    name: str
    si_unit: str
    example: str

    def __str__(self) -> str:
        return self.name


LENGTH = Dimension("a length", "m", "41 mm")
FORCE = Dimension("a force", "N", "65 N")
SPEED = Dimension("a speed", "m/s", "3.7 km/h")
ANGLE = Dimension("an angle", "rad", "2 deg")
STIFFNESS_PER_LENGTH = Dimension("a stiffness per unit length", "N/m^2", "7.6 N/mm^2")
STIFFNESS_PER_AREA = Dimension("a stiffness per unit area", "N/m^3", "4.2e8 N/m^3")
MODULUS = Dimension("a modulus", "Pa", "7.6 MPa")
SLOWNESS = Dimension("an inverse speed", "s/m", "0.5 s/m")
FREQUENCY = Dimension("a frequency", "Hz", "1 Hz")
STIFFNESS = Dimension("a stiffness", "N/m", "150 N/mm")
ROTATIONAL_STIFFNESS = Dimension("a rotational stiffness", "N*m/rad", "1.2 N*m/deg")
DAMPING = Dimension("a damping coefficient", "N*s/m", "50 N*s/m")
ROTATIONAL_DAMPING = Dimension("a rotational damping", "N*m*s/rad", "0.01 N*m*s/rad")
CORNERING_STIFFNESS = Dimension("a cornering stiffness", "N/rad", "210 N/rad")
DAMPING_PER_AREA = Dimension("a damping per unit area", "N*s/m^3", "2e6 N*s/m^3")
CURVATURE = Dimension("a curvature", "1/m", "0.02 /m")


PER_ANGLE = (ROTATIONAL_STIFFNESS, ROTATIONAL_DAMPING, CORNERING_STIFFNESS)
"""Dimensions per angle: pint treats the radian as dimensionless, so their values must
name the angle unit ("500 N/rad", "8.7 N/deg"); "500 N" is refused as ambiguous."""


def to_si(value: object, dimension: Dimension) -> float:
    """Convert ``value`` (a string with a unit) to a float in ``dimension.si_unit``.

    Raises:
        ValueError: with a message that says what was expected and what was found
            (the caller adds file and key).
    """
    expected = f"{dimension} with a unit, e.g. {dimension.example!r}"
    if isinstance(value, bool) or not isinstance(value, str):
        if isinstance(value, int | float):
            raise ValueError(f"must be {expected} (got the bare number {value!r})")
        raise ValueError(f"must be {expected} (got {value!r})")
    if not _NUMBER_FIRST.match(value):
        raise ValueError(f"must be {expected} (got {value!r}: it does not start with a number)")
    try:
        quantity = ureg.Quantity(value)
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError,
            pint.PintError, ValueError, AttributeError, TypeError, SyntaxError) as exc:
        raise ValueError(f"must be {expected} (got {value!r}: {exc})") from None
    if not isinstance(quantity, ureg.Quantity):
        raise ValueError(f"must be {expected} (got {value!r})")
    if quantity.unitless:
        raise ValueError(f"must be {expected} (got {value!r}, which has no unit)")
    target = ureg.Unit(dimension.si_unit)
    if dimension is FREQUENCY and _is_angular(quantity):
        raise ValueError(f"must be {expected} (got {value!r}: an angular velocity; give the "
                         "frequency f in Hz, omega = 2 pi f)")
    if dimension in PER_ANGLE and not _is_angular(quantity):
        raise ValueError(f"must be {expected} (got {value!r}, which has no angle unit: "
                         "write it per rad or per deg, they differ 57-fold)")
    try:
        magnitude = float(quantity.to(target).magnitude)
    except pint.DimensionalityError:
        raise ValueError(
            f"must be {expected} (got {value!r}, which is {_describe(quantity)})") from None
    if not math.isfinite(magnitude):
        raise ValueError(f"must be finite (got {value!r})")
    return magnitude


def _is_angular(quantity: pint.Quantity) -> bool:
    names = " ".join(str(name) for name in quantity.unit_items()).lower()
    return any(word in names for word in ("radian", "revolution", "degree", "turn"))


def _describe(quantity: pint.Quantity) -> str:
    dims = str(quantity.dimensionality)
    return f"in {quantity.units:~} [{dims}]"
