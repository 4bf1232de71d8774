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
  entry       (n_y,)      int64, cell where bristles of the row enter the contact (-1:
                          the row has none in contact; n_x or more: none enters, all n_x
                          cells are behind the entry, as in the NumPy twin)
  entry_frac  (n_y,)      share of a step the entering bristle travels in the contact
  params      (N_PARAMS,) see layout
  friction    (>= 2,)     packed friction law, see layout
  drive       (n_steps, N_DRIVE)
  row_out     (n_steps, n_y, N_OUT) scratch, overwritten
  out         (n_steps, N_OUT)      totals after each step, overwritten
"""

import numpy as np
from numba import njit, prange

from .borrow import borrowed
from .contact import sliding_speed, update_bristle
from .layout import (
    D_CX,
    D_CY,
    D_DT,
    D_QSCALE,
    D_SPIN,
    F_EXPONENTIAL,
    P_CX,
    P_CY,
    P_DA,
    P_DX,
    P_KX,
    P_KY,
    P_MU_RESTICK,
    P_MU_STICK,
)
from .row_pieces import (
    clear_front,
    clear_state,
    entering_path,
    is_radial_return,
    radial_entry,
    radial_run,
    ring_run,
    sliding_coefficient,
    sliding_update,
    store_row,
    sum_rows,
    trial_stress,
)
from .sliding_lockstep import (
    gather_sliding,
    lockstep_scratch,
    scatter_sliding,
    solve_gathered,
)


@njit(cache=True, parallel=True)
def advance_rigid(ex, ey, sliding, phase, x, y, qz, entry, entry_frac, params, friction,
                  drive, row_out, out):
    n_y, n_x = ex.shape
    fast = is_radial_return(params, friction)
    mu_slide = sliding_coefficient(friction) if fast else 0.0
    isotropic = params[P_KX] == params[P_KY] and params[P_CX] == params[P_CY]
    path = PATH_COULOMB if fast else PATH_ISOTROPIC if isotropic else PATH_GENERAL
    parallel = n_y * n_x >= PARALLEL_MIN_CELLS and n_y > 1
    chunks = row_chunks(n_y, n_x, path)
    if parallel:
        for b in prange(chunks):
            _rows((b * n_y) // chunks, ((b + 1) * n_y) // chunks, path, ex, ey, sliding,
                  phase, x, y, qz, entry, entry_frac, params, friction, mu_slide, drive,
                  row_out)
    else:   # small grids: starting threads costs more than it saves (and worse when busy)
        for b in range(chunks):
            _rows((b * n_y) // chunks, ((b + 1) * n_y) // chunks, path, ex, ey, sliding,
                  phase, x, y, qz, entry, entry_frac, params, friction, mu_slide, drive,
                  row_out)
    sum_rows(row_out, out, 0)


PARALLEL_MIN_CELLS = 4000
"""Grids with fewer bristles run their rows on one thread."""

PATH_GENERAL, PATH_ISOTROPIC, PATH_COULOMB = 0, 1, 2
"""Row loops: any law and anisotropy; K_x = K_y and C_x = C_y; and in addition a sliding
coefficient independent of speed with no damping (radial return)."""


@njit(cache=True, inline="always")
def row_chunks(n_y, n_x, path):
    """Chunks of consecutive rows that :func:`advance_rigid` runs as one unit: every row
    on its own, except on the isotropic path, whose rows go in blocks
    (:func:`block_rows`), their number rounded up to a multiple of :data:`CHUNK_MULTIPLE`
    (equal shares for 1, 2 or 4 threads). Results do not depend on it. (The thread count
    is not read here: ``numba.get_num_threads`` in compiled code stops it caching.)"""
    if path != PATH_ISOTROPIC:
        return n_y
    chunks = -(-n_y // block_rows(n_x))
    return min(n_y, -(-chunks // CHUNK_MULTIPLE) * CHUNK_MULTIPLE)


CHUNK_MULTIPLE = 4
""":func:`row_chunks` makes a multiple of this many chunks."""


@njit(cache=True, inline="always")
def _rows(j0, j1, path, ex, ey, sliding, phase, x, y, qz, entry, entry_frac, params,
          friction, mu_slide, drive, row_out):
    if path == PATH_ISOTROPIC:
        _advance_rows_isotropic(j0, j1, ex, ey, sliding, phase, x, y, qz, entry, entry_frac,
                                params, friction, drive, row_out)
        return
    for j in range(j0, j1):
        if path == PATH_COULOMB:
            _advance_row_coulomb(j, ex, ey, sliding, phase, x, y[j], qz, entry[j],
                                 entry_frac[j], params, mu_slide, drive, row_out)
        else:
            _advance_row(j, ex, ey, sliding, phase, x, y[j], qz, entry[j], entry_frac[j],
                         params, friction, drive, row_out)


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
                h, xm = entering_path(frac_j, dt, x[i], dxc)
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
        store_row(row_out, n, j, fx, fy, mz, stick, loaded, power, da)


@njit(cache=True, error_model="numpy", fastmath={"reassoc", "contract", "nsz", "arcp"})
def _advance_row_coulomb(j, ex, ey, sliding, phase, x, yj, qz, entry_j, frac_j, params,
                         mu_slide, drive, row_out):
    """:func:`_advance_row` for a sliding coefficient independent of speed (coulomb,
    static-kinetic), isotropic stiffness and no damping: the sliding bristle is the radial
    return ``e = e_trial mu q / (k |e_trial|)``, ``v = (|e_trial| - mu q / k) / dt``.
    The cells behind the entry cell run branch-free over 1-D views of the row's storage
    (:func:`row_pieces.radial_run`), so the loop vectorises with contiguous loads on
    either path (rows in parallel or not); the sums may be reassociated (results differ
    from :func:`_advance_row` by rounding)."""
    n_x = ex.shape[1]
    k, dxc, da = params[P_KY], params[P_DX], params[P_DA]
    inv_k = 1.0 / k
    mu_stick, mu_restick = params[P_MU_STICK], params[P_MU_RESTICK]
    ex_j, ey_j, sl_j, q_j = ex[j], ey[j], sliding[j], qz[j]
    for n in range(drive.shape[0]):
        c_x, c_y, spin, dt = drive[n, D_CX], drive[n, D_CY], drive[n, D_SPIN], drive[n, D_DT]
        qscale = drive[n, D_QSCALE] * inv_k        # q / k: a deflection per unit pressure
        vsx = c_x + spin * yj
        k0 = (phase + n + 1) % n_x
        ex_sum = ey_sum = xey_sum = stick = loaded = power = 0.0
        # cells behind the entry cell, in two contiguous runs of the ring buffer
        for seg in range(2):
            lo, hi, off = ring_run(seg, k0, n_x, entry_j)
            if hi <= lo:
                continue
            sx, sy, sxy, sst, sld, spw = radial_run(
                ex_j[lo + off:hi + off], ey_j[lo + off:hi + off], sl_j[lo + off:hi + off],
                q_j[lo:hi], x[lo:hi], qscale, vsx, c_y, spin, 0.5 * dxc, dt, mu_stick,
                mu_restick, mu_slide)
            ex_sum += sx
            ey_sum += sy
            xey_sum += sxy
            stick += sst
            loaded += sld
            power += spw
        fx = k * ex_sum
        fy = k * ey_sum
        mz = k * xey_sum                         # - y_j F_x is added below
        mz -= yj * fx
        power *= k / dt
        clear_front(j, entry_j + 1, k0, k0, (ex, ey), (ex, ey, sliding), None, 0.0)
        if 0 <= entry_j < n_x:      # the entering bristle: part of a step
            i = entry_j
            s = (i + k0) % n_x
            q = qz[j, i] * drive[n, D_QSCALE]
            if q > 0.0:
                h, xm = entering_path(frac_j, dt, x[i], dxc)
                etx, ety, r, slides, pw, _ = radial_entry(
                    vsx, c_y - spin * xm, h, 0.0, mu_stick * q * inv_k, mu_slide * q * inv_k,
                    k)
                loaded += 1.0
                if slides:
                    sliding[j, s] = 1
                    power += pw
                else:
                    sliding[j, s] = 0
                    stick += 1.0
                ex[j, s] = etx * r
                ey[j, s] = ety * r
                fx += k * etx * r
                fy += k * ety * r
                mz += x[i] * k * ety * r - yj * k * etx * r
            else:
                ex[j, s] = 0.0
                ey[j, s] = 0.0
                sliding[j, s] = 0
        store_row(row_out, n, j, fx, fy, mz, stick, loaded, power, da)


SOLVE = 2
"""``sliding`` marks a bristle between the two passes of :func:`_advance_rows_isotropic`
whose stuck stress exceeds the bound (its deflection still the old one)."""


ROW_BLOCK_CELLS = 4096
""":func:`_advance_rows_isotropic` advances rows in blocks of about this many cells (at
most 16 rows), step by step: the block's sliding bristles of a step are solved in one
lockstep call, long enough that its fixed cost is spread (with the padding to 8 lanes
of :func:`sliding_lockstep.solve_gathered`: 0.92x / 0.94x the time of one call per row
and step, exponential law, one thread, 200 x 50 / 400 x 100, same process), and its
state and pressure (25 bytes per cell) stay in the level-2 cache."""


@njit(cache=True, inline="always")
def block_rows(n_x):
    """Rows per block of :func:`_advance_rows_isotropic` for rows of n_x cells."""
    return max(1, min(16, ROW_BLOCK_CELLS // n_x))


@njit(cache=True, fastmath={"reassoc", "contract", "nsz", "arcp"})
def _advance_rows_isotropic(j0, j1, ex, ey, sliding, phase, x, y, qz, entry, entry_frac,
                            params, friction, drive, row_out):
    """:func:`_advance_row` of rows ``j0 <= j < j1`` for isotropic stiffness and damping
    (K_x = K_y = K, C_x = C_y = C), any friction law, in two passes over the cells behind
    each row's entry cell:

    1. branch-free (vectorises): the trial deflection ``e_t = e_old - V_s dt`` and the
       stuck stress ``e* = K e_t - C V_s``; a bristle within its bound sticks and is
       summed, one beyond it is marked :data:`SOLVE`;
    2. the marked bristles only: the sliding speed (:func:`contact.sliding_speed`) and the
       update of :func:`contact.update_bristle`; for the exponential law the marked
       bristles of a block of rows (:func:`block_rows`) are gathered and solved together
       (:mod:`treadsim_kernels.sliding_lockstep`, vectorised Halley passes).

    Rows are independent (rigid carcass) and each row's arithmetic and order of sums are
    the same whatever block it is in, so the results do not depend on j0, j1 or the block
    size. The sums may be reassociated (results differ from :func:`_advance_row` by
    rounding). The arrays are borrowed (:mod:`treadsim_kernels.borrow`): the views of each
    row and step, about a dozen, then skip NRT's reference counts (0.97-0.99x the time,
    exponential law, one thread, 200 x 50 and 400 x 100, same process; bits unchanged)."""
    ex, ey, sliding, qz = borrowed(ex), borrowed(ey), borrowed(sliding), borrowed(qz)
    x, y, entry, entry_frac = borrowed(x), borrowed(y), borrowed(entry), borrowed(entry_frac)
    n_x = ex.shape[1]
    k, c, dxc, da = params[P_KY], params[P_CY], params[P_DX], params[P_DA]
    mu_stick, mu_restick = params[P_MU_STICK], params[P_MU_RESTICK]
    lockstep = int(friction[0]) == F_EXPONENTIAL
    block = block_rows(n_x)
    scratch = lockstep_scratch(block * n_x if lockstep else 0)
    row_sums = np.empty((block, 6))     # F_x, F_y, sum x tau_y, stick, loaded, power
    slide_sums = np.zeros((block, 4))   # of the solved bristles: F_x, F_y, sum x tau_y, power
    row_end = np.zeros(block, dtype=np.int64)   # gathered bristles of rows b0 .. j: count
    for b0 in range(j0, j1, block):
        b1 = min(j1, b0 + block)
        for n in range(drive.shape[0]):
            c_x, c_y, spin, dt = drive[n, D_CX], drive[n, D_CY], drive[n, D_SPIN], \
                drive[n, D_DT]
            qscale = drive[n, D_QSCALE]
            k0 = (phase + n + 1) % n_x
            d_slide = k * dt + c
            count = 0
            for j in range(b0, b1):
                vsx = c_x + spin * y[j]
                ex_j, ey_j, sl_j, q_j = ex[j], ey[j], sliding[j], qz[j]
                fx = fy = mz = stick = loaded = power = 0.0
                for seg in range(2):
                    lo, hi, off = ring_run(seg, k0, n_x, entry[j])
                    if hi <= lo:
                        continue
                    exs, eys, sls = ex_j[lo + off:hi + off], ey_j[lo + off:hi + off], \
                        sl_j[lo + off:hi + off]
                    qs, xs = q_j[lo:hi], x[lo:hi]
                    sfx, sfy, smz, sst, sld = _isotropic_stick_pass(
                        exs, eys, sls, qs, xs, qscale, vsx, c_y, spin, 0.5 * dxc, dt, k, c,
                        mu_stick, mu_restick)
                    fx += sfx
                    fy += sfy
                    mz += smz
                    stick += sst
                    loaded += sld
                    if lockstep:
                        count = gather_sliding(count, scratch, SOLVE, exs, eys, sls, qs, xs,
                                               lo + off, qscale, vsx, c_y, spin, 0.5 * dxc,
                                               dt, k, c)
                        continue
                    for t in range(qs.shape[0]):
                        if sls[t] != SOLVE:
                            continue
                        q, _, etx, ety, esx, esy = trial_stress(
                            exs[t], eys[t], qs[t], xs[t], qscale, vsx, c_y, spin, 0.5 * dxc,
                            dt, k, c)
                        v, mu = sliding_speed(esx, esy, d_slide, d_slide, q, friction)
                        exs[t], eys[t], tx, ty, pw = sliding_update(
                            etx, ety, esx, esy, v, mu * q, d_slide * v + mu * q, dt)
                        sls[t] = 1
                        fx += tx
                        fy += ty
                        mz += xs[t] * ty
                        power += pw
                r = j - b0
                row_end[r] = count
                row_sums[r, 0] = fx
                row_sums[r, 1] = fy
                row_sums[r, 2] = mz
                row_sums[r, 3] = stick
                row_sums[r, 4] = loaded
                row_sums[r, 5] = power
            if lockstep:                # the sliding bristles of the block together
                slide_sums[:] = 0.0
                solve_gathered(count, scratch, d_slide, friction)
                scatter_sliding(row_end, b1 - b0, k0, scratch, ex, ey, sliding, b0, x, y, qz,
                                qscale, c_x, c_y, spin, 0.5 * dxc, d_slide, dt, k, c, friction,
                                slide_sums)
            for j in range(b0, b1):
                r = j - b0
                fx, fy, mz = row_sums[r, 0], row_sums[r, 1], row_sums[r, 2]
                stick, loaded, power = row_sums[r, 3], row_sums[r, 4], row_sums[r, 5]
                if lockstep:
                    fx += slide_sums[r, 0]
                    fy += slide_sums[r, 1]
                    mz += slide_sums[r, 2]
                    power += slide_sums[r, 3]
                yj = y[j]
                vsx = c_x + spin * yj
                mz -= yj * fx
                entry_j = entry[j]
                clear_front(j, entry_j + 1, k0, k0, (ex, ey), (ex, ey, sliding), None, 0.0)
                if 0 <= entry_j < n_x:  # the entering bristle: general update, part step
                    i = entry_j
                    s = (i + k0) % n_x
                    q = qz[j, i] * qscale
                    if q > 0.0:
                        h, xm = entering_path(entry_frac[j], dt, x[i], dxc)
                        loaded += 1.0
                        enx, eny, tx, ty, slides, pw = update_bristle(
                            0.0, 0.0, vsx, c_y - spin * xm, 0.0, 0.0, h, 0.0, q, k, k, c, c,
                            mu_stick, friction)
                        ex[j, s] = enx
                        ey[j, s] = eny
                        sliding[j, s] = 1 if slides else 0
                        if slides:
                            power += pw
                        else:
                            stick += 1.0
                        fx += tx
                        fy += ty
                        mz += x[i] * ty - yj * tx
                    else:
                        clear_state(j, s, (ex, ey, sliding))
                store_row(row_out, n, j, fx, fy, mz, stick, loaded, power, da)


@njit(cache=True, inline="always", error_model="numpy",
      fastmath={"reassoc", "contract", "nsz", "arcp"})
def _isotropic_stick_pass(exs, eys, sls, qs, xs, qscale, vsx, c_y, spin, half_dx, dt, k, c,
                          mu_stick, mu_restick):
    """Pass 1 of :func:`_advance_rows_isotropic` over one contiguous run of cells (1-D
    views indexed from 0): sticking bristles updated and summed, sliding ones marked
    :data:`SOLVE` and left as they were, cells without pressure cleared. Returns the sums
    ``(F_x, F_y, sum x tau_y, stick count, loaded count)`` of the sticking bristles."""
    fx = fy = mz = stick = loaded = 0.0
    for t in range(qs.shape[0]):
        q = qs[t] * qscale
        inside = q > 0.0
        was = sls[t] == 1
        vsy = c_y - spin * (xs[t] + half_dx)
        etx = exs[t] - vsx * dt
        ety = eys[t] - vsy * dt
        esx = k * etx - c * vsx
        esy = k * ety - c * vsy
        bound = (mu_restick if was else mu_stick) * q
        over = esx * esx + esy * esy > bound * bound
        slides = inside & over
        sticks = inside & (not over)
        exs[t] = etx if sticks else (exs[t] if slides else 0.0)
        eys[t] = ety if sticks else (eys[t] if slides else 0.0)
        sls[t] = SOLVE if slides else 0
        tx = esx if sticks else 0.0
        ty = esy if sticks else 0.0
        fx += tx
        fy += ty
        mz += xs[t] * ty
        stick += 1.0 if sticks else 0.0
        loaded += 1.0 if inside else 0.0
    return fx, fy, mz, stick, loaded
