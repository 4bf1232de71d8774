"""Pieces of a row loop shared by the rigid and the elastic kernel (Numba, inline only).

Every function here is ``inline="always"``: Numba copies it into the calling row loop,
which compiles it with its own fastmath flags, so a piece adds no call and computes what
the code written out in the loop computed. Layouts in :mod:`treadsim_kernels.layout`;
equations in ``docs/physics.md`` ("The bristle grid", "Elastic carcass").

* :func:`is_radial_return`, :func:`sliding_coefficient`: when the fast row loops apply;
* :func:`ring_run`: the cells behind the entry cell as two contiguous runs of storage;
* :func:`clear_front`, :func:`set_cell`, :func:`clear_state`: cells without a bristle;
* :func:`entering_path`, :func:`radial_entry`: the bristle entering the contact;
* :func:`radial_run`: the radial-return update of a contiguous run of cells;
* :func:`trial_stress`, :func:`sliding_update`: a sliding bristle's trial and update
  under an isotropic law;
* :func:`store_row`, :func:`sum_rows`: a row's per-step sums, and their totals over rows
  in the fixed order 0..n_y-1 (bitwise the same for any thread count).
"""

import math

from numba import njit

from .layout import (
    F_COULOMB,
    F_STATIC_KINETIC,
    O_FX,
    O_FY,
    O_LOADED_AREA,
    O_MZ,
    O_POWER,
    O_STICK_AREA,
    P_CX,
    P_CY,
    P_KX,
    P_KY,
)


@njit(cache=True, inline="always")
def is_radial_return(params, friction):
    """Coulomb or static-kinetic friction, isotropic stiffness, no damping: a sliding
    bristle is the radial return ``e = e_t mu q / (K |e_t|)``."""
    law = int(friction[0])
    return ((law == F_COULOMB or law == F_STATIC_KINETIC) and params[P_KX] == params[P_KY]
            and params[P_CX] == 0.0 and params[P_CY] == 0.0)


@njit(cache=True, inline="always")
def sliding_coefficient(friction):
    """mu of a sliding bristle for the speed-independent laws: coulomb's mu, else (the
    static-kinetic law) mu_kinetic."""
    return friction[1] if int(friction[0]) == F_COULOMB else friction[2]


@njit(cache=True, inline="always")
def ring_run(seg, k0, n_x, entry_j):
    """Cells ``lo <= i < hi`` behind the entry cell that are stored contiguously at
    ``i + off`` in the ring buffer of phase k0: run ``seg`` 0 (before the wrap) or 1."""
    lo = 0 if seg == 0 else n_x - k0
    hi = n_x - k0 if seg == 0 else n_x
    off = k0 if seg == 0 else k0 - n_x
    return lo, min(hi, entry_j), off


@njit(cache=True, inline="always")
def clear_front(j, first, k0, k0_new, old, new, cells, outflow):
    """Cells ``first <= i < n_x`` of row j carry no bristle in contact (those in front of
    its entry cell: first = entry + 1, or fewer where the caller cleared some itself).

    ``old = (ex, ey)`` the state before the step, read at ring phase k0; ``new = (ex,
    ey, sliding)`` the state written at ring phase k0_new (may be ``old``'s arrays, at
    the same phase), or None to write none; ``cells`` the per-cell outputs of the string
    (:func:`set_cell`) or None. Returns ``outflow`` plus ``sum |e_old|^2`` [m^2] of the
    bristles cleared (with ``new`` only)."""
    ex, ey = old
    n_x = ex.shape[1]
    for i in range(max(first, 0), n_x):
        s = i + k0
        if s >= n_x:
            s -= n_x
        set_cell(cells, j, i, 0.0, 0.0, 0.0)
        if new is not None:
            outflow += ex[j, s] ** 2 + ey[j, s] ** 2
            s_new = i + k0_new
            if s_new >= n_x:
                s_new -= n_x
            clear_state(j, s_new, new)
    return outflow


