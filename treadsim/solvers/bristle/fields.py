"""Contact-patch field capture: a handler the drivers call after each solved point.

The drivers own the loop; when a test asks for ``fields = true`` they hand each point's
state to :meth:`FieldStore.store`, and :meth:`FieldStore.result` gives the
:class:`~treadsim.result.ContactFields` of the points stored, in cell order.

Besides the deflections, stick and pressure of every point, a steady point on a rigid
carcass (given its time step) gets the maps of its frictional power density
``p = mu q_z v`` [W/m^2] and of its bristle tips' sliding velocity [m/s]
(:func:`~.patch_step.patch_step`), and with ``[wear]`` the map of its wear rate, the
depth abraded per second [m/s] = [m^3/(m^2 s)] (:func:`wear_rate`); with ``[thermal]``
the bristle-tip temperature [K].
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...result import ContactFields
from ...scenario_thermal import Wear
from ...slip_field import SlipCoefficients
from .binding import BristleState, KernelSetup, tip_temperatures
from .patch_step import patch_step

__all__ = ["FieldStore", "wear_rate"]

FloatArray = NDArray[np.float64]


def wear_rate(power: FloatArray, wear: Wear, dt: float, cell_area: float) -> FloatArray:
    """Depth abraded per second in each cell [m/s] from the power density map ``power``
    (n_y, n_x) [W/m^2] of a steady point with time step ``dt`` [s] and cell area [m^2].

    ``A p`` for the proportional law (A = ``abradability`` [m^3/(N m)]); with an energy
    exponent n, ``A p (w_j / w_ref)^(n - 1)`` with ``w_j = P_j dt / dA`` the work per
    area of a bristle of row j over its pass (P_j the row's power [W]), so that each row
    wears as ``rows_abrasion_rate`` says (``docs/physics.md``, Sect. 8.4): the map
    integrated over the patch is the point's ``abrasion_rate`` [m^3/m] times the rolling
    speed dx/dt."""
    rate = wear.abradability * power
    if wear.energy_exponent == 1.0:
        return rate
    w_ref = wear.reference_work_per_area
    work = power.sum(axis=1) * dt               # P_j dt / dA, with P_j = sum_i p dA
    factor = (work / w_ref) ** (wear.energy_exponent - 1.0)    # type: ignore[operator]
    return rate * np.where(work > 0.0, factor, 0.0)[:, None]


class FieldStore:
    """Collects the contact-patch fields of up to ``n`` points of an n_y x n_x grid;
    ``wear`` (the scenario's ``[wear]``, or None) adds the wear-rate map."""

    def __init__(self, n: int, n_y: int, n_x: int, wear: Wear | None = None) -> None:
        shape = (n, n_y, n_x)
        self.x = np.zeros((n, n_x))
        self.y = np.zeros((n, n_y))
        self.arrays = {k: np.zeros(shape) for k in ("ex", "ey", "qz", "vsx", "vsy", "limit")}
        self.stick = np.zeros(shape, dtype=bool)
        self.wear = wear
        self.optional: dict[str, FloatArray] = {}

    def _keep(self, name: str, p: int, values: FloatArray) -> None:
        """Point p's map of the optional field ``name`` (NaN at the points without one)."""
        if name not in self.optional:
            self.optional[name] = np.full(self.stick.shape, np.nan)
        self.optional[name][p] = values

    def store(self, p: int, state: BristleState, setup: KernelSetup,
              coeffs: SlipCoefficients, dt: float | None = None) -> None:
        """Keep point ``p``: deflections, stick, pressure, base slip and friction bound;
        the tip temperatures with a thermal state; and, given the steady point's time
        step ``dt`` [s], its power density, tip sliding velocity (and wear-rate) maps."""
        g = setup.grid
        idx = state.cells()
        loaded = setup.qz > 0.0
        self.x[p], self.y[p] = g.x, g.y
        self.arrays["ex"][p] = state.ex[:, idx]
        self.arrays["ey"][p] = state.ey[:, idx]
        self.arrays["qz"][p] = setup.qz
        vs = coeffs.at(g.x[None, :], g.y[:, None])
        self.arrays["vsx"][p], self.arrays["vsy"][p] = vs[..., 0], vs[..., 1]
        self.arrays["limit"][p] = setup.mu0 * setup.qz / setup.k_y
        self.stick[p] = loaded & (state.sliding[:, idx] == 0)
        tips = tip_temperatures(state, setup)
        if tips is not None:
            self._keep("temperature", p, np.where(loaded, tips,
                                                  setup.thermal.entry_temperature))
        if dt is None or not np.isfinite(dt) or dt <= 0.0:
            return
        replay = patch_step(state, setup, coeffs, dt)
        if replay is None:
            return
        power = replay.power
        self._keep("frictional_power_density", p, power)
        self._keep("tip_vx", p, replay.tip_velocity[..., 0])
        self._keep("tip_vy", p, replay.tip_velocity[..., 1])
        if self.wear is not None:
            self._keep("wear_rate", p, wear_rate(power, self.wear, dt, g.cell_area))

    def result(self, n: int) -> ContactFields:
        """The fields of the first ``n`` points."""
        a = {k: v[:n] for k, v in self.arrays.items()}
        return ContactFields(x=self.x[:n], y=self.y[:n], stick=self.stick[:n], **a,
                             **{k: v[:n] for k, v in self.optional.items()})
