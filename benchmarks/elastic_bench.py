"""Cost of the elastic-carcass kernel relative to the rigid one (issue 14: aim <= 2x).

The problem of :mod:`benchmarks.problem` (coulomb) on an elastic carcass with the
Grosch-wheel estimate of compound A (``docs/physics.md``): c_x = c_y = 1.90e5 N/m,
c_psi = 20.8 N m/rad. Two cases, each over the rigid benchmark's drive (two contact
passes):

- transient: from undeformed bristles and carcass at rest, every step couples the
  carcass (two bristle evaluations per step: the predictor, one Newton trial);
- steady: a point of a steady sweep, i.e. the carcass the steady solver uses (shifts
  held, no dampers: c_psi alone, ``treadsim.solvers.bristle.steady.steady_carcass``)
  from the state four passes of the same drive left (the warm start of the next pass).

Rigid, transient and steady are timed in turn within each repeat (interleaved), so the
ratios compare like with like on a noisy machine; the ratios of thread CPU time are
given beside the wall-time ones (on one thread the kernel runs on the calling thread).
"""

from __future__ import annotations

import statistics

import numba
import numpy as np
import treadsim_kernels as tk
from treadsim_kernels import layout as L

from .problem import A, Problem, make_problem
from .stats import relative_spread, time_repeats

GRIDS = ((200, 50), (400, 100))
CARCASS = {L.C_KX: 1.90e5, L.C_KY: 1.90e5, L.C_KPSI: 20.8}
STEADY_CARCASS = {L.C_KPSI: 20.8}
"""The steady solver's carcass: shifts held, no dampers (c_psi alone)."""
WARM_PASSES = 4
"""Passes of the drive (two contact passes each) run before a steady repeat."""


def _pack(values: dict[int, float]) -> np.ndarray:
    carcass = np.zeros(L.N_CARCASS)
    for index, value in values.items():
        carcass[index] = value
    carcass[L.C_TOL], carcass[L.C_MAX_ITER] = 1e-12, 50
    return carcass


def _elastic_call(p: Problem, state, carcass: np.ndarray) -> np.ndarray:
    """One call over ``p.drive`` from ``state`` (updated in place); its ``eout``."""
    ex, ey, sliding, cstate = state
    n = p.drive.shape[0]
    out, eout = np.empty((n, L.N_OUT)), np.empty((n, L.N_EOUT))
    tk.advance_elastic(ex, ey, sliding, 0, p.x, p.y, p.qz, p.entry, p.entry_frac,
                       np.full(p.ny, A), p.params, p.friction, carcass, cstate,
                       tk.new_predictor(p.nx), p.drive, np.zeros((p.ny, p.nx, 2)),
                       np.zeros((p.ny, p.nx)), out, eout)
    return eout


def _fresh(p: Problem):
    ex, ey, sliding = p.fresh_state()
    return ex, ey, sliding, np.zeros(L.S_W + p.nx)


def _warm_steady(p: Problem, carcass: np.ndarray):
    """The state after WARM_PASSES calls from rest (near the steady state)."""
    state = _fresh(p)
    for _ in range(WARM_PASSES):
        _elastic_call(p, state, carcass)
    return state


def measure(grids=GRIDS, repeats: int = 3) -> list[dict]:
    """``kernels`` entries ``elastic-coulomb`` (the transient) with the rigid rate of the
    same run and the steady case's figures (``steady_*``)."""
    transient_carcass, steady_carcass = _pack(CARCASS), _pack(STEADY_CARCASS)
    entries = []
    for nx, ny in grids:
        p = make_problem("coulomb", nx, ny)
        for threads in (1, 2):
            numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
            warm = _warm_steady(p, steady_carcass)
            eout = _elastic_call(p, _fresh(p), transient_carcass)   # warm-up, iterations
            steady_eout = _elastic_call(p, tuple(a.copy() for a in warm), steady_carcass)
            p.call(tk.advance_rigid, p.fresh_state())
            box: list = [None]
            runs = {
                "rigid": (lambda b=box, q=p: q.call(tk.advance_rigid, b[0]),
                          lambda b=box, q=p: b.__setitem__(0, q.fresh_state())),
                "transient": (lambda b=box, q=p: _elastic_call(q, b[0], transient_carcass),
                              lambda b=box, q=p: b.__setitem__(0, _fresh(q))),
                "steady": (lambda b=box, q=p: _elastic_call(q, b[0], steady_carcass),
                           lambda b=box, w=warm: b.__setitem__(0, tuple(a.copy() for a in w))),
            }
            times: dict[str, list[float]] = {name: [] for name in runs}
            cpu: dict[str, list[float]] = {name: [] for name in runs}
            shares = []
            for _ in range(repeats):            # interleaved: rigid, transient, steady
                for name, (run, setup) in runs.items():
                    t = time_repeats(run, 1, threads=threads, setup=setup)
                    times[name] += t.times
                    cpu[name] += t.thread_times
                    if name != "rigid":
                        shares.append(t.cpu_share)
            med = {name: statistics.median(ts) for name, ts in times.items()}
            med_cpu = {name: statistics.median(ts) for name, ts in cpu.items()}
            entries.append({
                "kernel": "elastic-coulomb", "nx": nx, "ny": ny, "threads": threads,
                "updates_per_s": p.updates / med["transient"], "numpy_updates_per_s": None,
                "repeats": repeats, "spread": relative_spread(times["transient"]),
                "rigid_updates_per_s": p.updates / med["rigid"],
                "elastic_over_rigid_cost": med["transient"] / med["rigid"],
                "carcass_iterations_per_step": float(np.mean(eout[:, L.E_ITER])),
                "steady_updates_per_s": p.updates / med["steady"],
                "steady_over_rigid_cost": med["steady"] / med["rigid"],
                "steady_carcass_iterations_per_step": float(np.mean(steady_eout[:, L.E_ITER])),
                "elastic_over_rigid_thread_cpu": (med_cpu["transient"] / med_cpu["rigid"]
                                                  if threads == 1 else None),
                "steady_over_rigid_thread_cpu": (med_cpu["steady"] / med_cpu["rigid"]
                                                 if threads == 1 else None),
                "cpu_share": min(shares), "steps": p.steps, "rows_timed": ny,
            })
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return entries
