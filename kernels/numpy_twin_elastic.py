"""Pure-NumPy twin of :func:`treadsim_kernels.elastic.advance_elastic` (same arguments).

Vectorised over the bristles of a step; Python loops run over steps, carcass iterations
and the tridiagonal sweeps. Used by the tests (the same numbers) and as a benchmark peer.
"""

import math

import numpy as np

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
    S_PSI,
    S_U,
    S_V,
    S_W,
)
from .numpy_twin import update_bristles_numpy


def _thomas(lower, diag, upper, rhs):
    n = diag.shape[0]
    c = np.empty(n)
    d = np.empty(n)
    c[0] = upper[0] / diag[0]
    d[0] = rhs[0] / diag[0]
    for i in range(1, n):
        m = diag[i] - lower[i] * c[i - 1]
        c[i] = upper[i] / m if i < n - 1 else 0.0
        d[i] = (rhs[i] - lower[i] * d[i - 1]) / m
    for i in range(n - 2, -1, -1):
        d[i] -= c[i] * d[i + 1]
    return d


def _w_at(x, xj, w, dx, ratio):
    n_x = x.shape[0]
    s = (xj - x[0]) / dx
    i = int(math.floor(s))
    if i >= n_x - 1:
        return w[n_x - 1] * (1.0 + (s - (n_x - 1)) * (ratio - 1.0))
    if i < 0:
        return w[0]
    return w[i] + (s - i) * (w[i + 1] - w[i])


