"""Closed-form brush model against hand values, independent quadrature and the seed paper.

Compound A and E values (seed Table 2, 65 N): k_b = 7.6 / 4.5 N/mm^2, a = 3.7 / 3.1 mm,
mu = 1.2 / 1.0. By hand:
  C_A = 2 * 7.6e6 * 0.0037^2 = 208.088 N/rad,  theta_A = 208.088 / (3 * 1.2 * 65) = 0.889265
  C_E = 2 * 4.5e6 * 0.0031^2 =  86.49  N/rad,  theta_E =  86.49  / (3 * 1.0 * 65) = 0.443538
  alpha_sliding = atan(1/theta) = atan(1.124524) = 48.3544 deg (A), atan(2.254596) = 66.0809 deg (E).
"""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.optimize import brentq

from treadsim import closed_form as cf

KB_A, A_A, MU_A = 7.6e6, 3.7e-3, 1.2
KB_E, A_E, MU_E = 4.5e6, 3.1e-3, 1.0
FZ = 65.0


# --------------------------------------------------------------- independent computations


def brush_integrals(sigma: float, kb: float, a: float, mu: float, fz: float,
                    pressure: str = "parabolic") -> tuple[float, float, float]:
    """F, M_z and stationary fraction by quadrature of the deflection, seed Eqs. (20)-(21).

    A bristle at x has travelled (a - x) since the leading edge; it carries
    min(k_b (a - x) |sigma|, mu q_z(x)) (sticks below the friction limit, slides at it).
    """
    if pressure == "parabolic":
        def qz(x):
            return 3 * fz / (4 * a) * (1 - (x / a) ** 2)
    else:
        def qz(x):
            return fz / (2 * a)

    s = abs(sigma)

    def excess(x):
        return kb * (a - x) * s - mu * qz(x)

    def q(x):
        return min(kb * (a - x) * s, mu * qz(x))

    # the kink of min(): where the straight stick line meets the friction limit
    grid = np.linspace(-a, a * (1 - 1e-9), 4001)
    sign_change = np.nonzero(np.diff(np.sign([excess(xi) for xi in grid])))[0]
    kinks = [brentq(excess, grid[i], grid[i + 1], xtol=1e-16) for i in sign_change]
    f = quad(q, -a, a, points=kinks or None, limit=200, epsabs=0, epsrel=1e-12)[0]
    m = quad(lambda x: q(x) * x, -a, a, points=kinks or None, limit=200, epsabs=1e-14 * f * a,
             epsrel=1e-13)[0]
    xs = np.linspace(-a, a, 200001)
    stick = np.array([kb * (a - xi) * s <= mu * qz(xi) for xi in xs])
    sign = math.copysign(1.0, sigma)
    return sign * f, sign * m, float(stick.mean())


def notes_force(sigma, kb, a, mu, fz):
    """NOTES.md polynomial form: F = 3 mu F_z theta sigma (1 - u + u^2/3), u < 1."""
    th = 2 * kb * a**2 / (3 * mu * fz)
    u = th * abs(sigma)
    if u >= 1:
        return math.copysign(mu * fz, sigma)
    return 3 * mu * fz * th * sigma * (1 - u + u**2 / 3)


def notes_moment(sigma, kb, a, mu, fz):
    th = 2 * kb * a**2 / (3 * mu * fz)
    u = min(th * abs(sigma), 1.0)
    return -math.copysign(1.0, sigma) * mu * fz * a * u * (1 - u) ** 3


# --------------------------------------------------------------- seed Table 2


def test_compound_a_and_e_table2_values():
    assert cf.cornering_stiffness(KB_A, A_A) == pytest.approx(208.088, rel=1e-12)
    assert cf.theta(KB_A, A_A, MU_A, FZ) == pytest.approx(208.088 / 234.0, rel=1e-12)
    assert math.degrees(cf.sliding_slip_angle(KB_A, A_A, MU_A, FZ)) == pytest.approx(
        48.3544, abs=1e-4)
    assert cf.cornering_stiffness(KB_E, A_E) == pytest.approx(86.49, rel=1e-12)
    assert cf.theta(KB_E, A_E, MU_E, FZ) == pytest.approx(86.49 / 195.0, rel=1e-12)
    assert math.degrees(cf.sliding_slip_angle(KB_E, A_E, MU_E, FZ)) == pytest.approx(
        66.0809, abs=1e-4)


def test_aligning_stiffness_and_trail_at_zero_slip():
    # C_M = 2/3 * 7.6e6 * 0.0037^3 = 0.256642 N m/rad
    assert cf.aligning_stiffness(KB_A, A_A) == pytest.approx(0.2566419, rel=1e-6)
    assert cf.pneumatic_trail(0.0, KB_A, A_A, MU_A, FZ) == pytest.approx(A_A / 3, rel=1e-14)
    assert cf.pneumatic_trail(1e-9, KB_A, A_A, MU_A, FZ) == pytest.approx(A_A / 3, rel=1e-8)


