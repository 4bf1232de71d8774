"""Temperatures and the thermal units; law "grosch", the WLF and pressure keys of
[friction]; the [thermal] and [wear] tables: SI values by hand and one-line refusals."""

import math
import tomllib
from pathlib import Path

import pytest

from treadsim import ScenarioError, loads_scenario
from treadsim import units as u
from treadsim.scenario import describe, load_scenario
from treadsim.scenario_schema import Friction, Scenario

BASE = """\
[scenario]
name = "thermal"
solver = "bristle"

[wheel]
radius = "41 mm"
width = "19 mm"

[contact]
half_length = "3.7 mm"
half_width = "9 mm"

[tread]
kb = "7.6 N/mm^2"

[friction]
law = "coulomb"
mu = 1.2

[machine]
kind = "flat"

[[test]]
name = "alpha"
speed = "3.7 km/h"
load = "65 N"
slip_angle = "2 deg"
"""
GROSCH = ('law = "grosch"\nmu_0 = 0.6\nmu_peak = 1.3\nv_peak = "2 cm/s"\nwidth = 1.5\n'
          'reference_temperature = "40 degC"')
FIXED = ('\n[thermal]\nmodel = "flash"\nbulk = "fixed"\ninitial_temperature = "30 degC"\n'
         'surface_temperature = "20 degC"\n')
EQUILIBRIUM = ('\n[thermal]\nmodel = "flash"\nconvection = "20 W/(m^2*K)"\n'
               'ambient_temperature = "20 degC"\ntread_depth = "8 mm"\n'
               'surface_temperature = "25 degC"\n')


def sub(old: str, new: str, text: str = BASE) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def friction(table: str, text: str = BASE) -> str:
    return sub('law = "coulomb"\nmu = 1.2', table, text)


def valid(text: str) -> Scenario:
    """The schema alone (the solvers' own checks are not part of these tests)."""
    return Scenario.model_validate(tomllib.loads(text))


def error(text: str) -> str:
    with pytest.raises(ScenarioError) as info:
        loads_scenario(text, source="s.toml")
    message = str(info.value)
    assert "\n" not in message
    return message


# --------------------------------------------------------------------------- units


@pytest.mark.parametrize("text", ["40 degC", "313.15 K", "104 degF", "40 °C", "563.67 degR"])
def test_temperatures_on_any_scale_are_kelvin(text):
    assert u.to_si(text, u.TEMPERATURE) == pytest.approx(313.15, abs=1e-9)


@pytest.mark.parametrize("text", ["101.6 K", "101.6 delta_degC", "182.88 delta_degF"])
def test_temperature_differences_in_kelvin_or_delta_units(text):
    assert u.to_si(text, u.TEMPERATURE_DIFFERENCE) == pytest.approx(101.6, abs=1e-9)


def test_a_celsius_reading_is_refused_as_a_difference():
    with pytest.raises(ValueError) as info:
        u.to_si("101.6 degC", u.TEMPERATURE_DIFFERENCE)
    assert str(info.value) == (
        "must be a temperature difference with a unit, e.g. '101.6 K' (got '101.6 degC': degC "
        "is a point on a temperature scale, not a difference (101.6 degC = 374.75 K); write "
        "'101.6 K' or '101.6 delta_degC')")


def test_a_difference_is_refused_as_a_temperature():
    with pytest.raises(ValueError, match="a temperature difference, not a temperature"):
        u.to_si("40 delta_degC", u.TEMPERATURE)
    with pytest.raises(ValueError, match="an angle; write degC"):
        u.to_si("40 deg", u.TEMPERATURE)


@pytest.mark.parametrize("text,dim", [("0.25 W/(m*degC)", u.THERMAL_CONDUCTIVITY),
                                      ("1900 J/(kg*degF)", u.HEAT_CAPACITY)])
