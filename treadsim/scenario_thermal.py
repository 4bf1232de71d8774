"""The scenario schema of temperature, pressure and wear (issue 13).

* ``[friction]``: the field types and checks of the ``grosch`` law and of the keys every
  law may take (``pressure_exponent``, ``reference_pressure``) or every speed-dependent law
  may take (``reference_temperature``, ``wlf_c1``, ``wlf_c2``, ``temperature``). The
  fields live on ``scenario_schema.Friction``, which calls :func:`foreign_key_message`,
  :func:`fill_wlf_defaults` and :func:`check_friction`.
* ``[thermal]`` (:class:`Thermal`) and ``[wear]`` (:class:`Wear`): schema only; the solver
  support comes separately.
* Checks across tables (:func:`check_scenario`) and the counter-surface defaults
  (:func:`fill_surface_defaults`), called by ``scenario_schema.Scenario``.

After validation every value is SI: K, W/(m K), kg/m^3, J/(kg K), W/(m^2 K), Pa, m, s,
m^3/(N m) (= m^2/N) and J/m^2. Defaults and their sources: ``docs/scenario-format.md``;
the physics: ``docs/physics.md`` Sects. 5-8.
"""

from __future__ import annotations

import logging
import math
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import BeforeValidator, model_validator

from . import units as u
from .errors import quoted
from .physical_limits import check_limit
from .scenario_fields import MAX_SIZE, MIN_SIZE, _Model, _number, _positive, _positive_q

if TYPE_CHECKING:
    from .scenario_schema import Friction, Scenario

__all__ = ["Thermal", "Wear", "SPEED_DEPENDENT_LAWS", "GROSCH_PARAMETERS", "SHIFT_KEYS",
           "PRESSURE_KEYS", "WLF_C1_UNIVERSAL", "WLF_C2_UNIVERSAL", "RUBBER", "ASPHALT",
           "SI_UNITS_BY_KEY", "foreign_key_message", "fill_wlf_defaults", "check_friction",
           "fill_surface_defaults", "check_scenario"]

SPEED_DEPENDENT_LAWS = ("exponential", "treadsim", "table", "grosch")
"""Laws of the sliding speed: the WLF shift evaluates them at the reduced speed a_T v."""
GROSCH_PARAMETERS = ("mu_0", "mu_peak", "v_peak", "width")
SHIFT_KEYS = ("reference_temperature", "wlf_c1", "wlf_c2", "temperature")
PRESSURE_KEYS = ("pressure_exponent", "reference_pressure")
WLF_C1_UNIVERSAL = 8.86
"""WLF's "universal" C1 [-] about T_s ~ T_g + 50 K (Williams, Landel and Ferry 1955)."""
WLF_C2_UNIVERSAL = 101.6
"""WLF's "universal" C2 [K] about T_s ~ T_g + 50 K."""

RUBBER = {"conductivity": 0.25, "density": 1150.0, "heat_capacity": 1900.0}
"""Default tread rubber: k [W/(m K)], rho [kg/m^3], c [J/(kg K)] (sources in the docs)."""
ASPHALT = {"surface_conductivity": "1.20 W/(m*K)", "surface_density": "2100 kg/m^3",
           "surface_heat_capacity": "920 J/(kg*K)"}
"""Default counter-surface on ``machine.kind = "flat"``: poured asphalt (CIBSE Guide A,
Table 3.36). The LAT100's corundum disk has no default (docs/scenario-format.md)."""
SURFACE_KEYS = tuple(ASPHALT)

SI_UNITS_BY_KEY = {
    "friction.v_peak": "m/s", "friction.width": "decades",
    "friction.reference_temperature": "K", "friction.wlf_c2": "K", "friction.temperature": "K",
    "friction.reference_pressure": "Pa",
    "thermal.initial_temperature": "K", "thermal.convection": "W/(m^2*K)",
    "thermal.ambient_temperature": "K", "thermal.surface_temperature": "K",
    "thermal.surface_conductivity": "W/(m*K)", "thermal.surface_density": "kg/m^3",
    "thermal.surface_heat_capacity": "J/(kg*K)", "thermal.conductivity": "W/(m*K)",
    "thermal.density": "kg/m^3", "thermal.heat_capacity": "J/(kg*K)",
    "thermal.tread_depth": "m", "thermal.dwell": "s",
    "wear.abradability": "m^3/(N*m)", "wear.reference_work_per_area": "J/m^2",
}
"""SI unit of each new key by its dotted path, for ``treadsim check`` (``describe``)."""


