"""One replayed step of a steady point's contact patch: the maps of its frictional power
density and of its bristle tips' sliding velocity.

At a rigid carcass's steady state one more step repeats the last one, so the maps of that
step are the point's. The step is taken on copies of the state by the solver's rigid
kernel, or with ``[thermal]`` by the thermal kernel, which also writes each cell's
frictional power density (:func:`patch_step`). The tips' sliding velocity on the road
follows from the kinematics of that step, for every friction law:
a bristle whose base slips at ``V_s`` and whose deflection goes from ``e_old`` to
``e_new`` over its time ``h`` in the step has its tip moving at

    v_t = V_s(x_mid) + (e_new - e_old) / h    [m/s]

(the kernels' trial deflection is ``e_old - V_s h``: a sticking tip has ``v_t = 0``).
Behind the entry cell ``h = dt`` and ``x_mid = x_i + dx / 2`` (the bristle comes from
cell i + 1); the bristle entering in cell i has ``e_old = 0``, ``h = f dt`` and ``x_mid =
x_i + f dx / 2`` with f its row's entry share (``docs/physics.md``, "The bristle grid").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from treadsim_kernels import layout as L

from ...slip_field import SlipCoefficients
from .binding import BristleState, KernelSetup, drive_steps, thermal_compiled
from .rigid_points import run_rows

__all__ = ["PatchStep", "patch_step", "tip_velocity"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PatchStep:
    """Maps of one replayed step, in cell order: ``power`` (n_y, n_x) frictional power per
    unit area [W/m^2] (0 where a bristle sticks or is unloaded) and ``tip_velocity``
    (n_y, n_x, 2) the tips' sliding velocity on the road [m/s] (0 unloaded; rounding of
    the base slip, ~1e-13 of it, where a tip sticks)."""

    power: FloatArray
    tip_velocity: FloatArray


def patch_step(state: BristleState, setup: KernelSetup, coeffs: SlipCoefficients,
               dt: float) -> PatchStep | None:
    """The maps of one more step of time ``dt`` [s] at the slip field ``coeffs`` from
    ``state``, which is left unchanged. None for an elastic carcass (its base moves with
    the string: not replayed).

    With ``[thermal]`` the thermal kernel takes the step (its friction depends on the
    tips' heat states) and writes the power density; without, the solver's own rigid
    kernel takes it (no other kernel to compile) and the power density is the friction
    stress times the sliding velocity, ``p = -tau . w`` with ``tau = K e_new + C (e_new -
    e_old) / h`` (the massless tip: friction balances the bristle's force), which is
    ``mu(|w|) q_z |w|`` for every law."""
    if setup.carcass is not None:
        return None
    g = setup.grid
    drive = drive_steps(coeffs.c_x, coeffs.c_y, coeffs.spin, dt, 1.0, n_steps=1)
    ex, ey, sliding = state.ex.copy(), state.ey.copy(), state.sliding.copy()
    if setup.thermal is not None:
        power = _thermal_power(state, setup, drive, ex, ey, sliding)
        return PatchStep(power=power,
                         tip_velocity=tip_velocity(state, ex, ey, setup, coeffs, dt))
    run_rows(ex, ey, sliding, state.phase, g.x, g.y, setup.qz, g.entry, g.entry_frac,
             setup.params, setup.friction, drive, np.empty((1, g.n_y, L.N_OUT)),
             np.empty((1, L.N_OUT)))
    e_x, e_y, rate_x, rate_y = _step_cells(state, ex, ey, setup, dt)
    w = _velocity(rate_x, rate_y, setup, coeffs)
    prm = setup.params
    power = -((prm[L.P_KX] * e_x + prm[L.P_CX] * rate_x) * w[..., 0]
              + (prm[L.P_KY] * e_y + prm[L.P_CY] * rate_y) * w[..., 1])
    power[sliding[:, (np.arange(g.n_x) + state.phase + 1) % g.n_x] == 0] = 0.0   # stuck
    return PatchStep(power=power, tip_velocity=w)


def _thermal_power(state: BristleState, setup: KernelSetup, drive: FloatArray,
                   ex: FloatArray, ey: FloatArray, sliding: NDArray[np.uint8]) -> FloatArray:
    """The thermal kernel's step from ``state`` into ``ex``, ``ey``, ``sliding`` (copies);
    the power density it writes [W/m^2], (n_y, n_x) in cell order."""
    from treadsim_kernels.advance_thermal import patch_power_thermal

    thermal_compiled()
    g, th = setup.grid, setup.thermal
    assert th is not None
    n_modes = th.modes.shape[1]
    z = (np.zeros((g.n_y, g.n_x, n_modes)) if state.z is None or state.z.shape[2] != n_modes
         else state.z.copy())
    power = np.zeros((g.n_y, g.n_x))
    patch_power_thermal(ex, ey, sliding, z, state.phase, g.x, g.y, setup.qz, g.entry,
                        g.entry_frac, setup.params, setup.friction, th.modes, th.thermal,
                        np.full(g.n_y, th.entry_temperature), drive, power)
    return power


def tip_velocity(before: BristleState, ex_after: FloatArray, ey_after: FloatArray,
                 setup: KernelSetup, coeffs: SlipCoefficients, dt: float) -> FloatArray:
    """The tips' sliding velocity (n_y, n_x, 2) [m/s] in cell order over one step of time
    ``dt`` [s] from the state ``before`` (storage order, phase p) to the deflections
    ``ex_after``, ``ey_after`` (n_y, n_x) [m] the kernel wrote (storage order, phase
    p + 1), at the slip field ``coeffs`` (module docstring); 0 in unloaded cells."""
    _, _, rate_x, rate_y = _step_cells(before, ex_after, ey_after, setup, dt)
    return _velocity(rate_x, rate_y, setup, coeffs)


def _entering(setup: KernelSetup) -> tuple[NDArray[np.int64], NDArray[np.int64], FloatArray]:
    """The rows with a bristle entering the contact, its cells and their shares of a step
    (a share of 0 is not built: ``grid.py`` uses a strict ``<``)."""
    g = setup.grid
    rows = np.flatnonzero((g.entry >= 0) & (g.entry < g.n_x) & (g.entry_frac > 0.0))
    return rows, g.entry[rows], g.entry_frac[rows]


def _unloaded(setup: KernelSetup) -> NDArray[np.bool_]:
    """Cells (n_y, n_x) without a bristle in contact: no pressure, or ahead of the entry."""
    g = setup.grid
    return (setup.qz <= 0.0) | (np.arange(g.n_x)[None, :] > g.entry[:, None])


def _step_cells(before: BristleState, ex_after: FloatArray, ey_after: FloatArray,
                setup: KernelSetup, dt: float
                ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(e_new,x, e_new,y, (e_new,x - e_old,x) / h, (e_new,y - e_old,y) / h)`` of every
    cell (n_y, n_x) in cell order [m, m/s] (module docstring: h = dt, or f_j dt and
    e_old = 0 for the entering bristle); 0 in unloaded cells."""
    g = setup.grid
    k = (np.arange(g.n_x) + before.phase + 1) % g.n_x    # storage of cell i after the step
    e_x, e_y = ex_after[:, k], ey_after[:, k]
    rate_x = (e_x - before.ex[:, k]) * (1.0 / dt)
    rate_y = (e_y - before.ey[:, k]) * (1.0 / dt)
    rows, i, share = _entering(setup)
    rate_x[rows, i] = e_x[rows, i] / (share * dt)
    rate_y[rows, i] = e_y[rows, i] / (share * dt)
    unloaded = _unloaded(setup)
    for a in (e_x, e_y, rate_x, rate_y):
        a[unloaded] = 0.0
    return e_x, e_y, rate_x, rate_y


def _velocity(rate_x: FloatArray, rate_y: FloatArray, setup: KernelSetup,
              coeffs: SlipCoefficients) -> FloatArray:
    """``w = V_s(x_mid, y_j) + (e_new - e_old) / h`` (n_y, n_x, 2) [m/s] from the rates of
    :func:`_step_cells`; 0 in unloaded cells."""
    g = setup.grid
    x_mid = np.broadcast_to(g.x + 0.5 * setup.params[L.P_DX], (g.n_y, g.n_x)).copy()
    rows, i, share = _entering(setup)
    x_mid[rows, i] = g.x[i] + 0.5 * setup.params[L.P_DX] * share
    v = np.empty((g.n_y, g.n_x, 2))
    v[..., 0] = (coeffs.c_x + coeffs.spin * g.y)[:, None] + rate_x
    v[..., 1] = coeffs.c_y - coeffs.spin * x_mid + rate_y
    v[_unloaded(setup)] = 0.0
    return v