@njit(cache=True, inline="always")
def set_cell(cells, j, i, g_xy, g_yy, q_y):
    """Per-cell outputs of the string, ``cells = (cell_g, cell_qy)``: G_xy dA, G_yy dA
    [N/m], tau_y dA [N]; nothing when ``cells`` is None (no string)."""
    if cells is not None:
        cell_g, cell_qy = cells
        cell_g[j, i, 0] = g_xy
        cell_g[j, i, 1] = g_yy
        cell_qy[j, i] = q_y


@njit(cache=True, inline="always")
def clear_state(j, s, state):
    """No bristle in contact at storage index s of row j of ``state = (ex, ey, sliding)``."""
    ex, ey, sliding = state
    ex[j, s] = 0.0
    ey[j, s] = 0.0
    sliding[j, s] = 0


@njit(cache=True, inline="always")
def entering_path(frac_j, dt, x_i, dxc):
    """The bristle entering the contact in cell i travels the share ``frac_j`` of a step:
    its time in the contact h [s] and the middle of its path x_mid [m]."""
    return frac_j * dt, x_i + 0.5 * frac_j * dxc


@njit(cache=True, inline="always")
def radial_entry(vsx, vsy, h, ddy, bound, limit, k):
    """The entering bristle (undeformed) under the radial return.

    Trial deflection ``e_t = -V_s h - (0, ddy)`` [m] (ddy: the carcass's move of its base);
    it sticks while ``|e_t| <= bound`` (mu(0) q / K [m]), else slides back to ``|e| =
    limit`` (mu q / K). Returns ``(etx, ety, r, slides, power, g_yy)``: ``e = r e_t``, the
    frictional power per unit area ``K limit (|e_t| - limit) / h`` [W/m^2] (0 stuck) and
    the tangent ``G_yy / K = r - r e_t,y^2 / |e_t|^2`` (1 stuck)."""
    etx = -vsx * h
    ety = -vsy * h - ddy
    e2 = etx * etx + ety * ety
    slides = e2 > bound * bound
    if slides:
        emag = math.sqrt(e2)
        r = limit / emag
        return etx, ety, r, True, k * limit * (emag - limit) / h, r - r / e2 * ety * ety
    return etx, ety, 1.0, False, 0.0, 1.0


@njit(cache=True, inline="always", error_model="numpy")
def radial_run(exs, eys, sls, qs, xs, qscale_k, vsx, c_y, spin, half_dx, dt, mu_stick,
               mu_restick, mu_slide):
    """One contiguous run of cells behind the entry cell under the radial return (1-D
    views of one row indexed from 0, so the loop compiles to contiguous vector loads):

    ``exs, eys`` (n,) deflections [m] and ``sls`` (n,) uint8 sliding marks at the cells'
    storage, updated in place; ``qs`` (n,) pressure [Pa] and ``xs`` (n,) centres [m] of
    the same cells; ``qscale_k`` the step's pressure scale over K [m^3/N]; ``vsx`` [m/s],
    the slip field ``V_s,y = c_y - spin x_mid`` along the path; ``dt`` [s].

    A bristle sticks while ``|e_t| <= mu q / K`` (mu_restick when it slid, else
    mu_stick), else returns to ``|e| = mu_slide q / K``; cells without pressure are
    cleared. Returns ``(sum e_x, sum e_y, sum x e_y, stick count, loaded count, sum l
    (|e_t| - l))`` over the run, ``l = mu_slide q / K`` [m, m, m^2, -, -, m^2]: times K
    they are F_x, F_y, the x tau_y part of M_z per area, and times K / dt the frictional
    power per area.

    Written branch-free for the vectoriser: the conditions are combined with ``&`` (a
    short-circuit ``and`` is a branch), and the ratio ``l / |e_t|`` is computed for every
    cell (0/0 = NaN where there is no pressure, never selected), so that every choice is
    a select and each array is stored once per cell. With a conditional division LLVM
    kept the branches and stored each array up to four times under masks: the loop ran
    at 0.33-0.39 of this one's speed (one thread, 200 x 50 and 400 x 100, same run)."""
    ex_sum = ey_sum = xey_sum = stick = loaded = power = 0.0
    for t in range(qs.shape[0]):
        qk = qs[t] * qscale_k
        inside = qk > 0.0
        mu_b = mu_restick if sls[t] == 1 else mu_stick
        vsy = c_y - spin * (xs[t] + half_dx)
        etx = exs[t] - vsx * dt
        ety = eys[t] - vsy * dt
        e2 = etx * etx + ety * ety
        bound = mu_b * qk
        emag = math.sqrt(e2)
        lim = mu_slide * qk
        ratio = lim / emag
        slides = (e2 > bound * bound) & inside
        sticks = inside & (e2 <= bound * bound)
        r = ratio if slides else (1.0 if inside else 0.0)
        enx = etx * r
        eny = ety * r
        exs[t] = enx
        eys[t] = eny
        sls[t] = 1 if slides else 0
        ex_sum += enx
        ey_sum += eny
        xey_sum += xs[t] * eny
        stick += 1.0 if sticks else 0.0
        loaded += 1.0 if inside else 0.0
        power += (lim * (emag - lim)) if slides else 0.0
    return ex_sum, ey_sum, xey_sum, stick, loaded, power