# --------------------------------------------------------------------------- field types


def _temperature(value: Any) -> float:
    kelvin = u.to_si(value, u.TEMPERATURE)
    if not kelvin > 0.0:
        raise ValueError(f"must be above absolute zero, > 0 K (got {quoted(value)} = "
                         f"{kelvin:.6g} K)")
    return check_limit(kelvin, u.TEMPERATURE)


def _share(value: Any) -> float:
    x = _number(value)
    if not 0.0 <= x <= 1.0:
        raise ValueError(f"must be in [0, 1] (got {x!r})")
    return x


def _non_negative(dim: u.Dimension) -> Any:
    def check(value: Any) -> float:
        x = check_limit(u.to_si(value, dim), dim)
        if x < 0.0:
            raise ValueError(f"must be >= 0 {dim.si_unit} (got {x:.6g} {dim.si_unit})")
        return x

    return Annotated[float, BeforeValidator(check)]


def _pressure_exponent(value: Any) -> float:
    x = _number(value)
    if not 0.0 <= x < 1.0:
        raise ValueError(f"must be in [0, 1): the friction stress mu q_z ~ q_z^(1-n) must "
                         f"still grow with q_z (got {x!r})")
    return x


Temperature = Annotated[float, BeforeValidator(_temperature)]
TemperatureStep = _positive_q(u.TEMPERATURE_DIFFERENCE)
PositiveNumber = Annotated[float, BeforeValidator(lambda v: _positive(_number(v)))]
PositiveSpeed = _positive_q(u.SPEED)
PositivePressure = _positive_q(u.PRESSURE)
PressureExponent = Annotated[float, BeforeValidator(_pressure_exponent)]
Share = Annotated[float, BeforeValidator(_share)]
Conductivity = _positive_q(u.THERMAL_CONDUCTIVITY)
Density = _positive_q(u.DENSITY)
HeatCapacity = _positive_q(u.HEAT_CAPACITY)


# --------------------------------------------------------------------------- [friction]


def foreign_key_message(law: str, key: str, allowed: tuple[str, ...]) -> str | None:
    """Why ``key`` may not be given with ``law`` (None: it may). ``allowed`` are the law's
    own parameters (``FRICTION_PARAMETERS[law]``)."""
    if key in PRESSURE_KEYS or (key in SHIFT_KEYS and law in SPEED_DEPENDENT_LAWS):
        return None
    if key in SHIFT_KEYS:
        return (f"{key} does not apply to law {law!r}: its mu does not depend on the sliding "
                "speed, so the WLF shift of the speed (mu(a_T v)) leaves it unchanged; use a "
                f"speed-dependent law ({', '.join(SPEED_DEPENDENT_LAWS)})")
    return f"{key} is not a parameter of law {law!r} (it takes: {', '.join(allowed)})"


def fill_wlf_defaults(data: dict[str, Any]) -> dict[str, Any]:
    """With ``reference_temperature`` given, C1 and C2 default to the universal values."""
    if "reference_temperature" not in data:
        return data
    return {"wlf_c1": WLF_C1_UNIVERSAL, "wlf_c2": f"{WLF_C2_UNIVERSAL} K", **data}


def check_friction(f: Friction) -> None:
    """Relations between the keys of one ``[friction]`` table (after field validation)."""
    if f.law == "grosch" and f.mu_peak < f.mu_0:  # type: ignore[operator]
        raise ValueError(f"mu_peak ({f.mu_peak!r}) must be >= mu_0 ({f.mu_0!r}): the master "
                         "curve rises from its low-speed value mu_0 to its peak")
    if f.reference_temperature is None:
        for key in ("wlf_c1", "wlf_c2", "temperature"):
            if getattr(f, key) is not None:
                raise ValueError(f"{key} needs reference_temperature (the temperature of the "
                                 "master curve); without it mu does not depend on temperature")
    elif f.temperature is not None:
        _check_wlf_range(f, f.temperature, "temperature")
    if f.pressure_exponent is not None and f.reference_pressure is None:
        raise ValueError("pressure_exponent needs reference_pressure, the q_z at which mu "
                         "takes the law's values: mu (q_z / reference_pressure)^(-n)")
    if f.reference_pressure is not None and f.pressure_exponent is None:
        raise ValueError("reference_pressure needs pressure_exponent (n in "
                         "mu (q_z / reference_pressure)^(-n))")


