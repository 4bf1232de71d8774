"""Heat in the steady driver: the flash model of a test and the tread surface temperature
its bristles enter at (``[thermal] bulk``), and the abrasion of a point (``[wear]``).

The kernel heats each sliding bristle tip by its share of the frictional power and gives
back the heat flow into the rubber; here that heat drives the 1-D conduction model of
the tread through one wheel revolution (:mod:`treadsim.thermal.tread_conduction`):

* ``bulk = "fixed"``: the bristles enter at ``initial_temperature``;
* ``bulk = "equilibrium"``: at the periodic steady state of the tread under the point's
  own heat, found by fixed-point iteration on the entry temperature (each iterate one
  steady solve; the entry temperature is linear in the flux, T_e = T_amb + G q, with G
  from one periodic solve);
* ``bulk = "history"``: the tread's temperature profile is carried from point to point;
  each point runs for ``dwell`` seconds (whole revolutions) under its heat, taken as the
  mean of the heat at the start and at the end of the dwell (one predictor and one
  corrector march), and the point is reported at the end of its dwell.

With ``[wear]`` each point's abrasion per distance rolled (:func:`abrasion`), and with a
test's ``distance`` the loss of an abrasion programme (:func:`with_programme`).

Equations in ``docs/physics.md`` ("Temperature").
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from ...result import TestResult
from ...scenario_schema import Scenario, SteadyTest
from ...thermal.duhamel import fit_exponential_sum
from ...thermal.partition import exposure_ratio, rubber_share
from ...thermal.tread_conduction import (
    Revolution,
    TreadLayer,
    advance_revolutions,
    periodic_state,
    revolutions_in,
)
from ...thermal.wear import rows_abrasion_rate
from .binding import BristleState, ThermalSetup, modes_table, pack_thermal

__all__ = ["TestHeat", "test_heat", "abrasion", "with_programme", "EQUILIBRIUM_TOLERANCE",
           "MAX_EQUILIBRIUM_ITER"]

FloatArray = NDArray[np.float64]

EQUILIBRIUM_TOLERANCE = 1e-3
"""The equilibrium iteration stops when the entry temperature changes by less [K]."""
MAX_EQUILIBRIUM_ITER = 50
MODE_ACCURACY = 1e-3
"""Relative accuracy of the exponential sum's constant-flux response (``duhamel``)."""


@dataclass
class TestHeat:
    """The thermal model of one steady test: kernel inputs and the tread's state."""

    scenario: Scenario
    modes: FloatArray                    # (N_MODE_ROWS, M)
    layer: TreadLayer | None             # None: no bulk model (fixed or no [thermal])
    profile: FloatArray | float | None = None   # history: the tread's temperature profile
    z: FloatArray | None = field(default=None)  # history: its node depths [m]

    def setup(self, speed: float, rolling_speed: float, entry_temperature: float
              ) -> ThermalSetup:
        """The kernel's thermal inputs at a point: the heat partition at its surface and
        rolling speeds [m/s], and the entry temperature [K]."""
        th = self.scenario.thermal
        if th is None:
            # no [thermal] (only pressure_exponent): the law is packed at the fixed
            # friction temperature already (binding.point_setup), so no second shift
            return pack_thermal(self.scenario.friction, 0.0, self.modes, entry_temperature,
                                temperature_shift=False)
        if th.partition is not None:
            share = th.partition
        else:
            share = rubber_share(th.effusivity, th.surface_effusivity,
                                 exposure_ratio(rolling_speed, speed))
        return pack_thermal(self.scenario.friction, share, self.modes, entry_temperature)

    @property
    def start_temperature(self) -> float:
        """The entry temperature of the first point [K]."""
        th = self.scenario.thermal
        if th is None:
            t = self.scenario.friction.evaluation_temperature
            return 293.15 if t is None else t
        if th.bulk == "equilibrium":
            return th.ambient_temperature  # type: ignore[return-value]
        if th.bulk == "history" and self.profile is not None:
            return float(np.atleast_1d(self.profile)[0])
        return th.start_temperature

    def revolution(self, half_length: float, rolling_speed: float, flux: float) -> Revolution:
        """One revolution of the wheel at the point: period 2 pi R / V_r, contact time
        2a / V_r [s], mean flux into the tread in the contact [W/m^2]."""
        period = 2.0 * math.pi * self.scenario.wheel.radius / rolling_speed
        return Revolution(period=period, contact_time=2.0 * half_length / rolling_speed,
                          flux=flux)

    def entry_temperature(self, solve: Callable[[float], tuple[float, float]],
                          half_length: float, rolling_speed: float
                          ) -> tuple[float, bool, str]:
        """The entry temperature of a point and whether it was found.

        ``solve(T_entry)`` solves the point with its bristles entering at T_entry [K] and
        returns ``(heat to rubber [W], loaded area [m^2])``; the last call is at the
        returned temperature, so the bristle state is that of the answer."""
        th = self.scenario.thermal
        if th is None or th.bulk == "fixed":
            solve(self.start_temperature)
            return self.start_temperature, True, ""
        if th.bulk == "equilibrium":
            return self._equilibrium(solve, half_length, rolling_speed)
        return self._history(solve, half_length, rolling_speed)

    def _equilibrium(self, solve, half_length, rolling_speed):
        assert self.layer is not None
        ambient = self.layer.ambient_temperature
        # the response to the flux alone (ambient at 0 K): the rise under a unit flux,
        # ~1e-3 K, taken as the difference of two ~300 K temperatures would keep only
        # ~6 digits of G (an error of ~1e-3 K in a 100 K rise)
        cold = replace(self.layer, ambient_temperature=0.0)
        gain = periodic_state(cold, self.revolution(half_length, rolling_speed, 1.0)
                              ).entry_temperature          # K per W/m^2
        t_e = ambient
        for iteration in range(1, MAX_EQUILIBRIUM_ITER + 1):
            heat, area = solve(t_e)
            t_next = ambient + gain * heat / area
            change = abs(t_next - t_e)
            if change <= EQUILIBRIUM_TOLERANCE:
                if t_next != t_e:
                    solve(t_next)
                return t_next, True, ""
            if iteration == MAX_EQUILIBRIUM_ITER:
                break
            t_e = t_next
        # not settled: the temperature of the last solve, whose state the bristles hold
        return t_e, False, (f"tread temperature did not settle in {MAX_EQUILIBRIUM_ITER} "
                            f"iterations (last change {change:.3g} K)")

    def _history(self, solve, half_length, rolling_speed):
        assert self.layer is not None and self.scenario.thermal is not None
        start = self.profile if self.profile is not None else self.start_temperature
        t0 = float(np.atleast_1d(start)[0])
        heat0, area = solve(t0)
        rev = self.revolution(half_length, rolling_speed, heat0 / area)
        n_rev = revolutions_in(self.scenario.thermal.dwell, rev.period)   # type: ignore[arg-type]
        predicted = advance_revolutions(self.layer, rev, start, n_rev, z=self.z)
        self.z = predicted.z
        heat1, _ = solve(predicted.entry_temperature)
        rev = self.revolution(half_length, rolling_speed, 0.5 * (heat0 + heat1) / area)
        final = advance_revolutions(self.layer, rev, start, n_rev, z=self.z)
        self.profile = final.profile
        solve(final.entry_temperature)
        return final.entry_temperature, True, ""