def test_an_offset_unit_inside_a_compound_unit_is_refused(text, dim):
    """pint would read degC there through the scale offset: 0.25 / 274.15 W/(m K)."""
    with pytest.raises(ValueError, match="is a point on a temperature scale, not a "
                                         "temperature step; write K or delta_degC"):
        u.to_si(text, dim)


@pytest.mark.parametrize("text,dim,si", [
    ("0.25 W/(m*K)", u.THERMAL_CONDUCTIVITY, 0.25),
    ("0.25 W/(m*delta_degC)", u.THERMAL_CONDUCTIVITY, 0.25),
    ("1.15 g/cm^3", u.DENSITY, 1150.0),
    ("1.9 kJ/(kg*K)", u.HEAT_CAPACITY, 1900.0),
    ("25 W/m^2/K", u.HEAT_TRANSFER_COEFFICIENT, 25.0),
    ("0.3 MPa", u.PRESSURE, 3e5),
    ("0.05 mm^3/(N*m)", u.ABRADABILITY, 5e-11),     # mm^3 = 1e-9 m^3
    ("5e-11 m^2/N", u.ABRADABILITY, 5e-11),         # the same dimension
    ("0.1 kJ/m^2", u.ENERGY_PER_AREA, 100.0),
    ("1 min", u.TIME, 60.0),
])
def test_thermal_dimensions_convert_to_si(text, dim, si):
    assert u.to_si(text, dim) == pytest.approx(si, rel=1e-12)


# --------------------------------------------------------------------------- [friction]


def test_grosch_law_in_si_with_the_universal_wlf_defaults():
    f = valid(friction(GROSCH)).friction
    assert (f.mu_0, f.mu_peak, f.v_peak, f.width) == pytest.approx((0.6, 1.3, 0.02, 1.5))
    assert f.reference_temperature == pytest.approx(313.15)
    assert (f.wlf_c1, f.wlf_c2) == (8.86, pytest.approx(101.6))
    assert f.temperature is None and f.evaluation_temperature == pytest.approx(313.15)
    assert f.static_value == 0.6       # mu(a_T v -> 0) = mu_0 at any temperature


def test_given_temperature_and_constants_are_kept():
    f = valid(friction(GROSCH + '\ntemperature = "60 degC"\nwlf_c1 = 17.44\n'
                                'wlf_c2 = "51.6 delta_degC"')).friction
    assert f.evaluation_temperature == pytest.approx(333.15)
    assert (f.wlf_c1, f.wlf_c2) == (17.44, pytest.approx(51.6))


def test_existing_laws_gain_no_shift_unless_asked():
    f = valid(BASE).friction
    assert f.reference_temperature is None and f.wlf_c1 is None and f.wlf_c2 is None
    assert f.evaluation_temperature is None and f.pressure_exponent is None


@pytest.mark.parametrize("law", [
    {"law": "exponential", "mu_static": 1.2, "mu_kinetic": 0.8, "v_c": "0.1 m/s"},
    {"law": "treadsim", "mu0": 1.3, "a_mu": "0.4 s/m"},
    {"law": "table", "speed": ["0 m/s", "1 m/s"], "mu": [1.2, 0.9]},
])
def test_every_speed_dependent_law_takes_the_wlf_shift(law):
    f = Friction(**law, reference_temperature="40 degC", temperature="50 degC")
    assert f.wlf_c1 == 8.86 and f.evaluation_temperature == pytest.approx(323.15)


def test_pressure_keys_apply_to_every_law():
    f = valid(sub("mu = 1.2", 'mu = 1.2\npressure_exponent = 0.3\nreference_pressure = '
                              '"0.3 MPa"')).friction
    assert (f.pressure_exponent, f.reference_pressure) == (0.3, pytest.approx(3e5))


