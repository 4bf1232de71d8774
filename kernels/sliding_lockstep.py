"""Sliding speeds of many bristles of the exponential law at once, in lockstep (Numba).

The isotropic exponential law's sliding speed solves ``g(v) = D v + mu(v) q_z - |e*| = 0``
with ``mu = mu_k + (mu_s - mu_k) exp(-(v/v_c)^n)`` by the safeguarded Halley iteration of
:func:`treadsim_kernels.contact._isotropic_exponential` (equations there and in
``docs/physics.md``, "Contact law per bristle"). Solved one bristle at a time the
iteration is a chain of branches around a libm ``exp`` call and does not vectorise.

Here the sliding bristles of a block of rows are gathered into 1-D arrays and iterated
together:

* one *pass* applies one iteration to every bristle still active, branch-free
  (:func:`halley_step` computes every candidate and selects), with the ``exp`` of
  :mod:`treadsim_kernels.fast_exp`, so the loop compiles to vector instructions;
* a bristle leaves the set when it meets the stopping test of the scalar solve (g = 0,
  an accepted last Halley step, or a bracket narrower than ``REL_TOL |e*| / D``);
* passes repeat while at least a quarter of the bristles is still active, then the rest
  continue one by one with the same step (:data:`contact.MAX_ITER` iterations in all).

Every bristle therefore takes exactly the iterations of the scalar solve: the results
differ from it only through ``fast_exp`` (<= 1 ulp from ``math.exp`` measured over the
range used) and the one division per step of :func:`halley_step`, within the root's
tolerance, and do not depend on how many bristles are solved together or when the
passes stop.
Compiled without fastmath flags (the arithmetic and its order are the scalar solve's).
Bristles of a falling law past the well-posedness bound (``contact._single_root``
false) are marked for the general solve of the caller.
"""

import math

import numpy as np
from numba import njit

from .contact import CURVATURE_ACCEPT, HALLEY_ACCEPT, MAX_ITER, REL_TOL, sliding_speed
from .fast_exp import fast_exp
from .row_pieces import sliding_update, trial_stress

__all__ = ["ACTIVE", "CONVERGED", "GENERAL", "gather_sliding", "halley_step",
           "lockstep_scratch", "scatter_sliding", "solve_exponential",
           "solve_gathered", "steepest_fall"]

CONVERGED, ACTIVE, GENERAL = 0, 1, 2
"""States of a gathered bristle: solved; still iterating; left to the general solve."""

LOCKSTEP_SHARE = 4
"""Passes in lockstep continue while at least 1/LOCKSTEP_SHARE of the bristles is active."""


@njit(cache=True, inline="always")
def steepest_fall(mu_s, mu_k, v_c, n):
    """max(-dmu/dv) [s/m] of the exponential law for n > 1 (as ``contact._single_root``):
    ``(mu_s - mu_k) (n/v_c) s^((n-1)/n) exp(-s)`` with ``s = (n-1)/n``; 0 for n <= 1
    (mu convex, one root for any damping)."""
    if n <= 1.0:
        return 0.0
    s = (n - 1.0) / n
    return (mu_s - mu_k) * n / v_c * math.exp(s * math.log(s) - s)


