"""Inputs a fuzz trial of 2026-12-25 found accepted that then failed or gave impossible
results, now refused by `treadsim check` with one line naming the key (file:line:key)."""

import re
from pathlib import Path

import pytest

from treadsim import ScenarioError, load_scenario, loads_scenario
from treadsim.solve import check_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _edited(name: str, old: str, new: str) -> str:
    text = (SCENARIOS / name).read_text(encoding="utf-8")
    assert old in text
    return text.replace(old, new, 1)


def _line_of(text: str, fragment: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if fragment in line)


def test_a_wlf_c1_whose_shift_factor_underflows_is_refused():
    """C1 = 700 made a_T = 10^(-C1 ...) underflow to 0: a division by zero in the thermal
    kernel (exit 3)."""
    text = _edited("lat100_compound_A_thermal.toml", 'width = 2.5 ',
                   'wlf_c1 = 700\nwidth = 2.5 ')
    with pytest.raises(ScenarioError, match=rf"s.toml:{_line_of(text, 'wlf_c1')}: "
                                            r"friction.wlf_c1 must be in \(0, 300\]"):
        loads_scenario(text, source="s.toml")
    ok = _edited("lat100_compound_A_thermal.toml", 'width = 2.5 ', 'wlf_c1 = 300\nwidth = 2.5 ')
    assert loads_scenario(ok).friction.wlf_c1 == 300.0


def test_a_programme_distance_beyond_1e9_m_is_refused():
    """1.7e308 m overflowed in the programme's sum after the results file was written."""
    text = _edited("lat100_abrasion_programme.toml", 'distance = ["2000 m"',
                   'distance = ["1.7e308 m"')
    with pytest.raises(ScenarioError, match=r"distance must be in \(0, 1e\+09\] m \(got "
                                            r"'1.7e308 m'\)"):
        loads_scenario(text, source="p.toml")


def test_an_elastic_carcass_needs_two_passes_to_judge_a_steady_state():
    """max_passes = 1 ended every point unconverged, reported as chatter of a coulomb law."""
    text = (SCENARIOS / "lat100_compound_A_elastic.toml").read_text(encoding="utf-8")
    text += "\n[steady_state]\nmax_passes = 1\n"
    with pytest.raises(ScenarioError, match=r"steady_state.max_passes must be >= 2 with an "
                                            r"elastic carcass \(got 1\)"):
        check_scenario(loads_scenario(text, source="e.toml"), quiet=True)
    rigid = load_scenario(SCENARIOS / "lat100_compound_A.toml")
    assert check_scenario(rigid, quiet=True) is not None


@pytest.mark.parametrize("key,value,bound", [
    ("conductivity", "1e-300 W/(m*K)", "0.001 W/(m*K)"),
    ("density", "1e-300 kg/m^3", "1 kg/m^3"),
    ("heat_capacity", "1e-300 J/(kg*K)", "10 J/(kg*K)"),
])
def test_tiny_thermal_properties_are_refused_at_their_line(key, value, bound):
    """Values of 1e-300 gave NaN forces under success or an internal error."""
    text = (SCENARIOS / "lat100_compound_A_thermal.toml").read_text(encoding="utf-8")
    line = re.search(rf"^{key} = .*$", text, re.M)
    if line is None:
        text = text.replace("[thermal]\n", f"[thermal]\n{key} = \"{value}\"\n", 1)
    else:
        text = text.replace(line.group(0), f'{key} = "{value}"', 1)
    with pytest.raises(ScenarioError, match=rf"t.toml:{_line_of(text, key + ' =')}: "
                                            rf"thermal.{key} must be at least "
                                            rf"{re.escape(bound)} in magnitude"):
        loads_scenario(text, source="t.toml")


