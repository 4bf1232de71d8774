"""Measured vertical-pressure maps ``{ map = "file.csv" }``: columns ``x, y, pressure``.

The file gives the pressure at scattered points of the contact (x forward, y lateral,
with units in the header, e.g. ``x [mm], y [mm], pressure [kPa]``). A solver
interpolates it linearly onto its cells and scales it so that its integral is F_z; only
its shape matters.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from . import units as u
from .errors import ScenarioError
from .tables import read_table

__all__ = ["map_path", "read_pressure_map", "check_pressure_map"]

_KEY = "contact.pressure.map"


def map_path(name: str, scenario_path: str) -> Path:
    """The map file, relative to the scenario file's folder unless absolute."""
    p = Path(name)
    if not p.is_absolute() and scenario_path and not scenario_path.startswith("<"):
        p = Path(scenario_path).parent / p
    return p


def read_pressure_map(name: str, scenario_path: str) -> tuple[NDArray[np.float64], ...]:
    """``(x, y, pressure)`` SI arrays of the map's points."""
    cols = read_table(map_path(name, scenario_path),
                      {"x": u.LENGTH, "y": u.LENGTH, "pressure": u.MODULUS}, key=_KEY)
    x, y, p = cols["x"], cols["y"], cols["pressure"]
    if len(x) < 3:
        raise ScenarioError(f"needs at least 3 points (got {len(x)})", key=_KEY)
    if np.any(p < 0):
        raise ScenarioError(f"pressure must be >= 0 (got min {p.min():.6g} Pa)", key=_KEY)
    if not np.any(p > 0):
        raise ScenarioError("pressure must be > 0 somewhere", key=_KEY)
    return x, y, p


def check_pressure_map(name: str, scenario_path: str) -> None:
    """Raise :class:`ScenarioError` unless the map file can be read and triangulated."""
    from scipy.interpolate import LinearNDInterpolator

    if not name:
        raise ScenarioError("must name a CSV file", key=_KEY)
    x, y, p = read_pressure_map(name, scenario_path)
    try:
        LinearNDInterpolator(np.column_stack([x, y]), p)
    except Exception as exc:  # scipy's Qhull errors: collinear or repeated points
        raise ScenarioError(f"{map_path(name, scenario_path)}: the points cannot be "
                            f"triangulated ({type(exc).__name__}); give a 2-D cloud of "
                            "distinct points", key=_KEY) from None
