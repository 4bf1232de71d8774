"""The compiled-C peer of the benchmark (benchmarks/c_peer.py) computes what the Numba
kernel computes: forces, areas and bristle states on small grids. Correctness only; how
fast either runs is measured by the benchmark, never asserted here."""

import numpy as np
import pytest
import treadsim_kernels as tk
from treadsim_kernels import layout as L

from benchmarks import c_peer
from benchmarks.problem import FZ, MU, make_problem

CC = c_peer.find_compiler()
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler ($CC, cc, gcc)")


@pytest.fixture(scope="module")
def builds(tmp_path_factory):
    dest = tmp_path_factory.mktemp("c-peer")
    c_peer.write_layout_header(dest)
    return {(law, flags): c_peer.load(c_peer.build(CC, law, flags, dest), law)
            for law in c_peer.SOURCES for flags in c_peer.FLAG_SETS}


def _irregular(law: str, static_kinetic: bool = False):
    """A 40 x 6 benchmark problem made irregular: rows entering at different cells, a
    row without pressure at its back, a deformed part-sliding start state, phase 7."""
    p = make_problem(law, 40, 6, passes=1.5)
    p.entry[:] = [39, 30, 39, 12, 0, 25]
    p.qz[2, :6] = 0.0
    p.drive[::3, L.D_QSCALE] = 0.7
    if static_kinetic:
        p.friction = np.array([L.F_STATIC_KINETIC, 1.3, 0.9])
        p.params[L.P_MU_STICK], p.params[L.P_MU_RESTICK] = 1.3, 0.9
    rng = np.random.default_rng(3)
    state = (rng.normal(0.0, 2e-5, (6, 40)), rng.normal(0.0, 2e-5, (6, 40)),
             rng.integers(0, 2, (6, 40)).astype(np.uint8))
    return p, state


def _both(p, state, c_kernel, phase=0):
    s_nb = tuple(a.copy() for a in state)
    s_c = tuple(a.copy() for a in state)
    return (p.call(tk.advance_rigid, s_nb, phase=phase), s_nb,
            p.call(c_kernel, s_c, phase=phase), s_c)


def _assert_same(out_nb, s_nb, out_c, s_c):
    tol = c_peer.FORCE_TOLERANCE
    np.testing.assert_allclose(out_c[:, :3] / (MU * FZ), out_nb[:, :3] / (MU * FZ), rtol=0,
                               atol=tol)
    loaded = out_nb[:, L.O_LOADED_AREA].max()
    np.testing.assert_allclose(out_c[:, 3:5] / loaded, out_nb[:, 3:5] / loaded, rtol=0,
                               atol=tol)
    np.testing.assert_allclose(out_c[:, L.O_POWER], out_nb[:, L.O_POWER], rtol=1e-11,
                               atol=1e-12 * np.abs(out_nb[:, L.O_POWER]).max())
    scale_e = max(np.abs(s_nb[0]).max(), np.abs(s_nb[1]).max())
    np.testing.assert_allclose(s_c[0], s_nb[0], rtol=0, atol=1e-11 * scale_e)
    np.testing.assert_allclose(s_c[1], s_nb[1], rtol=0, atol=1e-11 * scale_e)
    np.testing.assert_array_equal(s_c[2], s_nb[2])


@pytest.mark.parametrize("flags", list(c_peer.FLAG_SETS))
@pytest.mark.parametrize("law", list(c_peer.SOURCES))
def test_c_build_equals_kernel_on_the_benchmark_problem(builds, law, flags):
    p = make_problem(law, 40, 6)
    out_nb, s_nb, out_c, s_c = _both(p, p.fresh_state(), builds[law, flags])
    _assert_same(out_nb, s_nb, out_c, s_c)
    # both branches ran: some of the contact sticks and some slides at the end
    assert 0 < out_nb[-1, L.O_STICK_AREA] < out_nb[-1, L.O_LOADED_AREA]


@pytest.mark.parametrize("flags", list(c_peer.FLAG_SETS))
@pytest.mark.parametrize("law,static_kinetic", [("coulomb", False), ("coulomb", True),
                                                ("exponential", False)])
def test_c_build_equals_kernel_from_a_deformed_state(builds, law, static_kinetic, flags):
    p, state = _irregular(law, static_kinetic)
    out_nb, s_nb, out_c, s_c = _both(p, state, builds[law, flags], phase=7)
    _assert_same(out_nb, s_nb, out_c, s_c)
    assert (s_nb[2] == 1).any() and (out_nb[:, L.O_STICK_AREA] > 0).all()


def test_layout_header_holds_the_kernel_constants(tmp_path):
    text = c_peer.write_layout_header(tmp_path).read_text()
    assert f"#define P_MU_RESTICK {L.P_MU_RESTICK}\n" in text
    assert f"#define N_OUT {L.N_OUT}\n" in text
    assert f"#define F_COULOMB {L.F_COULOMB}\n" in text


def test_loading_the_fast_math_builds_keeps_subnormal_floats(builds):
    """A -ffast-math library linked with gcc's crtfastmath.o sets flush-to-zero and
    denormals-are-zero for the whole process when it is loaded (every later test then saw
    subnormals as 0); the peer links without it. The smallest subnormal, 2^-1074, times
    one is itself, and half the smallest normal is 2^-1023, not 0. Compared as bits: with
    denormals-are-zero a float comparison would read both sides as 0 and pass."""
    assert builds   # every flag set built and loaded in this process
    tiny = np.array([5e-324, 2.0**-1022])
    assert (tiny * 1.0).view(np.uint64)[0] == 1                  # bits of 2^-1074
    assert (tiny[1:] / 2.0).view(np.uint64)[0] == 1 << 51        # bits of 2^-1023
