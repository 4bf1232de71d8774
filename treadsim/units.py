"""Units: the one place where scenario values with units become SI floats.

Every dimensioned value in a scenario file is a string with a unit (``"6.5 km/h"``,
``"41 mm"``, ``"7.6 N/mm^2"``, ``"2 deg"``). Inside treadsim everything is SI: m, N, s,
rad, Pa, K.

A quantity must match a strict grammar (:func:`parse_quantity`), parsed here and never
handed to pint's expression evaluator; pint only looks up each unit *name*::

    quantity := number [spaces] [unit]                 (at most 200 characters)
    number   := the usual float syntax: 41, -2.5, .5, 1e3, 4.2E-8 (no comma, no "_")
    unit     := ["/"] product                          ("/m" is 1/m)
    product  := power {("*" | "/" | spaces) power}     (left to right: N/m*s = N s/m)
    power    := atom [("^" | "**") exponent]           (one exponent, no towers)
    exponent := integer in [-4, 4], optionally in parentheses: m^2, s^-1, m**(-2)
    atom     := name | "1" | "(" product ")"           (parentheses at most 4 deep)
    name     := letters, digits, "_" and the degree sign, not starting with a digit

Each name is looked up in pint's registry (``"mm"``, ``"degC"``, ``"°C"``, ``"kgf"``).
The bounds (length, exponent, depth) keep every parse linear and fast; every failure is
a :class:`ValueError` naming what is wrong and quoting at most 80 characters of the input.

Temperatures are the one offset quantity: ``"40 degC"``, ``"104 degF"`` and ``"313.15 K"``
are all 313.15 K as a temperature (:data:`TEMPERATURE`). A temperature *difference*
(:data:`TEMPERATURE_DIFFERENCE`, e.g. the WLF constant C2) is written in K or with pint's
delta units (``"101.6 K"``, ``"101.6 delta_degC"``); ``"101.6 degC"`` is refused there,
because pint would read it as the point 374.75 K on the scale, not as a step of 101.6 K.
For the same reason a Celsius or Fahrenheit unit inside a compound unit
(``"0.25 W/(m*degC)"``) is refused: pint silently converts it through the scale offset
(to 0.25/274.15 W/(m K)). Write K (or delta_degC) there.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache

import pint

from .errors import quoted, shorten

__all__ = ["Dimension", "LENGTH", "FORCE", "SPEED", "ANGLE", "STIFFNESS_PER_LENGTH",
           "STIFFNESS_PER_AREA", "MODULUS", "SLOWNESS", "FREQUENCY", "ROTATIONAL_STIFFNESS",
           "STIFFNESS", "DAMPING", "CORNERING_STIFFNESS", "DAMPING_PER_AREA", "CURVATURE",
           "ROTATIONAL_DAMPING", "TEMPERATURE", "TEMPERATURE_DIFFERENCE",
           "THERMAL_CONDUCTIVITY", "DENSITY", "HEAT_CAPACITY", "HEAT_TRANSFER_COEFFICIENT",
           "PRESSURE", "ABRADABILITY", "ENERGY_PER_AREA", "TIME",
           "ureg", "to_si", "parse_quantity", "parse_unit", "Quantity",
           "MAX_QUANTITY_LENGTH", "MAX_EXPONENT", "MAX_DEPTH"]


_NUMBER_FIRST = re.compile(r"^\s*[-+]?(\d|\.\d|inf|nan)", re.IGNORECASE)

MAX_QUANTITY_LENGTH = 200
"""Most characters of a quantity or unit string (the longest shipped one has 20)."""
MAX_EXPONENT = 4
"""Largest |n| of an exponent ``^n`` (the shipped units use 2 and 3)."""
MAX_DEPTH = 4
"""Deepest nesting of parentheses in a unit (``W/(m^2*K)`` has 1)."""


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
TEMPERATURE = Dimension("a temperature", "K", "40 degC")
TEMPERATURE_DIFFERENCE = Dimension("a temperature difference", "K", "101.6 K")
THERMAL_CONDUCTIVITY = Dimension("a thermal conductivity", "W/(m*K)", "0.25 W/(m*K)")
DENSITY = Dimension("a density", "kg/m^3", "1150 kg/m^3")
HEAT_CAPACITY = Dimension("a specific heat capacity", "J/(kg*K)", "1900 J/(kg*K)")
HEAT_TRANSFER_COEFFICIENT = Dimension("a heat transfer coefficient", "W/(m^2*K)",
                                      "25 W/(m^2*K)")
PRESSURE = Dimension("a pressure", "Pa", "0.3 MPa")
ABRADABILITY = Dimension("an abradability (volume per frictional energy)", "m^3/(N*m)",
                         "0.05 mm^3/(N*m)")
ENERGY_PER_AREA = Dimension("an energy per unit area", "J/m^2", "100 J/m^2")
TIME = Dimension("a time", "s", "60 s")


PER_ANGLE = (ROTATIONAL_STIFFNESS, ROTATIONAL_DAMPING, CORNERING_STIFFNESS)
"""Dimensions per angle: pint treats the radian as dimensionless, so their values must
name the angle unit ("500 N/rad", "8.7 N/deg"); "500 N" is refused as ambiguous."""


@dataclass(frozen=True)
class Quantity:
    """A parsed quantity: ``magnitude`` in ``unit``, and the unit names as written."""

    magnitude: float
    unit: pint.Unit
    names: tuple[str, ...]

    def pint(self) -> pint.Quantity:
        return ureg.Quantity(self.magnitude, self.unit)


_NUMBER = re.compile(r"\s*([-+]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|inf(?:inity)?|nan))",
                     re.IGNORECASE)
_TOKEN = re.compile(r"(?P<space>[ \t]+)|(?P<name>[^\W\d][\w\u00b0]*|\u00b0[\w\u00b0]*)"
                    r"|(?P<int>\d+)|(?P<op>\*\*|[*/^()+-])")


def parse_quantity(text: str) -> Quantity:
    """``"7.6 N/mm^2"`` -> Quantity(7.6, newton / millimeter ** 2, ("N", "mm")).

    The grammar is the module docstring's. A missing unit gives the dimensionless unit.

    Raises:
        ValueError: the reason, without the input (the caller quotes it), e.g.
            ``"'mmm' is not defined in the unit registry"``.
    """
    _check_length(text)
    m = _NUMBER.match(text)
    if not m:
        raise ValueError("it does not start with a number")
    magnitude = float(m.group(1))
    unit, names = _UnitParser(text, m.end()).parse()
    return Quantity(magnitude, unit, names)


def parse_unit(text: str) -> pint.Unit:
    """``"N*m/rad"`` -> the pint unit (the ``unit`` of the grammar alone, e.g. a CSV
    header's ``[N/mm^2]``).

    Raises:
        ValueError: as :func:`parse_quantity`.
    """
    _check_length(text)
    unit, _ = _UnitParser(text, 0).parse()
    return unit


def _check_length(text: str) -> None:
    if len(text) > MAX_QUANTITY_LENGTH:
        raise ValueError(f"longer than {MAX_QUANTITY_LENGTH} characters ({len(text)})")


@lru_cache(maxsize=1024)
def _unit_named(name: str) -> pint.Unit:
    """The registry's unit of one name (a single identifier; pint evaluates nothing)."""
    try:
        unit = ureg.Unit(name)
    except (pint.PintError, ValueError, AttributeError, TypeError, SyntaxError,
            KeyError):
        raise ValueError(f"{name!r} is not defined in the unit registry") from None
    if not isinstance(unit, pint.Unit):
        raise ValueError(f"{name!r} is not a unit")
    return unit


class _UnitParser:
    """Recursive descent over the unit part of ``text`` from ``start`` (bounded: the
    text is at most MAX_QUANTITY_LENGTH long and parentheses MAX_DEPTH deep)."""

    def __init__(self, text: str, start: int) -> None:
        self.text = text
        self.tokens: list[tuple[str, str, int]] = []   # (kind, text, position)
        self.names: list[str] = []
        pos = start
        while pos < len(text):
            t = _TOKEN.match(text, pos)
            if not t:
                raise ValueError(f"unexpected {text[pos]!r} at character {pos + 1}; a unit is "
                                 "made of names, '*', '/', '^' with an integer, parentheses "
                                 "and spaces")
            kind = t.lastgroup or ""
            if kind != "space":
                self.tokens.append((kind, t.group(), pos))
            pos = t.end()
        self.i = 0
        self.depth = 0

    def parse(self) -> tuple[pint.Unit, tuple[str, ...]]:
        if not self.tokens:
            return ureg.Unit(""), ()
        if self._peek() == "/":
            self.i += 1
            unit = ureg.Unit("") / self._power()
            unit = self._product(unit)
        else:
            unit = self._product(self._power())
        if self.i < len(self.tokens):
            self._unexpected()
        return unit, tuple(self.names)

    # ---- grammar
    def _product(self, unit: pint.Unit) -> pint.Unit:
        while self.i < len(self.tokens):
            op = self._peek()
            if op in ("*", "/"):
                self.i += 1
                rhs = self._power()
                unit = unit * rhs if op == "*" else unit / rhs
            elif self.tokens[self.i][0] in ("name", "int") or op == "(":
                unit = unit * self._power()          # "N m": a product, as in pint
            else:
                break
        return unit

    def _power(self) -> pint.Unit:
        unit = self._atom()
        if self._peek() in ("^", "**"):
            self.i += 1
            unit = unit ** self._exponent()
            if self._peek() in ("^", "**"):
                raise ValueError(f"a second exponent at character {self._where()}; write "
                                 "one integer exponent per unit, e.g. 'mm^3'")
        return unit

    def _exponent(self) -> int:
        paren = self._peek() == "("
        if paren:
            self.i += 1
        sign = 1
        if self._peek() in ("-", "+"):
            sign = -1 if self._peek() == "-" else 1
            self.i += 1
        if self.i >= len(self.tokens) or self.tokens[self.i][0] != "int":
            raise ValueError(f"an exponent must be an integer from -{MAX_EXPONENT} to "
                             f"{MAX_EXPONENT} ({self._found()})")
        digits = self.tokens[self.i][1]
        self.i += 1
        if len(digits) > 2 or int(digits) > MAX_EXPONENT:
            raise ValueError(f"an exponent must be an integer from -{MAX_EXPONENT} to "
                             f"{MAX_EXPONENT} (got {quoted(digits, 20)})")
        if paren:
            self._expect(")")
        return sign * int(digits)

    def _atom(self) -> pint.Unit:
        if self.i >= len(self.tokens):
            raise ValueError("the unit ends where a unit name was expected (a trailing "
                             "operator or an unclosed parenthesis?)")
        kind, tok, _ = self.tokens[self.i]
        if kind == "name":
            self.i += 1
            self.names.append(tok)
            return _unit_named(tok)
        if kind == "int":
            if tok != "1":
                raise ValueError(f"a number ({quoted(tok, 20)}) inside the unit at character "
                                 f"{self._where()}; only '1' may stand there, as in '1/m'")
            self.i += 1
            return ureg.Unit("")
        if tok == "(":
            if self.depth >= MAX_DEPTH:
                raise ValueError(f"parentheses nested deeper than {MAX_DEPTH}")
            self.i += 1
            self.depth += 1
            unit = self._product(self._power())
            self._expect(")")
            self.depth -= 1
            return unit
        self._unexpected()
        raise AssertionError  # not reached

    # ---- helpers
    def _peek(self) -> str:
        return self.tokens[self.i][1] if self.i < len(self.tokens) else ""

    def _where(self) -> int:
        return (self.tokens[self.i][2] if self.i < len(self.tokens) else len(self.text)) + 1

    def _found(self) -> str:
        if self.i >= len(self.tokens):
            return "the unit ends there"
        return f"got {quoted(self.tokens[self.i][1], 20)} at character {self._where()}"

    def _expect(self, token: str) -> None:
        if self._peek() != token:
            raise ValueError(f"expected {token!r} ({self._found()}); unbalanced parentheses?")
        self.i += 1

    def _unexpected(self) -> None:
        raise ValueError(f"unexpected {quoted(self.tokens[self.i][1], 20)} at character "
                         f"{self._where()}")


def to_si(value: object, dimension: Dimension) -> float:
    """Convert ``value`` (a string with a unit) to a float in ``dimension.si_unit``.

    Raises:
        ValueError: with a message that says what was expected and what was found
            (the caller adds file and key).
    """
    expected = f"{dimension} with a unit, e.g. {dimension.example!r}"
    if isinstance(value, bool) or not isinstance(value, str):
        if isinstance(value, int | float):
            raise ValueError(f"must be {expected} (got the bare number {quoted(value)})")
        raise ValueError(f"must be {expected} (got {quoted(value)})")
    got = quoted(value)
    if len(value) > MAX_QUANTITY_LENGTH:
        raise ValueError(f"must be {expected} (got {got}: longer than {MAX_QUANTITY_LENGTH} "
                         f"characters ({len(value)}))")
    if not _NUMBER_FIRST.match(value):
        raise ValueError(f"must be {expected} (got {got}: it does not start with a number)")
    comma = _DECIMAL_COMMA.match(value)
    if comma:
        fixed = value[:comma.start(2)] + "." + value[comma.end(2):]
        raise ValueError(f"must be {expected} (got {got}: a comma in the number; the "
                         "decimal point is '.' and there are no thousands separators: did you "
                         f"mean {quoted(fixed)}?)")
    try:
        parsed = parse_quantity(value)
    except ValueError as exc:
        raise ValueError(f"must be {expected} (got {got}: {exc})") from None
    if not math.isfinite(parsed.magnitude):
        raise ValueError(f"must be finite (got {got})")
    quantity = parsed.pint()
    if _unitless(quantity):
        raise ValueError(f"must be {expected} (got {got}, which has no unit)")
    try:
        _check_temperature_units(value, parsed, quantity, dimension, expected)
    except pint.DimensionalityError:    # an offset unit in a product ("25 degC*m")
        raise ValueError(f"must be {expected} (got {got}: degrees Celsius or Fahrenheit "
                         "are points on a scale and cannot be multiplied or divided; write "
                         f"e.g. {dimension.example!r})") from None
    target = ureg.Unit(dimension.si_unit)
    if dimension is FREQUENCY and _is_angular(quantity):
        raise ValueError(f"must be {expected} (got {got}: an angular velocity; give the "
                         "frequency f in Hz, omega = 2 pi f)")
    if dimension in PER_ANGLE and not _is_angular(quantity):
        raise ValueError(f"must be {expected} (got {got}, which has no angle unit: "
                         "write it per rad or per deg, they differ 57-fold)")
    try:
        magnitude = float(quantity.to(target).magnitude)
    except pint.DimensionalityError:
        raise ValueError(
            f"must be {expected} (got {got}, which is {_describe(quantity)})") from None
    except (ArithmeticError, ValueError, pint.PintError):
        magnitude = math.inf            # e.g. OverflowError in a unit's conversion factor
    if not math.isfinite(magnitude):
        raise ValueError(f"must be finite (got {got})")
    return magnitude


_DECIMAL_COMMA = re.compile(r"^\s*[-+]?(\d+)(,)\d")
"""A number written with a decimal comma, "4,5 mm" (pint reads it as 45 mm)."""

_NUMBER_PART = re.compile(r"^\s*[-+]?(\d+\.?\d*|\.\d+|inf|nan)([eE][-+]?\d+)?", re.IGNORECASE)


def _unitless(quantity: pint.Quantity) -> bool:
    """True for no unit at all ("0.5", "3 m/m"); an offset unit in a compound (which pint
    cannot reduce) counts as a unit."""
    try:
        return bool(quantity.unitless)
    except (pint.PintError, ValueError, ArithmeticError):
        return False


def _offset_names(parsed: Quantity) -> list[str]:
    """The unit names of ``parsed`` that name an offset (Celsius-like) unit."""
    return [name for name in parsed.names
            if not ureg.Quantity(1.0, _unit_named(name))._is_multiplicative]


def _check_temperature_units(value: str, parsed: Quantity, quantity: pint.Quantity,
                             dimension: Dimension, expected: str) -> None:
    """Refuse the readings of offset units that pint would convert silently but wrongly."""
    offsets = _offset_names(parsed)
    got = quoted(value)
    powered = [str(name) for name, power in quantity.unit_items()
               if power != 1 and not ureg.Quantity(1.0, ureg.Unit(name))._is_multiplicative]
    if powered and offsets and dimension in (TEMPERATURE, TEMPERATURE_DIFFERENCE):
        # '20 degC^2', '20 /degC': pint raises DimensionalityError on any use of them
        raise ValueError(f"must be {expected} (got {got}: {offsets[0]} is a point on a "
                         "temperature scale and cannot be raised to a power or divide; write "
                         f"e.g. {dimension.example!r})")
    single = len(list(quantity.unit_items())) == 1
    if dimension is TEMPERATURE:
        if any("delta_" in str(name) for name, _ in quantity.unit_items()):
            raise ValueError(f"must be {expected} (got {got}: a temperature difference, "
                             "not a temperature; write e.g. '40 degC' or '313.15 K')")
        if quantity.dimensionless and _is_angular(quantity):
            raise ValueError(f"must be {expected} (got {got}: an angle; write degC for "
                             "degrees Celsius)")
        if not offsets or single:
            return
    if not offsets:
        return
    word = offsets[0]
    if dimension is TEMPERATURE_DIFFERENCE and single:
        number = _NUMBER_PART.match(value)
        mag = number.group(0).strip() if number else "1"
        raise ValueError(
            f"must be {expected} (got {got}: {word} is a point on a temperature scale, "
            f"not a difference ({shorten(value.strip())} = {quantity.to('K').magnitude:.6g} K); "
            f"write '{mag} K' or '{mag} delta_degC')")
    raise ValueError(f"must be {expected} (got {got}: {word} is a point on a temperature "
                     f"scale, not a temperature step; write K or delta_degC in a compound "
                     f"unit, e.g. {dimension.example!r})")


def _is_angular(quantity: pint.Quantity) -> bool:
    names = " ".join(str(name) for name in quantity.unit_items()).lower()
    return any(word in names for word in ("radian", "revolution", "degree", "turn"))


def _describe(quantity: pint.Quantity) -> str:
    dims = str(quantity.dimensionality)
    return f"in {quantity.units:~} [{dims}]"
