"""Advance the bristle grid on an elastic carcass (Numba; rows in parallel within a step).

Equations in ``docs/physics.md`` ("Elastic carcass"). The base of the bristle in cell i of
row j sits displaced by

    D_x = u - psi y_j,     D_y = v + psi x_i + w_i,

with the carcass in quasi-static equilibrium with the forces the bristles transmit:

    c_x u + d_x du/dt = F_x,   c_y v + d_y dv/dt = F_y,   c_psi psi + d_psi dpsi/dt = M_z,
    -S w'' + k_w w = q_y(x)   (string on a foundation; w' = -+w/sigma at x = +-a,
                               sigma = sqrt(S/k_w): the free string outside decays),

discretised implicitly (backward Euler for the dampers). Over a step the base of a
bristle moves by ``dd = D(now, cell i) - D(previous step, cell i+1)`` (entering
bristles: from the leading edge of their row), which enters its trial deflection.

Each step solves the coupled problem by Newton's method on the carcass unknowns with the
stick stiffness as tangent: stuck bristles resist a base displacement with
``K + C/h`` per unit area, sliding ones (at the friction limit) with ~0. The linearised
system couples (v, psi, w) through the columns; with M = T + diag(K_i) (T the string
matrix) it is reduced to 2 x 2 by three tridiagonal solves. The step's bristle state is
committed once the carcass update is below ``tol``.

Arguments as :func:`treadsim_kernels.advance.advance_rigid`, plus

  carcass     (N_CARCASS,)       see layout
  cstate      (3 + n_x,)         [u, v, psi, w...], updated in place
  work        (n_y, n_x, 4)      scratch: new ex, ey, sliding, stuck tangent
  colq        (n_y, n_x)         scratch: tau_y dA per cell
  rows        (n_y, 12)          scratch: per-row sums
  tri         (n_x, 8)           scratch for the tridiagonal solves
  eout        (n_steps, N_EOUT)  carcass and energy outputs per step
"""

import math

from numba import njit, prange

