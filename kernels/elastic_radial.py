"""The radial-return row loop of the elastic kernel (Numba; one row, branch-free).

:func:`eval_row_radial` is :func:`treadsim_kernels.elastic._eval_row` for coulomb or
static-kinetic friction with isotropic, undamped bristles (:func:`is_radial_return`),
written so that LLVM vectorises the cells behind the entry cell. Layouts in
:mod:`treadsim_kernels.layout`, the row sums in :mod:`treadsim_kernels.carcass_newton`.

Reproducibility: the vectorised loop (:func:`_radial_run`) reassociates its sums, and
where it writes the new state LLVM guards it with a run-time test that the arrays it
reads and writes do not overlap, falling back to the scalar loop (other sums in the last
bits) when they might. Indexed ``[j, i + off]`` (an index Numba wraps when negative),
the ranges that test compares extend beyond the arrays, so it failed for arrays that
happened to lie next to each other in memory, and the forces depended on where the heap
put them (docs/physics.md, "Repeatability"). The loop therefore runs over 1-D views of
each contiguous run, indexed from 0: the test compares the exact ranges, and distinct
arrays always pass it.

No reference counting (``_nrt=False``): the row makes a dozen views and tuples of views,
and Numba calls NRT's incref and decref for each even when the array has no owner
(:mod:`treadsim_kernels.borrow`): 68 call sites more in the compiled row; the function
allocates nothing and no view outlives the call, so the counts have nothing to protect
(the caller holds every array). Without them: 0.89-0.92x the time of an elastic step
(200 x 50 and 400 x 100, transient and steady, one thread, same process), bits
unchanged.

Cost of an evaluation on this machine's CPU (AMD Zen 5, AVX-512), measured on rows of
200 cells: an evaluation takes 0.75-1.2 ns per cell, and neither its square root and
division nor its instruction count is what bounds it (without the square root and the
division it takes 0.76-0.78x the time; four vector instructions fewer per 8 cells changed
nothing measurable; the two passes of a step fused into one loop took 1.16x the time of
the two). What helped is taking the division off the square root's path in the
Newton-sums pass: it divides by ``|e_t|^2`` beside the root (``r = mu q |e_t| / (K
|e_t|^2)``, ``a = r / |e_t|^2``) instead of by ``|e_t|`` after it, 0.94x the time of a
transient step; the full pass keeps ``1 / |e_t|`` (the same change there: no gain).
Exact for ``|e_t|^2 >= 1e-300 m^2``; below it (only where ``mu q / K < 1e-150 m``)
the Newton sums of a sliding bristle are off, which can cost an iteration but not
accuracy: the committed state and the convergence test come from the full pass.
"""

import math

from numba import njit

from .carcass_newton import (
    R_DAMP,
    R_FX,
    R_FY,
    R_GXX,
    R_GXY,
    R_GXY_X,
    R_GYY,
    R_GYY_ENTRY,
    R_GYY_X,
    R_GYY_XX,
    R_INPUT,
    R_LOADED,
    R_MZ,
    R_OUT,
    R_POWER,
    R_STICK,
    R_STORED,
    R_WORK,
)
from .layout import (
    D_CX,
    D_CY,
    D_DT,
    D_QSCALE,
    D_SPIN,
    P_DA,
    P_DX,
    P_KY,
    P_MU_RESTICK,
    P_MU_STICK,
)
from .row_pieces import (
    clear_front,
    clear_state,
    entering_path,
    radial_entry,
    set_cell,
)

FASTMATH = {"reassoc", "contract", "nsz", "arcp"}

PAD = 8
"""Columns of padding beyond the grid's n_x in the arrays of :func:`eval_row_radial`: a
row's run is extended to a multiple of this many cells (the float64 vector width of
AVX-512; a multiple of 4 and 2 too)."""

__all__ = ["PAD", "eval_row_radial"]


