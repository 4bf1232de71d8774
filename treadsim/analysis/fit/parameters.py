"""The fitted values as dotted keys of the base scenario: where each is written, its unit,
its start value and bounds, and its normalised parameter x (see the module docstring of
:mod:`treadsim.analysis.fit`)."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ... import units as u
from ...errors import ScenarioError, quoted
from .results import short

__all__ = ["ParameterSpec", "parameter_spec", "resolve_key", "get_key", "set_key"]

_MU_KEYS = {"mu", "mu_static", "mu_kinetic", "mu0"}
_MU_MAX = 5.0
_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")
# last key -> SI unit shown in reports (values are converted with pint's base units)
_SI_UNIT = {
    "kb": "N/m^2", "k_area": "N/m^3", "shear_modulus": "Pa", "thickness": "m",
    "half_length": "m", "value": "m", "reference": "m", "half_width": "m",
    "cornering_stiffness": "N/rad", "v_c": "m/s", "a_mu": "s/m", "damping": "N*s/m^3",
    "loss_frequency": "Hz", "radius": "m", "width": "m", "reference_load": "N",
}


def _si_unit_of(base: Any) -> str:
    """The SI unit treadsim writes for the dimension of ``base`` (a pint quantity in base
    units): ``N/m`` for a stiffness, ``W/(m*K)`` for a conductivity (pint's own would be
    ``kg/s^2``, ``kg*m/K/s^3``); its compact base units when no dimension matches."""
    for dim in vars(u).values():
        if isinstance(dim, u.Dimension):
            target = u.ureg.Quantity(1.0, dim.si_unit)
            if target.dimensionality == base.dimensionality and _same_angle(target, base):
                return dim.si_unit
    return f"{base.units:~C}".replace("**", "^")


def _same_angle(a: Any, b: Any) -> bool:
    """Whether ``a`` and ``b`` (base units) carry the same power of radians (N*m vs
    N*m/rad have the same dimensionality in pint)."""
    def rad(q: Any) -> float:
        return dict(q.to_base_units().unit_items()).get("radian", 0)
    return rad(a) == rad(b)


@dataclass
class ParameterSpec:
    """How one fitted value maps to the normalised parameter x of the least squares.

    Attributes:
        name: the dotted name as requested; path: the TOML keys it is written to.
        unit: the base file's unit (``""`` for a plain number); si_unit: its SI unit.
        initial: the start value [unit]; si_per_unit: the SI value of 1 unit.
        log: fitted as ``x = log(v / initial)``, else linearly as ``v = scale (1 + x)``.
        lo, hi: the bounds in x.
    """
    name: str
    path: tuple[str, ...]
    unit: str            # "" for a plain number
    initial: float       # in unit
    si_per_unit: float   # SI value of 1 unit
    log: bool
    scale: float         # linear: v = scale (1 + x)
    lo: float            # bounds in x
    hi: float
    si_unit: str = ""

    def value(self, x: float) -> float:
        return self.initial * math.exp(x) if self.log else self.scale * (1.0 + x)

    def dvalue(self, x: float) -> float:
        return self.value(x) if self.log else self.scale

    def text(self, v: float, digits: int | None = None) -> Any:
        number = repr(float(v)) if digits is None else f"{v:.{digits}g}"
        if not self.unit:
            return float(number)
        return f"{number} {self.unit}"


def parameter_spec(data: dict[str, Any], name: str, start: float | None,
                   bound: tuple[float, float] | None, log_params: bool) -> ParameterSpec:
    """The spec of the dotted parameter ``name`` of the base scenario's TOML ``data``.

    Args:
        start: the start value in the base file's unit (None: the base file's value).
        bound: ``(low, high)`` in that unit (None: > 0, friction coefficients <= 5).
        log_params: fit ``log(v / v_0)`` where ``v_0 > 0``.

    Raises:
        ScenarioError: the key is not in the base file, is not a number or a quantity,
            or the bounds are bad.
    """
    path = resolve_key(data, name)
    raw = get_key(data, path)
    if isinstance(raw, bool) or not isinstance(raw, str | int | float):
        raise ScenarioError(f"{name} is {raw!r} in the base scenario; only a number or a "
                            "quantity with a unit can be fitted")
    if isinstance(raw, str):
        m = _NUMBER.match(raw)
        if not m or not m.group(2):
            raise ScenarioError(f"{name} = {raw!r} in the base scenario is not a number "
                                "with a unit")
        value, unit = float(m.group(1)), m.group(2)
        try:
            base = u.ureg.Quantity(1.0, u.parse_unit(unit)).to_base_units()
            si_per_unit = float(base.magnitude)
        except Exception as exc:  # noqa: BLE001 - pint raises many kinds
            raise ScenarioError(f"{name}: unit {quoted(unit)} not understood ({exc})") from None
        si_unit = _SI_UNIT.get(path[-1]) or _si_unit_of(base)
    else:
        value, unit, si_per_unit, si_unit = float(raw), "", 1.0, ""
    if start is not None:
        value = float(start)
    use_log = log_params and value > 0
    scale = abs(value) if value != 0 else 1.0
    lo_v, hi_v = (0.0, math.inf)
    if path[-1] in _MU_KEYS:
        hi_v = _MU_MAX
    if bound is not None:
        lo_v, hi_v = float(bound[0]), float(bound[1])
        if not lo_v < hi_v:
            raise ScenarioError(f"bounds of {name} must be low < high (got {bound})")
    if not lo_v <= value <= hi_v:
        raise ScenarioError(f"start value {short(value)} of {name} lies outside its bounds "
                            f"[{short(lo_v)}, {short(hi_v)}]")
    if use_log:
        lo = math.log(lo_v / value) if lo_v > 0 else -math.inf
        hi = math.log(hi_v / value) if math.isfinite(hi_v) else math.inf
    else:
        lo, hi = lo_v / scale - 1.0, hi_v / scale - 1.0
    return ParameterSpec(name=name, path=path, unit=unit, initial=value, si_per_unit=si_per_unit,
                  log=use_log, scale=scale, lo=lo, hi=hi, si_unit=si_unit)


def resolve_key(data: dict[str, Any], name: str) -> tuple[str, ...]:
    """The TOML path of the dotted parameter ``name`` (aliases of the contact length)."""
    path = tuple(name.split("."))
    if path == ("contact", "half_length"):
        hl = data.get("contact", {}).get("half_length")
        if isinstance(hl, str | int | float):
            return path
        if isinstance(hl, dict):
            if "value" in hl:
                return (*path, "value")
            if "reference" in hl:
                return (*path, "reference")
            if "cornering_stiffness" in hl:
                raise ScenarioError("contact.half_length is the dynamic form in the base "
                                    "scenario; fit contact.half_length.cornering_stiffness")
            if "length" in hl:
                raise ScenarioError("contact.half_length is a measured table in the base "
                                    "scenario; give a fixed value or a power law to fit it")
    try:
        get_key(data, path)
    except KeyError:
        raise ScenarioError(_missing(data, path)) from None
    return path


def _missing(data: dict[str, Any], path: tuple[str, ...]) -> str:
    name = ".".join(path)
    table = data
    for part in path[:-1]:
        if not isinstance(table, dict) or part not in table:
            return f"{name} is not in the base scenario (no table {part!r})"
        table = table[part]
    if isinstance(table, dict):
        have = ", ".join(k for k, v in table.items() if not isinstance(v, dict | list)) or "-"
        return (f"{name} is not in the base scenario; fit a key it has "
                f"({'.'.join(path[:-1])}: {have})")
    return f"{name} is not in the base scenario"


def get_key(data: dict[str, Any], path: Sequence[str]) -> Any:
    """The value at the TOML ``path``; KeyError naming the first missing part."""
    node: Any = data
    for part in path:
        if not isinstance(node, dict) or part not in node:
            raise KeyError(part)
        node = node[part]
    return node


def set_key(data: dict[str, Any], path: Sequence[str], value: Any) -> None:
    """Write ``value`` at the TOML ``path`` (its tables exist)."""
    node = data
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value