def test_dynamic_length_eq32_and_sliding_angle_eq33():
    # A cornering stiffness of 210 N/rad with k_b = 7.6 N/mm^2: a = sqrt(210 / 15.2e6)
    a = cf.dynamic_half_length(210.0, KB_A)
    assert a == pytest.approx(math.sqrt(210.0 / 15.2e6), rel=1e-14)
    assert a == pytest.approx(3.7169e-3, rel=1e-4)
    # Eq. 33 is independent of k_b and equals Eq. 19 evaluated at the dynamic length.
    for kb in (3.8e6, 7.6e6, 15.2e6):
        a_dyn = cf.dynamic_half_length(210.0, kb)
        assert cf.sliding_slip_angle(kb, a_dyn, MU_A, FZ) == pytest.approx(
            cf.dynamic_sliding_angle(210.0, MU_A, FZ), rel=1e-13)
    assert cf.dynamic_sliding_angle(210.0, MU_A, FZ) == pytest.approx(math.atan(234 / 210))


def test_sect_4_6_grosch_wheel_needs_about_41_degrees():
    """Tire at 60 km/h, theoretical slip 0.1 -> about 5.8-6 km/h; Grosch wheel at 6.5 km/h."""
    v_tire = 60 / 3.6
    vs_tire = cf.slip_speed(v_tire, slip_angle=math.atan(0.1))
    assert vs_tire * 3.6 == pytest.approx(6.0, rel=1e-12)   # 60 * 0.1 by hand
    alpha = math.degrees(cf.slip_angle_for_slip_speed(5.8 / 3.6, 6.5 / 3.6))
    assert 41.0 <= alpha < 42.0                          # atan(5.8/6.5) = 41.74 deg
    assert alpha == pytest.approx(math.degrees(math.atan(5.8 / 6.5)), rel=1e-13)


def test_slip_speed_combined():
    # V_x = 10 m/s, kappa = 0.03, tan(alpha) = 0.04 -> |V_s| = 10 * 0.05 = 0.5 m/s
    assert cf.slip_speed(10.0, math.atan(0.04), 0.03) == pytest.approx(0.5, rel=1e-12)


# --------------------------------------------------------------- against NOTES and quadrature


SIGMAS = np.array([-3.0, -1.2, -0.7, -0.3, -0.05, 0.0, 1e-6, 0.02, 0.2, 0.5, 0.9, 1.1245,
                   1.5, 10.0])


@pytest.mark.parametrize("kb,a,mu", [(KB_A, A_A, MU_A), (KB_E, A_E, MU_E)])
def test_force_and_moment_equal_notes_formulas(kb, a, mu):
    for s in SIGMAS:
        f = float(cf.force(s, kb, a, mu, FZ))
        m = float(cf.aligning_moment(s, kb, a, mu, FZ))
        assert f == pytest.approx(notes_force(s, kb, a, mu, FZ), rel=1e-12, abs=1e-300)
        assert m == pytest.approx(notes_moment(s, kb, a, mu, FZ), rel=1e-12, abs=1e-300)


@pytest.mark.parametrize("sigma", [-0.8, -0.1, 0.05, 0.3, 0.6, 1.0, 2.0])
def test_force_moment_fraction_equal_quadrature(sigma):
    f_q, m_q, lam_q = brush_integrals(sigma, KB_A, A_A, MU_A, FZ)
    assert cf.force(sigma, KB_A, A_A, MU_A, FZ) == pytest.approx(f_q, rel=1e-10)
    assert cf.aligning_moment(sigma, KB_A, A_A, MU_A, FZ) == pytest.approx(
        m_q, rel=1e-8, abs=1e-12 * MU_A * FZ * A_A)
    assert cf.stationary_fraction(sigma, KB_A, A_A, MU_A, FZ) == pytest.approx(lam_q, abs=2e-5)


@pytest.mark.parametrize("sigma", [-2.0, -0.4, 0.01, 0.1, 0.25, 0.5, 1.0])
def test_uniform_pressure_equals_quadrature(sigma):
    f_q, m_q, lam_q = brush_integrals(sigma, KB_A, A_A, MU_A, FZ, pressure="uniform")
    assert cf.uniform_pressure_force(sigma, KB_A, A_A, MU_A, FZ) == pytest.approx(f_q, rel=1e-10)
    assert cf.uniform_pressure_aligning_moment(sigma, KB_A, A_A, MU_A, FZ) == pytest.approx(
        m_q, rel=1e-8)
    assert cf.uniform_pressure_stationary_fraction(sigma, KB_A, A_A, MU_A, FZ) == pytest.approx(
        lam_q, abs=2e-5)


