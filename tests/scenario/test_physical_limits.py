"""Upper bounds of loads, speeds and every other dimensional or plain float of a scenario
(issue 12, item 1: physical ranges at load time): one line naming file, line and key,
exit 2 through the command. The bounds are the round numbers of
:mod:`treadsim.physical_limits` and :mod:`treadsim.scenario_ranges`; each case puts one
value just past its bound (and the bound itself is accepted)."""

import pytest

from treadsim import ScenarioError, loads_scenario
from treadsim.cli import main


def error(text: str) -> str:
    with pytest.raises(ScenarioError) as info:
        loads_scenario(text, source="s.toml")
    message = str(info.value)
    assert "\n" not in message and len(message) < 400
    return message


def sub(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


@pytest.mark.parametrize("old,new,start", [
    ('load = "65 N"', 'load = "1.5e6 N"',
     "s.toml:27: test[0].load must be at most 1e6 N in magnitude (got 1.5e+06 N)"),
    ('load = "65 N"', 'load = ["65 N", "2000 kN"]',
     "s.toml:27: test[0].load must be at most 1e6 N in magnitude (got 2e+06 N)"),
    ('speed = "3.7 km/h"', 'speed = "1001 m/s"',
     "s.toml:26: test[0].speed must be at most 1000 m/s in magnitude (got 1001 m/s)"),
    ('speed = "3.7 km/h"', 'speed = { start = "1 m/s", stop = "4000 km/h", num = 3 }',
     "s.toml:26: test[0].speed must be at most 1000 m/s in magnitude (got 1111.11 m/s)"),
    ('kb = "7.6 N/mm^2"', 'k_area = "2e15 N/m^3"',
     "s.toml:15: tread.k_area must be at most 1e15 N/m^3 in magnitude (got 2e+15 N/m^3)"),
    ('load = "65 N"', 'load = "65 N"\npath_curvature = "-2 /mm"',
     "s.toml:28: test[0].path_curvature must be at most 1000 1/m in magnitude (got -2000 1/m)"),
])
def test_dimensional_values_beyond_their_bound_are_refused(compound_a_text, old, new, start):
    assert error(sub(compound_a_text, old, new)).startswith(start)


@pytest.mark.parametrize("old,new,start", [
    ('kb = "7.6 N/mm^2"', 'kb = "7.6 N/mm^2"\nkx_over_ky = 1001',
     "s.toml:16: tread.kx_over_ky must be in [0.001, 1000] (got 1001)"),
    ('kb = "7.6 N/mm^2"', 'kb = "7.6 N/mm^2"\nloss_factor = 11\nloss_frequency = "10 Hz"',
     "s.toml:16: tread.loss_factor must be in (0, 10] (got 11)"),
    ('pressure = "parabolic"', 'pressure = { power = 101 }',
     "s.toml:12: contact.pressure.power must be in (0, 100] (got 101)"),
])
def test_plain_numbers_beyond_their_bound_are_refused(compound_a_text, old, new, start):
    assert error(sub(compound_a_text, old, new)).startswith(start)


def test_the_bounds_themselves_are_accepted(compound_a_text):
    text = sub(sub(compound_a_text, 'load = "65 N"', 'load = "1e6 N"'),
               'speed = "3.7 km/h"', 'speed = "1000 m/s"')
    test = loads_scenario(text).test[0]
    assert test.load == (1e6,) and test.speed == (1000.0,)


def test_the_tolerance_is_bounded(compound_a_text):
    text = sub(compound_a_text, "[machine]", "[steady_state]\ntolerance = 0.05\n\n[machine]")
    assert "steady_state.tolerance must be in (0, 0.01] (got 0.05)" in error(text)


def test_the_command_refuses_in_one_line_with_exit_2(compound_a_text, tmp_path, capsys):
    path = tmp_path / "heavy.toml"
    path.write_text(sub(compound_a_text, 'load = "65 N"', 'load = "1e7 N"'), encoding="utf-8")
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "test[0].load must be at most 1e6 N" in err
