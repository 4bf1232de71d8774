"""Pure-NumPy twin of :func:`treadsim_kernels.elastic.advance_elastic` (same arguments):
the independent reference of the tests.

Vectorised over the bristles of a step; Python loops run over steps, carcass iterations
and the tridiagonal sweeps. The same algorithm as the kernel (``docs/physics.md``,
"Elastic carcass", solution per step): damped Newton with the stick tangent, and the
consistent tangent of sliding bristles for the radial return, with one general loop over
the bristles (the update of :mod:`treadsim_kernels.numpy_twin`) and no code shared with
the kernel. Nor its arithmetic exactly: NumPy's pairwise sums, ``np.linalg.solve`` for the
3 x 3 system, Newton's method where the kernel uses Halley's (isotropic exponential law)
and the kernel's reassociated sums in its radial-return rows. The two agree to rounding,
not bitwise (the tests: iteration counts equal, values within tolerances).
"""

import math

import numpy as np

from .elastic import N_PRED, PRED_COLS, PRED_H, fresh_tangent, predict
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


def radial_return(params, friction):
    """Twin of :func:`treadsim_kernels.elastic.is_radial_return`."""
    law = int(friction[0])
    return bool((law == F_COULOMB or law == F_STATIC_KINETIC) and params[P_KX] == params[P_KY]
                and params[P_CX] == 0.0 and params[P_CY] == 0.0)


def bristle_tangent(etx, ety, slide, stuck, q, inv_h, params, mu_slide, fast):
    """Tangent G = d tau / d e_trial per bristle [N/m^3]: (G_xx, G_xy, G_yy).

    Stuck: diag(K_x + C_x/h, K_y + C_y/h). Sliding under the radial return:
    ``K r (I - n n^T)``, ``r = mu q / (K |e_t|)``, ``n = e_t / |e_t|``; else 0."""
    kx, ky, cx, cy = params[P_KX], params[P_KY], params[P_CX], params[P_CY]
    g_xx = np.where(stuck, kx + cx * inv_h, 0.0)
    g_yy = np.where(stuck, ky + cy * inv_h, 0.0)
    g_xy = np.zeros_like(g_xx)
    if fast and slide.any():
        e2 = etx[slide] ** 2 + ety[slide] ** 2
        r = mu_slide * q[slide] / (ky * np.sqrt(e2))
        a = r / e2
        g_xx[slide] = ky * (r - a * etx[slide] ** 2)
        g_xy[slide] = -ky * a * etx[slide] * ety[slide]
        g_yy[slide] = ky * (r - a * ety[slide] ** 2)
    return g_xx, g_xy, g_yy