FRICTION_ERRORS = [
    (sub("mu = 1.2", 'mu = 1.2\nreference_temperature = "40 degC"'),
     "s.toml:19: friction.reference_temperature does not apply to law 'coulomb': its mu does "
     "not depend on the sliding speed, so the WLF shift of the speed (mu(a_T v)) leaves it "
     "unchanged; use a speed-dependent law (exponential, treadsim, table, grosch)"),
    (friction('law = "static-kinetic"\nmu_static = 1.2\nmu_kinetic = 0.8\nwlf_c1 = 8.86'),
     "s.toml:20: friction.wlf_c1 does not apply to law 'static-kinetic': its mu does not "
     "depend on the sliding speed, so the WLF shift of the speed (mu(a_T v)) leaves it "
     "unchanged; use a speed-dependent law (exponential, treadsim, table, grosch)"),
    (sub("mu = 1.2", "mu = 1.2\nmu_0 = 0.6"),
     "s.toml:19: friction.mu_0 is not a parameter of law 'coulomb' (it takes: mu)"),
    (friction(GROSCH.replace("\nwidth = 1.5", "")), "s.toml:17: friction.law 'grosch' needs width"),
    (friction(GROSCH.replace("mu_peak = 1.3", "mu_peak = 0.5")),
     "s.toml:19: friction.mu_peak (0.5) must be >= mu_0 (0.6): the master curve rises from its "
     "low-speed value mu_0 to its peak"),
    (friction(GROSCH.replace("width = 1.5", "width = 0")),
     "s.toml:21: friction.width must be > 0 (got 0)"),
    (friction(GROSCH.replace('v_peak = "2 cm/s"', 'v_peak = "0 m/s"')),
     "s.toml:20: friction.v_peak must be > 0 m/s (got 0 m/s)"),
    (friction(GROSCH.replace('\nreference_temperature = "40 degC"', '\ntemperature = "20 degC"')),
     "s.toml:22: friction.temperature needs reference_temperature (the temperature of the "
     "master curve); without it mu does not depend on temperature"),
    # T_ref - C2 = 313.15 - 101.6 = 211.55 K; at T = 203.15 K: 101.6 + 203.15 - 313.15 = -8.4 K
    (friction(GROSCH + '\ntemperature = "-70 degC"'),
     "s.toml:23: friction.wlf_c2 + (temperature - reference_temperature) must be > 0 K (got "
     "-8.4 K at temperature = 203.15 K): the WLF shift diverges at reference_temperature - "
     "wlf_c2 = 211.55 K"),
    (friction(GROSCH + '\nwlf_c2 = "101.6 degC"'),
     "s.toml:23: friction.wlf_c2 must be a temperature difference with a unit, e.g. '101.6 K' "
     "(got '101.6 degC': degC is a point on a temperature scale, not a difference (101.6 degC "
     "= 374.75 K); write '101.6 K' or '101.6 delta_degC')"),
    (friction(GROSCH + "\nwlf_c1 = -8.86"), "s.toml:23: friction.wlf_c1 must be > 0 (got -8.86)"),
    (sub("mu = 1.2", "mu = 1.2\npressure_exponent = 0.3"),
     "s.toml:19: friction.pressure_exponent needs reference_pressure, the q_z at which mu takes "
     "the law's values: mu (q_z / reference_pressure)^(-n)"),
    (sub("mu = 1.2", 'mu = 1.2\nreference_pressure = "0.3 MPa"'),
     "s.toml:19: friction.reference_pressure needs pressure_exponent (n in "
     "mu (q_z / reference_pressure)^(-n))"),
    (sub("mu = 1.2", 'mu = 1.2\npressure_exponent = 1.0\nreference_pressure = "0.3 MPa"'),
     "s.toml:19: friction.pressure_exponent must be in [0, 1): the friction stress mu q_z ~ "
     "q_z^(1-n) must still grow with q_z (got 1.0)"),
]


@pytest.mark.parametrize("text,expected", FRICTION_ERRORS, ids=range(len(FRICTION_ERRORS)))
def test_friction_error_message(text, expected):
    assert error(text) == expected