@njit(cache=True, inline="always", error_model="numpy")
def halley_step(v, lo, hi, e, span, muk_q, d, tol, accept, inv_vc, n):
    """One iteration of ``contact._isotropic_exponential`` from iterate v in the bracket
    (lo, hi) [m/s], branch-free (the Halley and the Newton step from one division, so
    they may differ from the scalar solve's in the last bit). ``e`` = |e*| [Pa],
    ``span`` = (mu_s - mu_k) q_z [Pa], ``muk_q`` = mu_k q_z [Pa], ``d`` = K dt + C
    [N s/m^3], ``tol`` and ``accept`` the bracket and step thresholds [m/s], ``inv_vc`` =
    1/v_c [s/m].

    Returns ``(v, lo, hi, done)``: the next iterate (or the final one when done) and the
    bracket after this iteration."""
    r = v * inv_vc
    if n == 1.0:
        rn = r
        t = inv_vc
        t2 = inv_vc * inv_vc
    elif n == 2.0:
        rn = r * r
        t = 2.0 * r * inv_vc
        t2 = 2.0 * (2.0 * rn - 1.0) * inv_vc * inv_vc
    else:
        rn = fast_exp(n * math.log(r))
        t = n * rn / v
        t2 = t * (n * rn - n + 1.0) / v
    m = span * fast_exp(-rn)
    g = d * v + muk_q + m - e
    root = g == 0.0
    above = g > 0.0
    hi = v if above else hi
    lo = lo if above else v
    g1 = d - m * t
    gg2 = g * m * t2
    g1sq = g1 * g1
    den = g1sq - 0.5 * gg2
    inv = 1.0 / (g1 * den)          # one division for both candidate steps
    halley = (g1 > 0.0) & (abs(gg2) < g1sq)
    v_h = v - g * g1 * g1 * inv     # g g' / (g'^2 - g g''/2)
    last = halley & (abs(v_h - v) <= accept) & (abs(gg2) <= CURVATURE_ACCEPT * g1sq)
    v_last = min(max(v_h, lo), hi)
    v_new = v_h if halley else (v - g * den * inv if g1 > 0.0 else 0.5 * (lo + hi))
    v_new = v_new if (lo < v_new) & (v_new < hi) else 0.5 * (lo + hi)
    narrow = hi - lo <= tol
    done = root | last | narrow
    v_next = v_last if (last & (not root)) else (v if done else v_new)
    return v_next, lo, hi, done


@njit(cache=True, error_model="numpy", fastmath=False)
def solve_exponential(count, e, q, v, lo, hi, h0, state, d, mu_s, mu_k, v_c, n):
    """Sliding speeds v [m/s] of the ``count`` gathered bristles with |e*| = ``e[:count]``
    [Pa] and pressure ``q[:count]`` [Pa], damping-plus-stiffness ``d`` = K dt + C.

    ``lo``, ``hi``, ``h0`` (float64) and ``state`` (uint8, :data:`CONVERGED` /
    :data:`GENERAL` on return) are scratch of length >= count; ``v[:count]`` is
    overwritten. A bristle marked GENERAL (ill-posed, see the module doc) has no v here.
    ``fastmath=False`` explicitly: without it the kernel's flags would be inherited."""
    for t in range(count):
        state[t] = ACTIVE
    solve_marked(count, count, e, q, v, lo, hi, h0, state, d, mu_s, mu_k, v_c, n)


@njit(cache=True, error_model="numpy", fastmath=False)
def solve_marked(count, marked, e, q, v, lo, hi, h0, state, d, mu_s, mu_k, v_c, n):
    """:func:`solve_exponential` for the ``marked`` bristles among ``count`` whose
    ``state`` is :data:`ACTIVE` on entry; the others (:data:`CONVERGED`) are carried
    along in the lockstep passes and left as they are (their ``e`` and ``q`` must be
    finite and normal, say 1: they are computed with and discarded)."""
    inv_vc = 1.0 / v_c
    fall = steepest_fall(mu_s, mu_k, v_c, n)
    for t in range(count):          # the start of the scalar solve
        qt = q[t]
        span = (mu_s - mu_k) * qt
        h = e[t] / d
        excess = e[t] - mu_s * qt
        slope0 = d - span * inv_vc if n == 1.0 else d
        v0 = excess / (slope0 if slope0 > 0.0 else d)
        go = state[t] == ACTIVE
        v[t] = min(max(v0, 0.5 * h * 1e-12), h) if go else 0.5
        lo[t] = 0.0
        hi[t] = h if go else 1.0
        h0[t] = h if go else 1.0
        well_posed = (n <= 1.0) | (d > qt * fall)
        state[t] = (ACTIVE if well_posed else GENERAL) if go else CONVERGED
    if n == 1.0:                    # the exponent a constant in each loop (vectorises)
        done_passes = _passes(count, marked, e, q, v, lo, hi, h0, state, d, mu_s, mu_k,
                              inv_vc, 1.0)
    elif n == 2.0:
        done_passes = _passes(count, marked, e, q, v, lo, hi, h0, state, d, mu_s, mu_k,
                              inv_vc, 2.0)
    else:
        done_passes = _passes(count, marked, e, q, v, lo, hi, h0, state, d, mu_s, mu_k,
                              inv_vc, n)
    for t in range(count):          # the few slow ones, one by one, same iteration
        if state[t] != ACTIVE:
            continue
        qt = q[t]
        h = h0[t]
        vt, lot, hit = v[t], lo[t], hi[t]
        for _ in range(done_passes, MAX_ITER):
            vt, lot, hit, fin = halley_step(vt, lot, hit, e[t], (mu_s - mu_k) * qt,
                                            mu_k * qt, d, REL_TOL * h, HALLEY_ACCEPT * h,
                                            inv_vc, n)
            if fin:
                break
        v[t] = vt
        state[t] = CONVERGED


