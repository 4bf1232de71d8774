/* advance_rigid of kernels/advance.py on its coulomb path (_advance_row_coulomb and
 * row_pieces.radial_run / radial_entry): speed-independent friction (coulomb or
 * static-kinetic), isotropic stiffness, no damping; the sliding bristle is the radial
 * return e = e_t mu q / (K |e_t|). One thread, rows in order 0..n_y-1; same arguments
 * and layout as the Numba kernel (n_y, n_x, n_steps given explicitly). */
#include <math.h>
#include <stdint.h>
#include "rows.h"

static void row_coulomb(int64_t j, int64_t n_y, int64_t n_x, int64_t n_steps, double *ex,
                        double *ey, uint8_t *sliding, int64_t phase, const double *x,
                        double yj, const double *qz, int64_t entry_j, double frac_j,
                        const double *params, double mu_slide, const double *drive,
                        double *row_out)
{
    const double k = params[P_KY], dxc = params[P_DX], da = params[P_DA];
    const double inv_k = 1.0 / k;
    const double mu_stick = params[P_MU_STICK], mu_restick = params[P_MU_RESTICK];
    double *ex_j = ex + j * n_x, *ey_j = ey + j * n_x;
    uint8_t *sl_j = sliding + j * n_x;
    const double *q_j = qz + j * n_x;
    for (int64_t n = 0; n < n_steps; n++) {
        const double *d = drive + n * N_DRIVE;
        const double c_x = d[D_CX], c_y = d[D_CY], spin = d[D_SPIN], dt = d[D_DT];
        const double qscale = d[D_QSCALE] * inv_k;
        const double vsx = c_x + spin * yj, half_dx = 0.5 * dxc;
        const int64_t k0 = (phase + n + 1) % n_x;
        double ex_sum = 0.0, ey_sum = 0.0, xey_sum = 0.0, stick = 0.0, loaded = 0.0;
        double power = 0.0;
        for (int seg = 0; seg < 2; seg++) {
            int64_t lo, hi, off;
            ring_run(seg, k0, n_x, entry_j, &lo, &hi, &off);
            double *exs = ex_j + lo + off, *eys = ey_j + lo + off;
            uint8_t *sls = sl_j + lo + off;
            const double *qs = q_j + lo, *xs = x + lo;
            for (int64_t t = 0; t < hi - lo; t++) {        /* row_pieces.radial_run */
                double qk = qs[t] * qscale;
                int inside = qk > 0.0;
                int was = sls[t] == 1;
                double vsy = c_y - spin * (xs[t] + half_dx);
                double etx = exs[t] - vsx * dt;
                double ety = eys[t] - vsy * dt;
                double e2 = etx * etx + ety * ety;
                double bound = (was ? mu_restick : mu_stick) * qk;
                int slides = e2 > bound * bound;
                double emag = sqrt(e2);
                double lim = mu_slide * qk;
                double r = slides ? lim / emag : 1.0;
                r = inside ? r : 0.0;
                double enx = etx * r, eny = ety * r;
                exs[t] = enx;
                eys[t] = eny;
                sls[t] = (slides && inside) ? 1 : 0;
                ex_sum += enx;
                ey_sum += eny;
                xey_sum += xs[t] * eny;
                stick += (inside && !slides) ? 1.0 : 0.0;
                loaded += inside ? 1.0 : 0.0;
                power += (slides && inside) ? lim * (emag - lim) : 0.0;
            }
        }
        double fx = k * ex_sum, fy = k * ey_sum, mz = k * xey_sum;
        mz -= yj * fx;
        power *= k / dt;
        clear_front(ex_j, ey_j, sl_j, entry_j, k0, n_x);
        if (entry_j >= 0) {                    /* the entering bristle: part of a step */
            const int64_t i = entry_j, s = (i + k0) % n_x;
            const double q = q_j[i] * d[D_QSCALE];
            if (q > 0.0) {
                const double h = frac_j * dt, xm = x[i] + 0.5 * frac_j * dxc;
                const double bound = mu_stick * q * inv_k, lim = mu_slide * q * inv_k;
                const double etx = -vsx * h, ety = -(c_y - spin * xm) * h;   /* radial_entry */
                const double e2 = etx * etx + ety * ety;
                double r = 1.0;
                loaded += 1.0;
                if (e2 > bound * bound) {
                    const double emag = sqrt(e2);
                    r = lim / emag;
                    sl_j[s] = 1;
                    power += k * lim * (emag - lim) / h;
                } else {
                    sl_j[s] = 0;
                    stick += 1.0;
                }
                ex_j[s] = etx * r;
                ey_j[s] = ety * r;
                fx += k * etx * r;
                fy += k * ety * r;
                mz += x[i] * k * ety * r - yj * k * etx * r;
            } else {
                ex_j[s] = 0.0;
                ey_j[s] = 0.0;
                sl_j[s] = 0;
            }
        }
        store_row(row_out, n, j, n_y, fx, fy, mz, stick, loaded, power, da);
    }
}

void advance_rigid_coulomb(int64_t n_y, int64_t n_x, int64_t n_steps, double *ex, double *ey,
                           uint8_t *sliding, int64_t phase, const double *x, const double *y,
                           const double *qz, const int64_t *entry, const double *entry_frac,
                           const double *params, const double *friction, const double *drive,
                           double *row_out, double *out)
{
    const double mu_slide = (int)friction[0] == F_COULOMB ? friction[1] : friction[2];
    for (int64_t j = 0; j < n_y; j++)
        row_coulomb(j, n_y, n_x, n_steps, ex, ey, sliding, phase, x, y[j], qz, entry[j],
                    entry_frac[j], params, mu_slide, drive, row_out);
    sum_rows(row_out, out, n_steps, n_y);
}
