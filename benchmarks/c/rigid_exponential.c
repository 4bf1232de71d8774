/* advance_rigid of kernels/advance.py on its isotropic path (_advance_rows_isotropic,
 * _isotropic_stick_pass, contact.update_bristle / sliding_speed) for the exponential law
 * mu = mu_k + (mu_s - mu_k) exp(-(v/v_c)^n): K_x = K_y, C_x = C_y > 0. The sliding speed
 * is contact._isotropic_exponential (Halley safeguarded by bisection) where the root is
 * unique (contact._single_root), else contact._isotropic (Newton). One thread, rows in
 * order 0..n_y-1; same arguments and layout as the Numba kernel. */
#include <math.h>
#include <stdint.h>
#include "rows.h"

#define MAX_ITER 100
#define REL_TOL 1e-12
#define HALLEY_ACCEPT 1e-5
#define CURVATURE_ACCEPT 1e-4
#define SOLVE 2

typedef struct { double mu_s, mu_k, v_c, n; } law_t;

static inline double inside_or_mid(double v_new, double lo, double hi)
{
    return (lo < v_new && v_new < hi) ? v_new : 0.5 * (lo + hi);
}

/* friction.mu_and_slope for the exponential law, v > 0 */
static inline void mu_and_slope(double v, law_t f, double *mu, double *slope)
{
    double r = v / f.v_c, rn;
    if (f.n == 1.0)
        rn = r;
    else if (f.n == 2.0)
        rn = r * r;
    else
        rn = r > 0.0 ? exp(f.n * log(r)) : 0.0;
    double ex_ = exp(-rn);
    *slope = v > 0.0 ? -(f.mu_s - f.mu_k) * ex_ * f.n * rn / v : 0.0;
    *mu = f.mu_k + (f.mu_s - f.mu_k) * ex_;
}

static int single_root(double d, double qz, law_t f)
{
    if (f.n <= 1.0)
        return 1;
    double s = (f.n - 1.0) / f.n;
    double steepest = (f.mu_s - f.mu_k) * f.n / f.v_c * exp(s * log(s) - s);
    return d > qz * steepest;
}

static void isotropic_general(double e, double d, double qz, law_t f, double *v_out,
                              double *mu_out)
{
    double lo = 0.0, hi = e / d, tol = REL_TOL * hi, mu_lo, slope;
    mu_and_slope(1e-300, f, &mu_lo, &slope);
    double v = fmin(fmax((e - mu_lo * qz) / d, 0.5 * hi * 1e-12), hi), mu = mu_lo, v_new;
    for (int it = 0; it < MAX_ITER; it++) {
        mu_and_slope(v, f, &mu, &slope);
        double g = d * v + mu * qz - e;
        if (g > 0.0)
            hi = v;
        else
            lo = v;
        double gp = d + slope * qz;
        if (gp > 0.0) {
            v_new = v - g / gp;
            if (fabs(v_new - v) <= tol)
                break;
        } else {
            v_new = 0.5 * (lo + hi);
        }
        v_new = inside_or_mid(v_new, lo, hi);
        if (hi - lo <= tol)
            break;
        v = v_new;
    }
    *v_out = v;
    *mu_out = mu;
}

