"""Many revolutions of the tread ("history" bulk) by repeated squaring of the exact
one-revolution map: equal to the revolution-by-revolution march, and to the periodic
state after enough revolutions (a dwell of 1e9 s on the LAT100, 1.2e10 revolutions, had
marched for days; fuzz trial)."""

import time

import numpy as np
import pytest

from treadsim.thermal.tread_conduction import (
    SQUARING_FROM,
    Revolution,
    TreadLayer,
    advance_revolutions,
    march_revolutions,
    periodic_state,
)

LAYER = TreadLayer(conductivity=0.25, density=1150.0, heat_capacity=1900.0,
                   depth=8e-3, convection=50.0, ambient_temperature=293.15)
REV = Revolution(period=0.25, contact_time=0.007, flux=np.array([4e4, 6e4, 5e4]))


def test_squaring_equals_the_march_over_the_same_revolutions():
    n = SQUARING_FROM + 37
    marched = march_revolutions(LAYER, REV, 293.15, n)[1]
    squared = advance_revolutions(LAYER, REV, 293.15, n)
    np.testing.assert_allclose(squared.profile, marched.profile, rtol=1e-12, atol=0.0)
    assert squared.entry_temperature == pytest.approx(marched.entry_temperature, rel=1e-12)


def test_1e10_revolutions_reach_the_periodic_state_in_milliseconds():
    t0 = time.process_time()
    far = advance_revolutions(LAYER, REV, 293.15, 12_000_000_000)
    assert time.process_time() - t0 < 5.0           # a bound on work, not a timing claim
    periodic = periodic_state(LAYER, REV)
    assert far.entry_temperature == pytest.approx(periodic.entry_temperature, rel=1e-10)
