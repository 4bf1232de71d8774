"""Packing the bristle solver's inputs into the kernels' arrays
(``treadsim_kernels.layout``): the friction law (with a fixed temperature's WLF shift),
the elastic carcass and the per-step ``drive``; and the law's slope as the kernels
evaluate it. Part of the binding (:mod:`.binding`, which re-exports these names)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from treadsim_kernels import layout as L

from ...carcass import MAX_ITER as MAX_CARCASS_ITER
from ...carcass import TOLERANCE as CARCASS_TOLERANCE
from ...carcass import CarcassParameters
from ...scenario_schema import Friction

__all__ = ["pack_friction", "fixed_shift", "restick_value", "friction_slope", "pack_carcass",
           "drive_steps"]

FloatArray = NDArray[np.float64]


def pack_friction(friction: Friction, shift: float = 1.0) -> FloatArray:
    """The friction law as the kernels' packed array (``treadsim_kernels.layout``).

    ``shift`` is the WLF factor a_T [-] of a fixed temperature: the law is packed as
    ``mu_law(a_T v)`` (a speed parameter divided by a_T; exact for a_T = 1)."""
    packed = _pack_law(friction)
    if shift != 1.0:
        from treadsim_kernels.thermal_friction import shifted_law

        out = np.empty_like(packed)
        shifted_law(packed, shift, 1.0, out)
        packed = out
    return packed


def fixed_shift(friction: Friction, temperature: float | None = None) -> float:
    """a_T [-] at ``temperature`` [K] (default ``friction.evaluation_temperature``); 1
    without a reference temperature."""
    if friction.reference_temperature is None:
        return 1.0
    from treadsim_kernels.numpy_twin_master_curve import wlf_log10_shift_numpy

    at = friction.evaluation_temperature if temperature is None else temperature
    log10 = float(wlf_log10_shift_numpy(at,
                                        friction.reference_temperature, friction.wlf_c1,
                                        friction.wlf_c2))
    return 1.0 if log10 == 0.0 else 10.0 ** log10


def _pack_law(friction: Friction) -> FloatArray:
    law = friction.law
    if law == "grosch":
        return np.array([L.F_GROSCH, friction.mu_0, friction.mu_peak, friction.v_peak,
                         friction.width], dtype=np.float64)
    if law == "coulomb":
        return np.array([L.F_COULOMB, friction.mu], dtype=np.float64)
    if law == "static-kinetic":
        return np.array([L.F_STATIC_KINETIC, friction.mu_static, friction.mu_kinetic])
    if law == "exponential":
        n = 1.0 if friction.exponent is None else friction.exponent
        return np.array([L.F_EXPONENTIAL, friction.mu_static, friction.mu_kinetic,
                         friction.v_c, n], dtype=np.float64)
    if law == "treadsim":
        return np.array([L.F_TREADSIM, friction.mu0, friction.a_mu], dtype=np.float64)
    speeds, mus = np.asarray(friction.speed), np.asarray(friction.mu)
    return np.concatenate([[L.F_TABLE, len(speeds)], speeds, mus]).astype(np.float64)


def restick_value(friction: Friction) -> float:
    """mu(0+): the bound below which a sliding bristle sticks again."""
    if friction.law == "static-kinetic":
        return float(friction.mu_kinetic)  # type: ignore[arg-type]
    return friction.static_value


def friction_slope(speed: FloatArray, friction: Friction,
                   temperature: float | None = None) -> FloatArray:
    """``dmu/dv`` [s/m] of the law at sliding speeds ``speed`` [m/s] (same shape), as the
    kernels evaluate it (their NumPy twin): the law packed with its WLF shift at
    ``temperature`` [K] (default ``friction.evaluation_temperature``, as
    :func:`point_setup` packs it without ``[thermal]``)."""
    from treadsim_kernels.numpy_twin import mu_and_slope_numpy

    shift = fixed_shift(friction, temperature)
    _, slope = mu_and_slope_numpy(speed, pack_friction(friction, shift))
    return slope


def pack_carcass(carcass: CarcassParameters) -> FloatArray:
    """The carcass as the elastic kernel's packed array (N_CARCASS,), with the iteration
    controls of :mod:`treadsim.carcass`."""
    out = np.zeros(L.N_CARCASS)
    for index, value in ((L.C_KX, carcass.c_x), (L.C_KY, carcass.c_y),
                         (L.C_KPSI, carcass.c_psi), (L.C_DX, carcass.d_x),
                         (L.C_DY, carcass.d_y), (L.C_DPSI, carcass.d_psi),
                         (L.C_TENSION, carcass.tension), (L.C_FOUNDATION, carcass.foundation)):
        out[index] = value
    out[L.C_TOL] = CARCASS_TOLERANCE
    out[L.C_MAX_ITER] = MAX_CARCASS_ITER
    return out


def drive_steps(c_x: FloatArray | float, c_y: FloatArray | float, spin: FloatArray | float,
                dt: FloatArray | float, load_scale: FloatArray | float,
                n_steps: int | None = None) -> FloatArray:
    """The kernels' ``drive`` (n_steps, N_DRIVE): slip field ``V_s = (c_x + spin y,
    c_y - spin x)`` [m/s, rad/s], time step ``dt`` [s] and the factor on q_z of each
    step; arrays of length n_steps, or scalars repeated ``n_steps`` times."""
    if n_steps is None:
        n_steps = len(np.atleast_1d(c_x))
    drive = np.empty((n_steps, L.N_DRIVE))
    drive[:, L.D_CX], drive[:, L.D_CY], drive[:, L.D_SPIN] = c_x, c_y, spin
    drive[:, L.D_DT], drive[:, L.D_QSCALE] = dt, load_scale
    return drive