def advance_elastic_numpy(ex, ey, sliding, phase, x, y, qz, entry, entry_frac,
                          row_half_length, params, friction, carcass, cstate, drive, work, colq,
                          rows, tri, out, eout):
    """Twin of the elastic kernel; ``work``, ``colq``, ``rows``, ``tri`` are unused."""
    n_y, n_x = ex.shape
    kx, ky, cx, cy = params[P_KX], params[P_KY], params[P_CX], params[P_CY]
    dxc, da = params[P_DX], params[P_DA]
    cu, cv, cp = carcass[C_KX], carcass[C_KY], carcass[C_KPSI]
    du, dv, dp = carcass[C_DX], carcass[C_DY], carcass[C_DPSI]
    tension, found = carcass[C_TENSION], carcass[C_FOUNDATION]
    use_u, use_v, use_p = cu > 0, cv > 0, cp > 0
    use_w = tension > 0 and found > 0
    tol, max_iter = carcass[C_TOL], int(carcass[C_MAX_ITER])
    ratio = 0.0
    if use_w:
        h_ = 0.5 * dxc / math.sqrt(tension / found)
        ratio = (1.0 - h_) / (1.0 + h_)
    cells = np.arange(n_x)
    is_entry = cells[None, :] == entry[:, None]
    in_row = cells[None, :] <= entry[:, None]
    h_frac = np.where(is_entry, entry_frac[:, None], 1.0)
    xm = x[None, :] + 0.5 * h_frac * dxc
    x_next = np.append(x[1:], x[-1] + dxc)
    rows_i = np.arange(n_y)[:, None]
    um, vm, pm, wm = cstate[S_U], cstate[S_V], cstate[S_PSI], cstate[S_W:].copy()
    for n in range(drive.shape[0]):
        c_x, c_y, spin, dt = drive[n, D_CX], drive[n, D_CY], drive[n, D_SPIN], drive[n, D_DT]
        q = qz * drive[n, D_QSCALE]
        active = (q > 0.0) & in_row
        k = (cells + phase + n + 1) % n_x
        stored_x, stored_y = ex[rows_i, k[None, :]], ey[rows_i, k[None, :]]
        leaving = ~active | is_entry
        outflow = np.sum(np.where(leaving, 0.5 * (kx * stored_x**2 + ky * stored_y**2), 0.0)) * da
        eox = np.where(is_entry, 0.0, stored_x)
        eoy = np.where(is_entry, 0.0, stored_y)
        was_sliding = np.where(is_entry, False, sliding[rows_i, k[None, :]] == 1)
        h = h_frac * dt
        vsx = np.broadcast_to(c_x + spin * y[:, None], q.shape)
        vsy = c_y - spin * xm
        u0, v0, p0 = cstate[S_U], cstate[S_V], cstate[S_PSI]
        w0 = cstate[S_W:].copy()
        def evaluate(u, v, psi, w):
            w_use = w if use_w else np.zeros(n_x)
            w0_use = w0 if use_w else np.zeros(n_x)
            d_now = v + psi * x + w_use
            w0_next = np.append(w0_use[1:], 0.0)
            d_prev = np.broadcast_to(v0 + p0 * x_next + w0_next, q.shape).copy()
            for j in range(n_y):
                if entry[j] >= 0:
                    a_j = row_half_length[j]
                    d_prev[j, entry[j]] = v + psi * a_j + (_w_at(x, a_j, w, dxc, ratio)
                                                           if use_w else 0.0)
            ddy = np.where(active, d_now[None, :] - d_prev, 0.0)
            ddx = np.where(active & ~is_entry, ((u - psi * y) - (u0 - p0 * y))[:, None], 0.0)
            enx, eny, tx, ty, slide, power = update_bristles_numpy(
                eox, eoy, was_sliding, vsx, vsy, ddx, ddy, h, q, active, params, friction)
            stuck = active & ~slide
            tangent_y = np.where(stuck, (ky + cy * inv_h) * da, 0.0)
            tangent_x = np.where(stuck, (kx + cx * inv_h) * da, 0.0)
            ev = dict(enx=enx, eny=eny, tx=tx, ty=ty, slide=slide, power=power, stuck=stuck,
                      ddx=ddx, ddy=ddy, fx=np.sum(tx) * da, fy=np.sum(ty) * da,
                      mz=np.sum(x[None, :] * ty - y[:, None] * tx) * da,
                      kxs=np.sum(tangent_x), kxyy=np.sum(tangent_x * (y**2)[:, None]),
                      q_col=np.sum(ty * da, axis=0), k_col=np.sum(tangent_y, axis=0))
            r2 = 0.0
            if use_u:
                r2 += ((cu + du / dt) * u - du / dt * u0 - ev["fx"]) ** 2
            if use_v:
                r2 += ((cv + dv / dt) * v - dv / dt * v0 - ev["fy"]) ** 2
            if use_p:
                r2 += (((cp + dp / dt) * psi - dp / dt * p0 - ev["mz"]) / (0.5 * dxc * n_x)) ** 2
            if use_w:
                s = tension / dxc
                left = np.append(ratio * w[0], w[:-1])
                right = np.append(w[1:], ratio * w[-1])
                r2 += np.sum((s * (2 * w - left - right) + found * dxc * w - ev["q_col"]) ** 2)
            ev["r"] = math.sqrt(r2)
            return ev

        def propose(u, v, psi, w, ev):
            un = ((ev["fx"] + ev["kxs"] * u + du / dt * u0) / (cu + du / dt + ev["kxs"])
                  if use_u else 0.0)
            vn, pn, w_next = _lateral_update(x, ev["q_col"], ev["k_col"], w, w0, v, psi, v0,
                                             p0, ev["fy"], ev["mz"], ev["kxyy"], cv, dv, cp,
                                             dp, tension, found, ratio, dxc, dt, use_v, use_p,
                                             use_w)
            return un, vn, pn, w_next

        with np.errstate(divide="ignore", invalid="ignore"):
            inv_h = np.where(active, 1.0 / np.where(active, h, 1.0), 0.0)
        g = 1.0 if n > 0 else 0.0      # predictor, as the kernel
        u, v, psi = u0 + g * (u0 - um), v0 + g * (v0 - vm), p0 + g * (p0 - pm)
        w = w0 + g * (w0 - wm)
        ev = evaluate(u, v, psi, w)
        un, vn, pn, w_next = propose(u, v, psi, w, ev)
        lam, iters, last = 1.0, max_iter + 1, ev
        for it in range(max_iter):
            change = max(abs(un - u), abs(vn - v), abs(pn - psi) * dxc * n_x)
            if use_w:
                change = max(change, float(np.max(np.abs(w_next - w))))
            if change <= tol:
                iters = it + 1
                break
            ut, vt, pt = u + lam * (un - u), v + lam * (vn - v), psi + lam * (pn - psi)
            w_try = w + lam * (w_next - w)
            trial = evaluate(ut, vt, pt, w_try)
            last = trial
            if trial["r"] <= ev["r"] * (1.0 - 1e-4 * lam) or lam <= 1.0 / 64.0:
                u, v, psi, w, ev = ut, vt, pt, w_try, trial
                un, vn, pn, w_next = propose(u, v, psi, w, ev)
                lam = min(1.0, 2.0 * lam)
            else:
                lam *= 0.5
        if last is not ev:
            ev = evaluate(u, v, psi, w)
        enx, eny, tx, ty = ev["enx"], ev["eny"], ev["tx"], ev["ty"]
        slide, power, stuck = ev["slide"], ev["power"], ev["stuck"]
        ddx, ddy = ev["ddx"], ev["ddy"]
        fx, fy, mz = ev["fx"], ev["fy"], ev["mz"]
        ex[rows_i, k[None, :]] = enx
        ey[rows_i, k[None, :]] = eny
        sliding[rows_i, k[None, :]] = slide.astype(np.uint8)
        um, vm, pm, wm = u0, v0, p0, w0.copy()
        cstate[S_U], cstate[S_V], cstate[S_PSI] = u, v, psi
        cstate[S_W:] = w
        out[n, O_FX], out[n, O_FY], out[n, O_MZ] = fx, fy, mz
        out[n, O_STICK_AREA] = np.sum(stuck) * da
        out[n, O_LOADED_AREA] = np.sum(active) * da
        out[n, O_POWER] = np.sum(power) * da
        rate_x = np.where(active, (enx - eox) * inv_h, 0.0)
        rate_y = np.where(active, (eny - eoy) * inv_h, 0.0)
        eout[n, E_U], eout[n, E_V], eout[n, E_PSI], eout[n, E_ITER] = u, v, psi, iters
        eout[n, E_INPUT_POWER] = -np.sum(np.where(active, tx * vsx + ty * vsy, 0.0)) * da
        eout[n, E_DAMPING_POWER] = np.sum(cx * rate_x**2 + cy * rate_y**2) * da
        eout[n, E_STORED] = np.sum(0.5 * (kx * enx**2 + ky * eny**2)) * da
        eout[n, E_OUTFLOW] = outflow
        eout[n, E_CARCASS_WORK] = np.sum(tx * ddx + ty * ddy) * da