# --------------------------------------------------------------------------- [thermal]


def test_flat_machine_takes_asphalt_and_the_rubber_defaults():
    t = valid(BASE + EQUILIBRIUM).thermal
    assert (t.surface_conductivity, t.surface_density, t.surface_heat_capacity) == (
        pytest.approx(1.2), pytest.approx(2100.0), pytest.approx(920.0))
    assert (t.conductivity, t.density, t.heat_capacity) == (0.25, 1150.0, 1900.0)
    assert t.effusivity == pytest.approx(math.sqrt(0.25 * 1150 * 1900))
    assert t.surface_effusivity == pytest.approx(math.sqrt(1.2 * 2100 * 920))
    assert (t.convection, t.ambient_temperature, t.tread_depth) == pytest.approx(
        (20.0, 293.15, 0.008))
    assert t.partition is None and t.bulk == "equilibrium"


def test_given_surface_values_override_the_asphalt_default():
    t = valid(BASE + EQUILIBRIUM + 'surface_conductivity = "2 W/(m*K)"\n').thermal
    assert t.surface_conductivity == 2.0 and t.surface_density == pytest.approx(2100.0)


def test_lat100_disk_values_are_taken_as_given():
    lat = sub('kind = "flat"', 'kind = "lat100"\ntrack_radius = "100 mm"')
    t = valid(lat + FIXED + 'surface_conductivity = "3 W/(m*K)"\nsurface_density = '
                            '"3.2 g/cm^3"\nsurface_heat_capacity = "800 J/(kg*K)"\n').thermal
    assert (t.surface_conductivity, t.surface_density, t.surface_heat_capacity) == (
        3.0, pytest.approx(3200.0), 800.0)


def test_history_starts_at_ambient_unless_told():
    history = ('\n[thermal]\nmodel = "flash"\nbulk = "history"\nconvection = "0 W/(m^2*K)"\n'
               'ambient_temperature = "20 degC"\ntread_depth = "8 mm"\n'
               'surface_temperature = "25 degC"\ndwell = "1 min"\n')
    t = valid(BASE + history).thermal
    assert t.start_temperature == pytest.approx(293.15) and t.dwell == 60.0
    t = valid(BASE + history + 'initial_temperature = "35 degC"\n').thermal
    assert t.start_temperature == pytest.approx(308.15)
    assert t.coldest == ("ambient_temperature", pytest.approx(293.15))


TRANSIENT = BASE.replace('slip_angle = "2 deg"', 'slip_angle = "2 deg"\nkind = "transient"\n'
                         'slip_ratio = 0.0\ndistance = "0.1 m"')
LAT100 = sub('kind = "flat"', 'kind = "lat100"\ntrack_radius = "100 mm"')

