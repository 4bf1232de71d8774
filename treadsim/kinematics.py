"""Exact rigid-body kinematics of the LAT100 disk under the contact patch.

Frame: the wheel's contact frame (x forward along the wheel heading, y lateral, z up,
origin at the contact centre C); the wheel axle is fixed in the laboratory and the disk
surface moves under it.

Geometry (seed Fig. 27 and its Eq. 3): the disk centre H lies at the track radius R from
C, on the +y side of the wheel for ``side = +1``,

    H = side * R * (sin(alpha), cos(alpha)),

and the disk turns with the angular velocity ``omega_z = -side * V_t / R`` about z, so
that the disk surface velocity at C has magnitude V_t and makes the angle alpha with the
wheel heading:

    v_surf(P) = omega_z * z_hat x (P - H),      v_surf(C) = V_t (-cos(alpha), sin(alpha)).

The surface velocity varies across the patch in size and direction; it is never the
centre value everywhere. ``side = -1`` is the mirror image (disk centre on the -y side).

The bristle base points of a rigid carcass move backwards relative to C at the rolling
speed ``V_r = r_e Omega``. Their slip velocity relative to the surface below them is

    V_s(P) = (-V_r, 0) - v_surf(P)    [m/s],

which at C is ``(V_t cos(alpha) - V_r, -V_t sin(alpha))``, i.e. Pacejka's
``V_sx = V_x - V_r`` and ``V_sy = V_y = -V_x tan(alpha)``. Because the surface turns
rigidly, ``V_s`` is an affine field: ``V_s(P) = V_s(C) - omega_z z_hat x (P - C)``, so
``|V_s(P)| = |omega_z| |P - P_0|`` about the pole P_0 where the slip vanishes. That gives
the spread of slip speed over a rectangle exactly.

Arrays: ``x`` and ``y`` broadcast together (any shape ``S``); vector results have shape
``S + (2,)`` with the last axis (x, y). Units are SI (m, rad, m/s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

__all__ = [
    "LAT100_DISK_RADIUS",
    "DiskSpread",
    "disk_centre",
    "disk_angular_velocity",
    "disk_surface_velocity",
    "contact_point_radius",
    "free_rolling_speed",
    "base_slip_velocity",
    "slip_speed_seed_approximation",
    "slip_pole",
    "slip_speed_spread",
]

LAT100_DISK_RADIUS = 0.175
"""Radius of the LAT100 driven disk [m] (350 mm diameter, seed Sect. 2.1)."""


def _check(track_radius: float, side: int) -> None:
    if not np.all(np.asarray(track_radius) > 0.0):
        raise ValueError(f"track_radius must be > 0 m (got {track_radius!r})")
    if side not in (1, -1):
        raise ValueError(f"side must be +1 or -1 (got {side!r})")


def disk_centre(slip_angle: ArrayLike, track_radius: float, side: int = 1) -> FloatArray:
    """Disk centre H in the contact frame, ``side * R (sin alpha, cos alpha)`` [m], shape S+(2,)."""
    _check(track_radius, side)
    alpha = np.asarray(slip_angle, dtype=np.float64)
    return side * track_radius * np.stack([np.sin(alpha), np.cos(alpha)], axis=-1)


def disk_angular_velocity(disk_speed: ArrayLike, track_radius: float, side: int = 1) -> FloatArray:
    """Angular velocity of the disk about z, ``omega_z = -side V_t / R`` [rad/s].

    ``disk_speed`` V_t is the surface speed at the contact centre [m/s].
    """
    _check(track_radius, side)
    return -side * np.asarray(disk_speed, dtype=np.float64) / track_radius


def disk_surface_velocity(x: ArrayLike, y: ArrayLike, slip_angle: ArrayLike,
                          track_radius: float, disk_speed: ArrayLike,
                          side: int = 1) -> FloatArray:
    """Velocity of the disk surface at contact points (x, y), ``omega_z z x (P - H)`` [m/s].

    Returns shape ``broadcast(x, y, slip_angle, disk_speed) + (2,)``.
    """
    x_, y_, alpha, vt = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64)
                                              for v in (x, y, slip_angle, disk_speed)))
    h = disk_centre(alpha, track_radius, side)
    omega = disk_angular_velocity(vt, track_radius, side)
    dx = x_ - h[..., 0]
    dy = y_ - h[..., 1]
    return np.stack([-omega * dy, omega * dx], axis=-1)


def contact_point_radius(x: ArrayLike, y: ArrayLike, slip_angle: ArrayLike,
                         track_radius: float, side: int = 1) -> FloatArray:
    """Distance |P - H| of contact points from the disk centre [m] (seed Eq. 3, corrected).

    ``r = sqrt(R^2 + x^2 + y^2 - 2 side R (y cos(alpha) + x sin(alpha)))``; the seed
    prints the radicand (r^2) as r.
    """
    _check(track_radius, side)
    x_ = np.asarray(x, dtype=np.float64)
    y_ = np.asarray(y, dtype=np.float64)
    alpha = np.asarray(slip_angle, dtype=np.float64)
    r2 = (track_radius**2 + x_**2 + y_**2
          - 2.0 * side * track_radius * (y_ * np.cos(alpha) + x_ * np.sin(alpha)))
    return np.sqrt(np.maximum(r2, 0.0))


def free_rolling_speed(disk_speed: ArrayLike, slip_angle: ArrayLike) -> FloatArray:
    """Rolling speed ``V_r = V_t cos(alpha)`` [m/s] at which the contact centre has no
    longitudinal slip (a rigid wheel rolling freely, rubber deformation disregarded)."""
    return np.asarray(disk_speed, dtype=np.float64) * np.cos(np.asarray(slip_angle,
                                                                          dtype=np.float64))


def base_slip_velocity(x: ArrayLike, y: ArrayLike, slip_angle: ArrayLike, track_radius: float,
                       disk_speed: ArrayLike, rolling_speed: ArrayLike,
                       side: int = 1) -> FloatArray:
    """Slip velocity of bristle base points relative to the disk, ``(-V_r, 0) - v_surf(P)``.

    Args:
        x, y: contact points [m] (broadcast together).
        slip_angle: alpha [rad].
        track_radius: R, disk centre to contact centre [m]; no default.
        disk_speed: V_t, disk surface speed at the contact centre [m/s].
        rolling_speed: V_r = r_e Omega, speed of the base points backwards [m/s].
        side: +1 disk centre on the +y side (seed Eq. 3), -1 mirrored.

    Returns:
        shape ``S + (2,)`` [m/s].
    """
    v = disk_surface_velocity(x, y, slip_angle, track_radius, disk_speed, side)
    vr = np.asarray(rolling_speed, dtype=np.float64)
    out = -v
    out[..., 0] -= vr
    return out


def slip_speed_seed_approximation(x: ArrayLike, y: ArrayLike, slip_angle: ArrayLike,
                                  track_radius: float, disk_speed: ArrayLike,
                                  side: int = 1) -> FloatArray:
    """The seed's Eq. 2: ``V_s ~ V_t r(x, y, alpha) / R sin(alpha)`` [m/s].

    It scales the centre slip speed by the local disk radius and ignores the change of
    direction of the surface velocity and any longitudinal slip; compare
    :func:`base_slip_velocity` with ``rolling_speed = free_rolling_speed(...)``.
    """
    r = contact_point_radius(x, y, slip_angle, track_radius, side)
    return (np.asarray(disk_speed, dtype=np.float64) * r / track_radius
            * np.sin(np.asarray(slip_angle, dtype=np.float64)))


def slip_pole(slip_angle: float, track_radius: float, disk_speed: float,
              rolling_speed: float, side: int = 1) -> FloatArray:
    """Point P_0 of the contact plane where the base slip velocity vanishes [m], shape (2,).

    ``P_0 = C - z_hat x V_s(C) / omega_z``; ``|V_s(P)| = |omega_z| |P - P_0|``.
    """
    vs_c = base_slip_velocity(0.0, 0.0, slip_angle, track_radius, disk_speed, rolling_speed,
                              side)
    omega = float(disk_angular_velocity(disk_speed, track_radius, side))
    if omega == 0.0:
        raise ValueError("disk_speed must be non-zero for the slip pole to exist")
    w = vs_c / omega
    # z_hat x (wx, wy) = (-wy, wx)
    return -np.array([-w[1], w[0]])


@dataclass(frozen=True)
class DiskSpread:
    """Range of the base slip speed over a rectangular patch (seed Figs. 25-26) [m/s]."""

    min_slip_speed: float
    max_slip_speed: float

    @property
    def spread(self) -> float:
        """``Delta V_s = max - min`` [m/s]."""
        return self.max_slip_speed - self.min_slip_speed


def slip_speed_spread(half_length: float, half_width: float, slip_angle: float,
                      track_radius: float, disk_speed: float,
                      rolling_speed: float | None = None, side: int = 1) -> DiskSpread:
    """Exact minimum and maximum base slip speed over the patch ``|x| <= a, |y| <= b``.

    ``|V_s|`` is ``|omega_z|`` times the distance to the pole P_0, so the maximum is at the
    farthest corner and the minimum at the point of the rectangle nearest P_0 (zero if P_0
    lies inside). ``rolling_speed`` defaults to :func:`free_rolling_speed`, the seed's
    assumption for Figs. 25-26 (rubber deformation disregarded).
    """
    if half_length <= 0.0 or half_width <= 0.0:
        raise ValueError("half_length and half_width must be > 0 m "
                         f"(got {half_length!r}, {half_width!r})")
    if rolling_speed is None:
        rolling_speed = float(free_rolling_speed(disk_speed, slip_angle))
    p0 = slip_pole(slip_angle, track_radius, disk_speed, rolling_speed, side)
    omega = abs(float(disk_angular_velocity(disk_speed, track_radius, side)))
    corners = np.array([[sx * half_length, sy * half_width] for sx in (-1, 1) for sy in (-1, 1)])
    far = float(np.max(np.hypot(*(corners - p0).T)))
    nearest = np.clip(p0, [-half_length, -half_width], [half_length, half_width])
    near = float(np.hypot(*(nearest - p0)))
    return DiskSpread(min_slip_speed=omega * near, max_slip_speed=omega * far)
