"""exp(x) as a polynomial with range reduction, in plain arithmetic that vectorises (Numba).

This llvmlite has no vector math library (SVML), so a loop that calls ``math.exp`` calls
libm's scalar ``exp`` once per element and does not vectorise. :func:`fast_exp` is
written in additions, multiplications, a ``floor`` (``np.floor``: a float, where
``math.floor`` would convert to an integer and back) and integer bit operations only, so
that a loop around it compiles to vector instructions:

1. range reduction: ``k = floor(x / ln 2 + 1/2)`` and ``r = x - k ln 2`` with ln 2 split
   in a high part of 32 significant bits (``k ln2_hi`` is exact for |k| < 2^21) and the
   remainder (Cody and Waite), so ``|r| <= ln(2)/2 + 1e-16``;
2. ``exp(r)`` by its Taylor polynomial of degree 13 (truncation error below
   ``0.347^14 / 14! = 4e-18`` relative, 1/28 of an ulp at 1), as
   ``1 + r (1 + r (1/2 + r Q(r)))`` with Q of degree 10 by Estrin's scheme: the rounding
   errors of Q are scaled by r^3 / 6, and the chain of dependent operations is 8 deep
   instead of Horner's 13, which is what bounds the throughput of a vectorised loop;
3. scaling by ``2^k`` as two exact multiplications by powers of two ``2^k1 2^k2``
   (``k1 = floor(k/2)``), so that results down to the subnormal range round once.

Accuracy (tested against ``math.exp`` in ``tests/kernels/test_fast_exp.py`` over a
dense sample of [-745.2, 709.7827] and the edge values): at most 2 ulp for every x whose
exp is a normal number (x >= -708.39), and within 2 units of the smallest subnormal
below that; 0.0 for x < -745.2 (exp(x) < 2^-1075, rounds to 0), inf for x > 709.782712893384,
NaN for NaN. The friction laws use x <= 0 (``exp(-(v/v_c)^n)``).

The function sets its fastmath flags explicitly to ``contract`` only (fused
multiply-adds, no reordering) and is *not* ``inline="always"``: a callee without its own
setting inherits the caller's flags, and Numba's inlining copies it into the caller's IR
with them; under ``reassoc`` LLVM folds ``(x - k ln2_hi) - k ln2_lo`` into ``x - k ln 2``
and the reduction loses its accuracy. LLVM still inlines the small call into a
vectorised loop, keeping these flags. (With FMA the results are those of this CPU; a
CPU without FMA rounds differently, within the same bound.)
"""

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

__all__ = ["fast_exp", "EXP_MIN_ARG", "EXP_MAX_ARG"]

LN2_HI = 6.93147180369123816490e-01
"""ln 2 rounded to 32 significant bits (fdlibm's ``ln2HI``): k LN2_HI is exact for
|k| < 2^21."""
LN2_LO = 1.90821492927058770002e-10
"""ln 2 - LN2_HI (fdlibm's ``ln2LO``)."""
INV_LN2 = 1.44269504088896338700e00
"""1 / ln 2 (rounded)."""
EXP_MIN_ARG = -745.2
"""Below it exp(x) < 2^-1075 rounds to 0: the result is 0.0."""
EXP_MAX_ARG = 709.782712893384
"""ln of the largest double (rounded down): above it exp(x) overflows, the result is inf."""
SHIFT = 2.0**52 + 1023.0
"""2^52 + 1023: ``k + SHIFT`` holds the biased exponent ``k + 1023`` in its low bits."""

TAYLOR = tuple(1.0 / math.factorial(p) for p in range(14))
"""Coefficients 1/p! of the Taylor polynomial of exp, p = 0..13."""
C2, C3, C4, C5, C6, C7, C8, C9, C10, C11, C12, C13 = TAYLOR[2:]


@intrinsic
def _bits(typingctx, x):
    """The IEEE bits of a float64 as an int64 (a bit cast, no conversion)."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@intrinsic
def _from_bits(typingctx, i):
    """The float64 whose IEEE bits are the int64 ``i`` (a bit cast, no conversion)."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@njit(cache=True, fastmath=False)
def _power_of_two(k):
    """2^k [-] for an integer-valued float k in [-1022, 1023], exactly."""
    return _from_bits(_bits(k + SHIFT) << 52)


@njit(cache=True, fastmath={"contract"})
def fast_exp(x):
    """exp(x) for a float64 x, within 2 ulp of ``math.exp`` (see the module doc)."""
    xc = min(max(x, EXP_MIN_ARG), EXP_MAX_ARG)
    k = np.floor(xc * INV_LN2 + 0.5)
    r = (xc - k * LN2_HI) - k * LN2_LO
    # 1 + r + r^2/2 + r^3 Q(r), Q of degree 10 by Estrin's scheme (short dependency chains)
    r2 = r * r
    r4 = r2 * r2
    r8 = r4 * r4
    q01 = C3 + C4 * r
    q23 = C5 + C6 * r
    q45 = C7 + C8 * r
    q67 = C9 + C10 * r
    q89 = C11 + C12 * r
    q03 = q01 + q23 * r2
    q47 = q45 + q67 * r2
    q8a = q89 + C13 * r2
    q = (q03 + q47 * r4) + q8a * r8
    p = 1.0 + r * (1.0 + r * (0.5 + r * q))
    k1 = np.floor(0.5 * k)
    y = p * _power_of_two(k1) * _power_of_two(k - k1)
    if x < EXP_MIN_ARG:
        y = 0.0
    if x > EXP_MAX_ARG:
        y = math.inf
    if x != x:
        y = x
    return y
