"""The one slip-velocity field of the bristle bases: ``V_s = (c_x + s y, c_y - s x)``.

Every machine moves its surface rigidly under the wheel, so the slip of the bases relative
to the surface is affine in (x, y) (``docs/physics.md`` Sect. 2). This module turns a
machine and an operating point into the three coefficients; the kernels know nothing
else of machines. Pure side slip, longitudinal slip, combined slip, camber, turn slip and
the LAT100 disk all pass through :func:`slip_coefficients`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .scenario_schema import Machine, Wheel

__all__ = ["SlipCoefficients", "slip_coefficients", "rolling_speed", "forward_speed"]


@dataclass(frozen=True)
class SlipCoefficients:
    """``V_s(x, y) = (c_x + spin y, c_y - spin x)`` [m/s]; ``spin`` [rad/s]."""

    c_x: float
    c_y: float
    spin: float

    def at(self, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
        """Slip velocity at points (x, y) [m], shape broadcast(x, y) + (2,) [m/s]."""
        x_, y_ = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        return np.stack([self.c_x + self.spin * y_, self.c_y - self.spin * x_], axis=-1)


def forward_speed(speed: float, slip_angle: float) -> float:
    """``V_x = V cos(alpha)`` [m/s]: the surface speed V at C resolved on the wheel heading."""
    return speed * math.cos(slip_angle)


def rolling_speed(speed: float, slip_angle: float, slip_ratio: float) -> float:
    """``V_r = V_x (1 + kappa)`` [m/s], from ``kappa = -(V_x - V_r)/|V_x|``."""
    return forward_speed(speed, slip_angle) * (1.0 + slip_ratio)


def slip_coefficients(machine: Machine, wheel: Wheel, speed: float, slip_angle: float,
                      camber: float, path_curvature: float, v_r: float) -> SlipCoefficients:
    """Slip field of a wheel rolling at ``v_r`` [m/s] over the machine's surface.

    Args:
        speed: surface speed at the contact centre relative to the wheel axle [m/s]
            (the travel speed on a road; the disk speed V_t at the track on the LAT100).
        slip_angle, camber: [rad].
        path_curvature: 1/R of the wheel's path on a flat machine [1/m] (turn slip).
        v_r: rolling speed of the bases, ``r_e Omega`` [m/s].
    """
    v_x = forward_speed(speed, slip_angle)
    c_x = v_x - v_r
    c_y = -speed * math.sin(slip_angle)
    omega = v_r / wheel.radius
    camber_spin = (1.0 - wheel.camber_reduction) * omega * math.sin(camber)
    if machine.kind == "lat100":
        surface_spin = -machine.side * speed / float(machine.track_radius)  # type: ignore[arg-type]
        spin = surface_spin - camber_spin
    else:
        yaw_rate = speed * path_curvature     # V / R along the path
        spin = -(yaw_rate + camber_spin)
    return SlipCoefficients(c_x=c_x, c_y=c_y, spin=spin)