THERMAL_ERRORS = [
    (BASE + '\n[thermal]\nsurface_temperature = "20 degC"\n',
     "s.toml:29: thermal.model is required but missing"),
    (BASE + '\n[thermal]\nmodel = "flash"\nsurface_temperatur = "20 degC"\n',
     "s.toml:31: unknown key thermal.surface_temperatur; did you mean 'surface_temperature'?"),
    (BASE + '\n[thermal]\nmodel = "flash"\nsurface_temperature = "20 degC"\n',
     's.toml:29: thermal.bulk = "equilibrium" needs convection'),
    (BASE + FIXED.replace('initial_temperature = "30 degC"\n', ""),
     's.toml:31: thermal.bulk = "fixed" needs initial_temperature'),
    (BASE + FIXED + 'convection = "20 W/(m^2*K)"\n',
     's.toml:34: thermal.convection does not apply to bulk = "fixed" (it takes: '
     'initial_temperature)'),
    (BASE + EQUILIBRIUM + 'dwell = "60 s"\n',
     's.toml:35: thermal.dwell does not apply to bulk = "equilibrium" (it takes: convection, '
     'ambient_temperature, tread_depth)'),
    (BASE + EQUILIBRIUM.replace('"20 W/(m^2*K)"', '"0 W/(m^2*K)"'),
     's.toml:31: thermal.convection must be > 0 W/(m^2*K) for bulk = "equilibrium": it is '
     "the tread's only heat sink outside the contact, so without it no periodic steady state "
     "exists (got 0)"),
    (BASE + EQUILIBRIUM.replace('"20 W/(m^2*K)"', '"-1 W/(m^2*K)"'),
     "s.toml:31: thermal.convection must be >= 0 W/(m^2*K) (got -1 W/(m^2*K))"),
    (BASE + FIXED + "partition = 1.2\n", "s.toml:34: thermal.partition must be in [0, 1] (got 1.2)"),
    (BASE + FIXED + 'conductivity = "0.25 W/(m*degC)"\n',
     "s.toml:34: thermal.conductivity must be a thermal conductivity with a unit, e.g. "
     "'0.25 W/(m*K)' (got '0.25 W/(m*degC)': degC is a point on a temperature scale, not a "
     "temperature step; write K or delta_degC in a compound unit, e.g. '0.25 W/(m*K)')"),
    (BASE + FIXED.replace('"30 degC"', '"-300 degC"'),
     "s.toml:32: thermal.initial_temperature must be above absolute zero, > 0 K (got "
     "'-300 degC' = -26.85 K)"),
    (LAT100 + FIXED,
     's.toml:30: thermal.surface_conductivity is required on machine kind "lat100": the corundum '
     "disk has no default (no source for a bonded corundum disk was found; dense alumina, an "
     "upper bound, is 30 W/(m*K), 3980 kg/m^3, 780 J/(kg*K))"),
    (BASE + EQUILIBRIUM.replace('model = "flash"', 'model = "flash"\nbulk = "history"'),
     's.toml:29: thermal.dwell is required for bulk = "history" with steady tests (the time each '
     "steady point runs, as a LAT100 programme does)"),
    (TRANSIENT + EQUILIBRIUM.replace('model = "flash"', 'model = "flash"\nbulk = "history"\n'
                                     'dwell = "60 s"'),
     "s.toml:35: thermal.dwell applies to steady tests; this scenario has none"),
    (friction(GROSCH + '\ntemperature = "30 degC"') + FIXED,
     "s.toml:23: friction.temperature applies without [thermal]; with [thermal] friction is "
     "evaluated at each bristle tip's temperature (remove friction.temperature)"),
    # coldest: surface 193.15 K; 101.6 + 193.15 - 313.15 = -18.4 K
    (friction(GROSCH) + FIXED.replace('surface_temperature = "20 degC"',
                                      'surface_temperature = "-80 degC"'),
     "s.toml:37: friction.wlf_c2 + (thermal.surface_temperature - reference_temperature) must be "
     "> 0 K (got -18.4 K at thermal.surface_temperature = 193.15 K): the WLF shift diverges "
     "at reference_temperature - wlf_c2 = 211.55 K; no bristle tip gets colder than the "
     "coldest temperature of [thermal]"),
]


@pytest.mark.parametrize("text,expected", THERMAL_ERRORS, ids=range(len(THERMAL_ERRORS)))
def test_thermal_error_message(text, expected):
    assert error(text) == expected


def test_transient_history_needs_no_dwell():
    text = TRANSIENT + EQUILIBRIUM.replace('model = "flash"', 'model = "flash"\nbulk = "history"')
    assert valid(text).thermal.dwell is None


# --------------------------------------------------------------------------- [wear]


def test_wear_in_si_with_a_linear_default():
    w = valid(BASE + '\n[wear]\nabradability = "0.05 mm^3/(N*m)"\n').wear
    assert w.abradability == pytest.approx(5e-11) and w.energy_exponent == 1.0
    assert w.reference_work_per_area is None


