"""Field types shared by the scenario-schema modules: one-line validators that convert
scenario values to SI floats and check their ranges (``scenario_schema``,
``scenario_thermal``). Messages read "must be ... (got ...)"; the reader adds file, line
and key."""

from __future__ import annotations

import math
import sys
from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict

from . import units as u
from .errors import comma_hint, quoted
from .physical_limits import check_limit


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=True)


def _quantity(dimension: u.Dimension) -> BeforeValidator:
    return BeforeValidator(lambda v: check_limit(u.to_si(v, dimension), dimension))


def _positive(v: float, unit: str = "") -> float:
    if not v > 0.0:
        u_ = f" {unit}" if unit else ""
        raise ValueError(f"must be > 0{u_} (got {v:.6g}{u_})")
    return v


def _number(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ValueError(f"must be a plain number (got {quoted(v)}{comma_hint(v)})")
    if isinstance(v, int) and abs(v) > FLOAT_MAX_INT:
        raise ValueError(f"must be a number within the range of a float, about 1.8e308 "
                         f"(got {quoted(v)})")
    if not math.isfinite(v):
        raise ValueError(f"must be finite (got {v!r})")
    return float(v)


FLOAT_MAX_INT = int(sys.float_info.max)
"""Largest integer that converts to a finite float (about 1.8e308)."""

MIN_SIZE = 1e-6
"""Smallest length of a wheel, contact or tread [m]: 1 um. Below it a bristle is smaller
than the texture of any road or disk (0.01-10 mm), and the brush model has no meaning;
a half length of 1e-300 m gave zero forces, a half width of 1e-314 m infinite stiffness."""
MAX_SIZE = 10.0
"""Largest such length [m]: 10 m, beyond the largest tyres (about 4 m across)."""


def _size(v: Any) -> float:
    x = _positive(u.to_si(v, u.LENGTH), "m")
    if not MIN_SIZE <= x <= MAX_SIZE:
        raise ValueError(f"must be from 1 um to 10 m to make a brush (got {x:.6g} m)")
    return x


def _positive_q(dim: u.Dimension) -> Any:
    return Annotated[float, BeforeValidator(
        lambda v: check_limit(_positive(u.to_si(v, dim), dim.si_unit), dim))]


PositiveLength = _positive_q(u.LENGTH)
Size = Annotated[float, BeforeValidator(_size)]
"""A length of the wheel, contact, tread or machine: from MIN_SIZE to MAX_SIZE [m]."""
PositiveForce = _positive_q(u.FORCE)


def _mu(v: Any) -> float:
    x = _number(v)
    if not 0.0 < x <= 5.0:
        raise ValueError(f"must be in (0, 5] (got {x!r})")
    return x


Mu = Annotated[float, BeforeValidator(_mu)]


def _mu_or_list(v: Any) -> float | tuple[float, ...]:
    return tuple(_mu(x) for x in v) if isinstance(v, list) else _mu(v)


Number = Annotated[float, BeforeValidator(_number)]