def advance_elastic_numpy(ex, ey, sliding, phase, x, y, qz, entry, entry_frac,
                          row_half_length, params, friction, carcass, cstate, predictor, drive,
                          cell_g, cell_qy, out, eout):
    """Twin of the elastic kernel, same arguments; the scratch arrays ``cell_g`` and
    ``cell_qy`` are unused. ``predictor`` (N_PRED, 3 + n_x) as the kernel's
    (``elastic.new_predictor``): rows 0, 1 and 8 the corrected carcass of the last step
    and of the two before, row 2 [steps taken, iterations of the last step, steps since
    the tangent was evaluated], then the tangent kept for chord steps; zeros start
    afresh. The predictor and when the tangent is taken afresh are the kernel's
    (``elastic.predict``, ``elastic.fresh_tangent``)."""
    n_y, n_x = ex.shape
    kx, ky, cx, cy = params[P_KX], params[P_KY], params[P_CX], params[P_CY]
    dxc, da = params[P_DX], params[P_DA]
    fast = radial_return(params, friction)
    mu_slide = (friction[1] if int(friction[0]) == F_COULOMB else friction[2]) if fast else 0.0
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
    entry_arm = np.where(is_entry, x[None, :] - row_half_length[:, None], 0.0)  # x_i - a_j
    if predictor.shape != (N_PRED, S_W + n_x):
        raise ValueError(f"predictor has shape {predictor.shape}, expected "
                         f"{(N_PRED, S_W + n_x)} (new_predictor)")
    history = predictor[2, 0] > 0.0
    c_best = predictor[0].copy() if history else cstate.copy()
    c_best_before = predictor[1].copy() if history else cstate.copy()
    c_best_before2 = predictor[8].copy() if history else cstate.copy()
    taken = int(predictor[2, 0])
    iters = int(predictor[2, 1]) if history else 1
    # the last evaluation with the tangent (H and the string's column tangents), steps since
    tangent_ev, tangent_age = (_load_tangent(predictor), int(predictor[2, 2])) if history \
        else (None, 0)
    for n in range(drive.shape[0]):
        c_x, c_y, spin, dt = drive[n, D_CX], drive[n, D_CY], drive[n, D_SPIN], drive[n, D_DT]
        q = qz * drive[n, D_QSCALE]
        active = (q > 0.0) & in_row
        interior = active & ~is_entry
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
        c_old = cstate.copy()
        u0, v0, p0, w0 = c_old[S_U], c_old[S_V], c_old[S_PSI], c_old[S_W:]
        with np.errstate(divide="ignore", invalid="ignore"):
            inv_h = np.where(active, 1.0 / np.where(active, h, 1.0), 0.0)

        def evaluate(c):
            u, v, psi, w = c[S_U], c[S_V], c[S_PSI], c[S_W:]
            w_use = w if use_w else np.zeros(n_x)
            w0_next = np.append(w0[1:], 0.0) if use_w else np.zeros(n_x)
            ddy_col = (v + psi * x + w_use) - (v0 + p0 * x_next + w0_next)
            ddy = np.broadcast_to(ddy_col, q.shape).copy()
            for j in range(n_y):
                e = entry[j]
                if 0 <= e < n_x:
                    a_j = row_half_length[j]
                    ddy[j, e] = psi * (x[e] - a_j)
                    if use_w:
                        ddy[j, e] += w[e] - _w_at(x, a_j, w, dxc, ratio)
            ddy = np.where(active, ddy, 0.0)
            ddx = np.where(interior, ((u - psi * y) - (u0 - p0 * y))[:, None], 0.0)
            enx, eny, tx, ty, slide, power = update_bristles_numpy(
                eox, eoy, was_sliding, vsx, vsy, ddx, ddy, h, q, active, params, friction)
            stuck = active & ~slide
            g_xx, g_xy, g_yy = bristle_tangent(eox - vsx * h - ddx, eoy - vsy * h - ddy, slide,
                                               stuck, q, inv_h, params, mu_slide, fast)
            g_xx, g_xy = np.where(interior, g_xx, 0.0) * da, np.where(interior, g_xy, 0.0) * da
            g_entry = np.where(is_entry & active, g_yy, 0.0) * da
            g_yy = np.where(interior, g_yy, 0.0) * da
            yy, xx = y[:, None], x[None, :]
            hrr = dict(uu=np.sum(g_xx), uv=np.sum(g_xy), up=np.sum(-yy * g_xx + xx * g_xy),
                       vv=np.sum(g_yy), vp=np.sum(-yy * g_xy + xx * g_yy),
                       pp=np.sum(yy**2 * g_xx - 2.0 * xx * yy * g_xy + xx**2 * g_yy)
                       + np.sum(g_entry * entry_arm**2))
            ev = dict(enx=enx, eny=eny, tx=tx, ty=ty, slide=slide, power=power, stuck=stuck,
                      ddx=ddx, ddy=ddy, fx=np.sum(tx) * da, fy=np.sum(ty) * da,
                      mz=np.sum(x[None, :] * ty - y[:, None] * tx) * da, hrr=hrr,
                      q_col=np.sum(ty * da, axis=0), gxy_col=np.sum(g_xy, axis=0),
                      k_col=np.sum(g_yy, axis=0), p_col=x * np.sum(g_yy, axis=0)
                      - np.sum(yy * g_xy, axis=0))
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

        def propose(c, ev, tangent_ev):
            return newton_proposal(c, c_old, ev, tangent_ev, carcass, ratio, dxc, dt, use_w)

        def change(c, c_next):
            d = max(abs(c_next[S_U] - c[S_U]), abs(c_next[S_V] - c[S_V]),
                    abs(c_next[S_PSI] - c[S_PSI]) * dxc * n_x)
            return max(d, float(np.max(np.abs(c_next[S_W:] - c[S_W:])))) if use_w else d

        c = np.empty_like(c_best)                 # predictor and tangent policy: the kernel's
        predict(taken + n, c_best, c_best_before, c_best_before2, c)
        fresh = fresh_tangent(n == 0 and not history, iters, max_iter, tangent_age)
        ev = evaluate(c)
        if fresh:                      # else the tangent of an earlier evaluation (chord)
            tangent_ev = ev            # the first trial keeps the predictor's tangent
        c_next = propose(c, ev, tangent_ev)
        lam, iters, last = 1.0, max_iter + 1, ev
        for it in range(max_iter):
            if change(c, c_next) <= tol:
                iters = it + 1
                break
            c_try = c + lam * (c_next - c)
            trial = evaluate(c_try)
            last = trial
            if it != 0:
                tangent_ev = trial
            if trial["r"] <= ev["r"] * (1.0 - 1e-4 * lam) or lam <= 1.0 / 64.0:
                c, ev = c_try, trial
                c_next = propose(c, ev, tangent_ev)
                lam = min(1.0, 2.0 * lam)
            else:
                lam *= 0.5
        tangent_age = 0 if fresh or iters >= 3 else tangent_age + 1
        if last is not ev:
            ev = evaluate(c)
        enx, eny, tx, ty = ev["enx"], ev["eny"], ev["tx"], ev["ty"]
        slide, power, stuck = ev["slide"], ev["power"], ev["stuck"]
        ddx, ddy = ev["ddx"], ev["ddy"]
        fx, fy, mz = ev["fx"], ev["fy"], ev["mz"]
        ex[rows_i, k[None, :]] = enx
        ey[rows_i, k[None, :]] = eny
        sliding[rows_i, k[None, :]] = slide.astype(np.uint8)
        c_best_before2 = c_best_before
        c_best_before = c_best
        c_best = c_next if iters <= max_iter else c
        cstate[:] = c
        out[n, O_FX], out[n, O_FY], out[n, O_MZ] = fx, fy, mz
        out[n, O_STICK_AREA] = np.sum(stuck) * da
        out[n, O_LOADED_AREA] = np.sum(active) * da
        out[n, O_POWER] = np.sum(power) * da
        rate_x = np.where(active, (enx - eox) * inv_h, 0.0)
        rate_y = np.where(active, (eny - eoy) * inv_h, 0.0)
        eout[n, E_U], eout[n, E_V], eout[n, E_PSI] = c[S_U], c[S_V], c[S_PSI]
        eout[n, E_ITER] = iters
        eout[n, E_INPUT_POWER] = -np.sum(np.where(active, tx * vsx + ty * vsy, 0.0)) * da
        eout[n, E_DAMPING_POWER] = np.sum(cx * rate_x**2 + cy * rate_y**2) * da
        eout[n, E_STORED] = np.sum(0.5 * (kx * enx**2 + ky * eny**2)) * da
        eout[n, E_OUTFLOW] = outflow
        eout[n, E_CARCASS_WORK] = np.sum(tx * ddx + ty * ddy) * da
    predictor[0], predictor[1], predictor[8] = c_best, c_best_before, c_best_before2
    predictor[2, 0] += drive.shape[0]
    predictor[2, 1] = iters
    predictor[2, 2] = tangent_age
    _store_tangent(tangent_ev, predictor)


