"""The scenario-file schema: pydantic models that turn TOML tables into SI values.

Each table of a scenario file is one model below; every dimensioned value is converted
to SI by :func:`treadsim.units.to_si` as it is validated, so a validated
:class:`Scenario` holds plain floats in m, N, s, rad and Pa. The file format is
documented in ``docs/scenario-format.md``; reading files is :mod:`treadsim.scenario`.
"""

from __future__ import annotations

import logging
import math
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, BeforeValidator, Field, StrictBool, model_validator

from . import scenario_thermal as th
from . import scenario_wear as wear_programme
from . import units as u
from .errors import quoted
from .scenario_fields import (
    Mu,
    Number,
    PositiveForce,
    PositiveLength,
    Size,
    _Model,
    _mu_or_list,
    _number,
    _positive_q,
    _quantity,
    _size,
)
from .scenario_ranges import (
    COARSE_NX,
    MAX_GRID_CELLS,
    MAX_HALF_LENGTH_EXPONENT,
    MAX_SLIP_RATIO,
    MAX_TEST_POINTS,
    AnisotropyRatio,
    GroschWidth,
    LossFactor,
    PressurePower,
    Sweep,
    TestName,
    Tolerance,
    WlfC1,
    _angle,
    _cells,
    _friction_exponent,
    _grid_int,
    _nx,
    _scenario_name,
    _slip_ratio,
    _sweep,
    slowness,
)

log = logging.getLogger(__name__)

__all__ = ["Scenario", "SteadyTest", "TransientTest", "Program", "HalfLength", "Pressure",
           "Friction", "FRICTION_PARAMETERS", "SWEEPABLE"]


# --------------------------------------------------------------------------- sweeps


SWEEPABLE = ("speed", "load", "slip_angle", "slip_ratio", "camber")


# --------------------------------------------------------------------------- tables


class Meta(_Model):
    name: Annotated[str, Field(min_length=1), AfterValidator(_scenario_name)]
    description: str = ""
    solver: str = Field("bristle", max_length=40)   # a name in treadsim.solvers.METHODS


class Wheel(_Model):
    radius: Size
    width: Size
    camber_reduction: Annotated[float, BeforeValidator(_number)] = 0.0   # Pacejka's eps_gamma

    @model_validator(mode="after")
    def _reduction(self) -> Wheel:
        if not 0.0 <= self.camber_reduction <= 1.0:
            raise ValueError(f"camber_reduction must be in [0, 1] (got {self.camber_reduction!r})")
        return self


class HalfLength(_Model):
    """Contact half length a: fixed, measured against load, power law, or dynamic (Eq. 32)."""

    value: Size | None = None
    load: Annotated[Sweep, _sweep(u.FORCE, True)] | None = None
    length: Annotated[Sweep, _sweep(u.LENGTH, True, lambda x, item: _size(item))] | None = None
    reference_load: PositiveForce | None = None
    reference: Size | None = None
    exponent: Number | None = None
    cornering_stiffness: _positive_q(u.CORNERING_STIFFNESS) | None = None

    @property
    def mode(self) -> str:
        if self.value is not None:
            return "fixed"
        if self.load is not None:
            return "table"
        if self.reference_load is not None:
            return "power-law"
        return "dynamic"

    @model_validator(mode="after")
    def _one_form(self) -> HalfLength:
        given = {k for k, v in self if v is not None}
        forms = {"fixed": {"value"}, "table": {"load", "length"},
                 "power-law": {"reference_load", "reference"},
                 "dynamic": {"cornering_stiffness"}}
        matches = [f for f, keys in forms.items() if keys <= given]
        if len(matches) != 1:
            raise ValueError(
                "must be a length ('3.7 mm'), { load = [...], length = [...] }, "
                "{ reference_load, reference, exponent } or { cornering_stiffness } "
                f"(got keys {', '.join(sorted(given)) or 'none'})")
        if self.exponent is not None and not 0 < self.exponent <= MAX_HALF_LENGTH_EXPONENT:
            raise ValueError(f"exponent must be in (0, {MAX_HALF_LENGTH_EXPONENT:g}] (got "
                             f"{self.exponent!r}): Hertz gives 1/3 (a sphere) to 1/2 (a "
                             "cylinder), tyres 0.5-0.7")
        allowed = forms[matches[0]] | ({"exponent"} if matches[0] == "power-law" else set())
        if given - allowed:
            raise ValueError(f"form {matches[0]!r} does not take "
                             f"{', '.join(sorted(given - allowed))}")
        if self.load is not None:
            if len(self.load) != len(self.length or ()):
                raise ValueError(f"load and length must have the same number of values "
                                 f"(got {len(self.load)} and {len(self.length or ())})")
            if len(self.load) < 2 or np.any(np.diff(self.load) <= 0):
                raise ValueError("load must hold at least 2 strictly increasing values")
        return self

    def at(self, load: float, kb: float) -> float:
        """a [m] at vertical load [N] for bristle stiffness kb [N/m^2]."""
        if self.mode == "fixed":
            return float(self.value)  # type: ignore[arg-type]
        if self.mode == "table":
            return float(np.interp(load, self.load, self.length))  # type: ignore[arg-type]
        if self.mode == "power-law":
            exponent = 0.5 if self.exponent is None else self.exponent
            return float(self.reference * (load / self.reference_load) ** exponent)  # type: ignore[operator]
        return math.sqrt(self.cornering_stiffness / (2.0 * kb))  # type: ignore[operator]


