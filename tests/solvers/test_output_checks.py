"""A solved test whose converged points hold impossible outputs is failed, not success
(``treadsim.output_checks``; a fuzz trial found NaN forces, infinite wear and -2.3e12 K
in results labelled success)."""

import dataclasses

import numpy as np

from tests.io.test_plots import ALPHA, make_test
from treadsim.output_checks import checked
from treadsim.result import Status


def _thermal(**extra):
    n = ALPHA.size
    t = 300.0 + np.arange(n)
    return make_test("alpha", ALPHA, flash_temperature_max=t, flash_temperature_mean=t - 1,
                     bulk_temperature=t - 2, heat_to_rubber=np.ones(n),
                     heat_to_surface=np.ones(n), abrasion_rate=np.full(n, 1e-12), **extra)


def test_finite_outputs_within_range_are_left_as_they_are():
    test = _thermal()
    assert checked(test) is test


def test_a_nan_force_at_a_converged_point_fails_the_test_naming_it():
    test = _thermal()
    fy = test.fy.copy()
    fy[3] = np.nan
    out = checked(dataclasses.replace(test, fy=fy))
    assert out.status is Status.FAILED
    assert out.message.startswith(f"Fy is not finite at 1 of {ALPHA.size} converged point(s) "
                                  "(first: point 4, nan N)")
    np.testing.assert_array_equal(out.fy, fy)          # values kept as computed


def test_temperatures_at_or_below_zero_kelvin_or_above_1e4_k_fail():
    test = _thermal()
    for value, text in ((-2.3e12, "-2.3e+12 K"), (0.0, "0 K"), (1.75e4, "1.75e+04 K")):
        bulk = test.bulk_temperature.copy()
        bulk[2] = value
        out = checked(dataclasses.replace(test, bulk_temperature=bulk))
        assert out.status is Status.FAILED, value
        assert out.message.startswith("bulk_temperature is outside (0, 10000] K at 1 of")
        assert f"(first: point 3, {text})" in out.message


def test_infinite_wear_fails_and_unconverged_points_are_not_judged():
    test = _thermal()
    wear = test.abrasion_rate.copy()
    wear[1] = np.inf
    assert checked(dataclasses.replace(test, abrasion_rate=wear)).status is Status.FAILED
    converged = np.ones(ALPHA.size, dtype=bool)
    converged[1] = False                                # the solver said so already
    assert checked(dataclasses.replace(test, abrasion_rate=wear, converged=converged,
                                       status=Status.SUCCESS)).status is Status.SUCCESS
    interrupted = dataclasses.replace(test, abrasion_rate=wear, status=Status.INTERRUPTED)
    assert checked(interrupted) is interrupted


def test_shipped_thermal_and_transient_results_pass_the_checks():
    """Real results, not made-up arrays: the thermal LAT100 sweep (temperatures, heat
    flows, abrasion) and the transient step stay success under the checks solve
    applies (review)."""
    from pathlib import Path

    import treadsim

    scenarios = Path(__file__).resolve().parents[2] / "scenarios"
    for name in ("lat100_compound_A_thermal.toml", "lat100_compound_A_step.toml"):
        result = treadsim.solve(treadsim.load_scenario(scenarios / name), quiet=True)
        assert result.status is Status.SUCCESS, (name, result.message)
        for test in result.tests:
            assert checked(test) is test
