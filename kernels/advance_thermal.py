"""Advance the bristle grid of a rigid carcass with a flash temperature per bristle (Numba).

The rigid kernel of :mod:`treadsim_kernels.advance` plus a thermal state: each bristle
tip carries M modal heat states ``z`` (ring buffer like the deflections), heated by the
share of its frictional power that enters the rubber and cooling through the same
modes when it sticks. Friction is evaluated at the tip temperature at the start of the
step (explicit coupling) and the cell's pressure (:mod:`treadsim_kernels.thermal_friction`).
Equations in ``docs/physics.md`` ("Flash temperature"); layouts in
:mod:`treadsim_kernels.layout`. Rows run in parallel on large grids and are reduced in
the fixed order 0..n_y-1, so results are bitwise identical for any thread count.

Arguments of :func:`advance_rigid_thermal` (float64 unless noted): those of
:func:`treadsim_kernels.advance.advance_rigid`, and

  z           (n_y, n_x, M)  modal heat states [J/m^2], ring buffer, updated in place
  modes       (N_MODE_ROWS, M) the exponential sum (rows MODE_TAU, MODE_WEIGHT are read)
  thermal     (N_THERMAL,)   share of heat into the rubber, WLF and pressure parameters
  t_entry     (n_y,)         tread surface temperature the bristles of each row enter at [K]
  row_tout    (n_steps, n_y, N_TOUT) scratch, overwritten
  tout        (n_steps, N_TOUT)      thermal totals after each step, overwritten

:func:`patch_power_thermal` takes the same state and one step of ``drive`` and writes the
frictional power density of every cell of that step (the contact-patch map of
``fields = true``), on copies the caller makes: its arguments are those above but
``row_out``, ``row_tout``, ``out``, ``tout``, and

  cell_power  (n_y, n_x)     out: frictional power per unit area of each cell i in cell
                             order (not ring order) after the last step [W/m^2]; 0 where
                             a bristle sticks or no bristle is loaded
"""

import math

import numpy as np
from numba import njit, prange

from .advance import PARALLEL_MIN_CELLS, SOLVE
from .advance import _isotropic_stick_pass as isotropic_stick_pass
from .borrow import borrowed, hold
from .contact import sliding_speed, update_bristle
from .layout import (
    D_CX,
    D_CY,
    D_DT,
    D_QSCALE,
    D_SPIN,
    MODE_TAU,
    MODE_WEIGHT,
    N_OUT,
    N_TOUT,
    P_CX,
    P_CY,
    P_DA,
    P_DX,
    P_KX,
    P_KY,
    P_MU_RESTICK,
    P_MU_STICK,
    TH_P_EXPONENT,
    TH_P_REF,
    TH_RUBBER_SHARE,
    TH_T_REF,
    TH_WLF_C1,
    TH_WLF_C2,
    TO_HEAT_RUBBER,
    TO_HEAT_SURFACE,
    TO_T_AREA,
    TO_T_MAX,
)
from .master_curve import pressure_factor
from .row_pieces import (
    clear_front,
    entering_path,
    ring_run,
    sliding_update,
    store_row,
    sum_rows,
    trial_stress,
)
from .thermal import advance_modes, flash_rise, modal_coefficients
from .thermal_friction import shift_factor, shifted_law


@njit(cache=True, parallel=True)
def advance_rigid_thermal(ex, ey, sliding, z, phase, x, y, qz, entry, entry_frac, params,
                          friction, modes, thermal, t_entry, drive, row_out, row_tout, out,
                          tout):
    n_y, n_x = ex.shape
    n_steps = drive.shape[0]
    no_cells = np.empty((0, 0))        # cell_power of a call that keeps no per-cell power
    iso = is_isotropic(params)
    if n_y * n_x >= PARALLEL_MIN_CELLS and n_y > 1:
        for j in prange(n_y):
            _any_row(iso, j, ex, ey, sliding, z, phase, x, y[j], qz, entry[j], entry_frac[j],
                     params, friction, modes, thermal, t_entry[j], drive, row_out, row_tout,
                     no_cells)
    else:
        for j in range(n_y):
            _any_row(iso, j, ex, ey, sliding, z, phase, x, y[j], qz, entry[j], entry_frac[j],
                     params, friction, modes, thermal, t_entry[j], drive, row_out, row_tout,
                     no_cells)
    sum_rows(row_out, out, 0)
    sum_rows(row_tout, tout, TO_T_AREA)      # every column after TO_T_MAX is a sum
    for n in range(n_steps):
        t_max = -math.inf
        for j in range(n_y):
            t_max = max(t_max, row_tout[n, j, TO_T_MAX])
        tout[n, TO_T_MAX] = t_max


