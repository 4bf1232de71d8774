"""Advance the bristle grid of a rigid carcass by many steps (Numba, rows in parallel).

Equations in ``docs/physics.md`` ("The bristle grid"); array layouts in
:mod:`treadsim_kernels.layout`. With a rigid carcass the rows do not interact, so each
row runs all its steps on its own thread and writes its per-step sums to ``row_out``;
the totals are reduced over rows in the fixed order 0..n_y-1, so results are bitwise
identical run to run for any thread count.

Arguments of :func:`advance_rigid` (all float64 unless noted):

  ex, ey      (n_y, n_x)  deflections [m], ring buffer, updated in place
  sliding     (n_y, n_x)  uint8, 1 = sliding, updated in place
  phase       int         ring-buffer phase at entry (cell i <-> (i + phase) % n_x)
  x           (n_x,)      cell centres [m]
  y           (n_y,)      row centres [m]
  qz          (n_y, n_x)  vertical pressure [Pa]; 0 outside the contact
  entry       (n_y,)      int64, cell where bristles of the row enter the contact
  entry_frac  (n_y,)      share of a step the entering bristle travels in the contact
  params      (N_PARAMS,) see layout
  friction    (>= 2,)     packed friction law, see layout
  drive       (n_steps, N_DRIVE)
  row_out     (n_steps, n_y, N_OUT) scratch, overwritten
  out         (n_steps, N_OUT)      totals after each step, overwritten
"""

from numba import njit, prange

from .contact import update_bristle
from .layout import (
    D_CX,
    D_CY,
    D_DT,
    D_QSCALE,
    D_SPIN,
    N_OUT,
    O_FX,
    O_FY,
    O_LOADED_AREA,
    O_MZ,
    O_POWER,
    O_STICK_AREA,
    P_CX,
    P_CY,
    P_DA,
    P_DX,
    P_KX,
    P_KY,
    P_MU_RESTICK,
    P_MU_STICK,
)


@njit(cache=True, parallel=True)
def advance_rigid(ex, ey, sliding, phase, x, y, qz, entry, entry_frac, params, friction,
                  drive, row_out, out):
    n_y, n_x = ex.shape
    n_steps = drive.shape[0]
    for j in prange(n_y):
        _advance_row(j, ex, ey, sliding, phase, x, y[j], qz, entry[j], entry_frac[j], params,
                     friction, drive, row_out)
    for n in range(n_steps):
        for c in range(N_OUT):
            total = 0.0
            for j in range(n_y):
                total += row_out[n, j, c]
            out[n, c] = total


@njit(cache=True)
def _advance_row(j, ex, ey, sliding, phase, x, yj, qz, entry_j, frac_j, params, friction,
                 drive, row_out):
    n_x = ex.shape[1]
    kx, ky, cx, cy = params[P_KX], params[P_KY], params[P_CX], params[P_CY]
    dxc, da = params[P_DX], params[P_DA]
    mu_stick, mu_restick = params[P_MU_STICK], params[P_MU_RESTICK]
    for n in range(drive.shape[0]):
        c_x, c_y, spin, dt = drive[n, D_CX], drive[n, D_CY], drive[n, D_SPIN], drive[n, D_DT]
        qscale = drive[n, D_QSCALE]
        vsx = c_x + spin * yj              # x part of the slip field, the same along the row
        k0 = (phase + n + 1) % n_x         # ring-buffer phase after this step's transport
        fx = fy = mz = stick = loaded = power = 0.0
        for i in range(n_x):
            k = i + k0
            if k >= n_x:
                k -= n_x
            q = qz[j, i] * qscale
            if q <= 0.0 or i > entry_j:
                ex[j, k] = 0.0
                ey[j, k] = 0.0
                sliding[j, k] = 0
                continue
            if i == entry_j:               # a bristle entering the contact this step
                eox = 0.0
                eoy = 0.0
                was_sliding = False
                h = frac_j * dt
                xm = x[i] + 0.5 * frac_j * dxc
            else:
                eox = ex[j, k]
                eoy = ey[j, k]
                was_sliding = sliding[j, k] == 1
                h = dt
                xm = x[i] + 0.5 * dxc
            vsy = c_y - spin * xm
            loaded += 1.0
            enx, eny, tx, ty, slides, pw = update_bristle(
                eox, eoy, vsx, vsy, 0.0, 0.0, h, 0.0, q, kx, ky, cx, cy,
                mu_restick if was_sliding else mu_stick, friction)
            ex[j, k] = enx
            ey[j, k] = eny
            if slides:
                sliding[j, k] = 1
                power += pw
            else:
                sliding[j, k] = 0
                stick += 1.0
            fx += tx
            fy += ty
            mz += x[i] * ty - yj * tx
        row_out[n, j, O_FX] = fx * da
        row_out[n, j, O_FY] = fy * da
        row_out[n, j, O_MZ] = mz * da
        row_out[n, j, O_STICK_AREA] = stick * da
        row_out[n, j, O_LOADED_AREA] = loaded * da
        row_out[n, j, O_POWER] = power * da
