"""The hardware limit of one bristle update, and the share of it the kernel reaches.

Two code paths of ``advance_rigid`` run the coulomb benchmark problem, depending on the
kernel version:

* the fast path ``_advance_row_coulomb`` (from commit 699665a on: speed-independent
  friction, isotropic stiffness, no damping; counted at bdd8026), and
* the general path ``_advance_row`` + ``update_bristle`` (every law; the only path for
  coulomb before 699665a; counted at e419bbd, unchanged in its arithmetic since).

The limit is computed for both and ``applies`` says which one the measured kernel runs
(``_advance_row_coulomb`` present or not). Counts are per update of a loaded cell that
is not the entry cell (the common case), read from the source. When they were counted,
the assembly Numba emitted (``inspect_asm``) had scalar instructions on xmm registers and
no packed (vector) arithmetic in either path, and the scalar limit below was an upper
bound of the kernel. That no longer holds for the fast path: since issue 14 it runs each
contiguous run of a row over 1-D views (:func:`treadsim_kernels.row_pieces.radial_run`,
also the row loop of ``treadsim_kernels.advance_points``), which LLVM vectorises (packed
``vsqrtpd``/``vdivpd``, contiguous loads). Its instruction mix per update is the one
below, but executed several cells per instruction, so ``fraction_of_scalar_limit`` can
exceed 1; the bound that applies to it is ``vector_limit_updates_per_s`` (the minimal
update on the SIMD units).

Fast path, per update (``fastmath`` with ``contract``: an FMA is one instruction):

    qk = qz q_scale / k ; x_i + dx/2 ; vsy (FMA) ; etx = ex - vsx dt ; ety (FMA)
    e2 = etx^2 + ety^2 (mul + FMA) ; bound = mu qk ; bound^2 ; lim = mu qk    10 instr
    emag = sqrt(e2)           1 sqrt, executed for every cell (computed before the
                              branch on e2 > bound^2, so speculated for stuck ones too)
    stick: stick += 1, loaded += 1 ; fx, fy (k enx: mul + FMA), mz (FMA), +1   6 instr
    slide: r = lim / emag (1 div), enx = etx r, eny (2 mul) ; loaded += 1,
           power += lim (emag - lim) (sub + FMA) ; fx, fy, mz as above         9 instr
    -> stick 16 instructions + 1 sqrt; slide 19 instructions + 1 sqrt + 1 div.

General path, as compiled at e419bbd (no fastmath: ``a * b + c`` is a multiply and an
add; add/sub/mul each one instruction):

    q = qz * qscale                                   1 mul
    xm = x_i + dx/2                                   1 add   (dx/2 hoisted)
    vsy = c_y - spin * xm                             1 mul 1 sub
    etx = eox - vsx * h   (- ddx = 0 folded)          1 mul 1 sub
    ety = eoy - vsy * h                               1 mul 1 sub
    esx = kx * etx - cx * (vsx + 0)                   1 mul 1 sub (cx * vsx hoisted)
    esy = ky * ety - cy * (vsy + 0)                   2 mul 1 add 1 sub
    bound = mu * q                                    1 mul
    e2 = esx^2 + esy^2 ; bound^2 ; compare            3 mul 1 add (+1 compare)
    loaded += 1                                       1 add
    fx += tx ; fy += ty                               2 add
    mz += x_i * ty - y_j * tx                         2 mul 1 sub 1 add
                                                      -> 26 add/mul
Stick path adds ``stick += 1`` (1 add): 27 add/mul, no division, no square root.

Slide path (``sliding_speed`` coulomb branch and the rest of ``update_bristle``):

    dx_ = kx h + cx ; dy_ = ky h + cy                 2 mul 2 add
    e = sqrt(esx^2 + esy^2)                           1 sqrt  (e2 reused)
    v = (e - mu q) / dx_                              1 mul 1 sub 1 div
    m = mu q ; ax = dx_ v + m ; ay = dy_ v + m        2 mul 2 add (mu q reused)
    ex_new = etx - v esx / ax * h  (and ey)           4 mul 2 sub 2 div
    tx = m esx / ax ; ty = m esy / ay                 2 mul 2 div
    power += m v                                      1 mul 1 add
                                                      -> 20 add/mul, 5 div, 1 sqrt
so 46 add/mul + 5 div + 1 sqrt per sliding bristle.

Minimal work of the same update (what a kernel tuned for the hardware would need:
FMA contraction, the radial return of an isotropic coulomb bristle written with one
division, loop invariants such as h / D hoisted, integer counters for the stick and
loaded cells): stick 7 FMA (vsy, etx, ety, esx, esy, e2, mz) + 10 add/mul (q, xm,
cy vsy, esy^2, bound, bound^2, y_j tx, fx, fy, mz); slide additionally 1 sqrt, 1 div
(``s = bound / e``), tx = esx s and ty (2 mul), v = (e - bound) / D (1 sub 1 mul),
e_new = e_trial - (e_star - tau) h / D (2 sub 2 FMA), power (1 FMA): 10 FMA + 16 add/mul
+ 1 div + 1 sqrt per sliding bristle.

Rates of this machine (one thread, no memory traffic; the best of the repeats, as a peak
rate should be) are measured by small Numba
loops: independent dependency chains of ``a = a * m + c`` (one mul and one add each),
``a = c / (a + 1)`` and ``a = sqrt(a + c)``; enough chains to cover the latency, so the
loops run at the throughput of the execution units. Scalar loops are compiled without
fastmath (as the kernel) but with ``error_model="numpy"`` (no zero-division check
around each ``/``, which the kernel has); the assembly is checked for packed
instructions and ``packed_code`` names the widest vector register found (null:
scalar). Vector rates (``fastmath={"contract"}``: FMA fusion without reassociation,
which would fold the chains; small L1-resident arrays, several operations per load)
give the SIMD limit.

The limit per update takes the add/mul ports and the divider as running in parallel:
``t = max(n_addmul / R_addmul, n_div / R_div + n_sqrt / R_sqrt)`` (and the sum, the
pessimistic bound, is reported too). Loads, stores and integer index arithmetic are not
counted, so the limit is an upper bound on the throughput.
"""