def test_uniform_pressure_hand_values():
    # sigma_1 = mu F_z / (4 k_b a^2) = 78 / (4 * 7.6e6 * 1.369e-5) = 0.187423
    s1 = cf.uniform_pressure_sliding_slip(KB_A, A_A, MU_A, FZ)
    assert s1 == pytest.approx(78 / (4 * 7.6e6 * 0.0037**2), rel=1e-14)
    assert cf.uniform_pressure_force(s1, KB_A, A_A, MU_A, FZ) == pytest.approx(39.0, rel=1e-12)
    # At 4 sigma_1: F = mu F_z (1 - 1/8) = 68.25 N, stationary share 1/4
    assert cf.uniform_pressure_force(4 * s1, KB_A, A_A, MU_A, FZ) == pytest.approx(68.25)
    assert cf.uniform_pressure_stationary_fraction(4 * s1, KB_A, A_A, MU_A, FZ) == 0.25


# --------------------------------------------------------------- limits and continuity


def test_small_slip_slopes():
    h = 1e-7
    c = float(cf.slip_stiffness(KB_A, A_A))
    assert cf.lateral_force(h, KB_A, A_A, MU_A, FZ) / h == pytest.approx(c, rel=1e-6)
    assert cf.longitudinal_force(h, KB_A, A_A, MU_A, FZ) / h == pytest.approx(c, rel=1e-6)
    cm = float(cf.aligning_stiffness(KB_A, A_A))
    assert cf.aligning_moment(h, KB_A, A_A, MU_A, FZ) / h == pytest.approx(-cm, rel=1e-6)
    assert cf.uniform_pressure_force(h, KB_A, A_A, MU_A, FZ) / h == pytest.approx(c, rel=1e-12)


def test_full_sliding_and_continuity():
    s_sl = float(cf.sliding_slip(KB_A, A_A, MU_A, FZ))
    assert s_sl == pytest.approx(234.0 / 208.088, rel=1e-12)
    for eps in (1e-9, 1e-12):
        assert cf.force(s_sl * (1 - eps), KB_A, A_A, MU_A, FZ) == pytest.approx(78.0, rel=1e-8)
    assert cf.force(s_sl, KB_A, A_A, MU_A, FZ) == 78.0
    assert cf.force(5 * s_sl, KB_A, A_A, MU_A, FZ) == 78.0
    assert cf.aligning_moment(s_sl, KB_A, A_A, MU_A, FZ) == pytest.approx(0.0, abs=1e-15)
    assert cf.pneumatic_trail(s_sl, KB_A, A_A, MU_A, FZ) == pytest.approx(0.0, abs=1e-15)
    assert cf.aligning_moment(1.01 * s_sl, KB_A, A_A, MU_A, FZ) == 0.0
    assert cf.breakaway_point(s_sl, KB_A, A_A, MU_A, FZ) == pytest.approx(A_A)
    assert cf.breakaway_point(0.0, KB_A, A_A, MU_A, FZ) == pytest.approx(-A_A)
    # the break-away point of seed Eq. (18): 4 k_b a^3 / (3 mu F_z) s - a
    s = 0.4
    assert cf.breakaway_point(s, KB_A, A_A, MU_A, FZ) == pytest.approx(
        4 * KB_A * A_A**3 / (3 * MU_A * FZ) * s - A_A, rel=1e-12)


def test_alpha_kappa_equivalence_at_equal_theoretical_slip():
    """Seed Table 3: F_x(kappa) = F_y(alpha) when kappa/(1+kappa) = tan(alpha)."""
    s = np.linspace(-0.9, 0.99, 64)   # driving cannot exceed sigma_x = 1
    alpha = np.arctan(s)
    kappa = cf.slip_ratio_from_theoretical_slip(s)
    fy = cf.lateral_force(alpha, KB_A, A_A, MU_A, FZ)
    fx = cf.longitudinal_force(kappa, KB_A, A_A, MU_A, FZ)
    np.testing.assert_allclose(fx, fy, rtol=1e-12)
    assert cf.sliding_slip_ratio(KB_A, A_A, MU_A, FZ, braking=True) == pytest.approx(
        -(234 / 208.088) / (1 + 234 / 208.088), rel=1e-12)
    # theta_A < 1: a driven compound A brush never reaches full sliding
    assert cf.sliding_slip_ratio(KB_A, A_A, MU_A, FZ) == np.inf


def test_theoretical_slip_definitions_and_locked_wheel():
    sx, sy = cf.theoretical_slip(math.atan(0.2), 0.25)
    assert sx == pytest.approx(0.2) and sy == pytest.approx(0.16)
    sx, sy = cf.theoretical_slip(0.0, -1.0)
    assert sx == -np.inf and sy == 0.0
    assert cf.longitudinal_force(-1.0, KB_A, A_A, MU_A, FZ) == -78.0
    with pytest.raises(ValueError, match="slip ratio must be >= -1"):
        cf.theoretical_slip(0.0, -1.5)