def _lateral_update(x, q_col, k_col, w, w0, v, psi, v0, p0, fy, mz, kxyy, cv, dv, cp, dp,
                    tension, found, ratio, dxc, dt, use_v, use_p, use_w):
    """Twin of the kernel's Newton update of (v, psi, w): returns (v', psi', w')."""
    n_x = x.shape[0]
    d = v + psi * x + (w if use_w else 0.0)
    av = cv + dv / dt if use_v else 0.0
    ap = cp + dp / dt + kxyy if use_p else 0.0
    rv = fy + np.sum(k_col * d) + dv / dt * v0 if use_v else 0.0
    rp = mz + np.sum(k_col * x * d) + kxyy * psi + dp / dt * p0 if use_p else 0.0
    if use_w:
        s = tension / dxc
        lower = np.full(n_x, -s)
        upper = np.full(n_x, -s)
        diag = 2.0 * s + found * dxc + k_col
        diag[0] -= s * ratio
        diag[-1] -= s * ratio
        z0 = _thomas(lower, diag, upper, q_col + k_col * d)
        z1 = _thomas(lower, diag, upper, k_col.copy())
        z2 = _thomas(lower, diag, upper, k_col * x)
        k_z0, k_1, k_x = np.sum(k_col * z0), np.sum(k_col * (1 - z1)), np.sum(k_col * (x - z2))
        kx_z0 = np.sum(k_col * x * z0)
        kx_1, kx_x = np.sum(k_col * x * (1 - z1)), np.sum(k_col * x * (x - z2))
    else:
        k_z0 = kx_z0 = 0.0
        k_1, k_x = np.sum(k_col), np.sum(k_col * x)
        kx_1, kx_x = k_x, np.sum(k_col * x * x)
    a11, a12, b1 = av + k_1, k_x, rv - k_z0
    a21, a22, b2 = kx_1, ap + kx_x, rp - kx_z0
    if use_v and use_p:
        det = a11 * a22 - a12 * a21
        vn, pn = (b1 * a22 - a12 * b2) / det, (a11 * b2 - a21 * b1) / det
    elif use_v:
        vn, pn = b1 / a11, 0.0
    elif use_p:
        vn, pn = 0.0, b2 / a22
    else:
        vn, pn = 0.0, 0.0
    w_next = z0 - vn * z1 - pn * z2 if use_w else w
    return vn, pn, w_next
