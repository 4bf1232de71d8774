"""Bounds of the dimensional scenario values (issue 12): what a rolling wheel on a road
or a LAT100 disk can physically be, with a margin of several decades. A value beyond
its upper bound (:data:`LIMITS`), or a non-zero one below the lower bound of a
dimension whose tiny values break the models (:data:`LOWER_LIMITS`), is a mistake (a
missing unit prefix, a typo in the exponent), not an experiment, and would give a
plausible wrong answer or an overflow deep in a kernel.

:func:`check_limit` raises ValueError "must be ... (got ...)" (the scenario reader adds
file, line and key). Lengths that size the brush have their own range
(``scenario_fields.Size``), rolled distances are bounded by the time and memory they
take (``resources``); the
tread's k_b only through the stiffness per area k = k_b / (2b) it gives, which must be
finite (``scenario_schema``).
"""

from __future__ import annotations

import math

from . import units as u

__all__ = ["LIMITS", "LOWER_LIMITS", "check_limit"]

LIMITS: dict[u.Dimension, tuple[float, str]] = {
    u.FORCE: (1e6, "1e6 N is 100 t on one wheel, beyond the largest mining-truck tyre "
                   "(about 1e6 N)"),
    u.SPEED: (1e3, "1000 m/s is beyond any wheel (the land speed record is 341 m/s)"),
    u.CURVATURE: (1e3, "1e3 1/m is a path radius of 1 mm, below any contact patch"),
    u.STIFFNESS_PER_AREA: (1e15, "1e15 N/m^3 is a steel layer 0.1 mm thick (rubber "
                                 "treads are about 1e9 N/m^3)"),
    u.MODULUS: (1e12, "1e12 Pa is stiffer than diamond (rubber is about 1e6 Pa)"),
    u.FREQUENCY: (1e9, "1e9 Hz is far above any rubber test (DMTA reaches 1e4 Hz)"),
    u.DAMPING_PER_AREA: (1e12, "1e12 N*s/m^3 is 1e6 times the damping of a rubber tread"),
    u.STIFFNESS: (1e14, "1e14 N/m is 1e9 times a carcass (about 1e5 N/m); 1e12 N/m "
                        "already behaves as rigid"),
    u.ROTATIONAL_STIFFNESS: (1e12, "1e12 N*m/rad is 1e8 times a carcass (about 1e4)"),
    u.DAMPING: (1e9, "1e9 N*s/m is beyond any carcass (about 1e3)"),
    u.ROTATIONAL_DAMPING: (1e9, "1e9 N*m*s/rad is beyond any carcass (about 1)"),
    u.CORNERING_STIFFNESS: (1e9, "1e9 N/rad is beyond any tyre (about 1e5)"),
    u.SLOWNESS: (1e6, "1e6 s/m changes the friction by a_mu * v over 1 um/s"),
    u.TIME: (1e9, "1e9 s is 30 years"),
    u.TEMPERATURE: (1e4, "1e4 K is hotter than the surface of the sun (rubber burns "
                         "near 600 K)"),
    u.TEMPERATURE_DIFFERENCE: (1e4, "1e4 K is beyond any rubber (WLF C2 is about 100 K)"),
    u.THERMAL_CONDUCTIVITY: (1e4, "1e4 W/(m*K) is beyond diamond (about 2000)"),
    u.DENSITY: (1e5, "1e5 kg/m^3 is beyond osmium (22 590)"),
    u.HEAT_CAPACITY: (1e5, "1e5 J/(kg*K) is beyond hydrogen (14 300)"),
    u.HEAT_TRANSFER_COEFFICIENT: (1e7, "1e7 W/(m^2*K) is beyond boiling water"),
    u.PRESSURE: (1e10, "1e10 Pa is beyond the strength of any solid"),
    u.ABRADABILITY: (1e-3, "1e-3 m^3/(N*m) removes a cubic metre per kJ (rubber: 1e-13 to "
                           "1e-10)"),
    u.ENERGY_PER_AREA: (1e12, "1e12 J/m^2 is beyond any frictional work"),
}
"""Largest |value| in SI units of each dimension, and why."""

LOWER_LIMITS: dict[u.Dimension, tuple[float, str]] = {
    u.FORCE: (1e-3, "1e-3 N is below any wheel's load and any carcass string's tension"),
    u.SPEED: (1e-30, "1e-30 m/s is below any friction law's speed at any reference "
                     "temperature (a master curve's peak referred to T_g: about 1e-16 m/s); "
                     "at 1e-300 m/s a step's time overflowed the heat model"),
    u.STIFFNESS: (1e-3, "1e-3 N/m is 1e-8 of a carcass (about 1e5 N/m); softer, it would "
                        "shift by more than 1e6 m under a tyre's side force"),
    u.ROTATIONAL_STIFFNESS: (1e-6, "1e-6 N*m/rad is 1e-7 of a Grosch wheel's yaw stiffness "
                                   "(about 20)"),
    u.THERMAL_CONDUCTIVITY: (1e-3, "1e-3 W/(m*K) is below any solid (aerogel about 0.015, "
                                   "rubber about 0.25)"),
    u.DENSITY: (1.0, "1 kg/m^3 is below any solid (aerogel about 1, rubber about 1150)"),
    u.HEAT_CAPACITY: (10.0, "10 J/(kg*K) is below any solid at room temperature (lead 129, "
                            "rubber about 1800)"),
    u.HEAT_TRANSFER_COEFFICIENT: (0.1, "0.1 W/(m^2*K) is below still air's natural "
                                       "convection (2 to 25)"),
    u.ENERGY_PER_AREA: (1e-3, "1e-3 J/m^2 is 1e-6 of a sliding bristle's frictional work "
                              "per pass (about 1e3)"),
}
"""Smallest non-zero |value| in SI units of the dimensions whose tiny values break the
models (a fuzz trial: NaN forces, infinite wear, temperatures of -2e12 K, a carcass
shifted by 4e303 m, all from values like 1e-300), and why. Zero is left to each key's
own rule (a damping may be 0, a conductivity may not)."""


def check_limit(x: float, dimension: u.Dimension) -> float:
    """``x`` [SI] when within the bound of ``dimension`` (or it has none); ValueError
    otherwise (a NaN or infinite value included)."""
    limit = LIMITS.get(dimension)
    if limit is None:
        return x
    bound, why = limit
    if not (math.isfinite(x) and abs(x) <= bound):
        raise ValueError(f"must be at most {_plain(bound)} {dimension.si_unit} in magnitude "
                         f"(got {x:.6g} {dimension.si_unit}): {why}")
    lower = LOWER_LIMITS.get(dimension)
    if lower is not None and 0.0 < abs(x) < lower[0]:
        raise ValueError(f"must be at least {_plain(lower[0])} {dimension.si_unit} in "
                         f"magnitude (got {x:.6g} {dimension.si_unit}): {lower[1]}")
    return x


def _plain(x: float) -> str:
    """``1e6`` for 1e6, ``1000`` for 1e3, ``1e-3`` for 1e-3 (as the limits are written)."""
    return f"{x:g}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")
