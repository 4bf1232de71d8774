"""An abrasion programme: steady points each run for a distance (``[[test]] distance``).
The total loss printed by ``treadsim run`` and stored in the results file against the
sum of abrasion_mass_rate x distance computed by hand from the stored series; the key's
checks; the shipped LAT100 programme."""

from pathlib import Path

import numpy as np
import pytest

import treadsim
from treadsim import ScenarioError
from treadsim.cli import main
from treadsim.thermal.programme import programme_loss
from treadsim.validation.builders import scenario_text, steady_test

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
WEAR = '\n[wear]\nabradability = "0.05 mm^3/(N*m)"\n'
DENSITY = ('\n[thermal]\nmodel = "flash"\nbulk = "fixed"\ninitial_temperature = "20 degC"\n'
           'surface_temperature = "20 degC"\npartition = 0.5\ndensity = "1200 kg/m^3"\n')
SLIPS = '["2 deg", "5 deg", "10 deg"]'
SPEEDS = '["3.7 km/h", "10 km/h"]'


def programme(distance: str, extra: str = WEAR + DENSITY) -> str:
    """Two speeds x three slip angles of compound A (coulomb mu = 1), 20 x 1 cells."""
    test = steady_test(slip_angle=SLIPS, extra=f"distance = {distance}\n").replace(
        'speed = "3.7 km/h"', f"speed = {SPEEDS}")
    return scenario_text(20, test) + extra


SIX = '["1 km", "500 m", "250 m", "2 km", "1 km", "0.5 km"]'
SIX_M = np.array([1000.0, 500.0, 250.0, 2000.0, 1000.0, 500.0])


def test_total_loss_is_the_sum_of_mass_rate_times_distance(tmp_path, capsys):
    """Points in the order speed (slowest), slip angle; each stores its distance and its
    loss abrasion_mass_rate x distance; the printed total is the sum of those by hand, in
    mg, and over the summed distance in mg/km; the results file holds the same."""
    path = tmp_path / "p.toml"
    path.write_text(programme(SIX))
    assert main(["run", str(path), "-o", str(tmp_path / "p.h5"), "--no-plots",
                 "--no-progress"]) == 0
    t = treadsim.read_result(tmp_path / "p.h5").tests[0]
    np.testing.assert_array_equal(t.run_distance, SIX_M)
    np.testing.assert_allclose(t.speed, np.repeat([3.7 / 3.6, 10 / 3.6], 3), rtol=1e-15)
    by_hand_kg = sum(float(r) * float(d) for r, d in zip(t.abrasion_mass_rate, SIX_M,
                                                         strict=True))
    assert np.all(t.abrasion_mass_rate > 0.0)
    np.testing.assert_allclose(t.abrasion_mass_loss, t.abrasion_mass_rate * SIX_M, rtol=1e-15)
    np.testing.assert_allclose(t.abrasion_loss, t.abrasion_rate * SIX_M, rtol=1e-15)
    total = programme_loss(t)
    assert total.mg == pytest.approx(by_hand_kg * 1e6, rel=1e-13)
    assert total.mg_per_km == pytest.approx(by_hand_kg * 1e6 / 5.25, rel=1e-13)
    printed = capsys.readouterr().out
    assert (f"abrasion programme 'sweep': {by_hand_kg * 1e6:.4g} mg over 5.25 km "
            f"({by_hand_kg * 1e6 / 5.25:.4g} mg/km)") in printed


def test_one_distance_runs_every_point_and_volume_without_a_density():
    """distance = "300 m": 300 m at each of the six points; without [thermal] there is
    no rubber density, so the total is a volume (mm^3)."""
    t = treadsim.solve(treadsim.loads_scenario(programme('"300 m"', WEAR)), quiet=True
                       ).tests[0]
    np.testing.assert_array_equal(t.run_distance, np.full(6, 300.0))
    total = programme_loss(t)
    assert total.volume == pytest.approx(300.0 * float(np.sum(t.abrasion_rate)), rel=1e-13)
    assert np.isnan(total.mass) and "mm^3 over 1.8 km" in total.line()


def test_a_test_without_distance_has_no_programme():
    t = treadsim.solve(treadsim.loads_scenario(scenario_text(20, steady_test(
        slip_angle='"5 deg"')) + WEAR), quiet=True).tests[0]
    assert t.run_distance is None and t.abrasion_mass_loss is None
    assert programme_loss(t) is None


def error(text: str) -> str:
    with pytest.raises(ScenarioError) as info:
        treadsim.loads_scenario(text, source="s.toml")
    return str(info.value)


@pytest.mark.parametrize("distance, words", [
    ('["1 km", "2 km"]', "must be one length or one per point (got 2 for 6 points"),
    ('"-1 km"', "must be in (0, 1e+09] m (got '-1 km')"),
    ('"1.7e308 m"', "must be in (0, 1e+09] m (got '1.7e308 m')"),
    ("[]", "empty list"),
    ("1000", "a length with a unit"),
])
def test_distance_is_checked_when_read(distance, words):
    assert words in error(programme(distance))


def test_distance_needs_wear():
    assert "test[0].distance" in error(programme(SIX, extra="")) and "[wear]" in error(
        programme(SIX, extra=""))


def test_the_shipped_lat100_programme_reads_with_one_distance_per_point():
    s = treadsim.load_scenario(SCENARIOS / "lat100_abrasion_programme.toml")
    (test,) = s.test
    assert len(test.distance) == len(test.speed) * len(test.slip_angle) == 12
    assert s.wear is not None and s.thermal is not None and s.machine.kind == "lat100"
