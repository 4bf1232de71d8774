"""Contact law of one sliding bristle: the speed v at which its tip slides (Numba).

Equations (``docs/physics.md``, "Contact law per bristle"): with the stuck stress
``e_star = K e_trial - C V_s`` [Pa], ``D = K dt + C`` [N s/m^3] (diagonal) and
``m(v) = mu(v) q_z`` [Pa], the sliding speed v > 0 solves

    h(v) = (e*_x / (D_x v + m))^2 + (e*_y / (D_y v + m))^2 - 1 = 0

(isotropic: ``D v + m(v) = |e_star|``). The root is bracketed in ``(0, |e_star| / D_min]``
and found by Newton's method safeguarded by bisection; for the isotropic exponential law
with a single root by Halley's method (g' and g'' in closed form, typically 2-3
iterations where Newton needed 4), which returns mu from the force balance.
"""

import math

from numba import njit

from .friction import mu_and_slope
from .layout import F_COULOMB, F_EXPONENTIAL, F_STATIC_KINETIC

MAX_ITER = 100
REL_TOL = 1e-12
"""Converged when a Newton step moves v by less than REL_TOL |e_star| / D_min."""


@njit(cache=True, inline="always")
def sliding_speed(esx, esy, dx_, dy_, qz, friction):
    """Sliding speed v [m/s] and mu(v) of a bristle whose stuck stress (esx, esy) exceeds
    the friction bound; ``dx_``, ``dy_`` are D_x, D_y. Returns (v, mu)."""
    e = math.sqrt(esx * esx + esy * esy)
    law = int(friction[0])
    if dx_ == dy_:
        if law == F_COULOMB or law == F_STATIC_KINETIC:
            mu, _ = mu_and_slope(1.0, friction)
            return (e - mu * qz) / dx_, mu
        if law == F_EXPONENTIAL and _single_root(dx_, qz, friction):
            return _isotropic_exponential(e, dx_, qz, friction[1], friction[2], friction[3],
                                          friction[4])
        return _isotropic(e, dx_, qz, friction)
    return _anisotropic(esx, esy, dx_, dy_, qz, friction)


@njit(cache=True, inline="always")
def _inside(v_new, lo, hi):
    """The safeguard of the root solves: ``v_new`` if strictly inside the bracket, else
    its midpoint (bisection)."""
    return v_new if lo < v_new < hi else 0.5 * (lo + hi)


@njit(cache=True)
def _isotropic(e, d, qz, friction):
    """Root of g(v) = d v + mu(v) q_z - |e_star|."""
    lo, hi = 0.0, e / d
    tol = REL_TOL * hi
    mu_lo, _ = mu_and_slope(1e-300, friction)
    v = min(max((e - mu_lo * qz) / d, 0.5 * hi * 1e-12), hi)
    mu = mu_lo
    for _ in range(MAX_ITER):
        mu, slope = mu_and_slope(v, friction)
        g = d * v + mu * qz - e
        if g > 0.0:
            hi = v
        else:
            lo = v
        gp = d + slope * qz
        if gp > 0.0:
            v_new = v - g / gp
            if abs(v_new - v) <= tol:
                break           # a converged Newton step: v and its mu, within tol
        else:
            v_new = 0.5 * (lo + hi)
        v_new = _inside(v_new, lo, hi)
        if hi - lo <= tol:
            break
        v = v_new
    return v, mu


HALLEY_ACCEPT = 1e-5
"""A Halley step shorter than HALLEY_ACCEPT |e_star| / D taken where |g g''| / g'^2 is
below CURVATURE_ACCEPT is the last one: the iterate after it is within about
(step g''/g')^2 step <= 1e-13 |e_star| / D of the root (cubic convergence)."""
CURVATURE_ACCEPT = 1e-4


@njit(cache=True, inline="always")
def _single_root(d, qz, friction):
    """True when g(v) = d v + mu(v) q_z - |e_star| of the exponential law has one root
    for every |e_star|: for n <= 1 mu is convex, so g is; for n > 1 when g is increasing,
    d > q_z max(-dmu/dv) = q_z (mu_s - mu_k) (n/v_c) s^((n-1)/n) exp(-s), s = (n-1)/n.
    Otherwise (ill-posed falling friction) the general solve picks the root, as the
    NumPy twin does."""
    n = friction[4]
    if n <= 1.0:
        return True
    s = (n - 1.0) / n
    steepest = (friction[1] - friction[2]) * n / friction[3] * math.exp(
        s * math.log(s) - s)
    return d > qz * steepest