@njit(cache=True)
def patch_power_thermal(ex, ey, sliding, z, phase, x, y, qz, entry, entry_frac, params,
                        friction, modes, thermal, t_entry, drive, cell_power):
    n_y = ex.shape[0]
    n_steps = drive.shape[0]
    row_out = np.empty((n_steps, n_y, N_OUT))
    row_tout = np.empty((n_steps, n_y, N_TOUT))
    iso = is_isotropic(params)
    for j in range(n_y):
        _any_row(iso, j, ex, ey, sliding, z, phase, x, y[j], qz, entry[j], entry_frac[j],
                 params, friction, modes, thermal, t_entry[j], drive, row_out, row_tout,
                 cell_power)


@njit(cache=True, inline="always")
def is_isotropic(params):
    """K_x = K_y and C_x = C_y: the rows take :func:`_row_isotropic`."""
    return params[P_KX] == params[P_KY] and params[P_CX] == params[P_CY]


@njit(cache=True, inline="always")
def _any_row(iso, j, ex, ey, sliding, z, phase, x, yj, qz, entry_j, frac_j, params,
             friction, modes, thermal, t_in, drive, row_out, row_tout, cell_power):
    """Row j by :func:`_row_isotropic` or :func:`_row`. The row index is made signed here
    (a ``prange`` index is unsigned, a plain loop's signed), so that every loop calls the
    same compiled row functions: one specialisation of each instead of two (the
    thermal kernels' cold compile 38.3 s with two)."""
    row = np.int64(j)
    if iso:
        _row_isotropic(row, ex, ey, sliding, z, phase, x, yj, qz, entry_j, frac_j, params,
                       friction, modes, thermal, t_in, drive, row_out, row_tout, cell_power)
    else:
        _row(row, ex, ey, sliding, z, phase, x, yj, qz, entry_j, frac_j, params, friction,
             modes, thermal, t_in, drive, row_out, row_tout, cell_power)


@njit(cache=True)
def _row(j, ex, ey, sliding, z, phase, x, yj, qz, entry_j, frac_j, params, friction, modes,
         thermal, t_in, drive, row_out, row_tout, cell_power):
    n_x = ex.shape[1]
    kx, ky, cx, cy = params[P_KX], params[P_KY], params[P_CX], params[P_CY]
    dxc, da = params[P_DX], params[P_DA]
    mu_stick, mu_restick = params[P_MU_STICK], params[P_MU_RESTICK]
    share = thermal[TH_RUBBER_SHARE]
    t_ref, c1, c2 = thermal[TH_T_REF], thermal[TH_WLF_C1], thermal[TH_WLF_C2]
    p_ref, n_p = thermal[TH_P_REF], thermal[TH_P_EXPONENT]
    tau, weight = modes[MODE_TAU], modes[MODE_WEIGHT]
    n_modes = tau.shape[0]
    decay, gain = np.empty(n_modes), np.empty(n_modes)
    decay_in, gain_in = np.empty(n_modes), np.empty(n_modes)
    law = np.empty(friction.shape[0])
    last_dt, last_h_in = -1.0, -1.0
    for n in range(drive.shape[0]):
        c_x, c_y, spin, dt = drive[n, D_CX], drive[n, D_CY], drive[n, D_SPIN], drive[n, D_DT]
        qscale = drive[n, D_QSCALE]
        if dt != last_dt:
            modal_coefficients(tau, dt, decay, gain)
            last_dt = dt
        vsx = c_x + spin * yj
        k0 = (phase + n + 1) % n_x
        fx = fy = mz = stick = loaded = power = 0.0
        t_max, t_area, heat, heat_out = -math.inf, 0.0, 0.0, 0.0
        if cell_power.shape[0] > 0:
            cell_power[j, :] = 0.0
        for i in range(n_x):
            k = i + k0
            if k >= n_x:
                k -= n_x
            zc = z[j, k]
            q = qz[j, i] * qscale
            if q <= 0.0 or i > entry_j:
                ex[j, k] = 0.0
                ey[j, k] = 0.0
                sliding[j, k] = 0
                zc[:] = 0.0
                continue
            if i == entry_j:               # a bristle entering the contact this step
                eox = 0.0
                eoy = 0.0
                was_sliding = False
                h, xm = entering_path(frac_j, dt, x[i], dxc)
                zc[:] = 0.0
                if h != last_h_in:
                    modal_coefficients(tau, h, decay_in, gain_in)
                    last_h_in = h
                dec, gai = decay_in, gain_in
            else:
                eox = ex[j, k]
                eoy = ey[j, k]
                was_sliding = sliding[j, k] == 1
                h = dt
                xm = x[i] + 0.5 * dxc
                dec, gai = decay, gain
            vsy = c_y - spin * xm
            loaded += 1.0
            t_tip = t_in + flash_rise(zc, weight)
            f = pressure_factor(q, p_ref, n_p)
            shifted_law(friction, shift_factor(t_tip, t_ref, c1, c2), f, law)
            enx, eny, tx, ty, slides, pw = update_bristle(
                eox, eoy, vsx, vsy, 0.0, 0.0, h, 0.0, q, kx, ky, cx, cy,
                f * (mu_restick if was_sliding else mu_stick), law)
            ex[j, k] = enx
            ey[j, k] = eny
            flux = share * pw                # [W/m^2] into the rubber
            t_end = t_in + advance_modes(zc, flux, dec, gai, weight)
            t_max = max(t_max, t_end)
            t_area += t_end
            heat += flux
            heat_out += pw - flux
            if slides:
                sliding[j, k] = 1
                power += pw
                if cell_power.shape[0] > 0:
                    cell_power[j, i] = pw
            else:
                sliding[j, k] = 0
                stick += 1.0
            fx += tx
            fy += ty
            mz += x[i] * ty - yj * tx
        store_row(row_out, n, j, fx, fy, mz, stick, loaded, power, da)
        row_tout[n, j, TO_T_MAX] = t_max
        row_tout[n, j, TO_T_AREA] = t_area * da
        row_tout[n, j, TO_HEAT_RUBBER] = heat * da
        row_tout[n, j, TO_HEAT_SURFACE] = heat_out * da




