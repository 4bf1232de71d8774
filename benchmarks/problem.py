"""The benchmark problem: plain kernel inputs for a realistic LAT100 operating point.

Compound A's Grosch wheel (seed Table 2, as ``scenarios/lat100_compound_A.toml``):
k_b = 7.6 N/mm^2 over 2b = 18 mm, i.e. k = 4.22e8 N/m^3 per unit area, a = 3.7 mm,
b = 9 mm, parabolic pressure along x normalised to F_z = 65 N, disk speed 3.7 km/h on a
100 mm track, slip angle 10 deg, slip ratio 0 (V_r = V cos alpha). At 10 deg about a
third of the contact sticks (front) and the rest slides, so both branches of the
contact law run.

The exponential law is the one of ``treadsim validate`` (mu_s 1.2, mu_k 0.6,
v_c 0.5 m/s, n = 1) with Kelvin-Voigt damping from a loss factor 0.3 at 10 Hz,
c = eta k / (2 pi f) = 2.0e6 N s/m^3: about twice the well-posedness bound
q_z,max max(-dmu/dv) = 8.8e5, so the sliding state is unique on every grid.

The inputs are built here with NumPy (the same formulas as ``treadsim/grid.py`` and
``treadsim/slip_field.py``), so the benchmark depends only on the kernel signature and
``treadsim_kernels.layout``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from treadsim_kernels import layout as L

A = 3.7e-3            # half length [m]
B = 9.0e-3            # half width [m]
KB = 7.6e6            # stiffness per unit length [N/m^2]
K = KB / (2.0 * B)    # stiffness per unit area [N/m^3] = 4.22e8
FZ = 65.0             # load [N]
SPEED = 3.7 / 3.6     # disk surface speed at the contact centre [m/s]
TRACK_RADIUS = 0.100  # [m]
SLIP_ANGLE = math.radians(10.0)
MU = 1.2
EXPONENTIAL = (1.2, 0.6, 0.5, 1.0)   # mu_s, mu_k, v_c [m/s], n
LOSS_FACTOR, LOSS_FREQUENCY = 0.3, 10.0
LAWS = ("coulomb", "exponential")


@dataclass
class Problem:
    """Kernel arguments (without the state) of one benchmark case."""

    law: str
    nx: int
    ny: int
    steps: int
    x: np.ndarray
    y: np.ndarray
    qz: np.ndarray
    entry: np.ndarray
    entry_frac: np.ndarray
    params: np.ndarray
    friction: np.ndarray
    drive: np.ndarray

    @property
    def updates(self) -> int:
        """Bristle updates of one call: nx * ny * steps."""
        return self.nx * self.ny * self.steps

    def subset(self, rows: np.ndarray) -> Problem:
        """The same problem on a subset of the rows (rows are independent: rigid carcass)."""
        rows = np.asarray(rows, dtype=np.int64)
        return Problem(self.law, self.nx, len(rows), self.steps, self.x, self.y[rows].copy(),
                       self.qz[rows].copy(), self.entry[rows].copy(),
                       self.entry_frac[rows].copy(), self.params, self.friction, self.drive)

    def fresh_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Undeformed, stuck bristles (ex, ey, sliding)."""
        shape = (self.ny, self.nx)
        return np.zeros(shape), np.zeros(shape), np.zeros(shape, dtype=np.uint8)

    def outputs(self, steps: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Scratch ``row_out`` and ``out`` for ``steps`` steps (default: all)."""
        n = self.steps if steps is None else steps
        return np.empty((n, self.ny, L.N_OUT)), np.empty((n, L.N_OUT))

    def call(self, kernel, state, phase: int = 0, drive: np.ndarray | None = None) -> np.ndarray:
        """Run ``kernel`` on ``state`` (updated in place) from ``phase``; returns ``out``."""
        drive = self.drive if drive is None else drive
        row_out, out = self.outputs(drive.shape[0])
        ex, ey, sliding = state
        kernel(ex, ey, sliding, phase, self.x, self.y, self.qz, self.entry, self.entry_frac,
               self.params, self.friction, drive, row_out, out)
        return out


def spread_rows(ny: int, count: int) -> np.ndarray:
    """``count`` row indices spread evenly over 0..ny-1 (all rows if count >= ny)."""
    if count >= ny:
        return np.arange(ny)
    return np.unique(np.round(np.linspace(0, ny - 1, count)).astype(np.int64))


def damping_per_area() -> float:
    """Kelvin-Voigt damping c = eta k / (2 pi f) [N s/m^3]."""
    return LOSS_FACTOR * K / (2.0 * math.pi * LOSS_FREQUENCY)


def make_problem(law: str, nx: int, ny: int, passes: float = 2.0) -> Problem:
    """The compound-A LAT100 point on an nx x ny grid, ``passes`` contact passes of steps."""
    if law not in LAWS:
        raise ValueError(f"law must be one of {LAWS}, got {law!r}")
    dx, dy = 2.0 * A / nx, 2.0 * B / ny
    x = -A + (np.arange(nx) + 0.5) * dx
    y = -B + (np.arange(ny) + 0.5) * dy
    shape = np.broadcast_to(1.0 - (x / A) ** 2, (ny, nx)).copy()   # parabolic, rectangle
    qz = shape * (FZ / (shape.sum() * dx * dy))
    entry = np.full(ny, nx - 1, dtype=np.int64)
    entry_frac = np.full(ny, (A - x[-1]) / dx)                      # 0.5
    c = damping_per_area() if law == "exponential" else 0.0
    params = np.zeros(L.N_PARAMS)
    params[L.P_KX] = params[L.P_KY] = K
    params[L.P_CX] = params[L.P_CY] = c
    params[L.P_DX], params[L.P_DA] = dx, dx * dy
    if law == "coulomb":
        friction = np.array([L.F_COULOMB, MU])
        params[L.P_MU_STICK] = params[L.P_MU_RESTICK] = MU
    else:
        friction = np.array([L.F_EXPONENTIAL, *EXPONENTIAL])
        params[L.P_MU_STICK] = params[L.P_MU_RESTICK] = EXPONENTIAL[0]
    v_r = SPEED * math.cos(SLIP_ANGLE)                              # slip ratio 0
    steps = max(1, int(round(passes * nx)))
    drive = np.empty((steps, L.N_DRIVE))
    drive[:, L.D_CX] = SPEED * math.cos(SLIP_ANGLE) - v_r
    drive[:, L.D_CY] = -SPEED * math.sin(SLIP_ANGLE)
    drive[:, L.D_SPIN] = -SPEED / TRACK_RADIUS                      # disk centre on the left
    drive[:, L.D_DT] = dx / v_r
    drive[:, L.D_QSCALE] = 1.0
    return Problem(law, nx, ny, steps, x, y, qz, entry, entry_frac, params, friction, drive)


def well_posedness_margin(problem: Problem) -> float:
    """(min D) / (q_z,max max(-dmu/dv)) of the exponential case (inf for coulomb)."""
    if problem.law != "exponential":
        return math.inf
    mu_s, mu_k, v_c, _ = EXPONENTIAL
    d_min = K * problem.drive[0, L.D_DT] * problem.entry_frac[0] + damping_per_area()
    return d_min / (problem.qz.max() * (mu_s - mu_k) / v_c)