@njit(cache=True, inline="always", error_model="numpy")
def _passes(count, marked, e, q, v, lo, hi, h0, state, d, mu_s, mu_k, inv_vc, n):
    """Lockstep passes of :func:`solve_marked` over all ``count`` bristles while at least
    1/LOCKSTEP_SHARE of the ``marked`` ones, and at least one, is active (at most
    MAX_ITER). Returns the number of passes made."""
    done_passes = 0
    for _ in range(MAX_ITER):
        active = 0
        for t in range(count):
            st = state[t]
            qt = q[t]
            h = h0[t]
            vt, lot, hit, fin = halley_step(v[t], lo[t], hi[t], e[t], (mu_s - mu_k) * qt,
                                            mu_k * qt, d, REL_TOL * h, HALLEY_ACCEPT * h,
                                            inv_vc, n)
            go = st == ACTIVE
            v[t] = vt if go else v[t]
            lo[t] = lot if go else lo[t]
            hi[t] = hit if go else hi[t]
            still = go & (not fin)
            state[t] = ACTIVE if still else (CONVERGED if go else st)
            active += 1 if still else 0
        done_passes += 1
        if active == 0 or active * LOCKSTEP_SHARE < marked:
            break
    return done_passes


W_E, W_Q, W_V, W_LO, W_HI, W_H0, N_WORK = range(7)
"""Rows of the float scratch of :func:`lockstep_scratch`: |e*| [Pa], pressure [Pa],
sliding speed [m/s], the speed's bracket and |e*| / D [m/s]. The trial deflection and
stuck stress are not kept: :func:`scatter_sliding` computes them again from the old
state, which the stick pass leaves in place for a sliding bristle (4 stores and loads
fewer per sliding bristle)."""


@njit(cache=True, inline="always")
def lockstep_scratch(n):
    """Scratch for up to ``n`` gathered bristles: ``(work (N_WORK, n + LANES) float64,
    where (n,) int64 (storage index in its row), state (n + LANES,) uint8)``; the LANES
    extra entries pad a solve to a multiple of LANES."""
    return (np.empty((N_WORK, n + LANES)), np.empty(n, dtype=np.int64),
            np.empty(n + LANES, dtype=np.uint8))


LANES = 8
"""A solve is padded to a multiple of this many bristles (the float64 vector width of
AVX-512; a multiple of 4 and 2 too), so that its lockstep loops run no scalar remainder
(a scalar Halley step costs about as much as a vector one of 8)."""


@njit(cache=True, inline="always")
def gather_sliding(count, scratch, marked, exs, eys, sls, qs, xs, s0, qscale, vsx, c_y,
                   spin, half_dx, dt, k, c):
    """Append the bristles of one contiguous run of cells of a row marked ``marked`` in
    ``sls`` (1-D views from 0; storage index ``s0 + t``) to ``scratch`` from position
    ``count``, with their storage index, |e*|^2 [Pa^2] of the stuck stress e* = K e_t -
    C V_s (trial deflection e_t = e_old - V_s dt; :func:`solve_gathered` takes the
    roots, in a vector loop) and pressure q [Pa]. Returns the new count; the
    caller keeps where each row's bristles end (for :func:`scatter_sliding`). (A branch
    per cell: along a row the sliding cells are few runs, well predicted.)"""
    work, where, _ = scratch
    for t in range(qs.shape[0]):
        if sls[t] != marked:
            continue
        q, _, _, _, esx, esy = trial_stress(exs[t], eys[t], qs[t], xs[t], qscale, vsx, c_y,
                                            spin, half_dx, dt, k, c)
        work[W_E, count] = esx * esx + esy * esy     # |e*|^2: rooted in solve_gathered
        work[W_Q, count] = q
        where[count] = s0 + t
        count += 1
    return count