@njit(cache=True, fastmath={"reassoc", "contract", "nsz", "arcp"})
def _row_isotropic(j, ex, ey, sliding, z, phase, x, yj, qz, entry_j, frac_j, params,
                   friction, modes, thermal, t_in, drive, row_out, row_tout, cell_power):
    """:func:`_row` for isotropic stiffness and damping (K_x = K_y, C_x = C_y), in the
    passes of ``advance._advance_rows_isotropic`` over each contiguous run of cells behind
    the entry cell:

    1. branch-free: the trial deflection and stuck stress against the bound
       ``f(q) mu(0) q`` (temperature does not enter it); a bristle within it sticks and
       is summed, one beyond it is marked :data:`SOLVE`;
    2. the marked bristles only: tip temperature, the law at a_T(T_tip) and f(q), the
       sliding speed and update, and the flux into the rubber advancing its modes;
    3. the heat states of the other cells: a stuck bristle cools, an unloaded cell is
       cleared. A stuck bristle whose slowest mode is 0 has had no heat since it entered
       (every heating raises every mode, and the slowest, tau >= a pass, does not decay
       to 0 within one), so its modes are all 0 and stay so: skipped.

    The sums may be reassociated (results differ from :func:`_row` by rounding).

    The row's arrays are borrowed (:mod:`treadsim_kernels.borrow`): the views each step
    makes of them (six per run of cells) counted references with atomic instructions,
    a fifth of the kernel's time in a profile (200 x 50, one thread); without them
    0.89x the time (same process); the loops compile differently, so results moved by
    rounding (forces 2.5e-16, heat states 5.5e-16, deflections 2.4e-16 of their largest
    values on the benchmark problem), flags equal."""
    n_x = ex.shape[1]
    k, c, dxc, da = params[P_KY], params[P_CY], params[P_DX], params[P_DA]
    mu_stick, mu_restick = params[P_MU_STICK], params[P_MU_RESTICK]
    share = thermal[TH_RUBBER_SHARE]
    t_ref, c1, c2 = thermal[TH_T_REF], thermal[TH_WLF_C1], thermal[TH_WLF_C2]
    p_ref, n_p = thermal[TH_P_REF], thermal[TH_P_EXPONENT]
    tau, weight = modes[MODE_TAU], modes[MODE_WEIGHT]
    n_modes = tau.shape[0]
    decay, gain = np.empty(n_modes), np.empty(n_modes)
    decay_in, gain_in = np.empty(n_modes), np.empty(n_modes)
    law = np.empty(friction.shape[0])
    # no reference counts in the step loop (every array here outlives it; see the docstring)
    keep = (decay, gain, decay_in, gain_in, law)
    decay, gain, decay_in, gain_in = borrowed(decay), borrowed(gain), borrowed(decay_in), \
        borrowed(gain_in)
    law = borrowed(law)
    ex, ey, sliding, z, qz, x = borrowed(ex), borrowed(ey), borrowed(sliding), borrowed(z), \
        borrowed(qz), borrowed(x)
    tau, weight, friction, drive = borrowed(tau), borrowed(weight), borrowed(friction), \
        borrowed(drive)
    row_out, row_tout, cell_power = borrowed(row_out), borrowed(row_tout), borrowed(cell_power)
    record = cell_power.shape[0] > 0
    slowest = 0                        # the mode of the longest time constant
    for m in range(n_modes):
        if tau[m] > tau[slowest]:
            slowest = m
    ex_j, ey_j, sl_j, q_j, z_j = ex[j], ey[j], sliding[j], qz[j], z[j]
    last_dt, last_h_in = -1.0, -1.0
    for n in range(drive.shape[0]):
        c_x, c_y, spin, dt = drive[n, D_CX], drive[n, D_CY], drive[n, D_SPIN], drive[n, D_DT]
        qscale = drive[n, D_QSCALE]
        if dt != last_dt:
            modal_coefficients(tau, dt, decay, gain)
            last_dt = dt
        vsx = c_x + spin * yj
        k0 = (phase + n + 1) % n_x
        d_slide = k * dt + c
        fx = fy = mz = stick = loaded = power = 0.0
        t_max, t_area, heat, heat_out = -math.inf, 0.0, 0.0, 0.0
        if record:
            cell_power[j, :] = 0.0
        for seg in range(2):
            lo, hi, off = ring_run(seg, k0, n_x, entry_j)
            if hi <= lo:
                continue
            exs, eys, sls = ex_j[lo + off:hi + off], ey_j[lo + off:hi + off], \
                sl_j[lo + off:hi + off]
            zs, qs, xs = z_j[lo + off:hi + off], q_j[lo:hi], x[lo:hi]
            if n_p == 0.0:      # no pressure factor: advance_rigid's own pass (vectorises)
                sfx, sfy, smz, sst, sld = isotropic_stick_pass(
                    exs, eys, sls, qs, xs, qscale, vsx, c_y, spin, 0.5 * dxc, dt, k, c,
                    mu_stick, mu_restick)
            else:
                sfx, sfy, smz, sst, sld = _stick_pass(
                    exs, eys, sls, qs, xs, qscale, vsx, c_y, spin, 0.5 * dxc, dt, k, c,
                    mu_stick, mu_restick, p_ref, n_p)
            fx += sfx
            fy += sfy
            mz += smz
            stick += sst
            loaded += sld
            for t in range(qs.shape[0]):          # 2. the sliding bristles
                if sls[t] != SOLVE:
                    continue
                q, vsy, etx, ety, esx, esy = trial_stress(
                    exs[t], eys[t], qs[t], xs[t], qscale, vsx, c_y, spin, 0.5 * dxc, dt, k, c)
                rise = 0.0
                for m in range(n_modes):
                    rise += weight[m] * zs[t, m]
                f = pressure_factor(q, p_ref, n_p)
                shifted_law(friction, shift_factor(t_in + rise, t_ref, c1, c2), f, law)
                v, mu = sliding_speed(esx, esy, d_slide, d_slide, q, law)
                exs[t], eys[t], tx, ty, pw = sliding_update(etx, ety, esx, esy, v, mu * q,
                                                            d_slide * v + mu * q, dt)
                sls[t] = 1
                fx += tx
                fy += ty
                mz += xs[t] * ty
                power += pw
                if record:
                    cell_power[j, lo + t] = pw
                flux = share * pw
                end = 0.0
                for m in range(n_modes):
                    zm = zs[t, m] * decay[m] + flux * gain[m]
                    zs[t, m] = zm
                    end += weight[m] * zm
                t_end = t_in + end
                t_max = max(t_max, t_end)
                t_area += t_end
                heat += flux
                heat_out += pw - flux
            for t in range(qs.shape[0]):          # 3. stuck bristles cool; unloaded: none
                if sls[t] == 1:
                    continue
                if not qs[t] * qscale > 0.0:
                    for m in range(n_modes):
                        zs[t, m] = 0.0
                    continue
                end = 0.0
                if n_modes > 0 and zs[t, slowest] != 0.0:    # else: no heat since entry
                    for m in range(n_modes):
                        zm = zs[t, m] * decay[m]
                        zs[t, m] = zm
                        end += weight[m] * zm
                t_end = t_in + end
                t_max = max(t_max, t_end)
                t_area += t_end
        mz -= yj * fx
        clear_front(j, entry_j + 1, k0, k0, (ex, ey), (ex, ey, sliding), None, 0.0)
        for i in range(max(entry_j + 1, 0), n_x):
            s = i + k0
            if s >= n_x:
                s -= n_x
            for m in range(n_modes):
                z_j[s, m] = 0.0
        if 0 <= entry_j < n_x:      # the entering bristle: general update, part step
            i = entry_j
            s = (i + k0) % n_x
            q = q_j[i] * qscale
            for m in range(n_modes):
                z_j[s, m] = 0.0
            if q > 0.0:
                h, xm = entering_path(frac_j, dt, x[i], dxc)
                if h != last_h_in:
                    modal_coefficients(tau, h, decay_in, gain_in)
                    last_h_in = h
                loaded += 1.0
                f = pressure_factor(q, p_ref, n_p)
                shifted_law(friction, shift_factor(t_in, t_ref, c1, c2), f, law)
                enx, eny, tx, ty, slides, pw = update_bristle(
                    0.0, 0.0, vsx, c_y - spin * xm, 0.0, 0.0, h, 0.0, q, k, k, c, c,
                    f * mu_stick, law)
                ex[j, s] = enx
                ey[j, s] = eny
                sliding[j, s] = 1 if slides else 0
                flux = share * pw
                end = 0.0
                for m in range(n_modes):
                    zm = flux * gain_in[m]
                    z_j[s, m] = zm
                    end += weight[m] * zm
                t_end = t_in + end
                t_max = max(t_max, t_end)
                t_area += t_end
                heat += flux
                heat_out += pw - flux
                if slides:
                    power += pw
                    if record:
                        cell_power[j, i] = pw
                else:
                    stick += 1.0
                fx += tx
                fy += ty
                mz += x[i] * ty - yj * tx
            else:
                ex[j, s] = 0.0
                ey[j, s] = 0.0
                sliding[j, s] = 0
        store_row(row_out, n, j, fx, fy, mz, stick, loaded, power, da)
        row_tout[n, j, TO_T_MAX] = t_max
        row_tout[n, j, TO_T_AREA] = t_area * da
        row_tout[n, j, TO_HEAT_RUBBER] = heat * da
        row_tout[n, j, TO_HEAT_SURFACE] = heat_out * da
    hold(keep)


