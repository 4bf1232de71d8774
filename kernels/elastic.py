"""Advance the bristle grid on an elastic carcass (Numba; a step's rows in parallel or not).

The carcass modes, their coupling to the bristles and the damped Newton method of a step
(unknowns, residual, tangent, linear system, iteration, cost) are derived in
``docs/physics.md`` ("Elastic carcass", solution per step). Here: the step loop, the
Newton iteration, and the evaluation of all bristles under a trial carcass (rows in
parallel with more than one thread on large grids, else in a plain loop on the calling
thread: :func:`advance_elastic`; the branch-free row loop of the radial return is in
:mod:`treadsim_kernels.elastic_radial`); the carcass side of a Newton step
(residual, tangent of the rigid modes, proposal with the string eliminated) is in
:mod:`treadsim_kernels.carcass_newton`. Between steps the state is held in cell order
(cell i at column i; the caller's ring buffer is copied in and out once per call) in
arrays padded with :data:`elastic_radial.PAD` columns, the bristle leaving cell 0
copied to column n_x: a step reads cell i's bristle at column i + 1 and writes it at i,
so the cells behind a row's entry cell are one contiguous run (in the ring buffer they
are two, each with the vector loop's fixed cost), which the radial return extends over
the cells out of contact to a multiple of PAD (no scalar remainder). The new state is
written to a second buffer that becomes the state when the step is committed (no copy
per step).

    advance_elastic(ex, ey, sliding, phase, x, y, qz, entry, entry_frac, row_half_length,
                    params, friction, carcass, cstate, predictor, drive, cell_g, cell_qy,
                    out, eout)

(all float64 unless noted; layouts in :mod:`treadsim_kernels.layout`):

  ex, ey          (n_y, n_x)       deflections [m], ring buffer, updated in place
  sliding         (n_y, n_x)       uint8, 1 = sliding, updated in place
  phase           int              ring-buffer phase at entry
  x, y            (n_x,), (n_y,)   cell and row centres [m]
  qz              (n_y, n_x)       vertical pressure [Pa]; 0 outside the contact
  entry           (n_y,)           int64, cell where bristles of the row enter the contact
  entry_frac      (n_y,)           share of a step the entering bristle travels in contact
  row_half_length (n_y,)           a_j of each row [m]
  params          (N_PARAMS,)      bristles
  friction        (>= 2,)          packed friction law
  carcass         (N_CARCASS,)     carcass modes, tolerance and iteration limit
  cstate          (3 + n_x,)       [u, v, psi, w_0 ..], updated in place
  predictor       (N_PRED, 3 + n_x) carcass predictor and tangent, updated in place
                                   (:func:`new_predictor`): rows PRED_BEST, PRED_BEFORE
                                   and PRED_BEFORE2 (the Newton-corrected carcass of the
                                   last step and of the two before), row PRED_INFO [steps
                                   taken (0: none),
                                   iterations of the last step, steps since the tangent
                                   was evaluated, 0 ..], rows PRED_H the tangent H of the
                                   rigid modes, rows PRED_COLS the string's column
                                   tangents; zeros start afresh (the first step predicts
                                   cstate). Passing it on makes a call split in two
                                   bitwise one call.
  drive           (n_steps, N_DRIVE)
  cell_g          (n_y, n_x, 2)    scratch: [G_xy dA, G_yy dA] per cell [N/m]
  cell_qy         (n_y, n_x)       scratch: tau_y dA per cell [N]
  out             (n_steps, N_OUT)   totals after each step, overwritten
  eout            (n_steps, N_EOUT)  carcass and energy outputs per step, overwritten

The scratch arrays are read only with a string (C_TENSION, C_FOUNDATION > 0) but must
have these shapes always; their contents on entry do not matter.
"""

import math

import numpy as np
from numba import get_num_threads, njit, prange
from numba.core import types
from numba.extending import overload

from .borrow import borrowed, hold
from .carcass_newton import (
    GXY_COL,
    K_COL,
    N_COLS,
    N_H,
    N_SUMS,
    P_COL,
    R_DAMP,
    R_FX,
    R_FY,
    R_GXX,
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
    propose,
    reduce_column_tangent,
    reduce_rows,
    residual_norm,
)
from .contact import update_bristle
from .elastic_radial import PAD, eval_row_radial
from .layout import (
    C_FOUNDATION,
    C_MAX_ITER,
    C_TENSION,
    C_TOL,
    D_CX,
    D_CY,
    D_DT,
    D_QSCALE,
    D_SPIN,
    E_CARCASS_WORK,
    E_DAMPING_POWER,
    E_INPUT_POWER,
    E_ITER,
    E_OUTFLOW,
    E_PSI,
    E_STORED,
    E_U,
    E_V,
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
    S_PSI,
    S_U,
    S_V,
    S_W,
)
from .row_pieces import (
    clear_state,
    entering_path,
    is_radial_return,
    set_cell,
    sliding_coefficient,
)

TANGENT_REFRESH_STEPS = 8
"""A step accepted at its predictor keeps the tangent of an earlier evaluation (a chord
step, ``docs/physics.md``) for at most this many steps in a row."""