_H_KEYS = ("uu", "uv", "up", "vv", "vp", "pp")
"""H of the rigid modes in the kernel's packed order (``carcass_newton.H_UU`` ..)."""
_COL_KEYS = ("gxy_col", "k_col", "p_col")


def _load_tangent(predictor):
    """The tangent the kernel keeps in rows PRED_H, PRED_COLS of ``predictor``."""
    n_x = predictor.shape[1] - S_W
    hrr = {key: predictor[PRED_H + m // 3, m % 3] for m, key in enumerate(_H_KEYS)}
    tangent = {key: predictor[PRED_COLS + m, :n_x].copy() for m, key in enumerate(_COL_KEYS)}
    return dict(hrr=hrr, **tangent)


def _store_tangent(tangent_ev, predictor):
    """``tangent_ev``'s H and column tangents into ``predictor`` (:func:`_load_tangent`);
    nothing when there is none (a call of no steps without history)."""
    if tangent_ev is None:
        return
    n_x = predictor.shape[1] - S_W
    for m, key in enumerate(_H_KEYS):
        predictor[PRED_H + m // 3, m % 3] = tangent_ev["hrr"][key]
    for m, key in enumerate(_COL_KEYS):
        predictor[PRED_COLS + m, :n_x] = tangent_ev[key]


def newton_proposal(c, c_old, ev, tangent_ev, carcass, ratio, dxc, dt, use_w):
    """Twin of the kernel's Newton proposal: ``(A + H) c' = F + H c + D c_old`` with w
    eliminated by tridiagonal solves; a rigid mode stays 0. F and q from ``ev``, the
    tangent H from ``tangent_ev``. Returns c'."""
    hrr = tangent_ev["hrr"]
    s = np.array([[hrr["uu"], hrr["uv"], hrr["up"]],
                  [hrr["uv"], hrr["vv"], hrr["vp"]],
                  [hrr["up"], hrr["vp"], hrr["pp"]]])
    damp = np.array([carcass[C_DX], carcass[C_DY], carcass[C_DPSI]]) / dt
    stiff = np.array([carcass[C_KX], carcass[C_KY], carcass[C_KPSI]])
    c_r, w = c[:S_W], c[S_W:]
    b = np.array([ev["fx"], ev["fy"], ev["mz"]]) + s @ c_r + damp * c_old[:S_W]
    s = s + np.diag(stiff + damp)
    if use_w:
        k_col = tangent_ev["k_col"]
        p = np.stack([tangent_ev["gxy_col"], k_col, tangent_ev["p_col"]], axis=1)  # (n_x, 3)
        b = b + p.T @ w
        st = carcass[C_TENSION] / dxc
        n_x = w.shape[0]
        off = np.full(n_x, -st)
        diag = 2.0 * st + carcass[C_FOUNDATION] * dxc + k_col
        diag[0] -= st * ratio
        diag[-1] -= st * ratio
        z0 = _thomas(off, diag, off, ev["q_col"] + p @ c_r + k_col * w)
        z = np.stack([_thomas(off, diag, off, p[:, m].copy()) for m in range(3)], axis=1)
        s = s - p.T @ z
        b = b - p.T @ z0
    for a in range(3):
        if not stiff[a] > 0.0:
            s[a, :] = 0.0
            s[:, a] = 0.0
            s[a, a] = 1.0
            b[a] = 0.0
    c_r_next = np.linalg.solve(s, b)
    w_next = z0 - z @ c_r_next if use_w else w
    return np.concatenate([c_r_next, w_next])