def _check_wlf_range(f: Friction, temperature: float, where: str) -> None:
    """C2 + T - T_ref > 0 at ``temperature`` [K]: below T_ref - C2 the shift diverges."""
    t_ref, c2 = f.reference_temperature, f.wlf_c2
    denominator = c2 + temperature - t_ref  # type: ignore[operator]
    if not denominator > 0.0:
        raise ValueError(
            f"wlf_c2 + ({where} - reference_temperature) must be > 0 K (got {denominator:.6g} K "
            f"at {where} = {temperature:.6g} K): the WLF shift diverges at "
            f"reference_temperature - wlf_c2 = {t_ref - c2:.6g} K")  # type: ignore[operator]


# --------------------------------------------------------------------------- [thermal], [wear]

_BULK_NEEDS = {"equilibrium": ("convection", "ambient_temperature", "tread_depth"),
               "fixed": ("initial_temperature",),
               "history": ("convection", "ambient_temperature", "tread_depth")}
_BULK_TAKES = {"equilibrium": _BULK_NEEDS["equilibrium"],
               "fixed": _BULK_NEEDS["fixed"],
               "history": (*_BULK_NEEDS["history"], "initial_temperature", "dwell")}
_BULK_KEYS = ("initial_temperature", "convection", "ambient_temperature", "tread_depth",
              "dwell")


def _tread_depth(v: Any) -> float:
    x = _positive(u.to_si(v, u.LENGTH), "m")
    if not MIN_SIZE <= x <= MAX_SIZE:
        raise ValueError(f"must be from 1 um to 10 m (got {x:.6g} m): the depth of a tread's "
                         "conduction layer (1e-300 m gave NaN forces, 1e300 m an internal "
                         "error)")
    return x


TreadDepth = Annotated[float, BeforeValidator(_tread_depth)]
"""``thermal.tread_depth`` [m]: from MIN_SIZE to MAX_SIZE, as the brush's lengths."""


class Thermal(_Model):
    """``[thermal]``: the temperature a bristle tip sees (``model = "flash"``).

    All temperatures in K. The counter-surface (disk or road) keys default to asphalt on
    ``machine.kind = "flat"`` (filled in by the scenario) and are required on the LAT100.
    """

    model: Literal["flash"]
    partition: Share | None = None          # share of the frictional heat into the rubber [-]
    bulk: Literal["equilibrium", "fixed", "history"] = "equilibrium"
    initial_temperature: Temperature | None = None
    convection: _non_negative(u.HEAT_TRANSFER_COEFFICIENT) | None = None   # W/(m^2 K)
    ambient_temperature: Temperature | None = None
    surface_temperature: Temperature
    surface_conductivity: Conductivity | None = None     # W/(m K)
    surface_density: Density | None = None               # kg/m^3
    surface_heat_capacity: HeatCapacity | None = None    # J/(kg K)
    conductivity: Conductivity = RUBBER["conductivity"]
    density: Density = RUBBER["density"]
    heat_capacity: HeatCapacity = RUBBER["heat_capacity"]
    tread_depth: TreadDepth | None = None                # m, 1 um to 10 m
    dwell: _positive_q(u.TIME) | None = None             # s per steady point (bulk "history")

    @model_validator(mode="after")
    def _bulk_keys(self) -> Thermal:
        for key in _BULK_NEEDS[self.bulk]:
            if getattr(self, key) is None:
                raise ValueError(f'bulk = "{self.bulk}" needs {key}')
        for key in _BULK_KEYS:
            if getattr(self, key) is not None and key not in _BULK_TAKES[self.bulk]:
                raise ValueError(f'{key} does not apply to bulk = "{self.bulk}" (it takes: '
                                 f"{', '.join(_BULK_TAKES[self.bulk])})")
        if self.bulk == "equilibrium" and not self.convection > 0.0:  # type: ignore[operator]
            raise ValueError('convection must be > 0 W/(m^2*K) for bulk = "equilibrium": it is '
                             "the tread's only heat sink outside the contact, so without it "
                             "no periodic steady state exists (got 0)")
        return self

    @property
    def start_temperature(self) -> float:
        """Tread surface temperature [K] before the first step: ``initial_temperature``,
        else (``bulk = "history"``) ``ambient_temperature``."""
        if self.initial_temperature is not None:
            return self.initial_temperature
        return self.ambient_temperature  # type: ignore[return-value]

    @property
    def coldest(self) -> tuple[str, float]:
        """(key, T [K]) of the coldest temperature given. Frictional heat only warms, so no
        bristle tip gets colder than this (the maximum principle of the conduction models)."""
        given = [(key, getattr(self, key)) for key in
                 ("surface_temperature", "ambient_temperature", "initial_temperature")]
        return min(((k, t) for k, t in given if t is not None), key=lambda kt: kt[1])

    @property
    def effusivity(self) -> float:
        """Rubber effusivity ``e = sqrt(k rho c)`` [W s^0.5/(m^2 K)]."""
        return math.sqrt(self.conductivity * self.density * self.heat_capacity)

    @property
    def surface_effusivity(self) -> float:
        """Counter-surface effusivity [W s^0.5/(m^2 K)] (after the scenario's defaults)."""
        return math.sqrt(self.surface_conductivity * self.surface_density  # type: ignore[operator]
                         * self.surface_heat_capacity)