TRANSIENT_CHORD_STEPS = 2
"""A step after one that took two iterations (a transient) takes its first Newton step
with the tangent of an earlier evaluation (a chord step) for at most this many steps in
a row, then evaluates it afresh (``docs/physics.md``, predictor and tangent)."""

PRED_BEST, PRED_BEFORE, PRED_INFO, PRED_H, PRED_COLS, PRED_BEFORE2, N_PRED = \
    0, 1, 2, 3, 5, 8, 9
"""Rows of ``predictor``: PRED_INFO holds [steps taken, iterations of the last step,
steps since the tangent was evaluated]; PRED_H and PRED_H + 1 the packed H of the rigid
modes (three entries each, ``carcass_newton.H_UU`` ..); PRED_COLS + m the string's
column tangents (``carcass_newton.GXY_COL``, ``K_COL``, ``P_COL``) over the n_x columns;
PRED_BEFORE2 the corrected carcass two steps before the last."""


@njit(cache=True)
def predict(taken, best, before, before2, c):
    """The carcass predicted for the next step into ``c``, from the Newton-corrected
    carcass of the last three steps ``best``, ``before``, ``before2`` (``taken`` steps so
    far): extrapolated by the parabola through the three (``docs/physics.md``), by the
    line through two after one step, ``best`` itself before any."""
    for i in range(c.shape[0]):
        if taken >= 2:
            c[i] = before2[i] + 3.0 * (best[i] - before[i])
        elif taken == 1:
            c[i] = best[i] + (best[i] - before[i])
        else:
            c[i] = best[i]


@njit(cache=True)
def fresh_tangent(first, prev_iters, max_iter, tangent_age):
    """Whether a step's first evaluation takes the tangent afresh (else its first Newton
    step is a chord step with the last one): at the first step of a computation, after a
    step that took three iterations or more or did not converge (``prev_iters > max_iter``,
    which is 2 when ``max_iter`` is 1), and when the kept tangent is
    :data:`TRANSIENT_CHORD_STEPS` steps old after a step of two iterations (a transient),
    :data:`TANGENT_REFRESH_STEPS` after one accepted at its predictor."""
    limit = TRANSIENT_CHORD_STEPS if prev_iters >= 2 else TANGENT_REFRESH_STEPS
    return first or prev_iters >= 3 or prev_iters > max_iter or tangent_age >= limit


def new_predictor(n_x):
    """A predictor (:data:`N_PRED`, 3 + n_x) for a grid of n_x columns: zeros, no steps."""
    return np.zeros((N_PRED, S_W + n_x))


PARALLEL_MIN_CELLS = 20000
"""Grids with fewer bristles evaluate their rows on the calling thread, in a plain loop
(:func:`advance_elastic`). Higher than the rigid kernel's 4000: this
kernel starts two parallel regions per step (the rigid one one per call), and with a
core held by another process each start on two threads can wait for a scheduler time
slice (a 200 x 50 transient once took 6.4 s on 2 threads instead of 35 ms)."""


def variant_kind(parallel: bool, string: bool) -> str:
    """The kind of the variant with rows in parallel or not, with the string or not."""
    return "elastic" + ("-parallel" if parallel else "") + ("-string" if string else "")


VARIANTS = {variant_kind(parallel, string): (parallel, string)
            for parallel in (False, True) for string in (False, True)}
"""The compiled variants of the kernel by their kinds (:mod:`treadsim_kernels._warm`):
``(parallel, string)``, rows in a plain loop or in parallel, without or with the string
(:func:`advance_elastic`)."""

VARIANT_KINDS = tuple(VARIANTS)
"""``elastic``, ``elastic-string``, ``elastic-parallel``, ``elastic-parallel-string``."""


def rows_in_parallel(cells: int, threads: int) -> bool:
    """Whether :func:`advance_elastic` evaluates the rows of a grid of ``cells`` bristles
    in parallel on ``threads`` threads (else in a plain loop on the calling thread)."""
    return threads > 1 and cells >= PARALLEL_MIN_CELLS


def has_string(carcass) -> bool:
    """Whether the packed ``carcass`` (N_CARCASS,) has the string (C_TENSION and
    C_FOUNDATION > 0)."""
    return bool(carcass[C_TENSION] > 0.0 and carcass[C_FOUNDATION] > 0.0)


def variant_kinds(cells: int, string: bool, max_threads: int) -> tuple[str, ...]:
    """The variants a solve on a grid of ``cells`` bristles may call with up to
    ``max_threads`` threads: the plain loop, and the parallel one too where
    :func:`rows_in_parallel` can be true (the thread count may change between calls);
    with the string (``string``) or without."""
    loops = (False, True) if rows_in_parallel(cells, max_threads) else (False,)
    return tuple(variant_kind(parallel, string) for parallel in loops)


@njit(cache=True)
def string_edge_ratio(dx, tension, foundation):
    """Ghost-cell ratio r = w_ghost / w_edge of the free string outside the contact."""
    sigma = math.sqrt(tension / foundation)
    h = 0.5 * dx / sigma
    return (1.0 - h) / (1.0 + h)


