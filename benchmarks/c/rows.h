/* Pieces shared by the C row loops of benchmarks/c_peer.py: the ring runs, the cells in
 * front of the entry cell, the per-row sums and their totals over rows. The same
 * arithmetic as kernels/row_pieces.py; array layouts of kernels/layout.py, whose
 * constants c_peer.py writes to layout.h in the build directory (P_*, D_*, O_*, N_*, F_*).
 * Arrays are C-contiguous: ex[j * n_x + s], row_out[(n * n_y + j) * N_OUT + c]. */
#ifndef TREADSIM_C_PEER_ROWS_H
#define TREADSIM_C_PEER_ROWS_H

#include <stdint.h>
#include "layout.h"

/* Cells lo <= i < hi behind the entry cell stored contiguously at i + off in the ring
 * buffer of phase k0: run seg 0 (before the wrap) or 1 (row_pieces.ring_run). */
static inline void ring_run(int seg, int64_t k0, int64_t n_x, int64_t entry_j, int64_t *lo,
                            int64_t *hi, int64_t *off)
{
    *lo = seg == 0 ? 0 : n_x - k0;
    int64_t h = seg == 0 ? n_x - k0 : n_x;
    *off = seg == 0 ? k0 : k0 - n_x;
    *hi = h < entry_j ? h : entry_j;
}

/* Cells of a row in front of its entry cell carry no bristle (row_pieces.clear_front). */
static inline void clear_front(double *ex_j, double *ey_j, uint8_t *sl_j, int64_t entry_j,
                               int64_t k0, int64_t n_x)
{
    for (int64_t i = entry_j + 1 > 0 ? entry_j + 1 : 0; i < n_x; i++) {
        int64_t s = i + k0;
        if (s >= n_x)
            s -= n_x;
        ex_j[s] = 0.0;
        ey_j[s] = 0.0;
        sl_j[s] = 0;
    }
}

/* Row j's sums after step n, per cell -> per area (row_pieces.store_row). */
static inline void store_row(double *row_out, int64_t n, int64_t j, int64_t n_y, double fx,
                             double fy, double mz, double stick, double loaded, double power,
                             double da)
{
    double *r = row_out + (n * n_y + j) * N_OUT;
    r[O_FX] = fx * da;
    r[O_FY] = fy * da;
    r[O_MZ] = mz * da;
    r[O_STICK_AREA] = stick * da;
    r[O_LOADED_AREA] = loaded * da;
    r[O_POWER] = power * da;
}

/* out[n, c] = sum_j row_out[n, j, c], rows in the order 0..n_y-1 (row_pieces.sum_rows). */
static inline void sum_rows(const double *row_out, double *out, int64_t n_steps, int64_t n_y)
{
    for (int64_t n = 0; n < n_steps; n++)
        for (int c = 0; c < N_OUT; c++) {
            double total = 0.0;
            for (int64_t j = 0; j < n_y; j++)
                total += row_out[(n * n_y + j) * N_OUT + c];
            out[n * N_OUT + c] = total;
        }
}

#endif
