"""The rigid-carcass kernel calls of the bristle binding, and how they are scheduled.

With a rigid carcass the rows of a point do not interact, nor do the points of a steady
sweep (one contact pass flushes every bristle, so a point does not depend on the one
before; ``steady.py``). The kernels of :mod:`treadsim_kernels.advance_points` take work
items, a range of rows of one point each, that threads take one at a time; this module
chooses the items:

- ``points``: a batch of points, one item per point (:func:`run_points`): no barrier
  inside a point, one kernel call for the batch;
- ``rows``: one point whose call is large enough to pay for starting the threads, one
  item per row (:func:`run_rows`);
- ``serial``: the calling thread alone (one thread, or a small call).

Every choice gives each point bitwise the same totals and state (the rows of a point are
summed in the fixed order 0..n_y-1 after the items are done), so the choice is free to
follow the size of the call. Like :mod:`.binding`, this module imports
:mod:`treadsim_kernels`; nothing above the binding does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray
from treadsim_kernels import layout as L
from treadsim_kernels.advance_points import KERNELS, row_loop

__all__ = ["PARALLEL_MIN_UPDATES", "BATCH_UPDATES", "LOOP_COST", "PointRun", "batch_cap",
           "batch_pays", "cost_of",
           "schedule", "run_rows", "run_points", "loop_of"]

FloatArray = NDArray[np.float64]

LOOP_COST = {"coulomb": 1.0, "isotropic": 10.0, "general": 20.0}
"""Time of a bristle update on each row loop (:data:`treadsim_kernels.advance_points.
ROW_LOOPS`) relative to the coulomb loop's, for scheduling, with a speed-independent
law (coulomb, static-kinetic) or the exponential law on the isotropic loop (its lockstep
solve); other laws use :data:`SCALAR_SOLVE_COST` (:func:`cost_of`). Measured on one
thread, 2026-12-24, same run, 200 x 50: coulomb 902 M/s, the exponential law on the
isotropic loop 112 M/s, the general loop 48 M/s (coulomb, K_x != K_y)."""

SCALAR_SOLVE_COST = 75.0
"""The cost of an update whose sliding bristles are solved one by one by
``contact.sliding_speed`` with a speed-dependent law: the exponential law on the general
loop, 12 M/s in the run of :data:`LOOP_COST`; taken for the other speed-dependent laws
too (not measured separately)."""


def cost_of(loop: str, friction: FloatArray) -> float:
    """Cost of a bristle update (coulomb loop = 1) on row loop ``loop`` with the packed
    law ``friction``: :data:`LOOP_COST`, or :data:`SCALAR_SOLVE_COST` for a
    speed-dependent law off the lockstep solve."""
    law = int(friction[0])
    if loop == "coulomb" or law in (L.F_COULOMB, L.F_STATIC_KINETIC):
        return LOOP_COST[loop]
    if loop == "isotropic" and law == L.F_EXPONENTIAL:
        return LOOP_COST[loop]
    return SCALAR_SOLVE_COST


PARALLEL_MIN_UPDATES = 240_000_000
"""A kernel call of fewer coulomb-equivalent bristle updates (updates x
:func:`cost_of`), about 0.2 s on one thread, runs on the calling thread: beside a
process that keeps a core busy, every call on two threads waits 5-35 ms for the thread
that shares that core to be scheduled (a tiny parallel call took 8 ms there against
0.01 ms idle), which a shorter call does not win back (issue 14)."""

BATCH_UPDATES = 480_000_000
"""Coulomb-equivalent bristle updates of one batch of points at most (:func:`batch_cap`,
:func:`run_points`): about 0.4 s on one thread and 0.2-0.3 s on two, so that a signal is
honoured within about that between calls (:mod:`treadsim.interrupts`) and a batch is
long enough to pay for its threads (:data:`PARALLEL_MIN_UPDATES`)."""

BATCH_ROW_OUT_BYTES = 64 * 2**20
"""A batch's scratch ``row_out`` (48 B per row and step) stays below this."""


def batch_cap(n_y: int, n_x: int, cost: float) -> int:
    """Points per batch (at least 1) of points of n_y x n_x bristles at ``cost`` per
    update (:func:`cost_of`) whose first pass and check step take n_x + 1 steps:
    :data:`BATCH_UPDATES` and :data:`BATCH_ROW_OUT_BYTES`."""
    steps = n_x + 1
    by_work = BATCH_UPDATES / (n_y * n_x * steps * cost)
    by_memory = BATCH_ROW_OUT_BYTES / (steps * n_y * L.N_OUT * 8)
    return max(1, int(min(by_work, by_memory)))


def batch_pays(n_points: int, n_y: int, n_x: int, cost: float) -> bool:
    """True when a batch of ``n_points`` points (first pass and check step, n_x + 1
    steps) at ``cost`` per update is long enough to run on more threads
    (:data:`PARALLEL_MIN_UPDATES`): below that the points are solved one after the other
    as on one thread."""
    return n_points * n_y * n_x * (n_x + 1) * cost >= PARALLEL_MIN_UPDATES


def loop_of(params: FloatArray, friction: FloatArray) -> str:
    """The row loop (``coulomb``, ``isotropic`` or ``general``) of a packed point."""
    return row_loop(params, friction)


def schedule(n_points: int, n_rows: int, updates: int, threads: int | None = None,
             cost: float = 1.0) -> str:
    """``points``, ``rows`` or ``serial`` for a call of ``n_points`` points of ``n_rows``
    rows and ``updates`` bristle updates in all at ``cost`` per update (:func:`cost_of`),
    on ``threads`` threads (default: Numba's current count)."""
    threads = numba.get_num_threads() if threads is None else threads
    if threads < 2 or updates * cost < PARALLEL_MIN_UPDATES:
        return "serial"
    if n_points >= 2 * threads:
        return "points"
    return "rows" if n_rows >= 2 * threads else "serial"


