"""Cost of the elastic-carcass kernel relative to the rigid one (issue 5: aim <= 2x).

The problem of :mod:`benchmarks.problem` (coulomb) on an elastic carcass with the
Grosch-wheel estimate of compound A (``docs/physics.md``): c_x = c_y = 1.90e5 N/m,
c_psi = 20.8 N m/rad. Both kernels advance the same grid from undeformed bristles by two
contact passes (a transient: every step couples the carcass); the rigid kernel is timed
in the same loop, so the ratio compares like with like on a noisy machine.
"""

from __future__ import annotations

import numba
import numpy as np
import treadsim_kernels as tk
from treadsim_kernels import layout as L

from .problem import A, make_problem
from .stats import time_repeats

GRIDS = ((200, 50), (400, 100))
CARCASS = {L.C_KX: 1.90e5, L.C_KY: 1.90e5, L.C_KPSI: 20.8}


def _elastic_call(p, state) -> np.ndarray:
    ex, ey, sliding, cstate = state
    carcass = np.zeros(L.N_CARCASS)
    for index, value in CARCASS.items():
        carcass[index] = value
    carcass[L.C_TOL], carcass[L.C_MAX_ITER] = 1e-12, 50
    n = p.drive.shape[0]
    out, eout = np.empty((n, L.N_OUT)), np.empty((n, L.N_EOUT))
    tk.advance_elastic(ex, ey, sliding, 0, p.x, p.y, p.qz, p.entry, p.entry_frac,
                       np.full(p.ny, A), p.params, p.friction, carcass, cstate,
                       np.zeros((3, cstate.size)), p.drive,
                       np.zeros((p.ny, p.nx, 2)), np.zeros((p.ny, p.nx)), out, eout)
    return eout


def _fresh(p):
    ex, ey, sliding = p.fresh_state()
    return ex, ey, sliding, np.zeros(L.S_W + p.nx)


def measure(grids=GRIDS, repeats: int = 3) -> list[dict]:
    """``kernels`` entries ``elastic-coulomb`` with the rigid rate of the same run."""
    entries = []
    for nx, ny in grids:
        p = make_problem("coulomb", nx, ny)
        for threads in (1, 2):
            numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
            box = [_fresh(p)]
            eout = _elastic_call(p, box[0])                 # warm-up and iteration count
            elastic = time_repeats(lambda b=box, q=p: _elastic_call(q, b[0]), repeats,
                                   threads=threads,
                                   setup=lambda b=box, q=p: b.__setitem__(0, _fresh(q)))
            rbox = [p.fresh_state()]
            rigid = time_repeats(lambda b=rbox, q=p: q.call(tk.advance_rigid, b[0]), repeats,
                                 threads=threads,
                                 setup=lambda b=rbox, q=p: b.__setitem__(0, q.fresh_state()))
            entries.append({
                "kernel": "elastic-coulomb", "nx": nx, "ny": ny, "threads": threads,
                "updates_per_s": p.updates / elastic.median, "numpy_updates_per_s": None,
                "repeats": elastic.repeats, "spread": elastic.spread,
                "rigid_updates_per_s": p.updates / rigid.median,
                "elastic_over_rigid_cost": elastic.median / rigid.median,
                "carcass_iterations_per_step": float(np.mean(eout[:, L.E_ITER])),
                "cpu_share": elastic.cpu_share, "steps": p.steps, "rows_timed": ny,
            })
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return entries
