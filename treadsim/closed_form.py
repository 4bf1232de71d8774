"""Closed-form brush model: one row of bristles, rigid carcass, constant friction.

This is the limit every numerical method of treadsim must reproduce. Conventions
(Pacejka, as the seed paper; see ``docs/physics.md``):

* x forward, leading edge at x = +a, y lateral, z up, origin at the contact centre.
* ``tan(alpha) = -V_sy / |V_x|``, ``kappa = -V_sx / |V_x|``.
* Positive alpha gives F_y > 0 and M_z < 0; positive kappa (driving) gives F_x > 0.
* Theoretical slip ``sigma_x = kappa / (1 + kappa)``, ``sigma_y = tan(alpha) / (1 + kappa)``.

Parabolic pressure ``q_z(x) = 3 F_z / (4a) (1 - (x/a)^2)`` [N/m], bristle stiffness
``k_b`` [N/m^2] per unit contact length and deflection. With

    theta  = 2 k_b a^2 / (3 mu F_z)            [-]
    u      = min(theta |sigma|, 1)            [-]
    lambda = 1 - u                            (stationary share of the contact length)

the force and moment are

    F   = sign(sigma) mu F_z (1 - lambda^3)
    M_z = -sign(sigma) mu F_z a u lambda^3
    t_p = (a / 3) lambda^3 / (1 - u + u^2 / 3)
    x_t = a (2u - 1)                          (break-away point)

Full sliding starts at ``|sigma| = 1 / theta``; beyond it ``|F| = mu F_z`` and ``M_z = 0``.

Every function is vectorised: arguments broadcast with numpy rules and any shape is
accepted. Units are SI throughout (m, N, rad, m/s).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

__all__ = [
    "theta",
    "theoretical_slip",
    "slip_ratio_from_theoretical_slip",
    "normalised_slip",
    "force",
    "aligning_moment",
    "pneumatic_trail",
    "breakaway_point",
    "stationary_fraction",
    "lateral_force",
    "longitudinal_force",
    "combined_forces",
    "combined_aligning_moment",
    "slip_stiffness",
    "cornering_stiffness",
    "longitudinal_stiffness",
    "aligning_stiffness",
    "sliding_slip",
    "sliding_slip_angle",
    "sliding_slip_ratio",
    "dynamic_half_length",
    "dynamic_sliding_angle",
    "slip_speed",
    "slip_angle_for_slip_speed",
    "uniform_pressure_sliding_slip",
    "uniform_pressure_force",
    "uniform_pressure_aligning_moment",
    "uniform_pressure_stationary_fraction",
    "brush_outputs",
]


def _f(value: ArrayLike) -> FloatArray:
    return np.asarray(value, dtype=np.float64)


# --------------------------------------------------------------------------- parameters


def theta(kb: ArrayLike, a: ArrayLike, mu: ArrayLike, fz: ArrayLike) -> FloatArray:
    """Brush parameter ``theta = 2 k_b a^2 / (3 mu F_z)`` [-] (seed Eq. 26).

    Args:
        kb: bristle stiffness per unit contact length [N/m^2].
        a: contact half length [m].
        mu: friction coefficient [-].
        fz: vertical load [N].
    """
    return 2.0 * _f(kb) * _f(a) ** 2 / (3.0 * _f(mu) * _f(fz))


def slip_stiffness(kb: ArrayLike, a: ArrayLike) -> FloatArray:
    """Slip stiffness ``C = 2 k_b a^2`` [N per unit slip] (seed Eq. 14).

    It is both the cornering stiffness C_F_alpha [N/rad] and the longitudinal slip
    stiffness C_F_kappa [N] of the isotropic brush.
    """
    return 2.0 * _f(kb) * _f(a) ** 2


cornering_stiffness = slip_stiffness
longitudinal_stiffness = slip_stiffness


def aligning_stiffness(kb: ArrayLike, a: ArrayLike) -> FloatArray:
    """Aligning stiffness ``C_M = (2/3) k_b a^3`` [N m/rad]; ``M_z = -C_M alpha`` at small slip."""
    return 2.0 / 3.0 * _f(kb) * _f(a) ** 3


# --------------------------------------------------------------------------- slip


def theoretical_slip(
    slip_angle: ArrayLike = 0.0, slip_ratio: ArrayLike = 0.0
) -> tuple[FloatArray, FloatArray]:
    """Theoretical slip ``(sigma_x, sigma_y)`` from slip angle [rad] and slip ratio [-].

    ``sigma_x = kappa / (1 + kappa)`` and ``sigma_y = tan(alpha) / (1 + kappa)``. The
    slip ratio must be >= -1; ``kappa = -1`` is the locked wheel, whose theoretical slip
    is infinite (``-inf`` longitudinally, ``sign(alpha) inf`` laterally, 0 for alpha = 0).

    Raises:
        ValueError: a slip ratio below -1 (the wheel would spin backwards).
    """
    kappa = _f(slip_ratio)
    tan_alpha = np.tan(_f(slip_angle))
    if np.any(kappa < -1.0):
        raise ValueError(f"slip ratio must be >= -1 (got min {np.min(kappa)!r})")
    with np.errstate(divide="ignore", invalid="ignore"):
        one_plus = 1.0 + kappa
        sigma_x = np.where(one_plus > 0.0, kappa / np.where(one_plus > 0, one_plus, 1.0), -np.inf)
        sigma_x = np.where(kappa == np.inf, 1.0, sigma_x)   # kappa -> inf: sigma_x -> 1
        sigma_y = np.where(
            one_plus > 0.0,
            tan_alpha / np.where(one_plus > 0, one_plus, 1.0),
            np.sign(tan_alpha) * np.inf,
        )
    sigma_y = np.where(np.isnan(sigma_y), 0.0, sigma_y)
    return np.asarray(sigma_x, dtype=np.float64), np.asarray(sigma_y, dtype=np.float64)


def slip_ratio_from_theoretical_slip(sigma_x: ArrayLike) -> FloatArray:
    """Inverse of ``sigma_x = kappa / (1 + kappa)``: ``kappa = sigma_x / (1 - sigma_x)``.

    ``sigma_x >= 1`` cannot be reached by any finite driving slip ratio: returns ``inf``.
    """
    s = _f(sigma_x)
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = np.where(s < 1.0, s / (1.0 - np.where(s < 1.0, s, 0.0)), np.inf)
    return np.asarray(kappa, dtype=np.float64)


def normalised_slip(sigma: ArrayLike, theta_: ArrayLike) -> FloatArray:
    """``u = min(theta |sigma|, 1)`` [-]: 0 at zero slip, 1 from full sliding on."""
    return np.minimum(_f(theta_) * np.abs(_f(sigma)), 1.0)


# --------------------------------------------------------------------------- pure slip


def force(
    sigma: ArrayLike, kb: ArrayLike, a: ArrayLike, mu: ArrayLike, fz: ArrayLike
) -> FloatArray:
    """Pure-slip force ``F = sign(sigma) mu F_z (1 - lambda^3)`` [N] for theoretical slip sigma.

    Equal to ``3 mu F_z theta sigma (1 - u + u^2/3)`` before full sliding and to
    ``sign(sigma) mu F_z`` after it (the corrected seed Eq. 24/30).
    """
    s = _f(sigma)
    u = normalised_slip(s, theta(kb, a, mu, fz))
    # 1 - lambda^3 written as u (3 - 3u + u^2): no cancellation at small slip.
    return np.sign(s) * _f(mu) * _f(fz) * u * (3.0 - 3.0 * u + u**2)


def aligning_moment(
    sigma_y: ArrayLike, kb: ArrayLike, a: ArrayLike, mu: ArrayLike, fz: ArrayLike
) -> FloatArray:
    """Pure side-slip aligning moment ``M_z = -sign(sigma) mu F_z a u lambda^3`` [N m]."""
    s = _f(sigma_y)
    u = normalised_slip(s, theta(kb, a, mu, fz))
    lam = 1.0 - u
    return -np.sign(s) * _f(mu) * _f(fz) * _f(a) * u * lam**3


def pneumatic_trail(sigma: ArrayLike, kb: ArrayLike, a: ArrayLike, mu: ArrayLike,
                    fz: ArrayLike) -> FloatArray:
    """Pneumatic trail ``t_p = -M_z / F_y = (a/3) lambda^3 / (1 - u + u^2/3)`` [m].

    Even in sigma; ``a/3`` at zero slip (its limit), 0 from full sliding on.
    """
    u = normalised_slip(sigma, theta(kb, a, mu, fz))
    lam = 1.0 - u
    return _f(a) / 3.0 * lam**3 / (1.0 - u + u**2 / 3.0)


def breakaway_point(sigma: ArrayLike, kb: ArrayLike, a: ArrayLike, mu: ArrayLike,
                    fz: ArrayLike) -> FloatArray:
    """Break-away point ``x_t = a (2u - 1)`` [m] (seed Eq. 18, clipped at the leading edge).

    The stationary (adhesion) region runs from x_t to the leading edge x = a.
    """
    u = normalised_slip(sigma, theta(kb, a, mu, fz))
    return _f(a) * (2.0 * u - 1.0)


def stationary_fraction(sigma: ArrayLike, kb: ArrayLike, a: ArrayLike, mu: ArrayLike,
                        fz: ArrayLike) -> FloatArray:
    """Stationary (adhesion) share of the contact length, ``lambda = 1 - u`` [-]."""
    return 1.0 - normalised_slip(sigma, theta(kb, a, mu, fz))


def lateral_force(slip_angle: ArrayLike, kb: ArrayLike, a: ArrayLike, mu: ArrayLike,
                  fz: ArrayLike) -> FloatArray:
    """Pure side slip: ``F_y(alpha)`` [N] with sigma_y = tan(alpha)."""
    return force(np.tan(_f(slip_angle)), kb, a, mu, fz)


def longitudinal_force(slip_ratio: ArrayLike, kb: ArrayLike, a: ArrayLike, mu: ArrayLike,
                       fz: ArrayLike) -> FloatArray:
    """Pure longitudinal slip: ``F_x(kappa)`` [N] with sigma_x = kappa / (1 + kappa)."""
    sigma_x, _ = theoretical_slip(0.0, slip_ratio)
    return force(sigma_x, kb, a, mu, fz)


# --------------------------------------------------------------------------- combined slip


def _combined_magnitude(
    slip_angle: ArrayLike, slip_ratio: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(sigma, cos, sin)``: magnitude of theoretical slip and its direction cosines.

    A locked wheel (infinite sigma) keeps the direction of its finite limit
    ``(kappa, tan(alpha))``; zero slip gets the direction (0, 0).
    """
    sigma_x, sigma_y = theoretical_slip(slip_angle, slip_ratio)
    kappa = _f(slip_ratio)
    tan_alpha = np.tan(_f(slip_angle))
    locked = ~np.isfinite(sigma_x)
    # Direction of (sigma_x, sigma_y) = direction of (kappa, tan alpha) since 1+kappa > 0.
    dx = np.where(locked, kappa, sigma_x)
    dy = np.where(locked, tan_alpha, sigma_y)
    norm = np.hypot(dx, dy)
    safe = np.where(norm > 0.0, norm, 1.0)
    sigma = np.where(locked, np.inf, np.hypot(np.where(locked, 0, sigma_x),
                                              np.where(locked, 0, sigma_y)))
    return sigma, dx / safe, dy / safe


