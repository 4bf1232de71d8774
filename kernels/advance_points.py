"""Advance a batch of rigid-carcass bristle grids (points), one row loop per law (Numba).

The row loops are those of :mod:`treadsim_kernels.advance` (imported, not copied); what
this module adds is how they are scheduled. A work item is a range of rows of one point
(``items[t] = (p, j0, j1)``) that runs all its steps on one thread, so a batch of points
runs its points' row ranges on the threads (no barrier inside a point) and a single large
point its rows in parallel, in one kernel call each. After the parallel loop the rows of
every point are summed in the fixed order 0..n_y-1 (:func:`row_pieces.sum_rows`), so each
point's totals are bitwise the same whatever the items, the thread count or the order in
which threads take items; they equal :func:`advance.advance_rigid`'s on that point to
rounding (both kernels are compiled with ``reassoc``: LLVM may order a row's sums
differently in the two for the CPU it compiles for).

There is one kernel per row loop (``advance_<loop>``, :data:`KERNELS`, chosen in Python
by :func:`row_loop`), so that a scenario compiles only the row loop its law takes. On one
thread (``n_workers = 1`` after ``numba.set_num_threads(1)``) the same compiled code runs
every item on the calling thread, with no other thread woken.

Arguments (float64 unless noted); P points of one grid shape (n_y, n_x):

  ex, ey      (P, n_y, n_x)  deflections [m], ring buffers, updated in place
  sliding     (P, n_y, n_x)  uint8, 1 = sliding, updated in place
  phase       (P,)           int64, ring-buffer phase of each point at entry
  x           (P, n_x)       cell centres [m]
  y           (P, n_y)       row centres [m]
  qz          (P, n_y, n_x)  vertical pressure [Pa]
  entry       (P, n_y)       int64, entry cell of each row
  entry_frac  (P, n_y)       share of a step the entering bristle travels in the contact
  params      (P, N_PARAMS)  see layout
  friction    (>= 2,)        packed friction law, the same for every point
  drive       (P, n_steps, N_DRIVE)
  items       (n_items, 3)   int64 (point, first row, end row); every row of every
                             point once
  n_workers   int            threads that take items (at most Numba's thread count)
  row_out     (P, n_steps, n_y, N_OUT) scratch, overwritten
  out         (P, n_steps, N_OUT)      totals of each point after each step, overwritten
"""

import numpy as np
from numba import njit, prange

from ._atomic import fetch_add
from .advance import _advance_row, _advance_row_coulomb, _advance_rows_isotropic
from .layout import P_CX, P_CY, P_KX, P_KY
from .row_pieces import is_radial_return, sliding_coefficient, sum_rows

__all__ = ["ROW_LOOPS", "KERNELS", "row_loop"]

ROW_LOOPS = ("coulomb", "isotropic", "general")
"""The row loops of :mod:`treadsim_kernels.advance`: radial return (coulomb,
static-kinetic; isotropic, undamped), isotropic stiffness and damping with any law, and
any law and anisotropy."""


def row_loop(params, friction) -> str:
    """The row loop :func:`advance.advance_rigid` takes for ``params`` (N_PARAMS,) and the
    packed law ``friction`` (the same test, evaluated in Python)."""
    if is_radial_return.py_func(params, friction):
        return "coulomb"
    if params[P_KX] == params[P_KY] and params[P_CX] == params[P_CY]:
        return "isotropic"
    return "general"


@njit(cache=True, inline="always")
def _sum_points(row_out, out):
    for p in range(out.shape[0]):
        sum_rows(row_out[p], out[p], 0)


@njit(cache=True, parallel=True)
def advance_coulomb(ex, ey, sliding, phase, x, y, qz, entry, entry_frac, params,
                    friction, drive, items, n_workers, row_out, out):
    """The items on ``n_workers`` threads, each taking the next item when it is done
    (dynamic scheduling), with the radial-return row loop (module docstring)."""
    mu_slide = sliding_coefficient(friction)
    taken = np.zeros(1, dtype=np.int64)
    for _ in prange(n_workers):
        while True:
            t = fetch_add(taken, 1)
            if t >= items.shape[0]:
                break
            p = items[t, 0]
            for j in range(items[t, 1], items[t, 2]):
                _advance_row_coulomb(j, ex[p], ey[p], sliding[p], phase[p], x[p], y[p, j],
                                     qz[p], entry[p, j], entry_frac[p, j], params[p], mu_slide,
                                     drive[p], row_out[p])
    _sum_points(row_out, out)


@njit(cache=True, parallel=True)
def advance_isotropic(ex, ey, sliding, phase, x, y, qz, entry, entry_frac, params,
                      friction, drive, items, n_workers, row_out, out):
    """The items on ``n_workers`` threads, each taking the next item when it is done
    (dynamic scheduling), with the isotropic row loop (module docstring)."""
    taken = np.zeros(1, dtype=np.int64)
    for _ in prange(n_workers):
        while True:
            t = fetch_add(taken, 1)
            if t >= items.shape[0]:
                break
            p = items[t, 0]
            _advance_rows_isotropic(items[t, 1], items[t, 2], ex[p], ey[p], sliding[p],
                                    phase[p], x[p], y[p], qz[p], entry[p], entry_frac[p],
                                    params[p], friction, drive[p], row_out[p])
    _sum_points(row_out, out)


@njit(cache=True, parallel=True)
def advance_general(ex, ey, sliding, phase, x, y, qz, entry, entry_frac, params,
                    friction, drive, items, n_workers, row_out, out):
    """The items on ``n_workers`` threads, each taking the next item when it is done
    (dynamic scheduling), with the general row loop (module docstring)."""
    taken = np.zeros(1, dtype=np.int64)
    for _ in prange(n_workers):
        while True:
            t = fetch_add(taken, 1)
            if t >= items.shape[0]:
                break
            p = items[t, 0]
            for j in range(items[t, 1], items[t, 2]):
                _advance_row(j, ex[p], ey[p], sliding[p], phase[p], x[p], y[p, j],
                             qz[p], entry[p, j], entry_frac[p, j], params[p], friction,
                             drive[p], row_out[p])
    _sum_points(row_out, out)


KERNELS = {"coulomb": advance_coulomb, "isotropic": advance_isotropic,
           "general": advance_general}
"""The kernel of each row loop."""
