"""Measured curves drawn beside solved ones: points with their noise band.

A measured curve (:class:`treadsim.analysis.MeasuredCurve`) is drawn as points, with a
shaded band of +-1 standard deviation of its noise around them. The noise is the
sidecar's ``[extra]`` ``noise_force`` / ``noise_moment`` when given (a value with a unit,
e.g. ``"0.78 N"``), else estimated from the points themselves (:func:`noise_estimate`).
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from numpy.typing import NDArray

if TYPE_CHECKING:
    from ..analysis.measured import MeasuredCurve

__all__ = ["noise_estimate", "curve_noise", "draw_measured", "MEASURED_STYLE"]

logger = logging.getLogger(__name__)

MEASURED_STYLE = {"marker": "o", "ms": 3.5, "linestyle": "none", "mfc": "none", "alpha": 0.9}
"""Marker of measured points."""


def noise_estimate(values: NDArray[np.float64]) -> float:
    """Standard deviation of white noise on a smooth curve, from its second differences.

    For ``y_i = f(x_i) + e_i`` with independent ``e_i`` of deviation ``s`` and ``f``
    smooth on the point spacing, ``y_{i-1} - 2 y_i + y_{i+1}`` has deviation
    ``s sqrt(6)``; the median absolute second difference / 0.6745 / sqrt(6) estimates
    ``s`` robustly (the curvature of ``f`` near the peak biases it little). 0 for fewer
    than 3 points. Units those of ``values``.
    """
    y = np.asarray(values, dtype=np.float64)
    if y.size < 3:
        return 0.0
    d2 = y[:-2] - 2.0 * y[1:-1] + y[2:]
    return float(np.median(np.abs(d2)) / 0.6745 / np.sqrt(6.0))


def curve_noise(curve: MeasuredCurve, what: str) -> tuple[float, bool]:
    """The noise deviation of ``curve``'s ``what`` ("force" [N] or "moment" [N m]) and
    whether it was estimated (True) rather than given in the sidecar."""
    from .. import units as u

    values = curve.force if what == "force" else curve.moment
    key = "noise_force" if what == "force" else "noise_moment"
    given = curve.extra.get(key)
    if given is not None:
        dim = u.FORCE if what == "force" else u.Dimension("a moment", "N*m", "0.1 N*m")
        try:
            return abs(float(u.to_si(str(given), dim))), False
        except ValueError as exc:
            logger.info("%s: [extra] %s = %r is not a %s (%s): noise estimated",
                        curve.sidecar, key, given, what, exc)
    return noise_estimate(values if values is not None else np.zeros(0)), True


def draw_measured(ax: Axes, curve: MeasuredCurve, what: str, x_scale: float,
                  y_scale: float = 1.0, label: str | None = None, unit: str = "") -> bool:
    """Draw ``curve``'s ``what`` ("force" or "moment") on ``ax`` as points with a +-1
    sigma band, the slip times ``x_scale`` and the values times ``y_scale`` (in ``unit``,
    which the legend gives the noise in); False when the curve has no such column
    (nothing drawn)."""
    values = curve.force if what == "force" else curve.moment
    if values is None:
        return False
    sigma, estimated = curve_noise(curve, what)
    x = np.asarray(curve.slip) * x_scale
    y = np.asarray(values) * y_scale
    name = label or f"{curve.compound} (measured)"
    band = f"+-{sigma * y_scale:.3g}{f' {unit}' if unit else ''}{' est.' if estimated else ''}"
    (line,) = ax.plot(x, y, label=f"{name}, noise {band}", **MEASURED_STYLE)
    if sigma > 0:
        ax.fill_between(x, y - sigma * y_scale, y + sigma * y_scale, color=line.get_color(),
                        alpha=0.18, linewidth=0)
    return True