@njit(cache=True, inline="always")
def solve_gathered(count, scratch, d, friction):
    """:func:`solve_marked` on the gathered bristles, padded to a multiple of
    :data:`LANES` (exponential law ``friction``, packed as in
    :mod:`treadsim_kernels.layout`). Leaves v in ``W_V``; the GENERAL ones are marked
    in the scratch's state for :func:`scatter_sliding`."""
    work, _, state = scratch
    padded = -(-count // LANES) * LANES
    for u in range(count):
        state[u] = ACTIVE
    for u in range(count, padded):
        state[u] = CONVERGED
        work[W_E, u] = 1.0
        work[W_Q, u] = 1.0
    e = work[W_E]
    for u in range(padded):         # |e*| from the gathered squares (vector square roots)
        e[u] = math.sqrt(e[u])
    solve_marked(padded, count, work[W_E], work[W_Q], work[W_V], work[W_LO], work[W_HI],
                 work[W_H0], state, d, friction[1], friction[2], friction[3],
                 friction[4])


@njit(cache=True, inline="always")
def scatter_sliding(row_end, rows, k0, scratch, ex, ey, sl, j0, x, y, qz, qscale, c_x, c_y,
                    spin, half_dx, d, dt, k, c, friction, sums):
    """Write the gathered bristles' update (``contact.update_bristle`` sliding branch) to
    the state ``ex``, ``ey``, ``sl`` (n_y, n_x) of rows ``j0 + row``, ``row < rows``, whose
    bristles end before ``row_end[row]`` in the gathered order (storage order; marked
    sliding), and set ``sums[row] = (F_x, F_y, sum x tau_y, power)`` per unit area of each
    row's bristles (added in the order gathered; rows without any are left as they are),
    for cell centres ``x`` and row centres ``y`` [m] (cell ``s - k0`` mod n_x of storage
    s, ring phase k0), pressure ``qz`` times ``qscale`` [Pa] and the step's slip field
    (``c_x``, ``c_y``, ``spin``, ``half_dx``, as :func:`row_pieces.trial_stress`).

    Each bristle's trial deflection and stuck stress are computed again from its old
    deflection (still in ``ex``, ``ey``: the stick pass leaves a sliding bristle as it
    was), with the arithmetic of :func:`gather_sliding`. One index per bristle is stored
    (row ends per row, the cell from the phase). ``mu q`` is ``|e*| - D v`` and ``D v +
    mu q`` is ``|e*|`` (the force balance the lockstep solve meets: one division per
    bristle, not two), except for the GENERAL bristles, solved here by
    ``contact.sliding_speed``."""
    work, where, state = scratch
    n_x = ex.shape[1]
    u = 0
    for row in range(rows):
        end = row_end[row]
        if u == end:
            continue
        j = j0 + row
        ex_j, ey_j, sl_j, q_j = ex[j], ey[j], sl[j], qz[j]
        vsx = c_x + spin * y[j]
        fx = fy = mz = power = 0.0
        while u < end:
            s = where[u]
            i = s - k0
            i = i if i >= 0 else i + n_x
            q, _, etx, ety, esx, esy = trial_stress(ex_j[s], ey_j[s], q_j[i], x[i], qscale,
                                                    vsx, c_y, spin, half_dx, dt, k, c)
            e, v = work[W_E, u], work[W_V, u]
            m = e - d * v
            den = e
            if state[u] == GENERAL:         # ill-posed: the general solve, rarely
                v, mu = sliding_speed(esx, esy, d, d, q, friction)
                m = mu * q
                den = d * v + m
            ex_j[s], ey_j[s], tx, ty, pw = sliding_update(etx, ety, esx, esy, v, m, den, dt)
            sl_j[s] = 1
            fx += tx
            fy += ty
            mz += x[i] * ty
            power += pw
            u += 1
        sums[row, 0] = fx
        sums[row, 1] = fy
        sums[row, 2] = mz
        sums[row, 3] = power
