"""One replayed step of a steady point's contact patch: the maps of its frictional power
density and of its bristle tips' sliding velocity.

At a rigid carcass's steady state one more step repeats the last one, so the maps of that
step are the point's. The thermal kernel takes the step (with no modes, no shift and no
pressure factor when the setup has no thermal inputs: the rigid kernel's contact law) on
copies of the state, and writes each cell's frictional power density. The tips' sliding
velocity on the road follows from the kinematics of that step, for every friction law:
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
from .binding import (
    BristleState,
    KernelSetup,
    ThermalSetup,
    drive_steps,
    modes_table,
    thermal_compiled,
)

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
    the string: not replayed)."""
    from treadsim_kernels.advance_thermal import patch_power_thermal

    if setup.carcass is not None:
        return None
    thermal_compiled()
    g, th = setup.grid, setup.thermal
    if th is None:
        scalars = np.zeros(L.N_THERMAL)
        scalars[L.TH_WLF_C2] = scalars[L.TH_P_REF] = 1.0     # C1 = 0, n = 0: neither
        th = ThermalSetup(modes=modes_table(np.empty(0), np.empty(0)), thermal=scalars,
                          entry_temperature=293.15)
    n_modes = th.modes.shape[1]
    z = (np.zeros((g.n_y, g.n_x, n_modes)) if state.z is None or state.z.shape[2] != n_modes
         else state.z.copy())
    ex, ey = state.ex.copy(), state.ey.copy()
    power = np.zeros((g.n_y, g.n_x))
    drive = drive_steps(coeffs.c_x, coeffs.c_y, coeffs.spin, dt, 1.0, n_steps=1)
    patch_power_thermal(ex, ey, state.sliding.copy(), z, state.phase, g.x, g.y, setup.qz,
                        g.entry, g.entry_frac, setup.params, setup.friction, th.modes,
                        th.thermal, np.full(g.n_y, th.entry_temperature), drive, power)
    return PatchStep(power=power,
                     tip_velocity=tip_velocity(state, ex, ey, setup, coeffs, dt))


def tip_velocity(before: BristleState, ex_after: FloatArray, ey_after: FloatArray,
                 setup: KernelSetup, coeffs: SlipCoefficients, dt: float) -> FloatArray:
    """The tips' sliding velocity (n_y, n_x, 2) [m/s] in cell order over one step of time
    ``dt`` [s] from the state ``before`` (storage order, phase p) to the deflections
    ``ex_after``, ``ey_after`` (n_y, n_x) [m] the kernel wrote (storage order, phase
    p + 1), at the slip field ``coeffs`` (module docstring); 0 in unloaded cells."""
    g = setup.grid
    cell = np.arange(g.n_x)
    k = (cell + before.phase + 1) % g.n_x                # storage of cell i after the step
    v = np.empty((g.n_y, g.n_x, 2))
    # behind the entry cell: h = dt, x_mid = x_i + dx/2 (the entry cells are redone below)
    v[..., 0] = ex_after[:, k]
    v[..., 0] -= before.ex[:, k]
    v[..., 0] *= 1.0 / dt
    v[..., 0] += (coeffs.c_x + coeffs.spin * g.y)[:, None]
    v[..., 1] = ey_after[:, k]
    v[..., 1] -= before.ey[:, k]
    v[..., 1] *= 1.0 / dt
    v[..., 1] += coeffs.c_y - coeffs.spin * (g.x + 0.5 * setup.params[L.P_DX])
    # the bristle entering row j in cell entry[j]: e_old = 0, h = f_j dt
    rows = np.flatnonzero((g.entry >= 0) & (g.entry < g.n_x))
    i = g.entry[rows]
    f = g.entry_frac[rows]
    v[rows, i, 0] = (coeffs.c_x + coeffs.spin * g.y[rows]) + ex_after[rows, k[i]] / (f * dt)
    v[rows, i, 1] = (coeffs.c_y - coeffs.spin * (g.x[i] + 0.5 * f * setup.params[L.P_DX])
                     + ey_after[rows, k[i]] / (f * dt))
    v[(setup.qz <= 0.0) | (cell[None, :] > g.entry[:, None])] = 0.0
    return v
