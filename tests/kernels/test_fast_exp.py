"""fast_exp against math.exp: at most 2 ulp over the range the friction laws use."""

import math

import numpy as np
import pytest
from numba import njit
from treadsim_kernels.fast_exp import EXP_MAX_ARG, EXP_MIN_ARG, fast_exp

SMALLEST_NORMAL = 2.2250738585072014e-308


@njit(cache=False)
def _fill(xs, out):
    for i in range(xs.shape[0]):        # a loop that vectorises, as in the kernels
        out[i] = fast_exp(xs[i])


@njit(cache=False, fastmath={"reassoc", "contract", "nsz", "arcp"})
def _fill_fastmath(xs, out):
    for i in range(xs.shape[0]):        # the caller's reassoc must not reach fast_exp
        out[i] = fast_exp(xs[i])


def _ulps(xs, filler=_fill):
    out = np.empty_like(xs)
    filler(xs, out)
    ref = np.array([math.exp(v) for v in xs])
    return np.abs(out - ref) / np.spacing(np.maximum(ref, 5e-324)), ref


@pytest.mark.parametrize("filler", [_fill, _fill_fastmath])
def test_within_two_ulp_over_a_dense_sample(filler):
    rng = np.random.default_rng(14)
    xs = np.concatenate([np.linspace(EXP_MIN_ARG, EXP_MAX_ARG, 400_001),
                         rng.uniform(-50.0, 0.0, 200_000),        # exp(-(v/v_c)^n)
                         np.linspace(-1.0, 1.0, 100_001)])
    ulps, _ = _ulps(xs, filler)
    assert ulps.max() <= 2.0


def test_edges_of_the_range():
    # exactly representable results, the normal/subnormal boundary, under- and overflow
    xs = np.array([0.0, -0.0, 1.0, -1.0, math.log(2.0), -708.39, -708.4, -744.44,
                   -745.13, EXP_MAX_ARG, -1e-300, 1e-300])
    ulps, ref = _ulps(xs)
    assert ulps.max() <= 2.0
    out = np.empty(4)
    _fill(np.array([0.0, -1.0e-20, 1.0e-20, EXP_MAX_ARG]), out)
    assert out[0] == 1.0 and out[1] == 1.0 and out[2] == 1.0      # exp(x) = 1 to rounding
    assert math.isfinite(out[3]) and out[3] > 1.79e308


def test_outside_the_range_and_non_finite():
    xs = np.array([-745.2, -746.0, -1e300, -math.inf, 709.79, 1e300, math.inf, math.nan])
    out = np.empty_like(xs)
    _fill(xs, out)
    assert list(out[:4]) == [0.0, 0.0, 0.0, 0.0]
    assert list(out[4:7]) == [math.inf] * 3
    assert math.isnan(out[7])


def test_subnormal_results_within_two_units_of_the_smallest():
    xs = np.linspace(-745.1, -708.4, 50_001)
    out = np.empty_like(xs)
    _fill(xs, out)
    ref = np.array([math.exp(v) for v in xs])
    assert ref.max() < SMALLEST_NORMAL
    assert np.abs(out - ref).max() <= 2 * 5e-324