def test_wear_exponent_with_its_reference():
    w = valid(BASE + '\n[wear]\nabradability = "0.05 mm^3/(N*m)"\nenergy_exponent = 1.3\n'
                     'reference_work_per_area = "0.1 kJ/m^2"\n').wear
    assert (w.energy_exponent, w.reference_work_per_area) == (1.3, pytest.approx(100.0))


@pytest.mark.parametrize("table,expected", [
    ('abradability = "0.05 mm^3/(N*m)"\nenergy_exponent = 1.3',
     "s.toml:31: wear.energy_exponent = 1.3 needs reference_work_per_area (w_ref in "
     "abradability * w_ref * (w / w_ref)^n, so that abradability keeps its unit)"),
    ('abradability = "-0.05 mm^3/(N*m)"',
     "s.toml:30: wear.abradability must be > 0 m^3/(N*m) (got -5e-11 m^3/(N*m))"),
    ('abradability = "0.05 mm^3"',
     "s.toml:30: wear.abradability must be an abradability (volume per frictional energy) with "
     "a unit, e.g. '0.05 mm^3/(N*m)' (got '0.05 mm^3', which is in mm ** 3 [[length] ** 3])"),
])
def test_wear_error_message(table, expected):
    assert error(BASE + f"\n[wear]\n{table}\n") == expected


# --------------------------------------------------------------------------- unchanged


def test_shipped_scenarios_have_temperature_only_where_their_file_asks_for_it():
    for path in sorted((Path(__file__).parents[2] / "scenarios").glob("*.toml")):
        s, text = load_scenario(path), path.read_text()
        assert (s.thermal is None) == ("[thermal]" not in text), path
        assert (s.wear is None) == ("[wear]" not in text), path
        assert (s.friction.reference_temperature is None) == (
            "reference_temperature" not in text), path


def test_check_prints_the_new_keys_in_si_units():
    text = describe(valid(friction(GROSCH) + EQUILIBRIUM + '\n[wear]\nabradability = '
                                                          '"0.05 mm^3/(N*m)"\n'))
    for line in ("friction.width = 1.5 decades", "friction.v_peak = 0.02 m/s",
                 "friction.reference_temperature = 313.15 K", "friction.wlf_c1 = 8.86",
                 "friction.wlf_c2 = 101.6 K", "thermal.surface_temperature = 298.15 K",
                 "thermal.surface_conductivity = 1.2 W/(m*K)", "thermal.convection = 20 W/(m^2*K)",
                 "thermal.heat_capacity = 1900 J/(kg*K)", "thermal.tread_depth = 0.008 m",
                 "wear.abradability = 5e-11 m^3/(N*m)"):
        assert line in text.splitlines(), line


def test_no_pint_error_escapes_for_offset_units_in_any_dimension():
    """'25 degC*m' as a temperature still raised DimensionalityError (review): every
    dimension, every placement of an offset unit, is a ValueError (one line)."""
    dims = [getattr(u, n) for n in dir(u) if isinstance(getattr(u, n), u.Dimension)]
    units = ["degC", "degF", "degC^2", "/degC", "degC*m", "m/degC", "degC*degC", "degC/s",
             "kelvin*degC", "delta_degC*degC", "1/degF^2"]
    for dim in dims:
        for unit in units:
            try:
                u.to_si(f"25 {unit}", dim)
            except ValueError:
                pass


@pytest.mark.parametrize("text,dim", [("20 degC^2", u.TEMPERATURE), ("20 /degC", u.TEMPERATURE),
                                      ("68 degF**2", u.TEMPERATURE),
                                      ("20 degC^-1", u.TEMPERATURE_DIFFERENCE)])
def test_an_offset_unit_raised_to_a_power_is_one_line(text, dim):
    """pint raised DimensionalityError for these (exit 3 at `treadsim check`; fuzz trial)."""
    with pytest.raises(ValueError, match="is a point on a temperature scale and cannot be "
                                         "raised to a power or divide"):
        u.to_si(text, dim)