@njit(cache=True)
def _w_at(x0, xj, w, n_x, dx, ratio):
    """w at x = xj (between cell centres, or in the half cell beyond the last one)."""
    s = (xj - x0) / dx
    i = int(math.floor(s))
    if i >= n_x - 1:
        t = s - (n_x - 1)
        return w[n_x - 1] * (1.0 + t * (ratio - 1.0))
    if i < 0:
        return w[0]
    t = s - i
    return w[i] + t * (w[i + 1] - w[i])


def advance_elastic(ex, ey, sliding, phase, x, y, qz, entry, entry_frac, row_half_length,
                    params, friction, carcass, cstate, predictor, drive, cell_g, cell_qy, out,
                    eout, parallel=None):
    """The elastic kernel (module docstring): its rows in parallel (a ``prange`` loop) on
    Numba's current thread count when that is more than one and the grid has at least
    :data:`PARALLEL_MIN_CELLS` bristles, else in a plain loop on the calling thread.

    The plain loop runs over borrowed arrays (:mod:`treadsim_kernels.borrow`): with the
    reference counts of the arrays handed to each inlined row and of its views it was
    1.4-1.6x slower than the ``prange`` loop on one thread; without them it is 0.75-0.87x
    its time in transients and 0.74-0.78x in steady steps (100 x 10, 200 x 50), 0.95x /
    0.87x at 400 x 100 (one thread, same process), and a step no longer starts a
    parallel region (~1 us each, two per step). Both loops evaluate a row with the same
    compiled code (the row index unsigned in both) and sum rows in row order, so the bits
    do not depend on the loop or the thread count. ``parallel`` True or False forces one
    loop (the warm-up compiles each, :func:`variant_kinds`).

    Each loop, with and without the string (C_TENSION and C_FOUNDATION > 0), is a
    compiled variant of its own: the loop and the string's row function are chosen by
    the types of the arguments (``None`` or not), so a call compiles only what it runs
    (a cold compile of the plain loop without the string: ~40 % of all four's). A
    process that compiles a variant itself runs other last bits than the cache of another
    (docs/physics.md, "Repeatability"): for bits independent of the thread count, have
    :func:`treadsim_kernels.ensure_compiled` compile the variants first, as treadsim's
    warm-up does."""
    if predictor.shape != (N_PRED, S_W + ex.shape[1]):
        raise ValueError(f"predictor has shape {predictor.shape}, expected "
                         f"{(N_PRED, S_W + ex.shape[1])} (new_predictor)")
    if parallel is None:
        parallel = rows_in_parallel(ex.shape[0] * ex.shape[1], get_num_threads())
    string = has_string(carcass)
    _advance_elastic(True if parallel else None, ex, ey, sliding, phase, x, y, qz, entry,
                     entry_frac, row_half_length, params, friction, carcass, cstate, predictor,
                     drive, cell_g, cell_qy, (cell_g, cell_qy) if string else None, out, eout)


