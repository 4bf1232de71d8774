"""The operating points of a test: sweeps expanded into flat arrays, SI units.

Two or more sweeps make a grid, stored flat in C order of :data:`SWEEPABLE`
(speed, load, slip_angle, slip_ratio, camber; the first swept one varies slowest,
whatever the order of the keys in the file): every input array holds its value at every
point, shape (n_points,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .scenario_schema import SWEEPABLE, Scenario, SteadyTest, TransientTest

__all__ = ["TestPoints", "steady_points", "free_rolling"]


@dataclass(frozen=True)
class TestPoints:
    """Inputs at every point, shape (n_points,) each; ``swept`` names the swept inputs."""

    speed: NDArray[np.float64]
    load: NDArray[np.float64]
    slip_angle: NDArray[np.float64]
    slip_ratio: NDArray[np.float64]    # 0 where free_rolling: the solver finds it
    camber: NDArray[np.float64]
    swept: tuple[str, ...]
    free_rolling: bool

    @property
    def n_points(self) -> int:
        return int(self.speed.shape[0])


def free_rolling(test: SteadyTest | TransientTest, scenario: Scenario) -> bool:
    """True when the wheel spins freely (F_x = 0): ``slip_ratio = "free"``, or not given
    on the LAT100 (its Grosch wheel is not driven)."""
    if test.slip_ratio == "free":
        return True
    return test.slip_ratio is None and scenario.machine.kind == "lat100"


def steady_points(test: SteadyTest | TransientTest, scenario: Scenario) -> TestPoints:
    """Expand the test's inputs into the flat grid of its points."""
    free = free_rolling(test, scenario)
    values: dict[str, tuple[float, ...]] = {}
    for key in SWEEPABLE:
        v = getattr(test, key)
        if key == "slip_ratio" and (free or v is None):
            v = (0.0,)
        values[key] = tuple(v)
    swept = tuple(k for k in SWEEPABLE if len(values[k]) > 1)
    axes = [np.asarray(values[k], dtype=np.float64) for k in SWEEPABLE]
    mesh = np.meshgrid(*axes, indexing="ij")
    flat = {k: m.reshape(-1).copy() for k, m in zip(SWEEPABLE, mesh, strict=True)}
    return TestPoints(swept=swept, free_rolling=free, **flat)