def test_combined_slip_direction_and_magnitude():
    # tan(alpha) = 0.3, kappa = 0.25 -> sigma = (0.2, 0.24), |sigma| = 0.312410
    alpha, kappa = math.atan(0.3), 0.25
    fx, fy = cf.combined_forces(alpha, kappa, KB_A, A_A, MU_A, FZ)
    s = math.hypot(0.2, 0.24)
    f = notes_force(s, KB_A, A_A, MU_A, FZ)
    assert fx == pytest.approx(f * 0.2 / s, rel=1e-12)
    assert fy == pytest.approx(f * 0.24 / s, rel=1e-12)
    mz = cf.combined_aligning_moment(alpha, kappa, KB_A, A_A, MU_A, FZ)
    assert mz == pytest.approx(notes_moment(s, KB_A, A_A, MU_A, FZ) * 0.24 / s, rel=1e-12)
    # pure slip is the special case
    fx0, fy0 = cf.combined_forces(0.3, 0.0, KB_A, A_A, MU_A, FZ)
    assert fx0 == 0.0
    assert fy0 == pytest.approx(cf.lateral_force(0.3, KB_A, A_A, MU_A, FZ), rel=1e-14)
    # locked wheel with side slip: full sliding along (kappa, tan alpha) = (-1, 0.3)
    fx, fy = cf.combined_forces(alpha, -1.0, KB_A, A_A, MU_A, FZ)
    assert math.hypot(fx, fy) == pytest.approx(78.0)
    assert fy / fx == pytest.approx(-0.3)


def test_vectorised_over_any_shape():
    s = np.linspace(-1, 1, 24).reshape(2, 3, 4)
    f = cf.force(s, KB_A, A_A, MU_A, np.full((3, 4), FZ))
    assert f.shape == (2, 3, 4)
    assert f[1, 2, 3] == pytest.approx(notes_force(1.0, KB_A, A_A, MU_A, FZ), rel=1e-12)


# --------------------------------------------------------------- properties

sigmas = st.floats(-50, 50, allow_nan=False)
params = st.tuples(st.floats(1e5, 1e8), st.floats(1e-3, 0.1), st.floats(0.1, 3.0),
                   st.floats(10.0, 1e4))


@given(sigmas, params)
def test_odd_symmetry_and_bounds(s, p):
    kb, a, mu, fz = p
    f = float(cf.force(s, kb, a, mu, fz))
    assert float(cf.force(-s, kb, a, mu, fz)) == -f
    assert float(cf.aligning_moment(-s, kb, a, mu, fz)) == -float(
        cf.aligning_moment(s, kb, a, mu, fz))
    assert abs(f) <= mu * fz * (1 + 1e-15)
    assert abs(float(cf.uniform_pressure_force(s, kb, a, mu, fz))) <= mu * fz * (1 + 1e-15)
    m = float(cf.aligning_moment(s, kb, a, mu, fz))
    assert m * s <= 0.0                       # M_z opposes the slip (negative for alpha > 0)
    tp = float(cf.pneumatic_trail(s, kb, a, mu, fz))
    assert 0.0 <= tp <= a / 3 * (1 + 1e-12)


@given(st.floats(0, 1), st.floats(0, 1), params)
def test_monotone_up_to_sliding(t1, t2, p):
    kb, a, mu, fz = p
    s_sl = float(cf.sliding_slip(kb, a, mu, fz))
    lo, hi = sorted((t1 * 1.2 * s_sl, t2 * 1.2 * s_sl))
    assert float(cf.force(lo, kb, a, mu, fz)) <= float(cf.force(hi, kb, a, mu, fz))
    assert float(cf.stationary_fraction(lo, kb, a, mu, fz)) >= float(
        cf.stationary_fraction(hi, kb, a, mu, fz))


def test_closed_form_names_the_bristle_tables_it_does_not_use(compound_a_text):
    import treadsim
    from treadsim.solvers import get_method

    method = get_method("closed-form")
    plain = treadsim.loads_scenario(compound_a_text)
    assert not any("does not use" in line for line in method.advice(plain))
    text = compound_a_text.replace("[machine]", "[grid]\nny = 50\n\n[steady_state]\n"
                                   "tolerance = 1e-6\n\n[machine]")
    lines = method.advice(treadsim.loads_scenario(text, source="cf.toml"))
    assert ("cf.toml: solver 'closed-form' does not use grid.ny and [steady_state] (the "
            "bristle solver's rows and steady-state iteration)") in lines
    # grid.nx alone is used: the cells of its fields
    nx_only = compound_a_text.replace("[machine]", "[grid]\nnx = 40\n\n[machine]")
    assert not any("does not use" in line
                   for line in method.advice(treadsim.loads_scenario(nx_only)))