@njit(cache=True)
def _advance_elastic(parallel, ex, ey, sliding, phase, x, y, qz, entry, entry_frac,
                     row_half_length, params, friction, carcass, cstate, predictor, drive,
                     cell_g, cell_qy, cells, out, eout):
    """:func:`advance_elastic` with ``parallel`` True (rows in a ``prange`` loop) or None
    (a plain loop) and ``cells`` the string's scratch ``(cell_g, cell_qy)`` or None (no
    string): their types select the compiled variant."""
    n_y, n_x = ex.shape
    n_c = S_W + n_x
    fast = is_radial_return(params, friction)
    mu_slide = sliding_coefficient(friction) if fast else 0.0
    use_w = cells is not None
    ratio = string_edge_ratio(params[P_DX], carcass[C_TENSION], carcass[C_FOUNDATION]) \
        if use_w else 0.0
    tol = carcass[C_TOL]
    max_iter = int(carcass[C_MAX_ITER])
    c_old = cstate.copy()           # committed carcass of the previous step
    history = predictor[PRED_INFO, 0] > 0.0     # steps before this call: carry on
    # the Newton-corrected estimate of c_old (predictor) and the same one and two steps
    # before
    c_best = predictor[PRED_BEST].copy() if history else cstate.copy()
    c_best_before = predictor[PRED_BEFORE].copy() if history else cstate.copy()
    c_best_before2 = predictor[PRED_BEFORE2].copy() if history else cstate.copy()
    c = np.empty(n_c)               # accepted iterate
    c_next = np.empty(n_c)          # Newton proposal from c
    c_try = np.empty(n_c)
    ddy_col = np.zeros(n_x + PAD)   # zero beyond the grid (elastic_radial.PAD)
    sums = np.zeros((n_y, N_SUMS))
    tot = np.zeros(N_SUMS)
    hrr = np.zeros(N_H)
    lin = np.zeros((3, 4))
    cols = np.zeros((n_x, N_COLS))
    # the state in cell order (cell i at column i) between steps, padded with PAD zero
    # columns, the bristle leaving cell 0 copied to column n_x: a step reads cell i's
    # bristle at column i + 1 and writes it at i (elastic_radial.eval_row_radial)
    width = n_x + PAD
    cur_x, cur_y = np.zeros((n_y, width)), np.zeros((n_y, width))
    nxt_x, nxt_y = np.zeros((n_y, width)), np.zeros((n_y, width))
    cur_s, nxt_s = np.zeros((n_y, width), np.uint8), np.zeros((n_y, width), np.uint8)
    _rotate((ex, ey, sliding), phase, (cur_x, cur_y, cur_s), 0)
    _wrap_column(cur_x, cur_y, cur_s, n_x)
    x_pad, qz_pad = _padded_grid(x, qz, params[P_DX], width)
    # no reference counts in the step loop (every array here outlives it)
    keep = (c_old, c_best, c_best_before, c_best_before2, c, c_next, c_try, ddy_col, sums, tot,
            hrr, lin, cols, cur_x, cur_y, cur_s, nxt_x, nxt_y, nxt_s, qz_pad, x_pad)
    c_old, c_best, c_best_before = borrowed(c_old), borrowed(c_best), borrowed(c_best_before)
    c_best_before2 = borrowed(c_best_before2)
    c, c_next, c_try, ddy_col = borrowed(c), borrowed(c_next), borrowed(c_try), borrowed(ddy_col)
    sums, tot, hrr, lin, cols = borrowed(sums), borrowed(tot), borrowed(hrr), borrowed(lin), \
        borrowed(cols)
    cur_x, cur_y, cur_s = borrowed(cur_x), borrowed(cur_y), borrowed(cur_s)
    nxt_x, nxt_y, nxt_s = borrowed(nxt_x), borrowed(nxt_y), borrowed(nxt_s)
    x, y, qz, entry, entry_frac = borrowed(x), borrowed(y), borrowed(qz), borrowed(entry), \
        borrowed(entry_frac)
    qz_pad, x_pad = borrowed(qz_pad), borrowed(x_pad)
    row_half_length, params, friction = borrowed(row_half_length), borrowed(params), \
        borrowed(friction)
    carcass, drive = borrowed(carcass), borrowed(drive)
    cell_g, cell_qy, out, eout = borrowed(cell_g), borrowed(cell_qy), borrowed(out), \
        borrowed(eout)
    cells = _like(cells, (cell_g, cell_qy))
    prev_iters = int(predictor[PRED_INFO, 1]) if history else 1
    tangent_age = int(predictor[PRED_INFO, 2]) if history else 0   # steps since H was new
    if history:                     # the tangent a chord step of the next step may keep
        _load_tangent(predictor, hrr, cols)
    k0 = 1 % n_x
    taken = int(predictor[PRED_INFO, 0])
    for n in range(drive.shape[0]):
        predict(taken + n, c_best, c_best_before, c_best_before2, c)
        args = (cur_x, cur_y, cur_s, nxt_x, nxt_y, nxt_s, k0, x, y, qz, x_pad, qz_pad, entry,
                entry_frac,
                row_half_length, params, friction, fast, mu_slide, drive, n, c_old, ratio,
                use_w, cell_g, cell_qy, cells, sums, tot, hrr, cols, ddy_col, carcass)
        # a predictor that rarely converges at once needs the Newton sums alone; a step
        # keeps the tangent of an earlier one for a while (refreshed now and then)
        fresh = fresh_tangent(n == 0 and not history, prev_iters, max_iter, tangent_age)
        iters = _newton(parallel, c, c_next, c_try, c_old, fast and prev_iters >= 2, fresh, tol,
                        max_iter, args, tot, hrr, lin, x, y, cell_g, cell_qy, cols, carcass,
                        ratio, params[P_DX], drive[n, D_DT], use_w)
        prev_iters = iters
        tangent_age = 0 if fresh or iters >= 3 else tangent_age + 1
        # commit: the bristles evaluated at c become the state
        cur_x, nxt_x = nxt_x, cur_x
        cur_y, nxt_y = nxt_y, cur_y
        cur_s, nxt_s = nxt_s, cur_s
        _wrap_column(cur_x, cur_y, cur_s, n_x)
        _copy(c, c_old)
        _copy(c_best_before, c_best_before2)
        _copy(c_best, c_best_before)
        _copy(c_next if iters <= max_iter else c, c_best)
        _write_outputs(n, c, iters, tot, out, eout)
    _copy(c_old, cstate)
    _copy(c_best, predictor[PRED_BEST])
    _copy(c_best_before, predictor[PRED_BEFORE])
    _copy(c_best_before2, predictor[PRED_BEFORE2])
    predictor[PRED_INFO, 0] += drive.shape[0]
    predictor[PRED_INFO, 1] = prev_iters
    predictor[PRED_INFO, 2] = tangent_age
    _store_tangent(hrr, cols, predictor)
    # into the caller's arrays at the ring phase the steps left (cell i at i + phase + n)
    _rotate((cur_x[:, :n_x], cur_y[:, :n_x], cur_s[:, :n_x]), 0, (ex, ey, sliding),
            (phase + drive.shape[0]) % n_x)
    hold(keep)


def _like(marker, value):
    """None when ``marker`` is None, else ``value`` (resolved when the caller compiles)."""
    raise TypeError("_like is called from compiled code only")