def _half_length(value: Any) -> Any:
    return {"value": value} if not isinstance(value, dict) else value


class Pressure(_Model):
    kind: Literal["parabolic", "uniform", "hertz", "power", "map"]
    power: PressurePower | None = None
    map: str | None = None

    @model_validator(mode="after")
    def _check(self) -> Pressure:
        if self.kind == "power" and not (self.power is not None and self.power > 0):
            raise ValueError(f"power must be > 0 (got {self.power!r})")
        return self


def _pressure(value: Any) -> Any:
    if isinstance(value, str):
        if value in ("power", "map"):
            raise ValueError(f'"{value}" needs a table: {{ {value} = ... }}')
        return {"kind": value}
    if isinstance(value, dict):
        if set(value) == {"power"}:
            return {"kind": "power", **value}
        if set(value) == {"map"}:
            return {"kind": "map", **value}
        raise ValueError("must be \"parabolic\", \"uniform\", \"hertz\", { power = n } or "
                         f"{{ map = \"file.csv\" }} (got keys {', '.join(sorted(value))})")
    raise ValueError(f"must be a string or a table (got {quoted(value)})")


class Contact(_Model):
    half_length: Annotated[HalfLength, BeforeValidator(_half_length)]
    half_width: Size
    shape: Literal["rectangle", "ellipse"] = "rectangle"
    pressure: Annotated[Pressure, BeforeValidator(_pressure)] = Pressure(kind="parabolic")


class Tread(_Model):
    kb: _positive_q(u.STIFFNESS_PER_LENGTH) | None = None
    k_area: _positive_q(u.STIFFNESS_PER_AREA) | None = None
    shear_modulus: _positive_q(u.MODULUS) | None = None
    thickness: Size | None = None
    kx_over_ky: AnisotropyRatio = 1.0
    loss_factor: LossFactor | None = None
    loss_frequency: _positive_q(u.FREQUENCY) | None = None
    damping: _positive_q(u.DAMPING_PER_AREA) | None = None

    @model_validator(mode="after")
    def _one_stiffness(self) -> Tread:
        forms = [self.kb is not None, self.k_area is not None,
                 self.shear_modulus is not None or self.thickness is not None]
        if sum(forms) != 1:
            raise ValueError("needs exactly one of kb, k_area, or shear_modulus with thickness")
        if forms[2] and (self.shear_modulus is None or self.thickness is None):
            raise ValueError("shear_modulus and thickness must be given together")
        if (self.loss_factor is None) != (self.loss_frequency is None):
            raise ValueError("loss_factor and loss_frequency must be given together")
        if self.damping is not None and self.loss_factor is not None:
            raise ValueError("give damping or loss_factor with loss_frequency, not both")
        return self

    def damping_per_area(self, half_width: float) -> float:
        """Kelvin-Voigt damping c [N s/m^3] in y: given, or ``eta k / (2 pi f)``, or 0."""
        if self.damping is not None:
            return self.damping
        if self.loss_factor is not None:
            return (self.loss_factor * self.stiffness_per_area(half_width)
                    / (2.0 * math.pi * self.loss_frequency))  # type: ignore[operator]
        return 0.0

    def stiffness_per_length(self, half_width: float) -> float:
        """k_b [N/m^2] = k_area * 2b (the closed-form convention)."""
        if self.kb is not None:
            return self.kb
        return self.stiffness_per_area(half_width) * 2.0 * half_width

    def stiffness_per_area(self, half_width: float) -> float:
        """k [N/m^3]: given, or G / h, or k_b / (2b)."""
        if self.k_area is not None:
            return self.k_area
        if self.shear_modulus is not None:
            return self.shear_modulus / self.thickness  # type: ignore[operator]
        return self.kb / (2.0 * half_width)  # type: ignore[operator]