from __future__ import annotations

import re
import statistics
import time

import numpy as np
from numba import njit

# per bristle update, as compiled (see module docstring)
FAST_STICK = {"addmul": 16, "div": 0, "sqrt": 1}
FAST_SLIDE = {"addmul": 19, "div": 1, "sqrt": 1}
STICK_AS_COMPILED = {"addmul": 27, "div": 0, "sqrt": 0}
SLIDE_AS_COMPILED = {"addmul": 46, "div": 5, "sqrt": 1}
# minimal, with FMA (an FMA counts as one instruction, two flops)
STICK_MINIMAL = {"fma": 7, "addmul": 10, "div": 0, "sqrt": 0}
SLIDE_MINIMAL = {"fma": 10, "addmul": 16, "div": 1, "sqrt": 1}
FLOPS_PER_UPDATE_NOTE = ("flops: add/sub/mul count 1, an FMA 2; div and sqrt counted "
                         "apart")

CHAINS = 16


@njit(cache=False, error_model="numpy")
def _addmul_chains(n):
    a0 = 0.1
    a1 = 0.2
    a2 = 0.3
    a3 = 0.4
    a4 = 0.5
    a5 = 0.6
    a6 = 0.7
    a7 = 0.8
    a8 = 0.9
    a9 = 1.0
    a10 = 1.1
    a11 = 1.2
    a12 = 1.3
    a13 = 1.4
    a14 = 1.5
    a15 = 1.6
    m = 0.9999999
    c = 1e-7
    for _ in range(n):
        a0 = a0 * m + c
        a1 = a1 * m + c
        a2 = a2 * m + c
        a3 = a3 * m + c
        a4 = a4 * m + c
        a5 = a5 * m + c
        a6 = a6 * m + c
        a7 = a7 * m + c
        a8 = a8 * m + c
        a9 = a9 * m + c
        a10 = a10 * m + c
        a11 = a11 * m + c
        a12 = a12 * m + c
        a13 = a13 * m + c
        a14 = a14 * m + c
        a15 = a15 * m + c
    return (a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7 + a8 + a9 + a10 + a11 + a12 + a13 + a14
            + a15)


@njit(cache=False, error_model="numpy")
def _div_chains(n):
    a0 = 0.1
    a1 = 0.2
    a2 = 0.3
    a3 = 0.4
    a4 = 0.5
    a5 = 0.6
    a6 = 0.7
    a7 = 0.8
    for _ in range(n):
        a0 = 0.7 / (a0 + 1.0)
        a1 = 0.7 / (a1 + 1.0)
        a2 = 0.7 / (a2 + 1.0)
        a3 = 0.7 / (a3 + 1.0)
        a4 = 0.7 / (a4 + 1.0)
        a5 = 0.7 / (a5 + 1.0)
        a6 = 0.7 / (a6 + 1.0)
        a7 = 0.7 / (a7 + 1.0)
    return a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7