static void isotropic_exponential(double e, double d, double qz, law_t f, double *v_out,
                                  double *mu_out)
{
    const double n = f.n, span = (f.mu_s - f.mu_k) * qz;
    double lo = 0.0, hi = e / d;
    const double tol = REL_TOL * hi, accept = HALLEY_ACCEPT * hi, inv_vc = 1.0 / f.v_c;
    const double excess = e - f.mu_s * qz;
    const double slope0 = n == 1.0 ? d - span * inv_vc : d;
    double v = slope0 > 0.0 ? excess / slope0 : excess / d;
    v = fmin(fmax(v, 0.5 * hi * 1e-12), hi);
    for (int it = 0; it < MAX_ITER; it++) {
        double r = v * inv_vc, rn, t, t2, v_new;
        if (n == 1.0) {
            rn = r;
            t = inv_vc;
            t2 = inv_vc * inv_vc;
        } else if (n == 2.0) {
            rn = r * r;
            t = 2.0 * r * inv_vc;
            t2 = 2.0 * (2.0 * rn - 1.0) * inv_vc * inv_vc;
        } else {
            rn = exp(n * log(r));
            t = n * rn / v;
            t2 = t * (n * rn - n + 1.0) / v;
        }
        double m = span * exp(-rn);
        double g = d * v + f.mu_k * qz + m - e;
        if (g == 0.0)
            break;
        if (g > 0.0)
            hi = v;
        else
            lo = v;
        double g1 = d - m * t, gg2 = g * m * t2;
        if (g1 > 0.0 && fabs(gg2) < g1 * g1) {
            v_new = v - g * g1 / (g1 * g1 - 0.5 * gg2);
            if (fabs(v_new - v) <= accept && fabs(gg2) <= CURVATURE_ACCEPT * g1 * g1) {
                v = fmin(fmax(v_new, lo), hi);
                break;
            }
        } else if (g1 > 0.0) {
            v_new = v - g / g1;
        } else {
            v_new = 0.5 * (lo + hi);
        }
        v_new = inside_or_mid(v_new, lo, hi);
        if (hi - lo <= tol)
            break;
        v = v_new;
    }
    *v_out = v;
    *mu_out = (e - d * v) / qz;
}

/* contact.sliding_speed, isotropic D */
static inline void sliding_speed(double esx, double esy, double d, double q, law_t f,
                                 double *v, double *mu)
{
    double e = sqrt(esx * esx + esy * esy);
    if (single_root(d, q, f))
        isotropic_exponential(e, d, q, f, v, mu);
    else
        isotropic_general(e, d, q, f, v, mu);
}