def combined_forces(slip_angle: ArrayLike, slip_ratio: ArrayLike, kb: ArrayLike,
                    a: ArrayLike, mu: ArrayLike, fz: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Isotropic brush under combined slip: ``(F_x, F_y)`` [N].

    ``F = F(sigma)`` with ``sigma = |(sigma_x, sigma_y)|``, directed along
    ``(sigma_x, sigma_y) / sigma``.
    """
    sigma, cx, cy = _combined_magnitude(slip_angle, slip_ratio)
    magnitude = force(sigma, kb, a, mu, fz)
    return magnitude * cx, magnitude * cy


def combined_aligning_moment(slip_angle: ArrayLike, slip_ratio: ArrayLike, kb: ArrayLike,
                             a: ArrayLike, mu: ArrayLike, fz: ArrayLike) -> FloatArray:
    """Isotropic brush under combined slip: ``M_z = M(sigma) sigma_y / sigma`` [N m]."""
    sigma, _, cy = _combined_magnitude(slip_angle, slip_ratio)
    return aligning_moment(sigma, kb, a, mu, fz) * cy


# --------------------------------------------------------------------------- sliding limit


def sliding_slip(kb: ArrayLike, a: ArrayLike, mu: ArrayLike, fz: ArrayLike) -> FloatArray:
    """Theoretical slip at full sliding ``1/theta = 3 mu F_z / (2 k_b a^2)`` [-]."""
    return 1.0 / theta(kb, a, mu, fz)


def sliding_slip_angle(kb: ArrayLike, a: ArrayLike, mu: ArrayLike, fz: ArrayLike) -> FloatArray:
    """Slip angle at full sliding ``atan(3 mu F_z / (2 k_b a^2))`` [rad] (seed Eq. 19)."""
    return np.arctan(sliding_slip(kb, a, mu, fz))


def sliding_slip_ratio(kb: ArrayLike, a: ArrayLike, mu: ArrayLike, fz: ArrayLike,
                       braking: bool = False) -> FloatArray:
    """Slip ratio at full sliding [-], driving (default) or braking.

    Driving: ``kappa = s / (1 - s)`` with ``s = 1/theta`` (``inf`` when s >= 1: a driven
    brush with theta <= 1 never fully slides). Braking: ``kappa = -s / (1 + s)``.
    """
    s = sliding_slip(kb, a, mu, fz)
    return slip_ratio_from_theoretical_slip(-s if braking else s)


def dynamic_half_length(cornering_stiffness: ArrayLike, kb: ArrayLike) -> FloatArray:
    """"Dynamic" half contact length ``a = sqrt(C_F_alpha / (2 k_b))`` [m] (seed Eq. 32)."""
    return np.sqrt(_f(cornering_stiffness) / (2.0 * _f(kb)))


def dynamic_sliding_angle(cornering_stiffness: ArrayLike, mu: ArrayLike,
                          fz: ArrayLike) -> FloatArray:
    """Sliding angle with the dynamic length, ``atan(3 mu F_z / C_F_alpha)`` [rad] (Eq. 33).

    Independent of k_b: with ``a`` from Eq. 32, ``2 k_b a^2 = C_F_alpha``.
    """
    return np.arctan(3.0 * _f(mu) * _f(fz) / _f(cornering_stiffness))


# --------------------------------------------------------------------------- slip speed


def slip_speed(speed: ArrayLike, slip_angle: ArrayLike = 0.0,
               slip_ratio: ArrayLike = 0.0) -> FloatArray:
    """Slip speed of the contact centre ``|V_s| = |V_x| sqrt(kappa^2 + tan^2 alpha)`` [m/s].

    ``speed`` is the forward travel speed V_x [m/s]. Pure side slip gives the seed's
    Eq. 34, ``-V_sy = V_x tan(alpha)``.
    """
    return np.abs(_f(speed)) * np.hypot(_f(slip_ratio), np.tan(_f(slip_angle)))


def slip_angle_for_slip_speed(slip_speed_: ArrayLike, speed: ArrayLike) -> FloatArray:
    """Slip angle [rad] at which pure side slip at forward speed V_x reaches a slip speed.

    Inverse of Eq. 34: ``alpha = atan(V_s / V_x)``.
    """
    return np.arctan(_f(slip_speed_) / np.abs(_f(speed)))


# --------------------------------------------------------------------------- uniform pressure


def uniform_pressure_sliding_slip(kb: ArrayLike, a: ArrayLike, mu: ArrayLike,
                                  fz: ArrayLike) -> FloatArray:
    """Uniform pressure: theoretical slip at which sliding starts at the trailing edge [-].

    ``q_z = F_z / (2a)``; the trailing bristle (deflection ``2 a |sigma|``) reaches
    ``mu q_z / k_b`` at ``sigma_1 = mu F_z / (4 k_b a^2)``. Below it the whole contact
    sticks; above it the adhesion length from the leading edge is
    ``l = 2 a sigma_1 / |sigma|``; full sliding is only reached asymptotically.
    """
    return _f(mu) * _f(fz) / (4.0 * _f(kb) * _f(a) ** 2)


def _uniform_adhesion_share(sigma: ArrayLike, kb: ArrayLike, a: ArrayLike, mu: ArrayLike,
                            fz: ArrayLike) -> FloatArray:
    """``l / (2a) = min(1, sigma_1 / |sigma|)`` for uniform pressure."""
    s, s1 = np.broadcast_arrays(np.abs(_f(sigma)), uniform_pressure_sliding_slip(kb, a, mu, fz))
    return np.divide(s1, s, out=np.ones(s.shape), where=s > s1)


def uniform_pressure_force(sigma: ArrayLike, kb: ArrayLike, a: ArrayLike, mu: ArrayLike,
                           fz: ArrayLike) -> FloatArray:
    """Uniform-pressure pure-slip force [N].

    ``F = 2 k_b a^2 sigma`` for ``|sigma| <= sigma_1``, else
    ``sign(sigma) mu F_z (1 - sigma_1 / (2 |sigma|))``.
    """
    s = _f(sigma)
    share = _uniform_adhesion_share(s, kb, a, mu, fz)
    # With l = 2a*share: F = k_b |s| l^2 / 2 + mu F_z (1 - share); in full adhesion
    # (share = 1) that is 2 k_b a^2 |s|, otherwise k_b |s| l = mu F_z / (2a).
    stick = _f(kb) * np.abs(s) * (2.0 * _f(a) * share) ** 2 / 2.0
    slide = _f(mu) * _f(fz) * (1.0 - share)
    return np.sign(s) * (stick + slide)


def uniform_pressure_aligning_moment(sigma_y: ArrayLike, kb: ArrayLike, a: ArrayLike,
                                     mu: ArrayLike, fz: ArrayLike) -> FloatArray:
    """Uniform-pressure pure side-slip aligning moment [N m].

    Adhesion from the leading edge over ``l`` (deflection ``(a - x) |sigma|``), sliding
    stress ``p = mu F_z / (2a)`` behind it:
    ``M_z = sign(sigma) [ k_b |sigma| (a l^2/2 - l^3/3) + p (l^2 - 2 a l) / 2 ]``,
    which is ``-(2/3) k_b a^3 sigma`` in full adhesion (l = 2a).
    """
    s = _f(sigma_y)
    a_ = _f(a)
    length = 2.0 * a_ * _uniform_adhesion_share(s, kb, a, mu, fz)
    p = _f(mu) * _f(fz) / (2.0 * a_)
    stick = _f(kb) * np.abs(s) * (a_ * length**2 / 2.0 - length**3 / 3.0)
    slide = p * (length**2 - 2.0 * a_ * length) / 2.0
    return np.sign(s) * (stick + slide)


def uniform_pressure_stationary_fraction(sigma: ArrayLike, kb: ArrayLike, a: ArrayLike,
                                         mu: ArrayLike, fz: ArrayLike) -> FloatArray:
    """Uniform pressure: stationary share of the contact length ``min(1, sigma_1/|sigma|)``."""
    return _uniform_adhesion_share(sigma, kb, a, mu, fz)


def brush_outputs(sigma: ArrayLike, kb: ArrayLike, a: ArrayLike, mu: ArrayLike,
                  fz: ArrayLike, uniform: bool = False
                  ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(|F| [N], M_z magnitude [N m], stationary share [-])`` at theoretical slip
    ``|sigma|`` for the parabolic pressure, or the uniform one when ``uniform``."""
    if uniform:
        return (uniform_pressure_force(sigma, kb, a, mu, fz),
                uniform_pressure_aligning_moment(sigma, kb, a, mu, fz),
                uniform_pressure_stationary_fraction(sigma, kb, a, mu, fz))
    return (force(sigma, kb, a, mu, fz), aligning_moment(sigma, kb, a, mu, fz),
            stationary_fraction(sigma, kb, a, mu, fz))