@njit(cache=False, error_model="numpy")
def _sqrt_chains(n):
    a0 = 0.1
    a1 = 0.2
    a2 = 0.3
    a3 = 0.4
    a4 = 0.5
    a5 = 0.6
    a6 = 0.7
    a7 = 0.8
    for _ in range(n):
        a0 = np.sqrt(a0 + 0.5)
        a1 = np.sqrt(a1 + 0.5)
        a2 = np.sqrt(a2 + 0.5)
        a3 = np.sqrt(a3 + 0.5)
        a4 = np.sqrt(a4 + 0.5)
        a5 = np.sqrt(a5 + 0.5)
        a6 = np.sqrt(a6 + 0.5)
        a7 = np.sqrt(a7 + 0.5)
    return a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7


@njit(cache=False, fastmath={"contract"}, error_model="numpy")
def _fma_vector(a, n):
    m = 0.9999999
    c = 1e-7
    for _ in range(n):
        for i in range(a.shape[0]):
            x = a[i]
            x = x * m + c
            x = x * m + c
            x = x * m + c
            x = x * m + c
            x = x * m + c
            x = x * m + c
            x = x * m + c
            x = x * m + c
            a[i] = x
    return a[0]


@njit(cache=False, fastmath={"contract"}, error_model="numpy")
def _div_vector(a, n):
    for _ in range(n):
        for i in range(a.shape[0]):
            x = a[i]
            x = 0.7 / (x + 1.0)
            x = 0.7 / (x + 1.0)
            x = 0.7 / (x + 1.0)
            x = 0.7 / (x + 1.0)
            a[i] = x
    return a[0]


@njit(cache=False, fastmath={"contract"}, error_model="numpy")
def _sqrt_vector(a, n):
    for _ in range(n):
        for i in range(a.shape[0]):
            x = a[i]
            x = np.sqrt(x + 0.5)
            x = np.sqrt(x + 0.5)
            x = np.sqrt(x + 0.5)
            x = np.sqrt(x + 0.5)
            a[i] = x
    return a[0]


def _best_rate(fn, args, ops: float, repeats: int) -> tuple[float, float]:
    """(best ops/s, spread) of ``fn(*args)`` doing ``ops`` operations per call.

    A peak rate: the fastest repeat (the one least disturbed by other processes on this
    shared machine); the spread (max - min) / median shows the disturbance."""
    fn(*args)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    return ops / min(times), (max(times) - min(times)) / med


_PACKED = re.compile(r"\bv?(?:add|sub|mul|div|sqrt|fmadd\w*)pd\s+[^\n]*?%([xyz])mm")


def _packed_in(fn) -> str | None:
    """Widest register of the packed double arithmetic in ``fn``'s code (None: scalar)."""
    found = {m.group(1) for asm in fn.inspect_asm().values() for m in _PACKED.finditer(asm)}
    for reg, name in (("z", "zmm (512 bit)"), ("y", "ymm (256 bit)"), ("x", "xmm (128 bit)")):
        if reg in found:
            return name
    return None


def measure_rates(repeats: int = 5, scale: float = 1.0) -> dict:
    """Measured rates of this machine, one thread [operations per second]."""
    n = int(4_000_000 * scale)
    nd = int(1_500_000 * scale)
    rates = {}
    r, s = _best_rate(_addmul_chains, (n,), 2.0 * CHAINS * n, repeats)
    rates["scalar_addmul_per_s"] = {"rate": r, "spread": s,
                                    "packed_code": _packed_in(_addmul_chains)}
    r, s = _best_rate(_div_chains, (nd,), 8.0 * nd, repeats)
    rates["scalar_div_per_s"] = {"rate": r, "spread": s, "packed_code": _packed_in(_div_chains),
                                 "note": "each div comes with one add on another port"}
    r, s = _best_rate(_sqrt_chains, (nd,), 8.0 * nd, repeats)
    rates["scalar_sqrt_per_s"] = {"rate": r, "spread": s,
                                  "packed_code": _packed_in(_sqrt_chains),
                                  "note": "each sqrt comes with one add on another port"}
    arr = np.linspace(0.1, 0.9, 256)
    reps_v = max(1, int(20_000 * scale))
    r, s = _best_rate(_fma_vector, (arr, reps_v), 8.0 * arr.size * reps_v, repeats)
    rates["vector_fma_per_s"] = {"rate": r, "spread": s, "flops_per_s": 2 * r,
                                 "packed_code": _packed_in(_fma_vector)}
    reps_d = max(1, int(4_000 * scale))
    r, s = _best_rate(_div_vector, (arr.copy(), reps_d), 4.0 * arr.size * reps_d, repeats)
    rates["vector_div_per_s"] = {"rate": r, "spread": s, "packed_code": _packed_in(_div_vector)}
    r, s = _best_rate(_sqrt_vector, (arr.copy(), reps_d), 4.0 * arr.size * reps_d, repeats)
    rates["vector_sqrt_per_s"] = {"rate": r, "spread": s,
                                  "packed_code": _packed_in(_sqrt_vector)}
    return rates