from .contact import update_bristle
from .layout import (
    C_DPSI,
    C_DX,
    C_DY,
    C_FOUNDATION,
    C_KPSI,
    C_KX,
    C_KY,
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

PARALLEL_MIN_CELLS = 20000
"""Grids with fewer bristles evaluate their rows on one thread."""

# per-row sums in ``rows``
R_FX, R_FY, R_MZ, R_STICK, R_LOADED, R_POWER = 0, 1, 2, 3, 4, 5
R_KX, R_KXYY, R_INPUT, R_DAMP, R_OUT, R_WORK = 6, 7, 8, 9, 10, 11
N_ROWS = 12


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


@njit(cache=True)
def _eval_row(j, k0, ex, ey, sliding, x, yj, qz, entry_j, frac_j, a_j, params, friction,
              c_x, c_y, spin, dt, qscale, u, v, psi, w, u0, v0, psi0, w0, ratio, use_w,
              work, colq, rows):
    n_x = ex.shape[1]
    kx, ky, cx, cy = params[P_KX], params[P_KY], params[P_CX], params[P_CY]
    dxc, da = params[P_DX], params[P_DA]
    mu_stick, mu_restick = params[P_MU_STICK], params[P_MU_RESTICK]
    for c in range(rows.shape[1]):
        rows[j, c] = 0.0
    vsx = c_x + spin * yj
    ddx = (u - psi * yj) - (u0 - psi0 * yj)
    for i in range(n_x):
        k = i + k0
        if k >= n_x:
            k -= n_x
        q = qz[j, i] * qscale
        eox = ex[j, k]
        eoy = ey[j, k]
        if q <= 0.0 or i > entry_j or i == entry_j:
            # the stored bristle leaves the contact (or is already outside)
            rows[j, R_OUT] += 0.5 * (kx * eox * eox + ky * eoy * eoy) * da
        if q <= 0.0 or i > entry_j:
            work[j, i, 0] = 0.0
            work[j, i, 1] = 0.0
            work[j, i, 2] = 0.0
            work[j, i, 3] = 0.0
            colq[j, i] = 0.0
            continue
        d_now = v + psi * x[i] + (w[i] if use_w else 0.0)
        if i == entry_j:
            eox = 0.0
            eoy = 0.0
            was_sliding = False
            h = frac_j * dt
            xm = x[i] + 0.5 * frac_j * dxc
            d_prev = v + psi * a_j + (_w_at(x[0], a_j, w, n_x, dxc, ratio) if use_w else 0.0)
            ddx_i = 0.0
        else:
            was_sliding = sliding[j, k] == 1
            h = dt
            xm = x[i] + 0.5 * dxc
            d_prev = v0 + psi0 * x[i + 1] + (w0[i + 1] if use_w else 0.0)
            ddx_i = ddx
        ddy = d_now - d_prev
        inv_h = 1.0 / h
        vsy = c_y - spin * xm
        enx, eny, tx, ty, slides, pw = update_bristle(
            eox, eoy, vsx, vsy, ddx_i, ddy, h, inv_h, q, kx, ky, cx, cy,
            mu_restick if was_sliding else mu_stick, friction)
        work[j, i, 0] = enx
        work[j, i, 1] = eny
        work[j, i, 2] = 1.0 if slides else 0.0
        rows[j, R_LOADED] += da
        if slides:
            work[j, i, 3] = 0.0
            rows[j, R_POWER] += pw * da
        else:
            work[j, i, 3] = (ky + cy * inv_h) * da
            rows[j, R_STICK] += da
            rows[j, R_KX] += (kx + cx * inv_h) * da
            rows[j, R_KXYY] += (kx + cx * inv_h) * yj * yj * da
        rows[j, R_FX] += tx * da
        rows[j, R_FY] += ty * da
        rows[j, R_MZ] += (x[i] * ty - yj * tx) * da
        colq[j, i] = ty * da
        rows[j, R_INPUT] -= (tx * vsx + ty * vsy) * da
        rx = (enx - eox) * inv_h
        ry = (eny - eoy) * inv_h
        rows[j, R_DAMP] += (cx * rx * rx + cy * ry * ry) * da
        rows[j, R_WORK] += (tx * ddx_i + ty * ddy) * da


@njit(cache=True)
def _tridiag(lower, diag, upper, rhs, out, scratch):
    """Thomas algorithm for a tridiagonal system (lower[0], upper[-1] unused)."""
    n = diag.shape[0]
    scratch[0] = upper[0] / diag[0]
    out[0] = rhs[0] / diag[0]
    for i in range(1, n):
        m = diag[i] - lower[i] * scratch[i - 1]
        scratch[i] = upper[i] / m if i < n - 1 else 0.0
        out[i] = (rhs[i] - lower[i] * out[i - 1]) / m
    for i in range(n - 2, -1, -1):
        out[i] -= scratch[i] * out[i + 1]


@njit(cache=True)
def advance_elastic(ex, ey, sliding, phase, x, y, qz, entry, entry_frac, row_half_length,
                    params, friction, carcass, cstate, drive, work, colq, rows, tri, out, eout):
    n_y, n_x = ex.shape
    dxc = params[P_DX]
    kx, ky = params[P_KX], params[P_KY]
    cu, cv, cp = carcass[C_KX], carcass[C_KY], carcass[C_KPSI]
    tension, found = carcass[C_TENSION], carcass[C_FOUNDATION]
    use_u, use_v, use_p = cu > 0.0, cv > 0.0, cp > 0.0
    use_w = tension > 0.0 and found > 0.0
    tol = carcass[C_TOL]
    max_iter = int(carcass[C_MAX_ITER])
    ratio = string_edge_ratio(dxc, tension, found) if use_w else 0.0
    w0 = cstate[S_W:].copy()
    w = cstate[S_W:].copy()
    w_next = cstate[S_W:].copy()
    w_try = cstate[S_W:].copy()
    wm = cstate[S_W:].copy()                 # carcass one step before the previous
    um, vm, pm = cstate[S_U], cstate[S_V], cstate[S_PSI]
    for n in range(drive.shape[0]):
        c_x, c_y, spin, dt = drive[n, D_CX], drive[n, D_CY], drive[n, D_SPIN], drive[n, D_DT]
        qscale = drive[n, D_QSCALE]
        k0 = (phase + n + 1) % n_x
        u0, v0, p0 = cstate[S_U], cstate[S_V], cstate[S_PSI]
        # predictor: extrapolate the carcass from the last two steps of this call
        g = 1.0 if n > 0 else 0.0
        for i in range(n_x):
            w0[i] = cstate[S_W + i]
            w[i] = w0[i] + g * (w0[i] - wm[i])
        # damped Newton on the carcass: propose with the stick tangent, accept a trial
        # when it lowers the residual norm, else halve the step (bristles flipping between
        # stick and slip can make the full step overshoot)
        u, v, psi = u0 + g * (u0 - um), v0 + g * (v0 - vm), p0 + g * (p0 - pm)
        fx, fy, mz, kxs, kxyy, r = _evaluate(
            ex, ey, sliding, k0, x, y, qz, entry, entry_frac, row_half_length, params,
            friction, c_x, c_y, spin, dt, qscale, u, v, psi, w, u0, v0, p0, w0, ratio,
            use_w, work, colq, rows, tri, carcass, use_u, use_v, use_p)
        un, vn, pn = _propose(n_x, x, colq, work, tri, w, w0, w_next, u, v, psi, u0, v0, p0,
                              fx, fy, mz, kxs, kxyy, carcass, ratio, dxc, dt, use_u, use_v,
                              use_p, use_w)
        lam = 1.0
        iters = max_iter + 1
        current_evaluated = True
        for it in range(max_iter):
            change = max(abs(un - u), abs(vn - v), abs(pn - psi) * dxc * n_x)
            if use_w:
                for i in range(n_x):
                    change = max(change, abs(w_next[i] - w[i]))
            if change <= tol:
                iters = it + 1
                break
            ut, vt, pt = u + lam * (un - u), v + lam * (vn - v), psi + lam * (pn - psi)
            for i in range(n_x):
                w_try[i] = w[i] + lam * (w_next[i] - w[i])
            fx_t, fy_t, mz_t, kxs_t, kxyy_t, r_t = _evaluate(
                ex, ey, sliding, k0, x, y, qz, entry, entry_frac, row_half_length, params,
                friction, c_x, c_y, spin, dt, qscale, ut, vt, pt, w_try, u0, v0, p0, w0,
                ratio, use_w, work, colq, rows, tri, carcass, use_u, use_v, use_p)
            if r_t <= r * (1.0 - 1e-4 * lam) or lam <= 1.0 / 64.0:
                u, v, psi, r = ut, vt, pt, r_t
                fx, fy, mz, kxs, kxyy = fx_t, fy_t, mz_t, kxs_t, kxyy_t
                for i in range(n_x):
                    w[i] = w_try[i]
                un, vn, pn = _propose(n_x, x, colq, work, tri, w, w0, w_next, u, v, psi, u0,
                                      v0, p0, fx, fy, mz, kxs, kxyy, carcass, ratio, dxc, dt,
                                      use_u, use_v, use_p, use_w)
                lam = min(1.0, 2.0 * lam)
                current_evaluated = True
            else:
                lam *= 0.5
                current_evaluated = False
        if not current_evaluated:
            _evaluate(ex, ey, sliding, k0, x, y, qz, entry, entry_frac, row_half_length,
                      params, friction, c_x, c_y, spin, dt, qscale, u, v, psi, w, u0, v0, p0,
                      w0, ratio, use_w, work, colq, rows, tri, carcass, use_u, use_v, use_p)
        # commit the bristles evaluated with the accepted carcass (u, v, psi, w)
        for j in range(n_y):
            for i in range(n_x):
                k = i + k0
                if k >= n_x:
                    k -= n_x
                ex[j, k] = work[j, i, 0]
                ey[j, k] = work[j, i, 1]
                sliding[j, k] = 1 if work[j, i, 2] > 0.5 else 0
        um, vm, pm = u0, v0, p0
        for i in range(n_x):
            wm[i] = w0[i]
        cstate[S_U], cstate[S_V], cstate[S_PSI] = u, v, psi
        for i in range(n_x):
            cstate[S_W + i] = w[i]
        tot = rows[0].copy()
        for j in range(1, n_y):
            for c in range(N_ROWS):
                tot[c] += rows[j, c]
        out[n, O_FX], out[n, O_FY], out[n, O_MZ] = tot[R_FX], tot[R_FY], tot[R_MZ]
        out[n, O_STICK_AREA], out[n, O_LOADED_AREA] = tot[R_STICK], tot[R_LOADED]
        out[n, O_POWER] = tot[R_POWER]
        stored = 0.0
        for j in range(n_y):
            for i in range(n_x):
                stored += 0.5 * (kx * work[j, i, 0] ** 2 + ky * work[j, i, 1] ** 2)
        eout[n, E_U], eout[n, E_V], eout[n, E_PSI] = u, v, psi
        eout[n, E_ITER] = iters
        eout[n, E_INPUT_POWER] = tot[R_INPUT]
        eout[n, E_DAMPING_POWER] = tot[R_DAMP]
        eout[n, E_STORED] = stored * params[P_DA]
        eout[n, E_OUTFLOW] = tot[R_OUT]
        eout[n, E_CARCASS_WORK] = tot[R_WORK]


@njit(cache=True, parallel=True)
def _evaluate(ex, ey, sliding, k0, x, y, qz, entry, entry_frac, row_half_length, params,
              friction, c_x, c_y, spin, dt, qscale, u, v, psi, w, u0, v0, p0, w0, ratio,
              use_w, work, colq, rows, tri, carcass, use_u, use_v, use_p):
    """All bristles of the step under carcass (u, v, psi, w), rows in parallel.

    Returns the totals ``(F_x, F_y, M_z, K_x, K_xyy)`` and the norm of the carcass
    residual [N]: ``c' d - (F + d/dt d0)`` per rigid mode (M_z over the half length) and
    ``T w - q`` per string column.
    """
    n_y, n_x = ex.shape
    if n_y * n_x >= PARALLEL_MIN_CELLS:
        for j in prange(n_y):
            _eval_row(j, k0, ex, ey, sliding, x, y[j], qz, entry[j], entry_frac[j],
                      row_half_length[j], params, friction, c_x, c_y, spin, dt, qscale,
                      u, v, psi, w, u0, v0, p0, w0, ratio, use_w, work, colq, rows)
    else:   # small grids: a parallel launch per evaluation costs more than it saves
        for j in range(n_y):
            _eval_row(j, k0, ex, ey, sliding, x, y[j], qz, entry[j], entry_frac[j],
                      row_half_length[j], params, friction, c_x, c_y, spin, dt, qscale,
                      u, v, psi, w, u0, v0, p0, w0, ratio, use_w, work, colq, rows)
    fx = fy = mz = kxs = kxyy = 0.0
    for j in range(n_y):
        fx += rows[j, R_FX]
        fy += rows[j, R_FY]
        mz += rows[j, R_MZ]
        kxs += rows[j, R_KX]
        kxyy += rows[j, R_KXYY]
    half = 0.5 * params[P_DX] * n_x
    r2 = 0.0
    if use_u:
        r2 += ((carcass[C_KX] + carcass[C_DX] / dt) * u - carcass[C_DX] / dt * u0 - fx) ** 2
    if use_v:
        r2 += ((carcass[C_KY] + carcass[C_DY] / dt) * v - carcass[C_DY] / dt * v0 - fy) ** 2
    if use_p:
        r2 += (((carcass[C_KPSI] + carcass[C_DPSI] / dt) * psi - carcass[C_DPSI] / dt * p0
                - mz) / half) ** 2
    if use_w:
        s = carcass[C_TENSION] / params[P_DX]
        kw_dx = carcass[C_FOUNDATION] * params[P_DX]
        for i in range(n_x):
            q = 0.0
            for j in range(n_y):
                q += colq[j, i]
            left = w[i - 1] if i > 0 else ratio * w[0]
            right = w[i + 1] if i < n_x - 1 else ratio * w[n_x - 1]
            r2 += (s * (2.0 * w[i] - left - right) + kw_dx * w[i] - q) ** 2
    return fx, fy, mz, kxs, kxyy, math.sqrt(r2)


@njit(cache=True)
def _propose(n_x, x, colq, work, tri, w, w0, w_next, u, v, psi, u0, v0, p0, fx, fy, mz, kxs,
             kxyy, carcass, ratio, dxc, dt, use_u, use_v, use_p, use_w):
    """Newton proposal (u', v', psi') with the stick tangent; fills ``w_next``."""
    un = 0.0
    if use_u:
        du = carcass[C_DX]
        un = (fx + kxs * u + du / dt * u0) / (carcass[C_KX] + du / dt + kxs)
    vn, pn = _lateral_update(n_x, x, colq, work, tri, w, w0, w_next, v, psi, v0, p0, fy, mz,
                             kxyy, carcass[C_KY], carcass[C_DY], carcass[C_KPSI],
                             carcass[C_DPSI], carcass[C_TENSION], carcass[C_FOUNDATION],
                             ratio, dxc, dt, use_v, use_p, use_w)
    return un, vn, pn


@njit(cache=True)
def _lateral_update(n_x, x, colq, work, tri, w, w0, w_next, v, psi, v0, p0, fy, mz, kxyy,
                    cv, dv, cp, dp, tension, found, ratio, dxc, dt, use_v, use_p, use_w):
    """Newton update of (v, psi, w) with the stick tangent; returns (v', psi'), fills w_next.

    Column i: force q_i(D) ~ q_i - K_i (D' - D), D = v + psi x_i + w_i. Equations:
      (c_v + d_v/dt) v' + sum K_i D'_i = F_y + sum K_i D_i + (d_v/dt) v0
      (c_p + d_p/dt + Kxyy) psi' + sum K_i x_i D'_i = M_z + sum K_i x_i D_i + Kxyy psi
                                                      + (d_p/dt) psi0
      (T + diag K) w' + K (v' + psi' x) = q + K D             (T: the string, per column)
    """
    n_y = colq.shape[0]
    # column force and tangent, summed over rows in a fixed order
    for i in range(n_x):
        qi = 0.0
        ki = 0.0
        for j in range(n_y):
            qi += colq[j, i]
            ki += work[j, i, 3]
        tri[i, 0] = qi
        tri[i, 1] = ki
    sum_kd = 0.0
    sum_kxd = 0.0
    for i in range(n_x):
        d = v + psi * x[i] + (w[i] if use_w else 0.0)
        sum_kd += tri[i, 1] * d
        sum_kxd += tri[i, 1] * x[i] * d
    av = (cv + dv / dt) if use_v else 0.0
    ap = (cp + dp / dt + kxyy) if use_p else 0.0
    rv = fy + sum_kd + dv / dt * v0 if use_v else 0.0
    rp = mz + sum_kxd + kxyy * psi + dp / dt * p0 if use_p else 0.0
    if use_w:
        # T w: per column force of the string, S (2w_i - w_{i-1} - w_{i+1}) / dx + k_w w_i dx
        s = tension / dxc
        for i in range(n_x):
            tri[i, 2] = -s                                  # lower
            tri[i, 4] = -s                                  # upper
            tri[i, 3] = 2.0 * s + found * dxc + tri[i, 1]   # diag
        tri[0, 3] -= s * ratio
        tri[n_x - 1, 3] -= s * ratio
        # three solves: M z0 = q + K D,  M z1 = K,  M z2 = K x
        for i in range(n_x):
            d = v + psi * x[i] + w[i]
            tri[i, 5] = tri[i, 0] + tri[i, 1] * d
        _tridiag(tri[:, 2], tri[:, 3], tri[:, 4], tri[:, 5], w_next, tri[:, 6])
        for i in range(n_x):
            tri[i, 5] = tri[i, 1]
        _tridiag(tri[:, 2], tri[:, 3], tri[:, 4], tri[:, 5], tri[:, 7], tri[:, 6])
        z1 = tri[:, 7].copy()
        for i in range(n_x):
            tri[i, 5] = tri[i, 1] * x[i]
        _tridiag(tri[:, 2], tri[:, 3], tri[:, 4], tri[:, 5], tri[:, 7], tri[:, 6])
        z2 = tri[:, 7]
        # w' = z0 - v' z1 - psi' z2; D' = v' + psi' x + w'
        # sum K D' = sum K z0 + v' sum K (1 - z1) + psi' sum K (x - z2)
        k_z0 = k_1 = k_x = kx_z0 = kx_1 = kx_x = 0.0
        for i in range(n_x):
            ki = tri[i, 1]
            k_z0 += ki * w_next[i]
            k_1 += ki * (1.0 - z1[i])
            k_x += ki * (x[i] - z2[i])
            kx_z0 += ki * x[i] * w_next[i]
            kx_1 += ki * x[i] * (1.0 - z1[i])
            kx_x += ki * x[i] * (x[i] - z2[i])
    else:
        k_z0 = kx_z0 = 0.0
        k_1 = k_x = kx_1 = kx_x = 0.0
        for i in range(n_x):
            ki = tri[i, 1]
            k_1 += ki
            k_x += ki * x[i]
            kx_1 += ki * x[i]
            kx_x += ki * x[i] * x[i]
    # 2 x 2 system in (v', psi'); a rigid mode keeps its value 0
    a11, a12, b1 = av + k_1, k_x, rv - k_z0
    a21, a22, b2 = kx_1, ap + kx_x, rp - kx_z0
    if use_v and use_p:
        det = a11 * a22 - a12 * a21
        vn = (b1 * a22 - a12 * b2) / det
        pn = (a11 * b2 - a21 * b1) / det
    elif use_v:
        vn, pn = b1 / a11, 0.0
    elif use_p:
        vn, pn = 0.0, b2 / a22
    else:
        vn, pn = 0.0, 0.0
    if use_w:
        for i in range(n_x):
            w_next[i] = w_next[i] - vn * z1[i] - pn * tri[i, 7]
    return vn, pn
