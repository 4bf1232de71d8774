"""The scenario key of an abrasion programme: ``distance`` of a steady test.

A steady ``[[test]]`` with ``[wear]`` may give the distance each of its points runs, as
an abrasion test programme on the LAT100 does (a sequence of slip angles, loads and
speeds, each run for a distance): a length for every point (``distance = "1 km"``), or a
list of lengths with one per point in the order the points are solved (the sweeps'
grid in C order of speed, load, slip_angle, slip_ratio, camber: the first swept input
varies slowest). The distance is rolled by the tread (the distance the abrasion rate is
given per, ``docs/physics.md`` Sect. 8.4). The solver then reports the loss of each
point, ``abrasion_rate x distance``, and ``treadsim run`` prints the total
(``docs/scenario-format.md``, "Abrasion programme").
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any

from pydantic import BeforeValidator

from . import units as u

if TYPE_CHECKING:
    from .scenario_schema import Scenario

__all__ = ["RunDistances", "check_programme", "point_count"]


def _distances(value: Any) -> tuple[float, ...] | None:
    """A length or a non-empty list of lengths -> a tuple of lengths > 0 [m]."""
    if value is None:
        return None
    items = value if isinstance(value, list) else [value]
    if not items:
        raise ValueError("is an empty list; give a length, or one length per point")
    out = []
    for item in items:
        x = u.to_si(item, u.LENGTH)
        if not 0.0 < x <= MAX_RUN_DISTANCE:
            raise ValueError(f"must be in (0, {MAX_RUN_DISTANCE:g}] m (got {item!r}): 1e9 m is "
                             "20 times a tyre's life (about 5e7 m)")
        out.append(x)
    return tuple(out)


MAX_RUN_DISTANCE = 1e9
"""Longest distance rolled at one point of an abrasion programme [m]: the losses are
rates times distances and their sums (``distance = "1.7e308 m"`` overflowed in the sum
after the results file was written; fuzz trial)."""


RunDistances = Annotated[tuple[float, ...] | None, BeforeValidator(_distances)]
"""``distance`` of a steady test: the distance rolled at each point [m] (None: none)."""


def point_count(test: Any) -> int:
    """Points of a steady test: the product of the lengths of its sweeps."""
    n = 1
    for key in ("speed", "load", "slip_angle", "slip_ratio", "camber"):
        value = getattr(test, key)
        if isinstance(value, tuple):
            n *= len(value)
    return n


def check_programme(s: Scenario) -> None:
    """Steady tests with ``distance``: one length, or one per point, and ``[wear]``."""
    for i, t in enumerate(s.test):
        distance = getattr(t, "distance", None)
        if t.kind != "steady" or distance is None:
            continue
        if s.wear is None:
            raise ValueError(f"test[{i}].distance (the distance each point runs in an "
                             "abrasion programme) needs [wear]: without an abradability "
                             "there is no loss to total")
        n = point_count(t)
        if len(distance) not in (1, n):
            raise ValueError(f"test[{i}].distance must be one length or one per point "
                             f"(got {len(distance)} for {n} points of the sweeps)")