@overload(_like, inline="always")
def _like_variant(marker, value):
    if isinstance(marker, types.NoneType):
        return lambda marker, value: None
    return lambda marker, value: value


def _eval(parallel, lean, with_tangent, c, args):
    """:func:`_evaluate` (rows in parallel: ``parallel`` True) or :func:`_evaluate_serial`
    (``parallel`` None), chosen when the caller is compiled (:func:`_eval_variant`)."""
    raise TypeError("_eval is called from compiled code only")


@overload(_eval, inline="always")
def _eval_variant(parallel, lean, with_tangent, c, args):
    """The loop of :func:`_eval` by the type of ``parallel``: a caller compiled with
    ``parallel`` None compiles only the plain loop."""
    if isinstance(parallel, types.NoneType):
        return lambda parallel, lean, with_tangent, c, args: _evaluate_serial(
            lean, with_tangent, c, *args)
    return lambda parallel, lean, with_tangent, c, args: _evaluate(
        lean, with_tangent, c, *args)


@njit(cache=True)
def _newton(parallel, c, c_next, c_try, c_old, lean, fresh, tol, max_iter, args, tot, hrr,
            lin, x, y, cell_g, cell_qy, cols, carcass, ratio, dxc, dt, use_w):
    """Damped Newton from the predictor c (``docs/physics.md``); c becomes the accepted
    iterate, evaluated in full (its bristles in the ``nxt`` buffers of ``args``), c_next
    its proposal. The predictor is evaluated with the tangent when ``fresh`` (else the
    last one is kept), the first trial without it (a chord step with the predictor's).
    ``parallel``: rows in parallel. Returns the iterations used (max_iter + 1: not
    converged)."""
    r = _eval(parallel, lean, fresh, c, args)
    propose(c, c_old, c_next, tot, hrr, lin, x, y, cell_g, cell_qy, cols, carcass, ratio, dxc, dt,
            use_w)
    lam = 1.0
    committable = not lean      # the last evaluation is the full one at c
    for it in range(max_iter):
        if _change(c, c_next, dxc * x.shape[0], use_w) <= tol:
            if not committable:
                _eval(parallel, False, False, c, args)
            return it + 1
        for i in range(c.shape[0]):
            c_try[i] = c[i] + lam * (c_next[i] - c[i])
        r_try = _eval(parallel, False, it != 0, c_try, args)
        if r_try <= r * (1.0 - 1e-4 * lam) or lam <= 1.0 / 64.0:
            r = r_try
            _copy(c_try, c)
            propose(c, c_old, c_next, tot, hrr, lin, x, y, cell_g, cell_qy, cols, carcass, ratio,
                    dxc, dt, use_w)
            lam = min(1.0, 2.0 * lam)
            committable = True
        else:
            lam *= 0.5
            committable = False
    if not committable:
        _eval(parallel, False, False, c, args)
    return max_iter + 1