static void row_exponential(int64_t j, int64_t n_y, int64_t n_x, int64_t n_steps, double *ex,
                            double *ey, uint8_t *sliding, int64_t phase, const double *x,
                            double yj, const double *qz, int64_t entry_j, double frac_j,
                            const double *params, law_t f, const double *drive,
                            double *row_out)
{
    const double k = params[P_KY], c = params[P_CY], dxc = params[P_DX], da = params[P_DA];
    const double mu_stick = params[P_MU_STICK], mu_restick = params[P_MU_RESTICK];
    double *ex_j = ex + j * n_x, *ey_j = ey + j * n_x;
    uint8_t *sl_j = sliding + j * n_x;
    const double *q_j = qz + j * n_x;
    for (int64_t n = 0; n < n_steps; n++) {
        const double *dr = drive + n * N_DRIVE;
        const double c_x = dr[D_CX], c_y = dr[D_CY], spin = dr[D_SPIN], dt = dr[D_DT];
        const double qscale = dr[D_QSCALE], half_dx = 0.5 * dxc;
        const double vsx = c_x + spin * yj;
        const int64_t k0 = (phase + n + 1) % n_x;
        const double d_slide = k * dt + c;
        double fx = 0.0, fy = 0.0, mz = 0.0, stick = 0.0, loaded = 0.0, power = 0.0;
        for (int seg = 0; seg < 2; seg++) {
            int64_t lo, hi, off;
            ring_run(seg, k0, n_x, entry_j, &lo, &hi, &off);
            if (hi <= lo)
                continue;
            double *exs = ex_j + lo + off, *eys = ey_j + lo + off;
            uint8_t *sls = sl_j + lo + off;
            const double *qs = q_j + lo, *xs = x + lo;
            const int64_t len = hi - lo;
            double sfx = 0.0, sfy = 0.0, smz = 0.0, sst = 0.0, sld = 0.0;
            for (int64_t t = 0; t < len; t++) {       /* advance._isotropic_stick_pass */
                double q = qs[t] * qscale;
                int inside = q > 0.0, was = sls[t] == 1;
                double vsy = c_y - spin * (xs[t] + half_dx);
                double etx = exs[t] - vsx * dt, ety = eys[t] - vsy * dt;
                double esx = k * etx - c * vsx, esy = k * ety - c * vsy;
                double bound = (was ? mu_restick : mu_stick) * q;
                int slides = inside && esx * esx + esy * esy > bound * bound;
                int sticks = inside && !slides;
                exs[t] = sticks ? etx : (slides ? exs[t] : 0.0);
                eys[t] = sticks ? ety : (slides ? eys[t] : 0.0);
                sls[t] = slides ? SOLVE : 0;
                double tx = sticks ? esx : 0.0, ty = sticks ? esy : 0.0;
                sfx += tx;
                sfy += ty;
                smz += xs[t] * ty;
                sst += sticks ? 1.0 : 0.0;
                sld += inside ? 1.0 : 0.0;
            }
            fx += sfx;
            fy += sfy;
            mz += smz;
            stick += sst;
            loaded += sld;
            for (int64_t t = 0; t < len; t++) {       /* the sliding bristles */
                if (sls[t] != SOLVE)
                    continue;
                double q = qs[t] * qscale;
                double vsy = c_y - spin * (xs[t] + half_dx);
                double etx = exs[t] - vsx * dt, ety = eys[t] - vsy * dt;
                double esx = k * etx - c * vsx, esy = k * ety - c * vsy;
                double v, mu;
                sliding_speed(esx, esy, d_slide, q, f, &v, &mu);
                double m = mu * q;
                double fi = 1.0 / (d_slide * v + m);
                exs[t] = etx - v * dt * esx * fi;
                eys[t] = ety - v * dt * esy * fi;
                sls[t] = 1;
                double tx = m * esx * fi, ty = m * esy * fi;
                fx += tx;
                fy += ty;
                mz += xs[t] * ty;
                power += m * v;
            }
        }
        mz -= yj * fx;
        clear_front(ex_j, ey_j, sl_j, entry_j, k0, n_x);
        if (entry_j >= 0) {            /* the entering bristle: update_bristle, part step */
            const int64_t i = entry_j, s = (i + k0) % n_x;
            const double q = q_j[i] * qscale;
            if (q > 0.0) {
                const double h = frac_j * dt, xm = x[i] + 0.5 * frac_j * dxc;
                const double vsy = c_y - spin * xm;
                loaded += 1.0;
                double etx = 0.0 - vsx * h - 0.0, ety = 0.0 - vsy * h - 0.0;
                double esx = k * etx - c * (vsx + 0.0 * 0.0);
                double esy = k * ety - c * (vsy + 0.0 * 0.0);
                double bound = mu_stick * q, tx, ty;
                if (esx * esx + esy * esy <= bound * bound) {
                    ex_j[s] = etx;
                    ey_j[s] = ety;
                    sl_j[s] = 0;
                    stick += 1.0;
                    tx = esx;
                    ty = esy;
                } else {
                    const double dd = k * h + c;
                    double v, mu;
                    sliding_speed(esx, esy, dd, q, f, &v, &mu);
                    double m = mu * q, fi = 1.0 / (dd * v + m);
                    ex_j[s] = etx - v * h * esx * fi;
                    ey_j[s] = ety - v * h * esy * fi;
                    sl_j[s] = 1;
                    tx = m * esx * fi;
                    ty = m * esy * fi;
                    power += m * v;
                }
                fx += tx;
                fy += ty;
                mz += x[i] * ty - yj * tx;
            } else {
                ex_j[s] = 0.0;
                ey_j[s] = 0.0;
                sl_j[s] = 0;
            }
        }
        store_row(row_out, n, j, n_y, fx, fy, mz, stick, loaded, power, da);
    }
}

void advance_rigid_exponential(int64_t n_y, int64_t n_x, int64_t n_steps, double *ex,
                               double *ey, uint8_t *sliding, int64_t phase, const double *x,
                               const double *y, const double *qz, const int64_t *entry,
                               const double *entry_frac, const double *params,
                               const double *friction, const double *drive, double *row_out,
                               double *out)
{
    const law_t f = {friction[1], friction[2], friction[3], friction[4]};
    for (int64_t j = 0; j < n_y; j++)
        row_exponential(j, n_y, n_x, n_steps, ex, ey, sliding, phase, x, y[j], qz, entry[j],
                        entry_frac[j], params, f, drive, row_out);
    sum_rows(row_out, out, n_steps, n_y);
}
