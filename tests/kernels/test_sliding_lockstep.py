"""The lockstep sliding-speed solve of the exponential law against the scalar solve."""

import math

import numpy as np
import pytest
from numba import njit
from treadsim_kernels.contact import _isotropic_exponential, _single_root
from treadsim_kernels.sliding_lockstep import (
    ACTIVE,
    CONVERGED,
    GENERAL,
    solve_exponential,
    solve_marked,
)

MU_S, MU_K, V_C = 1.2, 0.6, 0.5
K, DT = 4.2e8, 1e-4


@njit(cache=False)
def _scalar(e, q, d, n):
    v = np.empty(e.shape[0])
    for t in range(e.shape[0]):
        v[t], _ = _isotropic_exponential(e[t], d, q[t], MU_S, MU_K, V_C, n)
    return v


def _lockstep(e, q, d, n):
    m = e.shape[0]
    v, lo, hi, h0 = (np.empty(m) for _ in range(4))
    state = np.empty(m, dtype=np.uint8)
    solve_exponential(m, e, q, v, lo, hi, h0, state, d, MU_S, MU_K, V_C, n)
    return v, state


def _cases(n_cases, d, rng):
    """Sliding bristles: |e*| from just above the static bound to far above it."""
    q = rng.uniform(1e4, 3e6, n_cases)
    e = MU_S * q * (1.0 + 10.0 ** rng.uniform(-9.0, 1.5, n_cases))
    return e, q


@pytest.mark.parametrize("n", [1.0, 2.0, 0.7, 1.5])
@pytest.mark.parametrize("c", [2.0e6, 4.0e5])
def test_same_root_as_the_scalar_solve(n, c):
    d = K * DT + c
    e, q = _cases(3000, d, np.random.default_rng(int(10 * n)))
    v, state = _lockstep(e, q, d, n)
    ok = state == CONVERGED
    single = np.array([n <= 1.0 or _single_root(d, qt, np.array([3.0, MU_S, MU_K, V_C, n]))
                       for qt in q])
    assert np.array_equal(ok, single)            # ill-posed ones are left to the caller
    v_ref = _scalar(e[ok], q[ok], d, n)
    hi = e[ok] / d
    assert np.all(np.abs(v[ok] - v_ref) <= 1e-12 * hi)
    # the force balance with libm's exp: d v + mu(v) q = |e*| to the root's tolerance
    mu = MU_K + (MU_S - MU_K) * np.exp(-(v[ok] / V_C) ** n)
    assert np.all(np.abs(d * v[ok] + mu * q[ok] - e[ok]) <= 1e-9 * e[ok])


def test_near_the_well_posedness_bound():
    # n = 1: dmu/dv at 0+ is -(mu_s - mu_k)/v_c; D just above q (mu_s - mu_k)/v_c makes
    # g nearly flat at the start, where a fixed pass count would stop short
    q = np.full(2000, 1e6)
    d = 1.0001 * q[0] * (MU_S - MU_K) / V_C
    e = MU_S * q * (1.0 + np.geomspace(1e-10, 1e-1, 2000))
    v, state = _lockstep(e, q, d, 1.0)
    assert np.all(state == CONVERGED)
    v_ref = _scalar(e, q, d, 1.0)
    # the root is as well-conditioned as g' allows: an ulp of |e*| moves it by ulp/g'
    g1 = d - (MU_S - MU_K) * q / V_C * np.exp(-v_ref / V_C)
    assert np.all(np.abs(v - v_ref) <= 1e-12 * e / d + 4.0 * np.spacing(e) / g1)
    # and it balances the forces as well as the scalar solve's (libm exp here)
    def residual(w):
        return np.abs(d * w + (MU_K + (MU_S - MU_K) * np.exp(-w / V_C)) * q - e)
    assert np.all(residual(v) <= 1e-14 * e)
    assert np.all(residual(v_ref) <= 1e-14 * e)


def test_a_bristle_does_not_depend_on_its_companions():
    d = K * DT + 2.0e6
    e, q = _cases(500, d, np.random.default_rng(3))
    v_all, _ = _lockstep(e, q, d, 1.0)
    v_half, _ = _lockstep(e[::2].copy(), q[::2].copy(), d, 1.0)
    v_one = np.array([_lockstep(e[t:t + 1].copy(), q[t:t + 1].copy(), d, 1.0)[0][0]
                      for t in range(0, 500, 50)])
    assert np.array_equal(v_all[::2], v_half)                  # bitwise
    assert np.array_equal(v_all[::50], v_one)
    v_again, _ = _lockstep(e, q, d, 1.0)
    assert np.array_equal(v_all, v_again)


def test_ill_posed_bristles_are_marked_general():
    # n = 2 has its steepest fall at v > 0; D below q max(-dmu/dv) is ill-posed
    n = 2.0
    s = (n - 1.0) / n
    steepest = (MU_S - MU_K) * n / V_C * math.exp(s * math.log(s) - s)
    q = np.array([1e6, 1e6])
    d_bound = q[0] * steepest
    _, state_below = _lockstep(MU_S * q * 1.5, q, 0.5 * d_bound, n)
    _, state_above = _lockstep(MU_S * q * 1.5, q, 2.0 * d_bound, n)
    assert np.all(state_below == GENERAL)
    assert np.all(state_above == CONVERGED)


@pytest.mark.parametrize("n", [1.0, 2.0, 1.5])
def test_marked_bristles_solve_as_alone_and_the_others_are_carried(n):
    """solve_marked with every third bristle CONVERGED on entry (as the kernel's padding,
    |e*| = q = 1): the marked ones get bitwise the
    speeds they get solved alone, the others stay CONVERGED, and for n = 2 an ill-posed
    bristle among them is marked GENERAL all the same."""
    d = K * DT + 2.0e6
    e, q = _cases(203, d, np.random.default_rng(7))
    if n == 2.0:
        s = 0.5
        steepest = (MU_S - MU_K) * n / V_C * math.exp(s * math.log(s) - s)
        q[10] = 2.0 * d / steepest                    # D = q max(-dmu/dv) / 2: ill-posed
        e[10] = 1.5 * MU_S * q[10]
    marked = np.ones(e.shape[0], dtype=bool)
    marked[1::3] = False
    marked[10] = True
    ee, qq = np.where(marked, e, 1.0), np.where(marked, q, 1.0)
    m = e.shape[0]
    v, lo, hi, h0 = (np.empty(m) for _ in range(4))
    state = np.where(marked, ACTIVE, CONVERGED).astype(np.uint8)
    solve_marked(m, int(marked.sum()), ee, qq, v, lo, hi, h0, state, d, MU_S, MU_K, V_C, n)
    v_alone, state_alone = _lockstep(e[marked].copy(), q[marked].copy(), d, n)
    assert np.array_equal(state[marked], state_alone)
    ok = state_alone == CONVERGED
    assert np.array_equal(v[marked][ok], v_alone[ok])            # bitwise
    assert np.all(state[~marked] == CONVERGED)
    if n == 2.0:
        assert state[10] == GENERAL