@njit(cache=True, fastmath=FASTMATH, _nrt=False)
def eval_row_radial(j, n_x, ex, ey, sliding, nxt, tangent, x, yj, qz, entry_j, frac_j, a_j,
                    params, mu_slide, drive, n, ddx, ddy_col, ddy_lin, ddy_entry, cells,
                    sums):
    """:func:`_eval_row` for the radial return (:func:`is_radial_return`): a sliding
    bristle is ``e = e_t mu q / (K |e_t|)``, ``v = (|e_t| - mu q / K) / h``, with the
    consistent tangent ``G = K r (I - e_t e_t^T / |e_t|^2)``, ``r = mu q / (K |e_t|)``
    (r = 1 and G = K I when stuck). Branch-free over the cells behind the entry cell so
    that the loop vectorises; the sums may be reassociated (they differ from
    :func:`_eval_row` by rounding).

    The grid has n_x cells; the arrays are padded (:data:`PAD` columns beyond n_x): the
    old state ``ex, ey, sliding`` (n_y, n_x + PAD) in cell order, with the bristle
    leaving cell 0 copied to column n_x, so that cell i's bristle of the step before is
    at column i + 1 for every cell; the new one ``nxt = (ex, ey, sliding)`` of the same
    shape, written at column i (or None for the Newton sums alone: F, M_z, tangent; no
    state and no output sums); ``qz`` (n_y, n_x + PAD) [Pa], ``x`` and ``ddy_col``
    (n_x + PAD,), zero pressure beyond n_x. ``tangent`` (any array) to accumulate the
    tangent sums, or None without them; ``cells`` (n_y, n_x) per-cell outputs of the
    string or None."""
    k, dxc, da = params[P_KY], params[P_DX], params[P_DA]
    inv_k = 1.0 / k
    mu_stick, mu_restick = params[P_MU_STICK], params[P_MU_RESTICK]
    c_x, c_y, spin, dt = drive[n, D_CX], drive[n, D_CY], drive[n, D_SPIN], drive[n, D_DT]
    qscale = drive[n, D_QSCALE] * inv_k            # q / K: a deflection per unit pressure
    vsx = c_x + spin * yj
    vsy0 = c_y - spin * 0.5 * dxc                  # V_s,y = vsy0 - spin x_i behind the entry
    fx = fy = mzx = stick = loaded = power = wrk = outflow = stored = 0.0
    gxx = gxy = gxy_x = gyy = gyy_x = gyy_xx = 0.0
    behind = min(max(entry_j, 0), n_x)             # cells 0 .. behind - 1
    # the run goes on over the entry cell, those in front and the padding (as cells out
    # of contact: cleared, their old bristles' energy to the outflow) to a multiple of
    # PAD cells, so that the vector loop leaves no scalar remainder (not with a string:
    # its per-cell outputs have n_x columns)
    covered = behind if cells is not None else -(-behind // PAD) * PAD
    if behind > 0:
        run = _radial_run(ex[j, 1:covered + 1], ey[j, 1:covered + 1],
                          sliding[j, 1:covered + 1], _state_views(nxt, j, 0, covered),
                          tangent, _cell_views(cells, j, 0, covered), qz[j, 0:covered],
                          x[0:covered], ddy_col[0:covered], behind, qscale, vsx, vsy0, spin,
                          dt, ddx, mu_stick, mu_restick, mu_slide, k, da)
        fx += run[0]
        fy += run[1]
        mzx += run[2]
        stick += run[3]
        loaded += run[4]
        power += run[5]
        wrk += run[6]
        outflow += run[7]
        stored += run[8]
        gxx += run[9]
        gxy += run[10]
        gxy_x += run[11]
        gyy += run[12]
        gyy_x += run[13]
        gyy_xx += run[14]
    # tau = K e: the slip power -sum tau . V_s dA from the sums (V_s,x is the row's)
    inp = vsx * fx + vsy0 * fy - spin * mzx
    if cells is None:   # no string: dd_y = (v - v0 - psi0 dx) + (psi - psi0) x_i, linear
        wrk = ddy_lin[0] * fy + ddy_lin[1] * mzx
    wrk += ddx * fx
    power *= k / dt
    mz = mzx - yj * fx
    # the old state as the grid's n_x columns at ring phase 1 (cell n_x - 1 reads column 0)
    outflow = clear_front(j, max(entry_j + 1, covered), 1, 0, (ex[:, :n_x], ey[:, :n_x]), nxt,
                          cells, outflow)
    gyy_entry = 0.0
    if 0 <= entry_j < n_x:        # the entering bristle (part of a step) replaces the stored
        i = entry_j
        if nxt is not None and i >= covered:      # else counted by the run
            outflow += ex[j, i + 1] ** 2 + ey[j, i + 1] ** 2
        qk = qz[j, i] * qscale
        if qk > 0.0:
            h, xm = entering_path(frac_j, dt, x[i], dxc)
            vsy = c_y - spin * xm
            etx, ety, r, slides, pw, g_yy = radial_entry(vsx, vsy, h, ddy_entry, mu_stick * qk,
                                                         mu_slide * qk, k)
            if slides:
                power += pw
            else:
                stick += 1.0
            enx, eny = etx * r, ety * r
            fx += enx
            fy += eny
            mz += x[i] * eny - yj * enx
            inp += enx * vsx + eny * vsy
            wrk += eny * ddy_entry
            stored += enx * enx + eny * eny
            loaded += 1.0
            gyy_entry = g_yy * (x[i] - a_j) ** 2
            set_cell(cells, j, i, 0.0, 0.0, k * eny * da)
            if nxt is not None:
                ex_n, ey_n, sl_n = nxt
                ex_n[j, i], ey_n[j, i], sl_n[j, i] = enx, eny, 1 if slides else 0
        else:
            set_cell(cells, j, i, 0.0, 0.0, 0.0)
            if nxt is not None:
                clear_state(j, i, nxt)
    kda = k * da
    sums[j, R_FX], sums[j, R_FY], sums[j, R_MZ] = fx * kda, fy * kda, mz * kda
    sums[j, R_STICK], sums[j, R_LOADED], sums[j, R_POWER] = stick * da, loaded * da, power * da
    sums[j, R_INPUT], sums[j, R_DAMP], sums[j, R_WORK] = -inp * kda, 0.0, wrk * kda
    sums[j, R_OUT], sums[j, R_STORED] = 0.5 * k * outflow * da, 0.5 * k * stored * da
    sums[j, R_GXX], sums[j, R_GXY], sums[j, R_GXY_X] = gxx * kda, gxy * kda, gxy_x * kda
    sums[j, R_GYY], sums[j, R_GYY_X], sums[j, R_GYY_XX] = gyy * kda, gyy_x * kda, gyy_xx * kda
    sums[j, R_GYY_ENTRY] = gyy_entry * kda


@njit(cache=True, inline="always")
def _state_views(nxt, j, a, b):
    """Storage ``a:b`` of row j of ``nxt = (ex, ey, sliding)``, or None."""
    if nxt is None:
        return None
    ex_n, ey_n, sl_n = nxt
    return ex_n[j, a:b], ey_n[j, a:b], sl_n[j, a:b]


@njit(cache=True, inline="always")
def _cell_views(cells, j, lo, hi):
    """Cells ``lo:hi`` of row j of ``cells = (cell_g, cell_qy)``, or None."""
    if cells is None:
        return None
    cell_g, cell_qy = cells
    return cell_g[j, lo:hi], cell_qy[j, lo:hi]


@njit(cache=True, fastmath=FASTMATH, inline="always")
def _radial_run(exs, eys, sls, new, tangent, cells, qs, xs, ds, behind, qscale, vsx, vsy0,
                spin, dt, ddx, mu_stick, mu_restick, mu_slide, k, da):
    """One contiguous run of cells, as 1-D views indexed from 0, of which the first
    ``behind`` are behind the entry cell (the rest are treated as out of contact): the
    old state ``exs, eys, sls``, the new one ``new`` (or None), the string's per-cell
    outputs ``cells`` (or None), pressure ``qs`` [Pa], centres ``xs`` [m] and the base's
    move ``ds`` [m]. Returns the run's sums (F_x, F_y, sum x e_y, stick, loaded, power,
    work, outflow, stored, then G_xx, G_xy, x G_xy, G_yy, x G_yy, x^2 G_yy), all per
    unit stiffness and area as :func:`eval_row_radial` adds them up.

    Inlined into :func:`eval_row_radial` (Numba IR), so the views and the loop are one
    function: as a call of its own per run the fixed cost of each row evaluation was
    larger than its cells' (an elastic 200 x 50 transient step 1.3x slower)."""
    fx = fy = mzx = stick = loaded = power = wrk = outflow = stored = 0.0
    gxx = gxy = gxy_x = gyy = gyy_x = gyy_xx = 0.0
    for t in range(qs.shape[0]):
        qk = qs[t] * qscale
        inside = (qk > 0.0) & (t < behind)
        eox = exs[t]
        eoy = eys[t]
        ddy = ds[t]
        xi = xs[t]
        etx = eox - vsx * dt - ddx
        ety = eoy - (vsy0 - spin * xi) * dt - ddy
        e2 = etx * etx + ety * ety
        bound = (mu_restick if sls[t] == 1 else mu_stick) * qk
        over = e2 > bound * bound
        slides = inside & over          # & not ``and``: a branch would stop vectorising
        emag = math.sqrt(e2)
        lim = mu_slide * qk
        if new is None:     # Newton sums alone: 1 / |e_t|^2 beside the root, not after it
            inv_e2 = 1.0 / max(e2, 1e-300)
            r = lim * (emag * inv_e2) if slides else (1.0 if inside else 0.0)
            a = r * inv_e2 if slides else 0.0       # G / K = r I - a e_t e_t^T
        else:
            inv_e = 1.0 / max(emag, 1e-300)   # used when sliding: |e_t| > mu q / K > 0
            r = lim * inv_e if slides else (1.0 if inside else 0.0)
            a = r * inv_e * inv_e if slides else 0.0
        enx = etx * r
        eny = ety * r
        fx += enx
        fy += eny
        mzx += xi * eny
        g_xx = r - a * etx * etx
        g_xy = -a * etx * ety
        g_yy = r - a * ety * ety
        if tangent is not None:
            gxx += g_xx
            gxy += g_xy
            gxy_x += g_xy * xi
            gyy += g_yy
            gyy_x += g_yy * xi
            gyy_xx += g_yy * xi * xi
        if cells is not None:
            cell_g, cell_qy = cells
            cell_g[t, 0] = k * g_xy * da
            cell_g[t, 1] = k * g_yy * da
            cell_qy[t] = k * eny * da
        if new is not None:
            ex_n, ey_n, sl_n = new
            ex_n[t] = enx
            ey_n[t] = eny
            sl_n[t] = 1 if slides else 0
            stick += 1.0 if (inside & (not over)) else 0.0
            loaded += 1.0 if inside else 0.0
            power += (lim * (emag - lim)) if slides else 0.0
            if cells is not None:       # else from the sums of eval_row_radial
                wrk += eny * ddy
            outflow += 0.0 if inside else (eox * eox + eoy * eoy)
            stored += enx * enx + eny * eny
    return (fx, fy, mzx, stick, loaded, power, wrk, outflow, stored,
            gxx, gxy, gxy_x, gyy, gyy_x, gyy_xx)