@njit(cache=True, inline="always")
def trial_stress(ex_old, ey_old, q_cell, x_cell, qscale, vsx, c_y, spin, half_dx, dt, k, c):
    """A bristle behind the entry cell over a whole step under an isotropic law: its
    pressure ``q = q_cell qscale`` [Pa], the slip field's ``V_s,y = c_y - spin (x_cell +
    dx/2)`` [m/s], the trial deflection ``e_t = e_old - V_s dt`` [m] and the stuck stress
    ``e* = K e_t - C V_s`` [Pa]: ``(q, vsy, etx, ety, esx, esy)``."""
    q = q_cell * qscale
    vsy = c_y - spin * (x_cell + half_dx)
    etx = ex_old - vsx * dt
    ety = ey_old - vsy * dt
    return q, vsy, etx, ety, k * etx - c * vsx, k * ety - c * vsy


@njit(cache=True, inline="always")
def sliding_update(etx, ety, esx, esy, v, m, den, dt):
    """The sliding branch of ``contact.update_bristle`` for isotropic stiffness and
    damping: from the trial deflection ``e_t`` [m], the stuck stress ``e*`` [Pa], the
    sliding speed v [m/s], ``m = mu q`` [Pa] and ``den = D v + m`` [Pa] (``D = K dt + C``
    [N s/m^3]; equal to |e*| at the root of the force balance), the new deflection ``e =
    e_t - v dt e* / den`` [m], the stress ``tau = m e* / den`` [Pa] and the frictional
    power per area ``m v`` [W/m^2]: ``(e_x, e_y, tau_x, tau_y, power)``."""
    f = 1.0 / den
    return etx - v * dt * esx * f, ety - v * dt * esy * f, m * esx * f, m * esy * f, m * v


@njit(cache=True, inline="always")
def store_row(row_out, n, j, fx, fy, mz, stick, loaded, power, da):
    """Row j's sums after step n, per cell -> per area (times dA)."""
    row_out[n, j, O_FX] = fx * da
    row_out[n, j, O_FY] = fy * da
    row_out[n, j, O_MZ] = mz * da
    row_out[n, j, O_STICK_AREA] = stick * da
    row_out[n, j, O_LOADED_AREA] = loaded * da
    row_out[n, j, O_POWER] = power * da


@njit(cache=True, inline="always")
def sum_rows(row_out, out, first):
    """``out[n, c] = sum_j row_out[n, j, c]`` for the columns c >= ``first``, rows added
    in the order 0..n_y-1."""
    for n in range(out.shape[0]):
        for c in range(first, out.shape[1]):
            total = 0.0
            for j in range(row_out.shape[1]):
                total += row_out[n, j, c]
            out[n, c] = total