@njit(cache=True)
def _load_tangent(predictor, hrr, cols):
    """The tangent kept in ``predictor`` (rows PRED_H, PRED_COLS) into hrr and cols."""
    for m in range(N_H):
        hrr[m] = predictor[PRED_H + m // 3, m % 3]
    for m, col in enumerate((GXY_COL, K_COL, P_COL)):
        for i in range(cols.shape[0]):
            cols[i, col] = predictor[PRED_COLS + m, i]


@njit(cache=True)
def _store_tangent(hrr, cols, predictor):
    """hrr and the column tangents of cols into ``predictor`` (:func:`_load_tangent`)."""
    for m in range(N_H):
        predictor[PRED_H + m // 3, m % 3] = hrr[m]
    for m, col in enumerate((GXY_COL, K_COL, P_COL)):
        for i in range(cols.shape[0]):
            predictor[PRED_COLS + m, i] = cols[i, col]


@njit(cache=True)
def _padded_grid(x, qz, dxc, width):
    """Cell centres (width,) [m] continued past the grid at the spacing dxc, and the
    pressure (n_y, width) [Pa], zero past the grid (elastic_radial.PAD)."""
    n_y, n_x = qz.shape
    x_pad = np.empty(width)
    for i in range(width):
        x_pad[i] = x[i] if i < n_x else x[n_x - 1] + (i - n_x + 1) * dxc
    qz_pad = np.zeros((n_y, width))
    qz_pad[:, :n_x] = qz
    return x_pad, qz_pad


@njit(cache=True)
def _wrap_column(ex, ey, sliding, n_x):
    """Column n_x := column 0 (the bristle leaving cell 0) of a padded state."""
    for j in range(ex.shape[0]):
        ex[j, n_x], ey[j, n_x], sliding[j, n_x] = ex[j, 0], ey[j, 0], sliding[j, 0]


@njit(cache=True)
def _rotate(src, src_phase, dst, dst_phase):
    """The state ``src = (ex, ey, sliding)``, cell i at storage (i + src_phase) mod n_x,
    into ``dst`` with cell i at (i + dst_phase) mod n_x."""
    _rotate_array(src[0], src_phase, dst[0], dst_phase)
    _rotate_array(src[1], src_phase, dst[1], dst_phase)
    _rotate_array(src[2], src_phase, dst[2], dst_phase)


@njit(cache=True)
def _rotate_array(src, src_phase, dst, dst_phase):
    """One (n_y, n_x) array of :func:`_rotate`."""
    n_y, n_x = src.shape
    for j in range(n_y):
        s, d = src_phase % n_x, dst_phase % n_x
        for _ in range(n_x):
            dst[j, d] = src[j, s]
            s = s + 1 if s + 1 < n_x else 0
            d = d + 1 if d + 1 < n_x else 0


@njit(cache=True)
def _copy(src, dst):
    """dst[:] = src for 1-d arrays of the same length (a plain loop)."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(cache=True)
def _change(c, c_next, length, use_w):
    """Size of the Newton step [m]: max |du|, |dv|, |dpsi| * length (2a), |dw|."""
    change = max(abs(c_next[S_U] - c[S_U]), abs(c_next[S_V] - c[S_V]),
                 abs(c_next[S_PSI] - c[S_PSI]) * length)
    if use_w:
        for i in range(S_W, c.shape[0]):
            change = max(change, abs(c_next[i] - c[i]))
    return change


@njit(cache=True)
def _write_outputs(n, c, iters, tot, out, eout):
    out[n, O_FX], out[n, O_FY], out[n, O_MZ] = tot[R_FX], tot[R_FY], tot[R_MZ]
    out[n, O_STICK_AREA], out[n, O_LOADED_AREA] = tot[R_STICK], tot[R_LOADED]
    out[n, O_POWER] = tot[R_POWER]
    eout[n, E_U], eout[n, E_V], eout[n, E_PSI] = c[S_U], c[S_V], c[S_PSI]
    eout[n, E_ITER] = iters
    eout[n, E_INPUT_POWER] = tot[R_INPUT]
    eout[n, E_DAMPING_POWER] = tot[R_DAMP]
    eout[n, E_STORED] = tot[R_STORED]
    eout[n, E_OUTFLOW] = tot[R_OUT]
    eout[n, E_CARCASS_WORK] = tot[R_WORK]


@njit(cache=True, parallel=True)
def _evaluate(lean, with_tangent, c, cur_x, cur_y, cur_s, nxt_x, nxt_y, nxt_s, k0, x, y, qz,
              x_pad, qz_pad, entry, entry_frac, row_half_length, params, friction, fast,
              mu_slide, drive, n, c_old, ratio, use_w, cell_g, cell_qy, cells, sums, tot, hrr,
              cols, ddy_col, carcass):
    """All bristles of step n under carcass c into the ``nxt`` buffers, rows in parallel
    (``lean``: the Newton sums alone, see
    :func:`treadsim_kernels.elastic_radial.eval_row_radial`).

    Fills ``tot`` (row sums added in row order) and, with a string, ``cell_qy`` per cell;
    ``with_tangent``: also the tangent, ``hrr`` (H of the rigid modes) and the string's
    column tangents in ``cols`` (else they keep the last ones). Returns the norm of the
    residual [N].
    """
    n_y = cur_x.shape[0]
    _column_displacement(c, c_old, x, params[P_DX], use_w, ddy_col)
    for j in prange(n_y):
        _row(j, lean, with_tangent, c, cur_x, cur_y, cur_s, (nxt_x, nxt_y, nxt_s), k0, x, y,
             qz, (x_pad, qz_pad), entry, entry_frac, row_half_length, params, friction, fast,
             mu_slide, drive, n, c_old, ratio, cells, sums, ddy_col)
    return _totals(with_tangent, c, c_old, x, y, params, drive, n, ratio, use_w, cell_g,
                   cell_qy, sums, tot, hrr, cols, carcass)


@njit(cache=True)
def _evaluate_serial(lean, with_tangent, c, cur_x, cur_y, cur_s, nxt_x, nxt_y, nxt_s, k0, x,
                     y, qz, x_pad, qz_pad, entry, entry_frac, row_half_length, params,
                     friction, fast, mu_slide, drive, n, c_old, ratio, use_w, cell_g, cell_qy,
                     cells, sums, tot, hrr, cols, ddy_col, carcass):
    """:func:`_evaluate` with the rows in a plain loop on the calling thread, over
    borrowed arrays (:mod:`treadsim_kernels.borrow`); each row runs the same compiled code
    as in the ``prange`` loop (:func:`_row` makes the row index unsigned in both)."""
    n_y = cur_x.shape[0]
    _column_displacement(c, c_old, x, params[P_DX], use_w, ddy_col)
    cur_x, cur_y, cur_s = borrowed(cur_x), borrowed(cur_y), borrowed(cur_s)
    nxt_x, nxt_y, nxt_s = borrowed(nxt_x), borrowed(nxt_y), borrowed(nxt_s)
    qz, x, y, ddy_col = borrowed(qz), borrowed(x), borrowed(y), borrowed(ddy_col)
    qz_pad, x_pad = borrowed(qz_pad), borrowed(x_pad)
    cell_g, cell_qy, sums = borrowed(cell_g), borrowed(cell_qy), borrowed(sums)
    entry, entry_frac = borrowed(entry), borrowed(entry_frac)
    row_half_length, params, friction = borrowed(row_half_length), borrowed(params), \
        borrowed(friction)
    drive, c, c_old = borrowed(drive), borrowed(c), borrowed(c_old)
    for j in range(n_y):
        _row(j, lean, with_tangent, c, cur_x, cur_y, cur_s, (nxt_x, nxt_y, nxt_s), k0, x, y,
             qz, (x_pad, qz_pad), entry, entry_frac, row_half_length, params, friction, fast,
             mu_slide, drive, n, c_old, ratio, cells, sums, ddy_col)
    return _totals(with_tangent, c, c_old, x, y, params, drive, n, ratio, use_w, cell_g,
                   cell_qy, sums, tot, hrr, cols, carcass)


@njit(cache=True)
def _totals(with_tangent, c, c_old, x, y, params, drive, n, ratio, use_w, cell_g, cell_qy,
            sums, tot, hrr, cols, carcass):
    """After the rows of an evaluation: ``tot``, the tangent (``with_tangent``) and the
    residual norm [N] (:func:`_evaluate`)."""
    reduce_rows(sums, y, tot, hrr, with_tangent)
    if use_w and with_tangent:
        reduce_column_tangent(cell_g, x, y, cols)
    return residual_norm(c, c_old, tot, cell_qy, carcass, ratio, params[P_DX], drive[n, D_DT],
                         use_w)


@njit(cache=True)
def _column_displacement(c, c_old, x, dxc, use_w, ddy_col):
    """dd_y of a bristle arriving in cell i from cell i+1 (the same for every row) [m]."""
    n_x = x.shape[0]
    for i in range(n_x):
        x_next = x[i + 1] if i + 1 < n_x else x[i] + dxc
        d_now = c[S_V] + c[S_PSI] * x[i]
        d_prev = c_old[S_V] + c_old[S_PSI] * x_next
        if use_w:
            d_now += c[S_W + i]
            d_prev += c_old[S_W + i + 1] if i + 1 < n_x else 0.0
        ddy_col[i] = d_now - d_prev


@njit(cache=True, inline="always")
def _row(row, lean, with_tangent, c, cur_x, cur_y, cur_s, nxt, k0, x, y, qz, padded, entry,
         entry_frac, row_half_length, params, friction, fast, mu_slide, drive, n, c_old, ratio,
         cells, sums, ddy_col):
    """Row j of an evaluation. The state buffers ``cur_*`` and ``nxt = (ex, ey,
    sliding)`` are padded (:data:`elastic_radial.PAD` columns), ``padded = (x, qz)``
    padded likewise; the general loop gets the grid's n_x columns at ring phase k0 = 1;
    ``cells`` the string's ``(cell_g, cell_qy)`` or None. (At most 30 arguments: a call
    with more compiles to ``f(*args)``, which Numba cannot inline.)

    The row index ``row`` becomes the unsigned ``j`` here (the index of either loop may
    be signed), so that both loops call the same compiled row functions: one
    specialisation of each instead of two (8 of the radial row's 16 before, ~2 s each to
    compile)."""
    j = np.uint64(row)
    n_x = x.shape[0]
    nxt_x, nxt_y, nxt_s = nxt
    x_pad, qz_pad = padded
    yj, a_j, entry_j = y[j], row_half_length[j], entry[j]
    ddx = (c[S_U] - c[S_PSI] * yj) - (c_old[S_U] - c_old[S_PSI] * yj)
    ddy_entry = 0.0
    if 0 <= entry_j < n_x:
        ddy_entry = c[S_PSI] * (x[entry_j] - a_j)
        if cells is not None:
            ddy_entry += c[S_W + entry_j] - _w_at(x[0], a_j, c[S_W:], n_x, params[P_DX],
                                                  ratio)
    ddy_lin = (c[S_V] - c_old[S_V] - c_old[S_PSI] * params[P_DX], c[S_PSI] - c_old[S_PSI])
    if not fast:
        _eval_row(j, cur_x[:, :n_x], cur_y[:, :n_x], cur_s[:, :n_x],
                  (nxt_x[:, :n_x], nxt_y[:, :n_x], nxt_s[:, :n_x]), k0, x, yj, qz, entry_j,
                  entry_frac[j], a_j, params, friction, drive, n, ddx, ddy_col,
                  ddy_entry, cells, sums)
    elif lean and not with_tangent:     # F and M_z alone (a chord step follows)
        _radial(j, n_x, cur_x, cur_y, cur_s, None, None, x_pad, yj, qz_pad, entry_j,
                entry_frac[j], a_j, params, mu_slide, drive, n, ddx, ddy_col, ddy_lin,
                ddy_entry, cells, sums)
    elif lean:              # Newton sums only: no new state, no output sums
        _radial(j, n_x, cur_x, cur_y, cur_s, None, sums, x_pad, yj, qz_pad, entry_j,
                entry_frac[j], a_j, params, mu_slide, drive, n, ddx, ddy_col, ddy_lin,
                ddy_entry, cells, sums)
    elif with_tangent:
        _radial(j, n_x, cur_x, cur_y, cur_s, nxt, sums, x_pad, yj, qz_pad, entry_j,
                entry_frac[j], a_j, params, mu_slide, drive, n, ddx, ddy_col, ddy_lin,
                ddy_entry, cells, sums)
    else:                   # no tangent sums: the chord step reuses the last ones
        _radial(j, n_x, cur_x, cur_y, cur_s, nxt, None, x_pad, yj, qz_pad, entry_j,
                entry_frac[j], a_j, params, mu_slide, drive, n, ddx, ddy_col, ddy_lin,
                ddy_entry, cells, sums)


@njit(cache=True, inline="always")
def _radial(j, n_x, ex, ey, sliding, nxt, tangent, x, yj, qz, entry_j, frac_j, a_j, params,
            mu_slide, drive, n, ddx, ddy_col, ddy_lin, ddy_entry, cells, sums):
    """:func:`treadsim_kernels.elastic_radial.eval_row_radial` with the per-cell outputs of
    the string, or without (``cells`` None: compiled without them, so that the loop
    vectorises)."""
    eval_row_radial(j, n_x, ex, ey, sliding, nxt, tangent, x, yj, qz, entry_j, frac_j, a_j,
                    params, mu_slide, drive, n, ddx, ddy_col, ddy_lin, ddy_entry, cells, sums)


@njit(cache=True)
def _eval_row(j, ex, ey, sliding, nxt, k0, x, yj, qz, entry_j, frac_j, a_j, params, friction,
              drive, n, ddx, ddy_col, ddy_entry, cells, sums):
    """Row j with the general contact law (:func:`update_bristle`); stick tangent. The
    old state is read at ring phase k0, the new one written in cell order."""
    n_x = ex.shape[1]
    ex_n, ey_n, sl_n = nxt
    kx, ky, cx, cy = params[P_KX], params[P_KY], params[P_CX], params[P_CY]
    dxc, da = params[P_DX], params[P_DA]
    mu_stick, mu_restick = params[P_MU_STICK], params[P_MU_RESTICK]
    c_x, c_y, spin, dt = drive[n, D_CX], drive[n, D_CY], drive[n, D_SPIN], drive[n, D_DT]
    qscale = drive[n, D_QSCALE]
    for col in range(N_SUMS):
        sums[j, col] = 0.0
    vsx = c_x + spin * yj
    for i in range(n_x):
        k = i + k0
        if k >= n_x:
            k -= n_x
        q = qz[j, i] * qscale
        eox = ex[j, k]
        eoy = ey[j, k]
        if q <= 0.0 or i >= entry_j:
            # the stored bristle leaves the contact (or is already outside)
            sums[j, R_OUT] += 0.5 * (kx * eox * eox + ky * eoy * eoy) * da
        if q <= 0.0 or i > entry_j:
            set_cell(cells, j, i, 0.0, 0.0, 0.0)
            clear_state(j, i, nxt)
            continue
        if i == entry_j:
            eox = 0.0
            eoy = 0.0
            was_sliding = False
            h, xm = entering_path(frac_j, dt, x[i], dxc)
            ddx_i = 0.0
            ddy = ddy_entry
        else:
            was_sliding = sliding[j, k] == 1
            h = dt
            xm = x[i] + 0.5 * dxc
            ddx_i = ddx
            ddy = ddy_col[i]
        inv_h = 1.0 / h
        vsy = c_y - spin * xm
        enx, eny, tx, ty, slides, pw = update_bristle(
            eox, eoy, vsx, vsy, ddx_i, ddy, h, inv_h, q, kx, ky, cx, cy,
            mu_restick if was_sliding else mu_stick, friction)
        ex_n[j, i] = enx
        ey_n[j, i] = eny
        sl_n[j, i] = 1 if slides else 0
        sums[j, R_LOADED] += da
        gxx = 0.0 if slides else (kx + cx * inv_h) * da
        gyy = 0.0 if slides else (ky + cy * inv_h) * da
        if slides:
            sums[j, R_POWER] += pw * da
        else:
            sums[j, R_STICK] += da
        if i == entry_j:
            sums[j, R_GYY_ENTRY] += gyy * (x[i] - a_j) ** 2
            gxx = gyy = 0.0
        else:
            sums[j, R_GXX] += gxx
            sums[j, R_GYY] += gyy
            sums[j, R_GYY_X] += gyy * x[i]
            sums[j, R_GYY_XX] += gyy * x[i] * x[i]
        sums[j, R_FX] += tx * da
        sums[j, R_FY] += ty * da
        sums[j, R_MZ] += (x[i] * ty - yj * tx) * da
        sums[j, R_INPUT] -= (tx * vsx + ty * vsy) * da
        rx = (enx - eox) * inv_h
        ry = (eny - eoy) * inv_h
        sums[j, R_DAMP] += (cx * rx * rx + cy * ry * ry) * da
        sums[j, R_WORK] += (tx * ddx_i + ty * ddy) * da
        sums[j, R_STORED] += 0.5 * (kx * enx * enx + ky * eny * eny) * da
        set_cell(cells, j, i, 0.0, gyy, ty * da)
