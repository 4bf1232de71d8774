"""A solved test's outputs checked against what they can physically be, before its
status is reported: a point the solver counts as converged whose forces, moments, heat,
temperatures, abrasion or carcass shift are not finite, or whose temperatures lie at or
below 0 K or above the scenarios' own temperature bound, is not a result. Such a test's
status becomes ``failed`` with a message naming the series, the first such point and
the value; the values stay in the results file as computed.

This is the last line of defence: the scenario's ranges refuse the inputs known to
lead there (``physical_limits``, ``scenario_ranges``), but combinations of allowed
values can still take a model outside its range (a tread without cooling heats without
bound in the equilibrium bulk model). A fuzz trial found NaN forces, infinite wear and
temperatures of -2.3e12 K in results labelled success.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from . import units as u
from .physical_limits import LIMITS
from .result import SERIES, Status, TestResult

__all__ = ["checked", "FINITE_SERIES", "TEMPERATURE_SERIES"]

FINITE_SERIES = ("fx", "fy", "fz", "mz", "stationary_fraction", "frictional_power",
                 "carcass_u", "carcass_v", "carcass_psi", "flash_temperature_max",
                 "flash_temperature_mean", "bulk_temperature", "heat_to_rubber",
                 "heat_to_surface", "abrasion_rate", "abrasion_loss")
"""Series that are finite at every converged point (the trail is NaN where F_y = 0 and
the abrasion mass NaN without a rubber density, by design: not checked)."""

TEMPERATURE_SERIES = ("flash_temperature_max", "flash_temperature_mean", "bulk_temperature")
"""Temperatures [K]: in (0, LIMITS[TEMPERATURE]] at every converged point."""

MAX_TEMPERATURE = LIMITS[u.TEMPERATURE][0]


def checked(test: TestResult) -> TestResult:
    """``test``, or a copy with status ``failed`` and a message when a converged point has
    an output outside what it can be (module docstring). Interrupted and failed tests are
    returned as they are."""
    if test.status in (Status.INTERRUPTED, Status.FAILED) or test.n_points == 0:
        return test
    converged = np.asarray(test.converged, dtype=bool)
    problem = _first_problem(test, converged)
    if problem is None:
        return test
    message = f"{test.message}; {problem}" if test.message else problem   # keep a chatter note
    return dataclasses.replace(test, status=Status.FAILED, message=message)


def _first_problem(test: TestResult, converged: np.ndarray) -> str | None:
    for name in FINITE_SERIES:
        values = getattr(test, name)
        if values is None:
            continue
        v = np.asarray(values, dtype=np.float64)
        bad = converged & ~np.isfinite(v)
        if name in TEMPERATURE_SERIES:
            with np.errstate(invalid="ignore"):
                bad |= converged & np.isfinite(v) & ((v <= 0.0) | (v > MAX_TEMPERATURE))
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            label, unit = SERIES[name][0], SERIES[name][1]
            what = (f"outside (0, {MAX_TEMPERATURE:g}] K" if name in TEMPERATURE_SERIES
                    and np.isfinite(v[k]) else "not finite")
            return (f"{label} is {what} at {int(bad.sum())} of {v.size} converged "
                    f"point(s) (first: point {k + 1}, {v[k]:.4g} {unit}): the inputs take "
                    "the model beyond what it can compute; not a result")
    return None