@njit(cache=True)
def _isotropic_exponential(e, d, qz, mu_s, mu_k, v_c, n):
    """Root of g(v) = d v + mu(v) q_z - |e_star| for mu = mu_k + (mu_s - mu_k)
    exp(-(v/v_c)^n) where it is the only root (:func:`_single_root`): Halley's method
    safeguarded by bisection, started from the tangent of g at v = 0+ for n = 1 and from
    ``(|e_star| - mu_s q_z)/d`` otherwise. With ``m = (mu - mu_k) q_z`` and
    ``t = n (v/v_c)^n / v``: g' = d - m t, g'' = m t (n (v/v_c)^n - n + 1) / v, and the
    Halley step is g g' / (g'^2 - g g''/2) (for n = 1 and 2 one exp and one division per
    iteration; other n add a log, an exp and two divisions).

    Returns (v, mu) with mu = (|e_star| - d v) / q_z, so that the pair satisfies the
    force balance d v + mu q_z = |e_star| exactly and mu(v) within the root's error."""
    span = (mu_s - mu_k) * qz                     # (mu_s - mu_k) q_z [Pa]
    lo, hi = 0.0, e / d
    tol = REL_TOL * hi
    accept = HALLEY_ACCEPT * hi
    inv_vc = 1.0 / v_c
    excess = e - mu_s * qz
    slope0 = d - span * inv_vc if n == 1.0 else d
    v = excess / slope0 if slope0 > 0.0 else excess / d
    v = min(max(v, 0.5 * hi * 1e-12), hi)
    for _ in range(MAX_ITER):
        r = v * inv_vc
        if n == 1.0:
            rn = r
            t = inv_vc
            t2 = inv_vc * inv_vc                  # t (n rn - n + 1) / v
        elif n == 2.0:
            rn = r * r
            t = 2.0 * r * inv_vc
            t2 = 2.0 * (2.0 * rn - 1.0) * inv_vc * inv_vc
        else:
            rn = math.exp(n * math.log(r))
            t = n * rn / v
            t2 = t * (n * rn - n + 1.0) / v
        m = span * math.exp(-rn)                  # (mu - mu_k) q_z
        g = d * v + mu_k * qz + m - e
        if g == 0.0:
            break                                 # v is the root
        if g > 0.0:
            hi = v
        else:
            lo = v
        g1 = d - m * t
        gg2 = g * m * t2                          # g g''
        if g1 > 0.0 and abs(gg2) < g1 * g1:
            v_new = v - g * g1 / (g1 * g1 - 0.5 * gg2)
            if abs(v_new - v) <= accept and abs(gg2) <= CURVATURE_ACCEPT * g1 * g1:
                v = min(max(v_new, lo), hi)       # the last step (cubic convergence)
                break
        elif g1 > 0.0:
            v_new = v - g / g1
        else:
            v_new = 0.5 * (lo + hi)
        v_new = _inside(v_new, lo, hi)
        if hi - lo <= tol:
            break
        v = v_new
    return v, (e - d * v) / qz


@njit(cache=True)
def _anisotropic(esx, esy, dx_, dy_, qz, friction):
    """Root of h(v) = sum (e*_i / (D_i v + m))^2 - 1 (decreasing where well-posed)."""
    e = math.sqrt(esx * esx + esy * esy)
    lo, hi = 0.0, e / min(dx_, dy_)
    tol = REL_TOL * hi
    mu_lo, _ = mu_and_slope(1e-300, friction)
    # start from the isotropic estimate with the mean damping
    v = min(max((e - mu_lo * qz) / (0.5 * (dx_ + dy_)), 1e-12 * hi), hi)
    for _ in range(MAX_ITER):
        mu, slope = mu_and_slope(v, friction)
        m = mu * qz
        ax = dx_ * v + m
        ay = dy_ * v + m
        h = (esx / ax) ** 2 + (esy / ay) ** 2 - 1.0
        if h > 0.0:
            lo = v
        else:
            hi = v
        hp = -2.0 * (esx * esx * (dx_ + slope * qz) / ax**3
                     + esy * esy * (dy_ + slope * qz) / ay**3)
        if hp < 0.0:
            v_new = v - h / hp
            if abs(v_new - v) <= tol:
                break           # a converged Newton step: v and its mu, within tol
        else:
            v_new = 0.5 * (lo + hi)
        v_new = _inside(v_new, lo, hi)
        if hi - lo <= tol:
            break
        v = v_new
    return v, mu


@njit(cache=True, inline="always")
def update_bristle(eox, eoy, vsx, vsy, ddx, ddy, h, inv_h, q, kx, ky, cx, cy, mu_bound,
                   friction):
    """One bristle over one step of duration h [s].

    The base slips by ``V_s h`` under the tip and the carcass moves the base by
    ``(ddx, ddy)`` [m]; with the tip held the trial deflection is
    ``e_trial = e_old - V_s h - dd`` and the stuck stress
    ``e_star = K e_trial - C (V_s + dd / h)`` (``inv_h = 1/h``). Sticks while
    ``|e_star| <= mu_bound q``, else slides at the speed of :func:`sliding_speed`.

    Returns ``(ex_new, ey_new, tau_x, tau_y, slides, power)`` with the stress tau [Pa]
    and the frictional power per unit area [W/m^2].
    """
    etx = eox - vsx * h - ddx
    ety = eoy - vsy * h - ddy
    esx = kx * etx - cx * (vsx + ddx * inv_h)
    esy = ky * ety - cy * (vsy + ddy * inv_h)
    bound = mu_bound * q
    if esx * esx + esy * esy <= bound * bound:
        return etx, ety, esx, esy, False, 0.0
    dx_ = kx * h + cx
    dy_ = ky * h + cy
    v, mu = sliding_speed(esx, esy, dx_, dy_, q, friction)
    m = mu * q
    fx_ = 1.0 / (dx_ * v + m)                   # tau / e_star per axis, over m
    fy_ = fx_ if dx_ == dy_ else 1.0 / (dy_ * v + m)
    return (etx - v * h * esx * fx_, ety - v * h * esy * fy_, m * esx * fx_, m * esy * fy_,
            True, m * v)