def _mix(stick: dict, slide: dict, stick_fraction: float) -> dict:
    return {k: stick_fraction * stick.get(k, 0) + (1 - stick_fraction) * slide.get(k, 0)
            for k in set(stick) | set(slide)}


def _limit_of(rates: dict, ops: dict, measured: float) -> dict:
    am = rates["scalar_addmul_per_s"]["rate"]
    dv = rates["scalar_div_per_s"]["rate"]
    sq = rates["scalar_sqrt_per_s"]["rate"]
    t_am = ops["addmul"] / am
    t_div = ops["div"] / dv + ops["sqrt"] / sq
    t_over = max(t_am, t_div)
    return {"ops_per_update": ops,
            "bound_by": "add/mul ports" if t_am >= t_div else "divider (div + sqrt)",
            "scalar_limit_updates_per_s": 1.0 / t_over,
            "scalar_limit_no_overlap_updates_per_s": 1.0 / (t_am + t_div),
            "fraction_of_scalar_limit": measured * t_over,
            "fraction_of_scalar_limit_no_overlap": measured * (t_am + t_div)}


def limit(rates: dict, stick_fraction: float, measured_updates_per_s: float,
          fast_path: bool) -> dict:
    """Hardware limit per update at this stick/slide mix, and the kernel's share of it."""
    fast = _limit_of(rates, _mix(FAST_STICK, FAST_SLIDE, stick_fraction),
                     measured_updates_per_s)
    general = _limit_of(rates, _mix(STICK_AS_COMPILED, SLIDE_AS_COMPILED, stick_fraction),
                        measured_updates_per_s)
    fast["applies"], general["applies"] = fast_path, not fast_path
    used = fast if fast_path else general
    vf = rates["vector_fma_per_s"]["rate"]
    vd = rates["vector_div_per_s"]["rate"]
    vs = rates["vector_sqrt_per_s"]["rate"]
    mops = _mix(STICK_MINIMAL, SLIDE_MINIMAL, stick_fraction)
    # on the vector units an add or a mul costs what an FMA costs
    tv_am = (mops["fma"] + mops["addmul"]) / vf
    tv_div = mops["div"] / vd + mops["sqrt"] / vs
    tv = max(tv_am, tv_div)
    return {
        "stick_fraction": stick_fraction,
        "path": "fast (_advance_row_coulomb)" if fast_path else "general (_advance_row)",
        "fast_path": fast,
        "general_path": general,
        "ops_per_update_as_compiled": used["ops_per_update"],
        "ops_per_update_minimal": mops,
        "flops_per_update_minimal": 2 * mops["fma"] + mops["addmul"],
        "bound_by": used["bound_by"],
        "scalar_limit_updates_per_s": used["scalar_limit_updates_per_s"],
        "scalar_limit_no_overlap_updates_per_s": used["scalar_limit_no_overlap_updates_per_s"],
        "vector_limit_updates_per_s": 1.0 / tv,
        "measured_updates_per_s": measured_updates_per_s,
        "fraction_of_scalar_limit": used["fraction_of_scalar_limit"],
        "fraction_of_scalar_limit_no_overlap": used["fraction_of_scalar_limit_no_overlap"],
        "fraction_of_vector_limit": measured_updates_per_s * tv,
        "note": ("as compiled: the scalar instruction mix of the path the kernel runs (an "
                 "FMA is one instruction); minimal: the same update with FMA, one division "
                 "and SIMD (ymm, as LLVM vectorises here); loads/stores and integer index "
                 "arithmetic not counted. " + FLOPS_PER_UPDATE_NOTE),
    }