@njit(cache=True, inline="always", error_model="numpy",
      fastmath={"reassoc", "contract", "nsz", "arcp"})
def _stick_pass(exs, eys, sls, qs, xs, qscale, vsx, c_y, spin, half_dx, dt, k, c, mu_stick,
                mu_restick, p_ref, n_p):
    """Pass 1 of :func:`_row_isotropic` over one contiguous run of cells (1-D views from
    0): ``advance._isotropic_stick_pass`` with the bound times the pressure factor f(q)
    (f = 1 for n = 0). Returns ``(F_x, F_y, sum x tau_y, stick count, loaded count)`` of
    the sticking bristles."""
    fx = fy = mz = stick = loaded = 0.0
    for t in range(qs.shape[0]):
        q = qs[t] * qscale
        inside = q > 0.0
        was = sls[t] == 1
        vsy = c_y - spin * (xs[t] + half_dx)
        etx = exs[t] - vsx * dt
        ety = eys[t] - vsy * dt
        esx = k * etx - c * vsx
        esy = k * ety - c * vsy
        f = 1.0 if n_p == 0.0 else pressure_factor(q, p_ref, n_p)
        bound = f * (mu_restick if was else mu_stick) * q
        slides = inside and esx * esx + esy * esy > bound * bound
        sticks = inside and not slides
        exs[t] = etx if sticks else (exs[t] if slides else 0.0)
        eys[t] = ety if sticks else (eys[t] if slides else 0.0)
        sls[t] = SOLVE if slides else 0
        tx = esx if sticks else 0.0
        ty = esy if sticks else 0.0
        fx += tx
        fy += ty
        mz += xs[t] * ty
        stick += 1.0 if sticks else 0.0
        loaded += 1.0 if inside else 0.0
    return fx, fy, mz, stick, loaded
