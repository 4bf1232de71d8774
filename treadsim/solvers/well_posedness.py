"""Is sliding well posed? Friction that falls with sliding speed against bristle damping.

A sliding bristle balances ``D v + mu(v) q_z = |e*|`` for its sliding speed v, with
``D = k dt + c`` [N s/m^3] from its stiffness k over one time step and its damping c.
The solution is unique while ``D > q_z max(-dmu/dv)``; below that the state can jump
between roots from step to step (chatter) and the forces depend on the grid.

:func:`well_posedness_margin` is ``D / (q_z max(-dmu/dv))`` on the test's grid;
:func:`minimal_damping` the ``tread.damping`` c that brings it to 1, and
:func:`damping_advice` says so in the words every warning and result message uses
(with the equivalent loss factor ``eta = 2 pi f c / k`` at a frequency f,
:func:`advice_frequency`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ..grid import build_grid
from ..scenario_ranges import MAX_LOSS_FACTOR
from ..scenario_schema import Friction, Scenario, SteadyTest, TransientTest

__all__ = ["max_falling_slope", "well_posedness_margin", "ill_posed_warning", "DAMPING_ADVICE",
           "minimal_damping", "advice_frequency", "damping_advice", "WellPosedDamping"]

DAMPING_ADVICE = "give tread.loss_factor with tread.loss_frequency, or tread.damping"
"""The fix for ill-posed sliding, where no number can be given for it."""


def max_falling_slope(friction: Friction, temperature: float | None = None) -> float:
    """``max_v (-dmu/dv)`` [s/m] over 1e-6 .. 1e3 m/s (0 if mu never falls), at
    ``temperature`` [K] (default: the friction's own evaluation temperature)."""
    from .bristle.binding import friction_slope  # the kernels' own law (no import cycle)

    v = np.logspace(-6, 3, 4001)
    return float(max(0.0, np.max(-friction_slope(v, friction, temperature))))


@dataclass(frozen=True)
class _LoadCase:
    """What the bound needs at one load of a test: the friction stress' steepest fall
    ``q_max max(-dmu/dv)`` [N s/m^3], the finest time step dt [s] (V_r up to twice the
    test's highest speed), the half length a [m] and that speed [m/s]."""

    falling: float
    dt: float
    a: float
    speed: float


def _load_cases(scenario: Scenario, test: SteadyTest | TransientTest) -> Iterator[_LoadCase]:
    """One :class:`_LoadCase` per load of ``test`` (none if mu never falls with speed).

    With ``[thermal]`` the slope is taken at its coldest temperature, where a_T and so the
    steepest fall are largest (a hotter tip only slows the curve); with a pressure
    exponent n the friction stress is ``f(q) q = q^(1-n) p_ref^n``."""
    thermal = scenario.thermal
    slope = max_falling_slope(scenario.friction,
                              None if thermal is None else thermal.coldest[1])
    if slope == 0.0:
        return
    kb = scenario.tread.stiffness_per_length(scenario.contact.half_width)
    program = getattr(test, "program", None)
    speed = max(list(test.speed) + list(getattr(program, "speed", None) or []))
    for fz in test.load:
        a = scenario.contact.half_length.at(fz, kb)
        grid = build_grid(scenario.contact, a, scenario.grid.nx, scenario.grid.ny,
                          scenario.source_path)
        q_max = float(grid.pressure(fz).max())
        n = scenario.friction.pressure_exponent or 0.0
        if n:
            q_max *= (q_max / scenario.friction.reference_pressure) ** (-n)
        yield _LoadCase(q_max * slope, grid.dx / (speed * 2.0), a, speed)


def _stiffness_ratio(scenario: Scenario) -> float:
    """``min(1, k_x/k_y)``: the softer direction's share of k and c (c_x = c k_x/k_y)."""
    return min(1.0, scenario.tread.kx_over_ky)


def well_posedness_margin(scenario: Scenario, test: SteadyTest | TransientTest) -> float:
    """``min_i D_i / (q_z,max f(q_z,max) max(-dmu/dv))`` on the test's finest time step
    (inf if mu never falls with speed); < 1 means the sliding state is not unique."""
    b = scenario.contact.half_width
    r = _stiffness_ratio(scenario)
    k = scenario.tread.stiffness_per_area(b) * r
    c = scenario.tread.damping_per_area(b) * r
    return min(((k * case.dt + c) / case.falling for case in _load_cases(scenario, test)),
               default=math.inf)


@dataclass(frozen=True)
class WellPosedDamping:
    """The least bristle damping that makes a test well posed (margin >= 1).

    ``on_grid``: ``tread.damping`` c [N s/m^3] for margin 1 on the scenario's grid (0
    when the stiffness over one step is enough alone); ``any_grid`` [N s/m^3]: the c
    enough on every grid (dt -> 0); ``frequency`` [Hz] at which ``loss_factor`` [-],
    ``eta = 2 pi f c_on_grid / k``, gives the same c."""

    on_grid: float
    any_grid: float
    frequency: float
    loss_factor: float


def advice_frequency(scenario: Scenario, speed: float, half_length: float) -> float:
    """The frequency [Hz] a loss factor is quoted at: ``tread.loss_frequency`` when the
    scenario gives one, else the bristle's passage through the patch, ``V / (2a)``
    (``docs/physics.md``, "Choosing damping from DMTA data")."""
    given = scenario.tread.loss_frequency
    return float(given) if given is not None else speed / (2.0 * half_length)


def minimal_damping(scenario: Scenario,
                    test: SteadyTest | TransientTest) -> WellPosedDamping | None:
    """The least ``tread.damping`` giving :func:`well_posedness_margin` >= 1, or None if
    mu never falls with speed (any damping will do).

    From ``r (k dt + c) >= q_max max(-dmu/dv)`` (r = min(1, k_x/k_y)) at every load:
    ``c >= q_max max(-dmu/dv) / r - k dt``, the largest over the loads; the loss factor
    is quoted at :func:`advice_frequency` of the load that needs the most."""
    k = scenario.tread.stiffness_per_area(scenario.contact.half_width)
    r = _stiffness_ratio(scenario)
    worst: tuple[float, _LoadCase] | None = None
    any_grid = 0.0
    for case in _load_cases(scenario, test):
        need = case.falling / r - k * case.dt
        any_grid = max(any_grid, case.falling / r)
        if worst is None or need > worst[0]:
            worst = (need, case)
    if worst is None:
        return None
    on_grid, case = max(0.0, worst[0]), worst[1]
    f = advice_frequency(scenario, case.speed, case.a)
    return WellPosedDamping(on_grid, any_grid, f, 2.0 * math.pi * f * on_grid / k)


def damping_advice(scenario: Scenario, test: SteadyTest | TransientTest) -> str:
    """What to give for a well-posed test, e.g. ``"give tread.damping >= 2.1e6 N*s/m^3
    (or tread.loss_factor >= 0.12 at 10 Hz) for a margin >= 1 on this grid (2.3e6 on any
    grid)"``; values rounded up to two digits; the loss factor only when it is one a
    scenario accepts (at most ``scenario_ranges.MAX_LOSS_FACTOR``), else the damping alone
    and why. :data:`DAMPING_ADVICE` when the damping given is enough by the margin (or mu
    does not fall), yet the bristles chatter."""
    need = minimal_damping(scenario, test)
    have = scenario.tread.damping_per_area(scenario.contact.half_width)
    if need is None or need.on_grid <= have:
        return DAMPING_ADVICE
    c = round_up(need.on_grid)
    f = float(f"{need.frequency:.3g}")
    k = scenario.tread.stiffness_per_area(scenario.contact.half_width)
    eta = round_up(2.0 * math.pi * f * c / k)
    any_grid = f"({format_number(round_up(need.any_grid))} N*s/m^3 on any grid)"
    if eta > MAX_LOSS_FACTOR:       # a loss factor no scenario accepts: the damping alone
        return (f"give tread.damping >= {format_number(c)} N*s/m^3 for a margin >= 1 on "
                f"this grid {any_grid}; as a loss factor that is {format_number(eta)} at "
                f"{format_number(f)} Hz, more than tread.loss_factor accepts "
                f"({format_number(MAX_LOSS_FACTOR)}: rubber's tan(delta) peaks near 2): mu "
                f"may fall too steeply with speed")
    return (f"give tread.damping >= {format_number(c)} N*s/m^3 (or tread.loss_factor >= "
            f"{format_number(eta)} at {format_number(f)} Hz) for a margin >= 1 on this grid "
            f"{any_grid}")


def round_up(x: float, digits: int = 2) -> float:
    """``x`` > 0 rounded up to ``digits`` significant digits (0 stays 0)."""
    if not x > 0.0:
        return 0.0
    unit = 10.0 ** (math.floor(math.log10(x)) - (digits - 1))
    return float(f"{math.ceil(x / unit * (1.0 - 1e-12)) * unit:.{digits}g}")


def format_number(x: float) -> str:
    """``x`` in at most three significant digits, ``2.1e6`` rather than ``2.1e+06``."""
    text = f"{x:.3g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def ill_posed_warning(scenario: Scenario, test: SteadyTest | TransientTest,
                      margin: float) -> str:
    """The warning for a test whose margin is below 1."""
    return (f"{scenario.source_path or scenario.name}: test {test.name!r}: friction falls "
            "faster with sliding speed than the bristles are damped (margin "
            f"{margin:.3g} < 1): sliding is ill-posed on this grid and results may chatter "
            f"and depend on nx; {damping_advice(scenario, test)}")
