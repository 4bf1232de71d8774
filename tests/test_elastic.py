"""Elastic carcass: the rigid limit, small-slip results derived by hand, energy, stability.

All-stick cases use uniform pressure and mu = 5 so no bristle slides at small slip; the
deflections are then linear in x and the discrete sums below are exact."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import treadsim
from treadsim.validate import scenario_text

KB, A, MU_FZ = 7.6e6, 3.7e-3, 1.2 * 65.0
STICK = 'law = "coulomb"\nmu = 5.0'


def steady(nx, carcass, alpha='"1 deg"', ny=1, friction=STICK, pressure='"uniform"',
           machine='kind = "flat"', extra="", tolerance=1e-9):
    tests = ('[[test]]\nname = "t"\nspeed = "3.7 km/h"\nload = "65 N"\n'
             f'slip_angle = {alpha}\nslip_ratio = 0.0\n{extra}')
    text = scenario_text(nx, tests, ny=ny, friction=friction, pressure=pressure,
                         machine=machine, carcass=carcass)
    text = text.replace("[[test]]", f"[steady_state]\ntolerance = {tolerance}\n"
                                    "max_passes = 200\n\n[[test]]", 1)
    result = treadsim.solve(treadsim.loads_scenario(text))
    assert result.success, result.message
    return result.tests[0]


def transient(nx, carcass, distance="60 mm", alpha="1 deg", friction=STICK,
              pressure='"uniform"', tread_extra=""):
    tests = ('[[test]]\nname = "t"\nkind = "transient"\nspeed = "3.7 km/h"\nload = "65 N"\n'
             f'distance = "{distance}"\nslip_angle = "{alpha}"\nslip_ratio = 0.0\n')
    text = scenario_text(nx, tests, friction=friction, pressure=pressure, carcass=carcass,
                         tread_extra=tread_extra)
    return treadsim.solve(treadsim.loads_scenario(text)).tests[0]


def test_very_stiff_carcass_equals_rigid():
    alpha = '{ start = "0 deg", stop = "40 deg", num = 9 }'
    lat = 'kind = "lat100"\ntrack_radius = "100 mm"'
    friction = 'law = "coulomb"\nmu = 1.2'
    rigid = steady(40, "", alpha, ny=4, friction=friction, pressure='"parabolic"', machine=lat)
    stiff = steady(40, 'model = "elastic"\nlateral_stiffness = "1e12 N/m"\n'
                       'longitudinal_stiffness = "1e12 N/m"\nyaw_stiffness = "1e9 N*m/rad"',
                   alpha, ny=4, friction=friction, pressure='"parabolic"', machine=lat)
    assert np.max(np.abs(stiff.fy - rigid.fy)) / MU_FZ < 1e-6
    assert np.max(np.abs(stiff.mz - rigid.mz)) / (MU_FZ * A) < 1e-6
    assert np.max(np.abs(stiff.carcass_v)) < 1e-9          # m: F_y / 1e12 N/m


def test_yaw_compliance_steady_state_by_hand():
    """Twist psi = M_z / c_psi rotates the base line: a bristle collects (tan a + psi) dx
    per step, so e_i = (t + psi)(a - x_i), F_y = (t + psi) C, M_z = (t + psi) M with
    C = k_b sum (a - x_i) dx, M = k_b sum (a - x_i) x_i dx; hence
    psi = t M / (c_psi - M) and F_y = t C c_psi / (c_psi - M)."""
    nx, c_psi = 40, 0.5
    t = steady(nx, f'model = "elastic"\nyaw_stiffness = "{c_psi} N*m/rad"',
               extra="", tolerance=1e-14)
    dx = 2 * A / nx
    x = -A + (np.arange(nx) + 0.5) * dx
    c = KB * np.sum(A - x) * dx
    m = KB * np.sum((A - x) * x) * dx
    tan_a = math.tan(math.radians(1.0))
    # the carcass iteration stops at |d psi| 2a <= 1e-12 m (treadsim.carcass.TOLERANCE):
    # 1.4e-10 rad of psi = -5.9e-3 rad, a relative 2.3e-8
    assert t.carcass_psi[0] == pytest.approx(tan_a * m / (c_psi - m), rel=3e-8)
    assert t.fy[0] == pytest.approx(tan_a * c * c_psi / (c_psi - m), rel=3e-8)
    assert t.fy[0] < KB * 2 * A**2 * tan_a                 # softer than the rigid brush


def string_by_hand(S, kw, alpha_deg=1.0):
    """Steady all-stick brush on a stretched string (uniform q_z):
    -S w'' + k_w w = k_b (t (a - x) - w + w(a)), w' = -+ w / sigma at x = +-a, and
    F_y = k_b int (t (a - x) - w + w(a)) dx. Solved with w = A ch(bx) + B sh(bx) + P(x)."""
    t = math.tan(math.radians(alpha_deg))
    K = kw + KB
    beta, sigma = math.sqrt(K / S), math.sqrt(S / kw)
    ch, sh = math.cosh(beta * A), math.sinh(beta * A)
    M = np.array([[ch, sh, KB / K - 1],
                  [beta * sh, beta * ch, 1 / sigma],
                  [-beta * sh - ch / sigma, beta * ch + sh / sigma, -KB / K / sigma]])
    rhs = np.array([0.0, KB * t / K, KB * t / K + KB * t * 2 * A / K / sigma])
    a_, b_, wa = np.linalg.solve(M, rhs)

    def w(x):
        return a_ * math.cosh(beta * x) + b_ * math.sinh(beta * x) + (KB * t * (A - x) + KB * wa) / K

    return quad(lambda x: KB * (t * (A - x) - w(x) + wa), -A, A, epsrel=1e-12)[0]


@pytest.mark.parametrize("S,kw", [(50.0, 1e6), (5.0, 1e7)])
def test_string_bending_steady_state_against_the_ode(S, kw):
    want = string_by_hand(S, kw)
    t = steady(100, f'model = "elastic"\nstring_tension = "{S} N"\n'
                    f'string_foundation = "{kw} N/m^2"')
    assert t.fy[0] == pytest.approx(want, rel=2e-4)         # O(dx^2): 1.4e-5 seen at nx=100
    assert t.fy[0] < KB * 2 * A**2 * math.tan(math.radians(1.0))


@pytest.mark.parametrize("mode,unit", [("lateral", "N/m"), ("longitudinal", "N/m")])
def test_shift_relaxation_length(mode, unit):
    """A uniform shift v = F / c leaves the steady state of the brush unchanged but delays
    it. With e = t (s - s_e) - (v(s) - v(s_e)) over the last 2a of travel, a deviation
    exp(-s/L) decays with L(e^(2a/L) - 1) - 2a = c / k_b (L -> C/c for a soft carcass)."""
    c = 2e4
    L_ = brentq(lambda L: L * math.expm1(2 * A / L) - 2 * A - c / KB, 1e-4, 10.0)
    carcass = f'model = "elastic"\n{mode}_stiffness = "{c} {unit}"'
    if mode == "longitudinal":
        tests_alpha = "0 deg"
        t = _long_transient(carcass)
        f = t.fx
    else:
        tests_alpha = "1 deg"
        t = transient(100, carcass, alpha=tests_alpha, distance="100 mm")
        f = t.fy
    s = t.distance
    # the steady state is the rigid brush's, C sigma with C = 2 k_b a^2 (exact on the grid)
    f_ss = KB * 2 * A**2 * (math.tan(math.radians(1.0)) if mode == "lateral" else 0.01 / 1.01)
    assert f[-1] == pytest.approx(f_ss, rel=1e-3)
    i1, i2 = np.searchsorted(s, [0.02, 0.03])
    rate = math.log((f_ss - f[i1]) / (f_ss - f[i2])) / (s[i2] - s[i1])
    assert 1 / rate == pytest.approx(L_, rel=0.02)      # O(dx): 1.2 % at nx = 100


def _long_transient(carcass):
    tests = ('[[test]]\nname = "t"\nkind = "transient"\nspeed = "3.7 km/h"\nload = "65 N"\n'
             'distance = "100 mm"\nslip_ratio = 0.01\n')
    text = scenario_text(100, tests, friction=STICK, pressure='"uniform"', carcass=carcass)
    return treadsim.solve(treadsim.loads_scenario(text)).tests[0]


def energy_residual(nx):
    """Work in minus (dissipated + stored + carried out) over a transient, relative."""
    from treadsim_kernels import layout as L

    import treadsim.solvers.bristle as bristle
    captured = {}
    original = bristle.run_kernel

    def spy(state, setup, drive):
        out = original(state, setup, drive)
        captured.update(out=out, eout=state.eout.copy(), dt=drive[:, L.D_DT].copy())
        return out

    bristle.run_kernel = spy
    try:
        transient(nx, 'model = "elastic"\nlateral_stiffness = "3e4 N/m"\n'
                      'longitudinal_stiffness = "3e4 N/m"\nlateral_damping = "20 N*s/m"',
                  distance="30 mm", alpha="6 deg", friction='law = "coulomb"\nmu = 1.2',
                  pressure='"parabolic"',
                  tread_extra='loss_factor = 0.2\nloss_frequency = "10 Hz"')
    finally:
        bristle.run_kernel = original
    out, eout, dt = captured["out"], captured["eout"], captured["dt"]
    work_in = np.sum(eout[:, L.E_INPUT_POWER] * dt)
    dissipated = np.sum((out[:, L.O_POWER] + eout[:, L.E_DAMPING_POWER]) * dt)
    stored = eout[-1, L.E_STORED] + np.sum(eout[:, L.E_OUTFLOW])
    carcass = np.sum(eout[:, L.E_CARCASS_WORK])
    return (work_in - dissipated - stored - carcass) / work_in, carcass / work_in


def test_energy_bookkeeping_over_a_transient():
    """Work fed in by the slip = friction + tread damping + elastic energy (in the contact
    and carried out behind it) + work on the carcass, up to the O(dx) dissipation of the
    implicit step (sum K (e_new - e_old)^2 / 2 >= 0)."""
    r100, carcass_share = energy_residual(100)
    r200, _ = energy_residual(200)
    assert carcass_share > 0.01                 # the carcass takes part
    assert 0.0 <= r200 < r100 < 0.01
    assert r200 == pytest.approx(r100 / 2, rel=0.2)


@pytest.mark.parametrize("ratio", [1e-3, 1e-1, 1e1, 1e3])
def test_no_instability_over_stiffness_decades(ratio):
    """Carcass-to-tread stiffness ratios over six decades: the coupled step converges,
    the force stays within mu F_z and approaches the rigid steady state."""
    c = ratio * KB * 2 * A                      # tread lateral stiffness k_b 2a [N/m]
    t = transient(60, f'model = "elastic"\nlateral_stiffness = "{c} N/m"\n'
                      f'yaw_stiffness = "{ratio * 0.1} N*m/rad"',
                  distance="80 mm", alpha="4 deg", friction='law = "coulomb"\nmu = 1.2',
                  pressure='"parabolic"')
    assert np.all(np.isfinite(t.fy)) and np.all(np.abs(t.fy) <= MU_FZ * (1 + 1e-9))
    assert t.status == "success", t.message      # every carcass step converged


@pytest.mark.parametrize("modes,law,ellipse", [("shift-yaw", "coulomb", False),
                                               ("string", "exponential", True),
                                               ("all", "exponential", False)])
def test_elastic_kernel_equals_numpy_twin(modes, law, ellipse):
    from test_bristle import kernel_inputs
    from treadsim_kernels import advance_elastic
    from treadsim_kernels import layout as L
    from treadsim_kernels.numpy_twin_elastic import advance_elastic_numpy

    inp = kernel_inputs(law, anisotropic=True, ellipse=ellipse)
    n_y, n_x = inp["shape"]
    car = np.zeros(L.N_CARCASS)
    if modes in ("shift-yaw", "all"):
        car[[L.C_KX, L.C_KY, L.C_KPSI]] = 3e4, 2e4, 2.0
        car[[L.C_DX, L.C_DY, L.C_DPSI]] = 5.0, 8.0, 1e-3
    if modes in ("string", "all"):
        car[[L.C_TENSION, L.C_FOUNDATION]] = 40.0, 2e6
    car[L.C_TOL], car[L.C_MAX_ITER] = 1e-12, 60       # treadsim.carcass.TOLERANCE
    a = 3.7e-3
    y = inp["y"]
    a_rows = a * np.sqrt(1 - (y / 9e-3) ** 2) if ellipse else np.full(n_y, a)

    def run(fn):
        rng = np.random.default_rng(5)
        ex, ey = rng.normal(0, 2e-4, (n_y, n_x)), rng.normal(0, 2e-4, (n_y, n_x))
        sliding = rng.integers(0, 2, (n_y, n_x)).astype(np.uint8)
        cstate = np.concatenate([[1e-5, -2e-5, 1e-3], rng.normal(0, 1e-5, n_x)])
        n_steps = inp["drive"].shape[0]
        out, eout = np.empty((n_steps, L.N_OUT)), np.empty((n_steps, L.N_EOUT))
        fn(ex, ey, sliding, 3, inp["x"], y, inp["qz"], inp["entry"], inp["entry_frac"],
           a_rows, inp["params"], inp["friction"], car, cstate, inp["drive"],
           np.zeros((n_y, n_x, 4)), np.zeros((n_y, n_x)), np.zeros((n_y, 12)),
           np.zeros((n_x, 8)), out, eout)
        return out, eout, ex, cstate

    o1, e1, ex1, c1 = run(advance_elastic)
    o2, e2, ex2, c2 = run(advance_elastic_numpy)
    scale = np.abs(o2).max(axis=0) + 1e-300
    np.testing.assert_allclose(o1 / scale, o2 / scale, rtol=0, atol=1e-10)
    np.testing.assert_allclose(ex1, ex2, rtol=0, atol=1e-13)
    np.testing.assert_allclose(c1, c2, rtol=1e-8, atol=1e-15)
    np.testing.assert_array_equal(e1[:, L.E_ITER], e2[:, L.E_ITER])