def test_heat(scenario: Scenario, test: SteadyTest, speeds: FloatArray,
              rolling_speeds: FloatArray, half_lengths: FloatArray) -> TestHeat | None:
    """The thermal model of a steady test (None: friction depends on neither temperature
    nor pressure and nothing is heated). ``speeds``, ``rolling_speeds`` [m/s] and
    ``half_lengths`` [m] of its points size the exponential sum: from a tenth of the
    shortest time step to twice the longest contact pass."""
    th, friction = scenario.thermal, scenario.friction
    if th is None and not friction.pressure_exponent:
        return None
    if th is None:
        return TestHeat(scenario, modes_table(np.empty(0), np.empty(0)), None)
    nx = scenario.grid.nx
    dt_min = float(np.min(2.0 * half_lengths / nx / rolling_speeds))
    pass_max = float(np.max(2.0 * half_lengths / rolling_speeds))
    sums = fit_exponential_sum(dt_min / 10.0, 2.0 * pass_max, rel_tol=MODE_ACCURACY)
    modes = modes_table(sums.tau, sums.weight / th.effusivity)
    layer = None
    if th.bulk != "fixed":
        layer = TreadLayer(conductivity=th.conductivity, density=th.density,
                           heat_capacity=th.heat_capacity, depth=th.tread_depth,
                           convection=th.convection, ambient_temperature=th.ambient_temperature)
    return TestHeat(scenario, modes, layer)


def abrasion(scenario: Scenario, state: BristleState, power: float, dt: float,
             cell_area: float, dx: float) -> tuple[float, float]:
    """Volume [m^3/m] and mass [kg/m] abraded per distance rolled at a steady point from
    its frictional power [W] (per row where the kernel gives it), NaN without ``[wear]``
    (mass: NaN without a rubber density, ``[thermal] density``)."""
    wear = scenario.wear
    if wear is None:
        return math.nan, math.nan
    ref = wear.reference_work_per_area or 1.0
    if state.row_power is not None:
        volume = rows_abrasion_rate(state.row_power, dt, cell_area, cell_area / dx,
                                    wear.abradability, wear.energy_exponent, ref)
    else:       # elastic carcass: the total (energy_exponent 1, checked by the method)
        volume = wear.abradability * power * dt / dx
    density = scenario.thermal.density if scenario.thermal is not None else math.nan
    return volume, volume * density


def with_programme(test: SteadyTest, result: TestResult) -> TestResult:
    """``result`` with the abrasion programme of ``test`` (its ``distance``): the distance
    rolled at each point [m] and the volume [m^3] and mass [kg] abraded over it,
    ``abrasion_rate x distance`` (NaN where the rate is). Unchanged without ``distance``."""
    if test.distance is None or result.abrasion_rate is None:
        return result
    n = result.n_points
    given = np.asarray(test.distance, dtype=np.float64)
    distance = np.full(n, given[0]) if given.size == 1 else given[:n].copy()
    mass = (None if result.abrasion_mass_rate is None
            else result.abrasion_mass_rate * distance)
    return replace(result, run_distance=distance, abrasion_loss=result.abrasion_rate * distance,
                   abrasion_mass_loss=mass)
