"""Throughput of ``treadsim_kernels.advance_rigid`` and of its NumPy twin.

One measurement = one kernel call advancing the grid from undeformed bristles by
``steps = 2 * nx`` Courant-1 steps (two contact passes: the first fills the contact, the
second is the steady state), timed over repeats after a warm-up. Throughput is
``nx * rows * steps / median_time`` bristle updates per second.

Budgets keep the whole run short on a slow kernel:

* Numba: when one 1-thread call on the full grid would take longer than
  ``call_budget`` (estimated from a probe on two rows), only a subset of the rows is
  advanced (an even number, spread evenly over the width). Rows are independent with a
  rigid carcass and each row runs all its steps in a tight loop on one thread, so the
  cost per update does not depend on how many rows there are. ``rows_timed`` says so.
* NumPy twin: it is vectorised over the bristles of a step, so it needs enough of them
  (at least ``MIN_TWIN_BRISTLES`` per step) to run at its real speed; it uses the Numba
  rows or more. When the full two passes would exceed ``twin_budget`` it is timed on
  three windows of ``w`` steps, starting from the states the Numba kernel reaches at
  step 0 (fresh), nx/2 (half the first pass) and nx (steady state), and the time of
  the two passes is estimated as ``nx (t_0 + 2 t_mid + t_steady) / 4 + (steps - nx)
  t_steady`` from the per-step times (trapezoid over the first pass, exact for the
  second, whose steps all do the same work). ``numpy.method`` says which.
"""

from __future__ import annotations

import math
import statistics
import time

import numba
import numpy as np
import treadsim_kernels as tk
from treadsim_kernels import layout as L

from .problem import FZ, MU, Problem, make_problem, spread_rows
from .stats import repeats_for, time_repeats

MIN_TWIN_BRISTLES = 20_000


def warm_up() -> float:
    """First call of the kernel in this process (compile or cache load) [s]."""
    p = make_problem("coulomb", 8, 2)
    t0 = time.perf_counter()
    p.call(tk.advance_rigid, p.fresh_state())
    first = time.perf_counter() - t0
    q = make_problem("exponential", 8, 2)
    for th in thread_counts():
        numba.set_num_threads(th)
        q.call(tk.advance_rigid, q.fresh_state())
    return first


def thread_counts() -> list[int]:
    """1 and 2 threads (or what numba may use)."""
    return [t for t in (1, 2) if t <= numba.config.NUMBA_NUM_THREADS]


def _numba_call(p: Problem, state_box: list) -> None:
    p.call(tk.advance_rigid, state_box[0])


def _states_along(p: Problem, marks: list[int]) -> dict[int, tuple]:
    """Bristle states (copies) after ``m`` steps for each m in ``marks`` (Numba kernel)."""
    numba.set_num_threads(max(thread_counts()))
    state = p.fresh_state()
    done = 0
    states = {}
    for m in sorted(marks):
        if m > done:
            p.call(tk.advance_rigid, state, phase=done % p.nx, drive=p.drive[done:m])
            done = m
        states[m] = tuple(a.copy() for a in state)
    return states


def measure_twin(p: Problem, budget: float) -> dict:
    """NumPy twin throughput on problem ``p`` (already row-subset), see module doc."""
    nx, steps = p.nx, p.steps
    half = nx // 2
    states = _states_along(p, [0, half, nx])
    # probe: one steady step
    s = tuple(a.copy() for a in states[nx])
    t0 = time.perf_counter()
    p.call(tk.advance_rigid_numpy, s, phase=nx % nx, drive=p.drive[:1])
    t_step = time.perf_counter() - t0
    estimate = steps * t_step
    result: dict = {"rows_timed": p.ny}
    if estimate <= budget:
        reps = repeats_for(estimate, budget, lo=1, hi=3)
        box = [None]
        timing = time_repeats(lambda: p.call(tk.advance_rigid_numpy, box[0]), reps,
                              setup=lambda: box.__setitem__(0, p.fresh_state()))
        total = timing.median
        result.update(method="full", steps_timed=steps, repeats=timing.repeats,
                      spread=timing.spread, times_s=timing.times)
        # agreement with the Numba kernel on the same work
        ref = p.call(tk.advance_rigid, p.fresh_state())
        twin = p.call(tk.advance_rigid_numpy, p.fresh_state())
        result["max_force_difference_of_mu_fz"] = float(
            np.abs(ref[:, :3] - twin[:, :3]).max() / (MU * FZ))
    else:
        w = int(max(2, min(half, budget / (3.0 * t_step))))
        per_step = {}
        diffs = []
        for start in (0, half, nx):
            s = tuple(a.copy() for a in states[start])
            drive = p.drive[start:start + w]
            t0 = time.perf_counter()
            twin = p.call(tk.advance_rigid_numpy, s, phase=start % nx, drive=drive)
            per_step[start] = (time.perf_counter() - t0) / w
            s = tuple(a.copy() for a in states[start])
            ref = p.call(tk.advance_rigid, s, phase=start % nx, drive=drive)
            diffs.append(float(np.abs(ref[:, :3] - twin[:, :3]).max() / (MU * FZ)))
        t0_, tm, ts = per_step[0], per_step[half], per_step[nx]
        total = nx * (t0_ + 2.0 * tm + ts) / 4.0 + (steps - nx) * ts
        result.update(method="windows", window_steps=w, steps_timed=3 * w, repeats=1,
                      spread=None, per_step_s={"start": t0_, "mid_first_pass": tm,
                                               "steady": ts},
                      max_force_difference_of_mu_fz=max(diffs))
    result["estimated_time_s"] = total
    result["updates_per_s"] = p.nx * p.ny * steps / total
    return result