MAX_ENERGY_EXPONENT = 4.0
"""Largest n of the abrasion law h = gamma w_ref (w / w_ref)^n: fits of measured abrasion
give 1-2; at n = 4, (w / w_ref)^n stays finite in float64 for w up to 1e77 w_ref, where
n = 1e6 overflowed to an infinite wear depth."""


def _energy_exponent(value: Any) -> float:
    x = _positive(_number(value))
    if x > MAX_ENERGY_EXPONENT:
        raise ValueError(f"must be <= {MAX_ENERGY_EXPONENT:g} (got {x!r}): (w / w_ref)^n must "
                         "stay finite for the frictional work of a pass")
    return x


class Wear(_Model):
    """``[wear]``: abrasion from frictional work. Per bristle pass, the abraded depth is
    ``h = abradability * w`` for frictional work per unit area w [J/m^2]; with
    ``energy_exponent`` n != 1, ``h = abradability * w_ref * (w / w_ref)^n``."""

    abradability: _positive_q(u.ABRADABILITY)           # m^3/(N m) = m^2/N
    energy_exponent: Annotated[float, BeforeValidator(_energy_exponent)] = 1.0
    reference_work_per_area: _positive_q(u.ENERGY_PER_AREA) | None = None   # J/m^2

    @model_validator(mode="after")
    def _reference(self) -> Wear:
        if self.energy_exponent != 1.0 and self.reference_work_per_area is None:
            raise ValueError(f"energy_exponent = {self.energy_exponent!r} needs "
                             "reference_work_per_area (w_ref in abradability * w_ref * "
                             "(w / w_ref)^n, so that abradability keeps its unit)")
        if self.energy_exponent == 1.0 and self.reference_work_per_area is not None:
            logging.getLogger(__name__).warning(
                "wear.reference_work_per_area has no effect with energy_exponent = 1 "
                "(abradability * w_ref * (w / w_ref)^1 is abradability * w)")
        return self


# --------------------------------------------------------------------------- across tables


def fill_surface_defaults(data: Any) -> Any:
    """Raw scenario data with the asphalt defaults put into ``[thermal]`` on a flat machine."""
    if not isinstance(data, dict) or not isinstance(data.get("thermal"), dict):
        return data
    machine = data.get("machine", {})
    if not isinstance(machine, dict) or machine.get("kind", "flat") != "flat":
        return data
    return {**data, "thermal": {**ASPHALT, **data["thermal"]}}


def check_scenario(s: Scenario) -> None:
    """Relations between ``[thermal]`` and the other tables (messages name the keys)."""
    t, f = s.thermal, s.friction
    if t is None:
        return
    if f.temperature is not None:
        raise ValueError("friction.temperature applies without [thermal]; with [thermal] "
                         "friction is evaluated at each bristle tip's temperature (remove "
                         "friction.temperature)")
    if s.machine.kind == "lat100":
        for key in SURFACE_KEYS:
            if getattr(t, key) is None:
                raise ValueError(
                    f'thermal.{key} is required on machine kind "lat100": the corundum '
                    "disk has no default (no source for a bonded corundum disk was found; "
                    "dense alumina, an upper bound, is 30 W/(m*K), 3980 kg/m^3, 780 J/(kg*K))")
    if f.reference_temperature is not None:
        key, coldest = t.coldest
        try:
            _check_wlf_range(f, coldest, f"thermal.{key}")
        except ValueError as err:
            raise ValueError(f"friction.{err}; no bristle tip gets colder than the coldest "
                             "temperature of [thermal]") from None
    if t.bulk == "history":
        steady = any(test.kind == "steady" for test in s.test)
        if steady and t.dwell is None:
            raise ValueError('thermal.dwell is required for bulk = "history" with steady tests '
                             "(the time each steady point runs, as a LAT100 programme does)")
        if not steady and t.dwell is not None:
            raise ValueError("thermal.dwell applies to steady tests; this scenario has none")