def test_table_friction_errors_are_at_the_key_they_are_about():
    """Were at the [friction] header without a dotted key or the values found."""
    base = _edited("lat100_compound_A.toml", 'law = "coulomb"\nmu = 1.2',
                   'law = "table"\nspeed = ["0 m/s", "1 m/s", "1 m/s", "30 m/s"]\n'
                   'mu = [1.0, 1.1, 1.2, 0.8]')
    line = _line_of(base, "speed = [")
    with pytest.raises(ScenarioError, match=rf"f.toml:{line}: friction.speed of law 'table' "
                                            r"must be strictly increasing \(got 1 then 1 "
                                            r"m/s, values 2 and 3\)"):
        loads_scenario(base, source="f.toml")
    short = base.replace('"1 m/s", "1 m/s"', '"1 m/s", "2 m/s"').replace("1.2, 0.8", "1.2")
    with pytest.raises(ScenarioError, match=rf"f.toml:{line}: friction.speed and mu of law "
                                            r"'table' must be lists of equal length >= 2 "
                                            r"\(got 4 speed\(s\) and 3 mu value\(s\)\)"):
        loads_scenario(short, source="f.toml")


def test_an_array_of_tables_for_a_table_says_so_at_its_header():
    """[[thermal]] for [thermal] named pydantic's 'valid dictionary or instance of
    Thermal' without a line."""
    text = (SCENARIOS / "lat100_compound_A_thermal.toml").read_text(encoding="utf-8")
    text = text.replace("[thermal]\n", "[[thermal]]\n", 1)
    with pytest.raises(ScenarioError, match=rf"t.toml:{_line_of(text, '[[thermal]]')}: "
                                            r"thermal must be a table \[thermal\] of keys "
                                            r"\(got an array of tables \[\[thermal\]\]\)"):
        loads_scenario(text, source="t.toml")


def test_a_speed_of_1e_300_m_per_s_is_refused():
    """It passed check; the run's heat model overflowed (NaN forces, a failed test)."""
    text = _edited("lat100_compound_A_thermal.toml", 'speed = "3.7 km/h"',
                   'speed = "1e-20 m/s"')
    with pytest.raises(ScenarioError, match=r"test\[0\].speed must be at least 1e-15 m/s "
                                            r"\(got '1e-20 m/s'\)"):
        loads_scenario(text, source="t.toml")
    tiny = _edited("lat100_compound_A_thermal.toml", 'speed = "3.7 km/h"',
                   'speed = "1e-300 m/s"')
    with pytest.raises(ScenarioError, match=r"speed must be at least 1e-30 m/s in magnitude"):
        loads_scenario(tiny, source="t.toml")
    # a master curve's peak referred to a glass transition far below: about 1e-16 m/s
    slow_peak = _edited("lat100_compound_A_thermal.toml", 'v_peak = "0.3 m/s"',
                        'v_peak = "1e-16 m/s"')
    assert loads_scenario(slow_peak).friction.v_peak == 1e-16


def test_a_programme_of_one_distance_says_it_needs_a_list():
    """'30 mm' alone was refused as 'must start at 0 and never decrease'."""
    text = _edited("lat100_compound_A_step.toml",
                   'distance = ["0 mm", "15 mm", "20 mm", "30 mm"]\n'
                   'slip_angle = ["2 deg", "2 deg", "10 deg", "10 deg"]',
                   'distance = "30 mm"')
    with pytest.raises(ScenarioError, match=r"distance must be a list of at least 2 distances "
                                            r"from 0 \(got 0.03 m alone\)"):
        loads_scenario(text, source="s.toml")


def test_a_reference_work_without_an_exponent_is_said_to_do_nothing(caplog):
    import logging

    text = _edited("lat100_compound_A_thermal.toml", 'abradability = "0.05 mm^3/(N*m)"',
                   'abradability = "0.05 mm^3/(N*m)"\nreference_work_per_area = "1 kJ/m^2"')
    with caplog.at_level(logging.WARNING):
        loads_scenario(text)
    assert "wear.reference_work_per_area has no effect with energy_exponent = 1" in caplog.text