def measure(law: str, nx: int, ny: int, call_budget: float, measure_budget: float,
            twin_budget: float, with_twin: bool = True) -> list[dict]:
    """Entries (one per thread count) of ``law`` on an nx x ny grid."""
    full = make_problem(law, nx, ny)
    # probe on two rows, one thread: cost per row of a 2-pass call
    numba.set_num_threads(1)
    probe = full.subset(spread_rows(ny, min(ny, 2)))
    box = [probe.fresh_state()]
    t = time_repeats(lambda: _numba_call(probe, box), 1)
    per_row = t.median / probe.ny
    if per_row * ny <= call_budget:
        rows = np.arange(ny)
    else:
        count = max(4, 2 * int(call_budget / per_row / 2))
        rows = spread_rows(ny, min(count, ny))
    p = full if len(rows) == ny else full.subset(rows)
    estimate = per_row * p.ny
    entries = []
    base_rate = None
    for threads in thread_counts():
        numba.set_num_threads(threads)
        box = [p.fresh_state()]
        if estimate < 0.5:
            _numba_call(p, box)           # warm-up (threads, caches)
        reps = repeats_for(estimate / threads, measure_budget)
        timing = time_repeats(lambda b=box: _numba_call(p, b), reps, threads=threads,
                              setup=lambda b=box: b.__setitem__(0, p.fresh_state()))
        out = p.call(tk.advance_rigid, p.fresh_state())
        rate = p.updates / timing.median
        entry = {
            "kernel": f"rigid-{law}",
            "nx": nx,
            "ny": ny,
            "threads": threads,
            "updates_per_s": rate,
            "numpy_updates_per_s": None,
            "repeats": timing.repeats,
            "spread": timing.spread,
            "steps": p.steps,
            "rows_timed": p.ny,
            "updates_timed": p.updates,
            "median_s": timing.median,
            "times_s": timing.times,
            "cpu_share": timing.cpu_share,
            # 1 thread: the calling thread does the work, so updates per second of its
            # CPU time is a rate that descheduling by other processes does not lower
            "updates_per_thread_cpu_s": (p.updates / statistics.median(timing.thread_times)
                                         if threads == 1 and min(timing.thread_times) > 0
                                         else None),
            "stick_fraction": float(out[-1, L.O_STICK_AREA] / out[-1, L.O_LOADED_AREA]),
            "fy_rows_timed_N": float(out[-1, L.O_FY]),
        }
        if threads == 1:
            base_rate = rate
        elif base_rate:
            entry["speedup_vs_1_thread"] = rate / base_rate
            entry["parallel_efficiency"] = rate / base_rate / threads
        entries.append(entry)
    if with_twin:
        need = min(ny, max(p.ny, math.ceil(MIN_TWIN_BRISTLES / nx)))
        pt = p if need == p.ny else full.subset(spread_rows(ny, need))
        twin = measure_twin(pt, twin_budget)
        for entry in entries:
            entry["numpy_updates_per_s"] = twin["updates_per_s"]
            entry["numba_over_numpy"] = entry["updates_per_s"] / twin["updates_per_s"]
            entry["numpy"] = twin
    numba.set_num_threads(max(thread_counts()))
    return entries