FRICTION_PARAMETERS: dict[str, tuple[str, ...]] = {
    "coulomb": ("mu",),
    "static-kinetic": ("mu_static", "mu_kinetic"),
    "exponential": ("mu_static", "mu_kinetic", "v_c", "exponent"),
    "treadsim": ("mu0", "a_mu"),
    "table": ("speed", "mu"),
    "grosch": th.GROSCH_PARAMETERS,
}
_REQUIRED = {"exponential": ("mu_static", "mu_kinetic", "v_c")}


class Friction(_Model):
    """Friction law mu(v) of the sliding speed v [m/s]; parameters per law. Speed-dependent
    laws take the WLF shift, every law the pressure factor (``scenario_thermal``)."""

    law: Literal["coulomb", "static-kinetic", "exponential", "treadsim", "table",
                 "grosch"] = "coulomb"
    mu: Annotated[Any, BeforeValidator(_mu_or_list)] = None   # a list only for law "table"
    mu_static: Mu | None = None
    mu_kinetic: Mu | None = None
    v_c: _positive_q(u.SPEED) | None = None
    exponent: Annotated[float, BeforeValidator(_friction_exponent)] | None = None
    mu0: Mu | None = None
    a_mu: Annotated[float, BeforeValidator(slowness)] | None = None
    speed: Annotated[Sweep, _sweep(u.SPEED, False)] | None = None
    mu_0: Mu | None = None
    mu_peak: Mu | None = None
    v_peak: th.PositiveSpeed | None = None
    width: GroschWidth | None = None                        # decades
    reference_temperature: th.Temperature | None = None     # K
    wlf_c1: WlfC1 | None = None
    wlf_c2: th.TemperatureStep | None = None                # K
    temperature: th.Temperature | None = None               # K; None: reference_temperature
    pressure_exponent: th.PressureExponent | None = None
    reference_pressure: th.PositivePressure | None = None   # Pa

    @model_validator(mode="before")
    @classmethod
    def _law_parameters(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        law = data.get("law", "coulomb")
        if not isinstance(law, str) or law not in FRICTION_PARAMETERS:
            return data  # the Literal check reports it
        allowed = FRICTION_PARAMETERS[law]
        if any(key not in cls.model_fields for key in data):
            return data  # a misspelt key: the field check reports it (with did-you-mean)
        for key in data:
            if key != "law" and key in cls.model_fields and key not in allowed:
                message = th.foreign_key_message(law, key, allowed)
                if message:
                    raise ValueError(message)
        for key in _REQUIRED.get(law, allowed):
            if key not in data:
                raise ValueError(f"law {law!r} needs {key}")
        if law == "table":
            if not isinstance(data["mu"], list):
                raise ValueError("law 'table' needs mu as a list, one value per speed")
        elif "mu" in data and isinstance(data["mu"], list | dict):
            raise ValueError(f"mu must be a single number for law {law!r}")
        return th.fill_wlf_defaults(data)

    @model_validator(mode="after")
    def _consistent(self) -> Friction:
        if self.law == "table":
            # each message starts with the key it is about: reported at that key's line
            speeds, mus = self.speed or (), self.mu
            n_mu = len(mus) if isinstance(mus, tuple) else 1
            if not isinstance(mus, tuple) or len(mus) != len(speeds) or len(speeds) < 2:
                raise ValueError(f"speed and mu of law 'table' must be lists of equal length "
                                 f">= 2 (got {len(speeds)} speed(s) and {n_mu} mu value(s))")
            if speeds[0] < 0:
                raise ValueError(f"speed of law 'table' must be >= 0 m/s (got {speeds[0]:g} "
                                 "m/s first)")
            steps = np.flatnonzero(np.diff(speeds) <= 0)
            if steps.size:          # the first pair out of order, not the whole list
                k = int(steps[0])
                raise ValueError(f"speed of law 'table' must be strictly increasing (got "
                                 f"{speeds[k]:g} then {speeds[k + 1]:g} m/s, values {k + 1} "
                                 f"and {k + 2})")
        if (self.mu_kinetic is not None and self.mu_static is not None
                and self.mu_kinetic > self.mu_static):
            raise ValueError(f"mu_kinetic ({self.mu_kinetic!r}) must not exceed mu_static "
                             f"({self.mu_static!r})")
        if self.law == "treadsim" and self.a_mu is not None and self.a_mu < 0:
            raise ValueError(f"a_mu must be >= 0 s/m (got {self.a_mu!r} s/m)")
        th.check_friction(self)
        return self

    @property
    def evaluation_temperature(self) -> float | None:
        """T [K] of mu without [thermal]: ``temperature``, else ``reference_temperature``."""
        return self.reference_temperature if self.temperature is None else self.temperature

    @property
    def static_value(self) -> float:
        """mu(0), the coefficient that bounds a stuck bristle."""
        if self.law == "coulomb":
            return float(self.mu)  # type: ignore[arg-type]
        if self.law in ("static-kinetic", "exponential"):
            return float(self.mu_static)  # type: ignore[arg-type]
        if self.law == "treadsim":
            return float(self.mu0)  # type: ignore[arg-type]
        if self.law == "grosch":
            return float(self.mu_0)  # type: ignore[arg-type]   # a_T v -> 0 at any T
        return float(np.asarray(self.mu)[0])


GROSCH_HUB_RADIUS = 0.0175
"""Hub radius of the Grosch wheel [m] (35 mm inner diameter, seed Sect. 2.1)."""


class Carcass(_Model):
    """Carcass compliance (``docs/physics.md`` Sect. 4). With ``model = "elastic"`` any
    subset of the modes may be given; the others stay rigid."""

    model: Literal["rigid", "elastic"] = "rigid"
    lateral_stiffness: _positive_q(u.STIFFNESS) | None = None
    longitudinal_stiffness: _positive_q(u.STIFFNESS) | None = None
    yaw_stiffness: _positive_q(u.ROTATIONAL_STIFFNESS) | None = None
    lateral_damping: _positive_q(u.DAMPING) | None = None
    longitudinal_damping: _positive_q(u.DAMPING) | None = None
    yaw_damping: _positive_q(u.ROTATIONAL_DAMPING) | None = None
    string_tension: _positive_q(u.FORCE) | None = None
    string_foundation: _positive_q(u.STIFFNESS_PER_LENGTH) | None = None
    estimate: Literal["grosch-wheel"] | None = None
    hub_radius: Size | None = None
    shear_modulus: _positive_q(u.MODULUS) | None = None

    @model_validator(mode="after")
    def _consistent(self) -> Carcass:
        given = {k for k, v in self if v is not None and k != "model"}
        if self.model == "rigid" and given:
            raise ValueError(f'model "rigid" takes no other keys (got {", ".join(sorted(given))}'
                             '); set model = "elastic"')
        if self.model == "elastic":
            modes = {"lateral_stiffness", "longitudinal_stiffness", "yaw_stiffness",
                     "string_tension"}
            if not (given & modes) and self.estimate is None:
                raise ValueError('model "elastic" needs at least one of lateral_stiffness, '
                                 'longitudinal_stiffness, yaw_stiffness, string_tension with '
                                 'string_foundation, or estimate = "grosch-wheel"')
            if (self.string_tension is None) != (self.string_foundation is None):
                raise ValueError("string_tension and string_foundation must be given together")
            if self.estimate is None and (self.hub_radius or self.shear_modulus):
                raise ValueError('hub_radius and shear_modulus apply to estimate = "grosch-wheel"')
            for mode, damp in (("lateral", self.lateral_damping),
                               ("longitudinal", self.longitudinal_damping),
                               ("yaw", self.yaw_damping)):
                stiff = getattr(self, f"{mode}_stiffness")
                if damp is not None and stiff is None and self.estimate is None:
                    raise ValueError(f"{mode}_damping needs {mode}_stiffness")
        return self


class Machine(_Model):
    kind: Literal["flat", "lat100"] = "flat"
    track_radius: Size | None = None
    disk_radius: Size | None = None
    disk_centre: Literal["left", "right"] | None = None  # side (+y / -y); default "left"

    @property
    def side(self) -> int:
        return -1 if self.disk_centre == "right" else 1

    @model_validator(mode="after")
    def _lat100(self) -> Machine:
        if self.kind == "lat100" and self.track_radius is None:
            raise ValueError('kind "lat100" needs track_radius (disk centre to contact centre),'
                             ' e.g. track_radius = "100 mm"')
        if self.kind == "flat" and (self.track_radius or self.disk_radius or self.disk_centre):
            raise ValueError('track_radius, disk_radius and disk_centre apply only to kind '
                             '"lat100"')
        if self.kind == "lat100" and self.track_radius >= self.disk_radius_or_default:  # type: ignore[operator]
            raise ValueError(f"track_radius ({self.track_radius:.6g} m) must be smaller than "
                             f"the disk radius ({self.disk_radius_or_default:.6g} m)")
        return self

    @property
    def disk_radius_or_default(self) -> float:
        return 0.175 if self.disk_radius is None else self.disk_radius


class Grid(_Model):
    nx: Annotated[int, BeforeValidator(_nx)] = 200
    ny: Annotated[int, BeforeValidator(_cells)] = 1

    @model_validator(mode="after")
    def _enough(self) -> Grid:
        if self.nx * self.ny > MAX_GRID_CELLS:
            raise ValueError(f"nx * ny must be at most {MAX_GRID_CELLS:.0e} (got "
                             f"{self.nx * self.ny:.3g})")
        return self


class SteadyState(_Model):
    """Controls of the steady-state iteration of the bristle solver."""

    tolerance: Tolerance = 1e-9
    max_passes: Annotated[int, BeforeValidator(_grid_int)] = 50
    warm_start: StrictBool = True


MIN_TEST_SPEED = 1e-15
"""Slowest travel speed of a test [m/s] (3 cm in a million years): at 1e-25 m/s a step's
time overflowed the heat model (NaN forces; fuzz trial). Friction-law speeds have the
lower floor of ``physical_limits.LOWER_LIMITS``."""


def _test_speed(x: float, item: Any) -> None:
    if x < MIN_TEST_SPEED:
        raise ValueError(f"must be at least {MIN_TEST_SPEED:g} m/s (got {quoted(item)}): "
                         "slower, a step's time overflows the heat model")


SpeedSweep = Annotated[Sweep, _sweep(u.SPEED, True, _test_speed)]
LoadSweep = Annotated[Sweep, _sweep(u.FORCE, True)]
AngleSweep = Annotated[Sweep, _sweep(u.ANGLE, False, _angle)]
SlipRatio = Annotated[Any, BeforeValidator(_slip_ratio)]


class SteadyTest(_Model):
    name: TestName
    kind: Literal["steady"] = "steady"
    speed: SpeedSweep
    load: LoadSweep
    slip_angle: AngleSweep = (0.0,)
    slip_ratio: SlipRatio = None
    camber: AngleSweep = (0.0,)
    path_curvature: Annotated[float, _quantity(u.CURVATURE)] = 0.0
    fields: StrictBool = False
    distance: wear_programme.RunDistances = None   # m rolled per point (abrasion programme)

    @model_validator(mode="after")
    def _points(self) -> SteadyTest:
        n = 1
        for key in SWEEPABLE:
            value = getattr(self, key)
            n *= len(value) if isinstance(value, tuple) else 1
        if n > MAX_TEST_POINTS:
            raise ValueError(f"has {n:.3g} points (the product of its sweeps); at most "
                             f"{MAX_TEST_POINTS:.0e}: split it into several tests")
        return self

    def swept(self) -> tuple[str, ...]:
        """Inputs given with more than one value, in the order of SWEEPABLE."""
        return tuple(k for k in SWEEPABLE
                     if isinstance(getattr(self, k), tuple) and len(getattr(self, k)) > 1)


class Program(_Model):
    """Piecewise-linear inputs over the rolled distance [m] of a transient test."""

    distance: Annotated[Sweep, _sweep(u.LENGTH, False)]
    slip_angle: AngleSweep | None = None
    slip_ratio: Annotated[Sweep, _sweep(None, False)] | None = None
    camber: AngleSweep | None = None
    speed: SpeedSweep | None = None
    load: LoadSweep | None = None

    @model_validator(mode="after")
    def _lengths(self) -> Program:
        if len(self.distance) < 2:      # a single value: not a programme over distance
            raise ValueError(f"distance must be a list of at least 2 distances from 0 (got "
                             f"{self.distance[0]:g} m alone), e.g. [\"0 mm\", \"30 mm\"]")
        if self.distance[0] != 0.0 or np.any(np.diff(self.distance) < 0):
            raise ValueError("distance must start at 0 and never decrease")
        if self.slip_ratio is not None and any(k <= -1.0 for k in self.slip_ratio):
            raise ValueError(f"slip_ratio must be > -1 (got {min(self.slip_ratio)!r})")
        if self.slip_ratio is not None and max(self.slip_ratio) > MAX_SLIP_RATIO:
            raise ValueError(f"slip_ratio must be <= {MAX_SLIP_RATIO:g} (got "
                             f"{max(self.slip_ratio)!r})")
        for key in SWEEPABLE:
            values = getattr(self, key)
            if values is not None and len(values) != len(self.distance):
                raise ValueError(f"{key} must have one value per distance "
                                 f"(got {len(values)} for {len(self.distance)})")
        return self


class TransientTest(_Model):
    name: TestName
    kind: Literal["transient"]
    speed: SpeedSweep
    load: LoadSweep
    distance: PositiveLength
    slip_angle: AngleSweep = (0.0,)
    slip_ratio: SlipRatio = None
    camber: AngleSweep = (0.0,)
    program: Program | None = None
    path_curvature: Annotated[float, _quantity(u.CURVATURE)] = 0.0
    fields: StrictBool = False

    @model_validator(mode="after")
    def _scalars(self) -> TransientTest:
        if self.slip_ratio == "free" and self.program and self.program.slip_ratio:
            raise ValueError('slip_ratio = "free" contradicts program.slip_ratio; give one')
        for key in SWEEPABLE:
            value = getattr(self, key)
            if isinstance(value, tuple) and len(value) > 1:
                raise ValueError(f"{key} of a transient test must be a single value; "
                                 "vary inputs over distance with [test.program]")
        return self


def _tread_key(tread: Tread) -> str:
    """The key that gives the tread's stiffness (for messages)."""
    if tread.kb is not None:
        return "kb"
    return "k_area" if tread.k_area is not None else "shear_modulus"


class Scenario(_Model):
    """A validated scenario: every value SI. Build with :func:`treadsim.load_scenario`."""

    scenario: Meta
    wheel: Wheel
    contact: Contact
    tread: Tread
    friction: Friction
    carcass: Carcass = Carcass()
    machine: Machine = Machine()
    grid: Grid = Grid()
    steady_state: SteadyState = SteadyState()
    thermal: th.Thermal | None = None
    wear: th.Wear | None = None
    test: list[Annotated[SteadyTest | TransientTest, Field(discriminator="kind")]] = Field(
        min_length=1)

    # filled by load_scenario: the text as read and where it came from
    source_text: str = ""
    source_path: str = ""

    @model_validator(mode="before")
    @classmethod
    def _default_kind(cls, data: Any) -> Any:
        data = th.fill_surface_defaults(data)
        if isinstance(data, dict) and isinstance(data.get("test"), list):
            data = dict(data)
            data["test"] = [dict(t, kind=t.get("kind", "steady")) if isinstance(t, dict) else t
                            for t in data["test"]]
        return data

    @model_validator(mode="after")
    def _names_unique(self) -> Scenario:
        if 2.0 * self.contact.half_width > self.wheel.width * (1 + 1e-12):
            raise ValueError(f"contact.half_width ({self.contact.half_width:.6g} m) is more than "
                             f"half the wheel width ({self.wheel.width:.6g} m)")
        if self.machine.kind == "lat100":
            r, b = self.machine.track_radius, self.contact.half_width
            if r <= b:  # type: ignore[operator]
                raise ValueError(f"machine.track_radius ({r:.6g} m) must exceed "
                                 f"contact.half_width ({b:.6g} m): the disk centre would lie "
                                 "under the contact")
            if r + b > self.machine.disk_radius_or_default:  # type: ignore[operator]
                raise ValueError(f"machine.track_radius + contact.half_width ({r + b:.6g} m) "
                                 "exceeds the disk radius "
                                 f"({self.machine.disk_radius_or_default:.6g} m): the contact "
                                 "would overhang the disk")
            for i, t in enumerate(self.test):
                if t.path_curvature != 0.0:
                    raise ValueError(f"test[{i}].path_curvature applies to the flat machine; "
                                     "the LAT100's curvature follows from machine.track_radius")
        if self.carcass.estimate == "grosch-wheel":
            hub = (GROSCH_HUB_RADIUS if self.carcass.hub_radius is None
                   else self.carcass.hub_radius)
            if hub >= self.wheel.radius:
                raise ValueError(f"carcass.hub_radius ({hub:.6g} m) must be smaller than "
                                 f"wheel.radius ({self.wheel.radius:.6g} m) for "
                                 'estimate = "grosch-wheel"')
        th.check_scenario(self)
        wear_programme.check_programme(self)
        names = [t.name for t in self.test]
        for j, name in enumerate(names):
            if name in names[:j]:
                raise ValueError(f"test[{j}].name: test names must be unique (repeated: "
                                 f"{quoted(name)[1:-1]})")
        self._check_stiffness()
        if self.scenario.solver == "bristle" and self.grid.nx < COARSE_NX:
            log.warning("grid.nx = %d is coarse: the bristle scheme is first order in dx, so "
                        "forces are off by about 1/nx (%.0f %%); give nx >= %d",
                        self.grid.nx, 100.0 / self.grid.nx, COARSE_NX)
        return self

    def _check_stiffness(self) -> None:
        """The tread's stiffnesses and damping at this half width are finite and > 0."""
        b = self.contact.half_width
        values = (("stiffness per unit length k_b", self.tread.stiffness_per_length(b),
                   "N/m^2"),
                  ("stiffness per unit area k", self.tread.stiffness_per_area(b), "N/m^3"),
                  ("longitudinal stiffness per unit area kx_over_ky k",
                   self.tread.kx_over_ky * self.tread.stiffness_per_area(b), "N/m^3"),
                  ("damping per unit area", self.tread.damping_per_area(b), "N*s/m^3"))
        for what, value, unit in values:
            if not (math.isfinite(value) and (value > 0.0 or what.startswith("damping"))):
                raise ValueError(f"tread.{_tread_key(self.tread)} with contact.half_width = "
                                 f"{b:.6g} m gives a {what} of {value:.6g} {unit}; it must "
                                 "be finite and > 0")

    @property
    def name(self) -> str:
        return self.scenario.name