def run_rows(ex: FloatArray, ey: FloatArray, sliding: NDArray[np.uint8], phase: int,
             x: FloatArray, y: FloatArray, qz: FloatArray, entry: NDArray[np.int64],
             entry_frac: FloatArray, params: FloatArray, friction: FloatArray,
             drive: FloatArray, row_out: FloatArray, out: FloatArray) -> None:
    """:func:`treadsim_kernels.advance_rigid`'s call (same arguments, one point), run on
    the rows in parallel or serially as :func:`schedule` chooses."""
    n_y, n_x = ex.shape
    loop = loop_of(params, friction)
    how = schedule(1, n_y, n_y * n_x * drive.shape[0], cost=cost_of(loop, friction))
    _call(KERNELS[loop], how,
          (ex[None], ey[None], sliding[None], np.array([phase], dtype=np.int64), x[None],
           y[None], qz[None], entry[None], entry_frac[None], params[None], friction,
           drive[None]), _items(1, n_y, per_row=how == "rows"), row_out[None], out[None])


def _call(kernel, how: str, args: tuple, items: NDArray[np.int64], row_out: FloatArray,
          out: FloatArray) -> None:
    """``kernel(*args, items, n_workers, row_out, out)``: on the calling thread alone for
    ``serial`` (Numba's thread count set to 1 for the call: no other thread is woken),
    else on every thread."""
    threads = numba.get_num_threads()
    if how != "serial" and threads > 1:
        kernel(*args, items, threads, row_out, out)
        return
    numba.set_num_threads(1)
    try:
        kernel(*args, items, 1, row_out, out)
    finally:
        numba.set_num_threads(threads)


POINT_PIECES = 4
"""Work items per point of a batch run points-in-parallel: each point's rows in this many
ranges, so that the last items of a call are small and a thread on a core that another
process keeps busy holds up the call for a quarter of a point, not a whole one."""


def _items(n_points: int, n_rows: int, per_row: bool) -> NDArray[np.int64]:
    """Work items (n_items, 3) = (point, first row, end row): every row of every point
    (``per_row``), else every point in :data:`POINT_PIECES` ranges of rows (fewer when it
    has fewer rows), in point order. The rows of a point are summed in order after all
    items are done, so the split does not change a bit."""
    if not per_row:
        pieces = min(POINT_PIECES, n_rows)
        edges = np.arange(pieces + 1, dtype=np.int64) * n_rows // pieces
        items = np.zeros((n_points * pieces, 3), dtype=np.int64)
        items[:, 0] = np.repeat(np.arange(n_points), pieces)
        items[:, 1] = np.tile(edges[:-1], n_points)
        items[:, 2] = np.tile(edges[1:], n_points)
        return items
    items = np.zeros((n_points * n_rows, 3), dtype=np.int64)
    items[:, 0] = np.repeat(np.arange(n_points), n_rows)
    items[:, 1] = np.tile(np.arange(n_rows), n_points)
    items[:, 2] = items[:, 1] + 1
    return items


@dataclass
class PointRun:
    """One point of a batch after :func:`run_points`: its totals ``out`` (n_steps, N_OUT),
    its bristles ``ex``, ``ey``, ``sliding`` (n_y, n_x) and the phase after the steps, and
    the power of each row in the last step [W] (``row_power``, (n_y,))."""

    out: FloatArray
    ex: FloatArray
    ey: FloatArray
    sliding: NDArray[np.uint8]
    phase: int
    row_power: FloatArray


def run_points(grids: list, qz: list[FloatArray], params: list[FloatArray],
               friction: FloatArray, phases: list[int], drives: list[FloatArray]
               ) -> list[PointRun]:
    """Run each point of a batch from undeformed bristles at its phase ``phases[p]`` over
    its ``drives[p]`` (n_steps, N_DRIVE) (the same n_steps for all), one kernel call:
    points in parallel (:func:`schedule`), else on the calling thread.

    ``grids[p]`` (:class:`treadsim.grid.BristleGrid`, one shape (n_y, n_x) for all),
    ``qz[p]`` (n_y, n_x) [Pa] and ``params[p]`` (N_PARAMS,) are the points' packed inputs;
    ``friction`` their packed law (one law, one row loop). The caller bounds the batch
    (:func:`batch_cap`)."""
    n_p = len(grids)
    n_y, n_x = grids[0].n_y, grids[0].n_x
    n_steps = drives[0].shape[0]
    ex = np.zeros((n_p, n_y, n_x))
    ey = np.zeros((n_p, n_y, n_x))
    sliding = np.zeros((n_p, n_y, n_x), dtype=np.uint8)
    args = (ex, ey, sliding, np.asarray(phases, dtype=np.int64),
            np.stack([g.x for g in grids]), np.stack([g.y for g in grids]), np.stack(qz),
            np.stack([g.entry for g in grids]).astype(np.int64),
            np.stack([g.entry_frac for g in grids]), np.stack(params), friction,
            np.ascontiguousarray(np.stack(drives)))
    row_out = np.empty((n_p, n_steps, n_y, L.N_OUT))
    out = np.empty((n_p, n_steps, L.N_OUT))
    loop = loop_of(params[0], friction)
    how = schedule(n_p, n_y, n_p * n_y * n_x * n_steps, cost=cost_of(loop, friction))
    _call(KERNELS[loop], how, args,
          _items(n_p, n_y, per_row=how == "rows"), row_out, out)
    return [PointRun(out[p], ex[p], ey[p], sliding[p], (phases[p] + n_steps) % n_x,
                     row_out[p, -1, :, L.O_POWER].copy()) for p in range(n_p)]
