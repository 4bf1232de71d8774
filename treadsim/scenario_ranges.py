"""Sweeps (``_sweep``: a scalar, a list or ``{start, stop, num}``) and the bounds of the
scenario values that make a brush the solvers can evaluate (issue 12): sweep and grid
counts, slip angles and ratios, exponents, names. Each check raises ValueError with a
"must be ... (got ...)" message; the reader adds file, line and key. The ranges and their
reasons are tabled in ``docs/scenario-format.md`` ("Ranges checked when a file is read");
sizes (1 um to 10 m) are ``scenario_fields.Size``."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Annotated, Any

import numpy as np
from pydantic import AfterValidator, BeforeValidator, Field

from . import units as u
from .errors import comma_hint, quoted
from .physical_limits import check_limit
from .scenario_fields import _number, _positive

Sweep = tuple[float, ...]

MAX_SWEEP_POINTS = 10_000
"""Most values of one swept input (``num`` or a list): a measured curve has tens to
hundreds; the points of the swept inputs multiply (:data:`MAX_TEST_POINTS`)."""
MAX_TEST_POINTS = 1_000_000
"""Most operating points of one test (the product of its sweeps)."""


MAX_ANGLE = math.pi / 2
"""Slip angles and cambers must lie strictly within +-90 deg: at 90 deg the wheel rolls
sideways (its rolling speed along the road is zero), beyond it rolls backwards."""
MAX_SLIP_RATIO = 10.0
"""Largest slip ratio kappa = (Omega r - V) / V: 10 is a wheel spinning at 11 times its
free-rolling speed, far past the friction peak (|kappa| ~ 0.1) of any tyre."""


def _angle(x: float, item: Any) -> None:
    if not abs(x) < MAX_ANGLE:
        raise ValueError(f"must lie within -90 deg and 90 deg, exclusive (got {quoted(item)}"
                         f" = {math.degrees(x):.6g} deg): at 90 deg the wheel rolls sideways")


def _kappa(x: float, item: Any) -> None:
    if x <= -1.0:
        raise ValueError(f"must be > -1: the wheel must roll (got {x!r}; "
                         "kappa = -1 is a locked wheel)")
    if x > MAX_SLIP_RATIO:
        raise ValueError(f"must be <= {MAX_SLIP_RATIO:g} (got {x!r}): kappa = 10 is a wheel "
                         "spinning 11 times faster than free rolling")


MAX_NAME_LENGTH = 100
"""Longest scenario or test name (names become parts of file paths and HDF5 groups)."""


def _name_rule(name: str) -> str:
    """Why ``name`` may not name a scenario or a test ("" if it may)."""
    if "\x00" in name or any(ord(c) < 32 or ord(c) == 127 for c in name):
        return "a control character (NUL, tab, newline, ...)"
    if "\\" in name:
        return "a backslash (a path separator on Windows)"
    if len(name) > MAX_NAME_LENGTH:
        return f"more than {MAX_NAME_LENGTH} characters ({len(name)})"
    return ""


def _test_name(name: Any) -> Any:
    if not isinstance(name, str):
        return name                       # the str check reports it
    if "/" in name or name[:1] == "." or name[:1].isspace():
        raise ValueError("must be a name without '/' that does not start with '.' or a "
                         f"space (got {quoted(name)})")
    why = _name_rule(name)
    if why:
        raise ValueError(f"must be a name without {why.split(' (')[0]} (got {quoted(name)}); "
                         "names become parts of file paths and HDF5 groups")
    return name


def _scenario_name(name: Any) -> Any:
    if not isinstance(name, str):
        return name
    why = _name_rule(name) or ("a '/'" if "/" in name else "") or (
        "'.' or '..'" if name.strip() in (".", "..") else "")
    if why:
        raise ValueError(f"must be a name without {why.split(' (')[0]} (got {quoted(name)});"
                         " names become parts of file paths and HDF5 groups")
    return name


TestName = Annotated[str, Field(min_length=1), AfterValidator(_test_name)]


MAX_HALF_LENGTH_EXPONENT = 2.0
"""Largest n of the power law a = a_ref (F / F_ref)^n: with n > 1 the mean contact
pressure already falls as the load rises; 2 leaves room for any fit."""


MAX_FRICTION_EXPONENT = 20.0
"""Largest n of the exponential law mu_k + (mu_s - mu_k) exp(-(v/v_c)^n). The kernel
evaluates (v/v_c)^n = exp(n ln(v/v_c)) at every sliding speed its root search tries, from
1e-12 of the trial speed to the trial speed itself, so ratios v/v_c of up to ~1e15;
exp(n ln r) stays below the float64 limit (e^709) there for n <= 709 / ln(1e15) = 20.5."""


def _friction_exponent(v: Any) -> float:
    x = _positive(_number(v))
    if x > MAX_FRICTION_EXPONENT:
        raise ValueError(f"must be <= {MAX_FRICTION_EXPONENT:g} (got {x!r}): (v/v_c)^n must "
                         "stay finite at the sliding speeds the solver tries")
    return x


def _grid_int(v: Any, least: int = 1) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise ValueError(f"must be an integer >= {least} (got {quoted(v)})")
    if v < 1:
        raise ValueError(f"must be >= {least} (got {quoted(v)})")
    return v


MIN_NX = 2
"""Fewest cells along a row: a bristle enters at the leading cell and is carried to the
next one (``grid.build_grid``: entry cell and the transport to cell i - 1); with one cell
it enters and leaves in the same step and no deflection is ever carried."""
COARSE_NX = 20
"""Below this many cells along x a warning is logged: the scheme is first order in dx,
so the force error is of order 1/n_x (5 % at 20 cells)."""
MAX_GRID_CELLS = 10**9
"""Most cells of a grid (nx * ny); memory and time are checked against the machine
separately, this only keeps the counts to sizes arrays can have."""


def _cells(v: Any, least: int = 1) -> int:
    n = _grid_int(v, least)
    if n > MAX_GRID_CELLS:
        raise ValueError(f"must be at most {MAX_GRID_CELLS:.0e} (got {quoted(n)})")
    return n


def _nx(v: Any) -> int:
    n = _cells(v, MIN_NX)
    if n < MIN_NX:
        raise ValueError(f"must be >= {MIN_NX} (got {n}): a bristle is carried from the cell "
                         f"where it enters to the next one; give >= {COARSE_NX} for forces "
                         "within about 5 %")
    return n


def _sweep(dimension: u.Dimension | None, positive: bool,
           check: Callable[[float, Any], None] | None = None) -> BeforeValidator:
    """A scalar, a list, or ``{start, stop, num}`` -> a tuple of SI floats; ``check(x,
    item)`` raises ValueError for a value out of range (a sweep's ends are checked)."""

    def convert(item: Any) -> float:
        x = _number(item) if dimension is None else check_limit(u.to_si(item, dimension),
                                                                dimension)
        if positive and not x > 0.0:
            unit = "" if dimension is None else f" {dimension.si_unit}"
            raise ValueError(f"must be > 0{unit} (got {quoted(item)})")
        if check is not None:
            check(x, item)
        return x

    def parse(value: Any) -> tuple[float, ...]:
        if isinstance(value, dict):
            extra = set(value) - {"start", "stop", "num"}
            if extra or not {"start", "stop", "num"} <= set(value):
                raise ValueError("a sweep table needs exactly the keys start, stop, num "
                                 f"(got {', '.join(sorted(value)) or 'none'})")
            num = value["num"]
            if isinstance(num, bool) or not isinstance(num, int) or num < 1:
                raise ValueError(f"sweep num must be an integer >= 1 (got {quoted(num)})")
            if num > MAX_SWEEP_POINTS:
                raise ValueError(f"sweep num must be at most {MAX_SWEEP_POINTS} (got "
                                 f"{quoted(num)}); split the sweep into several tests")
            start, stop = convert(value["start"]), convert(value["stop"])
            return tuple(float(x) for x in np.linspace(start, stop, num))
        if isinstance(value, list):
            if not value:
                raise ValueError("is an empty list; give at least one value")
            if len(value) > MAX_SWEEP_POINTS:
                raise ValueError(f"holds {len(value)} values; at most {MAX_SWEEP_POINTS} "
                                 "(split the sweep into several tests)")
            return tuple(convert(item) for item in value)
        return (convert(value),)

    return BeforeValidator(parse)


def _slip_ratio(value: Any) -> Any:
    if value == "free":
        return "free"
    if isinstance(value, str):
        raise ValueError(f'must be a number, a list, a sweep table or "free" (got '
                         f'{quoted(value)}{comma_hint(value)})')
    parsed = _sweep(None, False).func(value)
    _kappa(min(parsed), min(parsed))
    _kappa(max(parsed), max(parsed))
    return parsed


def _bounded(low: float, high: float, why: str, low_open: bool = True
             ) -> Callable[[Any], float]:
    """A validator of a plain number in (low, high] (``[low, high]`` with ``low_open``
    False); ``why`` ends the message."""

    def check(v: Any) -> float:
        x = _number(v)
        if low_open and low == 0.0:
            _positive(x)                  # "must be > 0", as for every positive number
        if not ((low < x if low_open else low <= x) and x <= high):
            left = "(" if low_open else "["
            raise ValueError(f"must be in {left}{low:g}, {high:g}] (got {x:.6g}): {why}")
        return x

    return check


MAX_ANISOTROPY = 1e3
"""Largest (and 1/it the smallest) tread stiffness ratio k_x / k_y: a tread block is
stiffer along its long side by a factor of a few; 1e3 is a blade."""
MAX_LOSS_FACTOR = 10.0
"""Largest loss factor tan(delta) of the tread: rubber peaks near 2 at its glass
transition; 10 is beyond any solid."""
MAX_TOLERANCE = 1e-2
"""Largest steady-state tolerance (relative to mu(0) F_z): 1e-2 already allows a 1 %
error in every force; a larger one would report an unconverged pass as converged."""
MAX_PRESSURE_POWER = 100.0
"""Largest n of the pressure shape 1 - |xi|^n: at n = 100 the profile is uniform to 1 %
over 95 % of the length."""
MAX_WLF_C1 = 300.0
"""Largest WLF constant C1 (measured: 8-20; 17.44 is the 'universal' value). The shift
``log10 a_T = -C1 (T - T_ref) / (C2 + T - T_ref)`` stays above -C1 for T > T_ref: with
C1 <= 300, ``a_T >= 1e-300`` and a speed divided by it is finite (C1 = 700 made a_T
underflow to 0 in the thermal kernel: a division by zero, exit 3; fuzz trial)."""
MAX_GROSCH_WIDTH = 100.0
"""Largest width of the Grosch friction peak [decades of speed] (measured: 1-4)."""

AnisotropyRatio = Annotated[float, BeforeValidator(_bounded(
    1.0 / MAX_ANISOTROPY, MAX_ANISOTROPY, "a tread is at most a few times stiffer one way",
    low_open=False))]
LossFactor = Annotated[float, BeforeValidator(_bounded(
    0.0, MAX_LOSS_FACTOR, "rubber's tan(delta) peaks near 2"))]
Tolerance = Annotated[float, BeforeValidator(_bounded(
    0.0, MAX_TOLERANCE, "a larger tolerance reports a force error over 1 % as converged"))]
PressurePower = Annotated[float, BeforeValidator(_bounded(
    0.0, MAX_PRESSURE_POWER, "at 100 the profile is already uniform"))]
WlfC1 = Annotated[float, BeforeValidator(_bounded(
    0.0, MAX_WLF_C1, "measured C1 are 8-20; beyond 300 the shift factor underflows"))]
GroschWidth = Annotated[float, BeforeValidator(_bounded(
    0.0, MAX_GROSCH_WIDTH, "measured widths are 1-4 decades"))]


def slowness(v: Any) -> float:
    """``friction.a_mu`` [s/m], bounded (:mod:`treadsim.physical_limits`)."""
    return check_limit(u.to_si(v, u.SLOWNESS), u.SLOWNESS)
