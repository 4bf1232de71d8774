"""Characteristic values of force curves against closed-form brush values and hand results.

Compound A (seed Table 2): k_b = 7.6e6 N/m^2, a = 3.7e-3 m, mu = 1.2, F_z = 65 N.
By hand: C = 2 k_b a^2 = 208.088 N/rad, mu F_z = 78 N, theta = C / (3 mu F_z) = 0.889265,
alpha_sliding = atan(1/theta) = 48.3544 deg.

The brush force before full sliding is the cubic F = C s - C theta s|s| + C theta^2 s^3/3
in the theoretical slip s. A least-squares line through evenly spaced points 0, h, .., w
(n points, midpoint m = w/2, deviations d from m) has, for the monomials (by hand):
  s^2: slope 2m = w,  intercept mean(s^2) - w m = var(d) - m^2 = -w^2 (n-2) / (6 (n-1))
  s^3: slope 3 m^2 + E[d^4]/E[d^2] = 3 m^2 + h^2 (3n^2 - 7)/20,
       intercept mean(s^3) - slope m = m^3 + 3 m var(d) - slope m,
with var(d) = h^2 (n^2 - 1)/12 and E[d^4] = h^4 (n^2 - 1)(3 n^2 - 7)/240. So the fitted
slope is C (1 - theta w + theta^2 slope_3 / 3): low by u_w = theta w at most (the cubic
only raises it). In the slip angle, s = tan(alpha) adds a positive cubic too, so
C (1 - theta tan w) <= slope <= C there.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from treadsim import closed_form as cf
from treadsim.analysis import characterize

KB, A, MU, FZ = 7.6e6, 3.7e-3, 1.2, 65.0
C_A = 2 * KB * A**2                       # 208.088 N/rad
THETA = C_A / (3 * MU * FZ)               # 0.889265
MUFZ = MU * FZ                            # 78 N


def test_hand_values_of_compound_a():
    assert C_A == pytest.approx(208.088, rel=1e-12)
    assert THETA == pytest.approx(0.889265, rel=1e-6)
    assert math.degrees(math.atan(1 / THETA)) == pytest.approx(48.3544, abs=1e-4)


def _line_moments(n: int, w: float) -> tuple[float, float, float, float]:
    """(slope, intercept) of the LSQ line through s^2 and s^3 on n even points 0..w (by hand)."""
    h, m = w / (n - 1), w / 2
    var = h**2 * (n**2 - 1) / 12
    slope2, icpt2 = w, -w**2 * (n - 2) / (6 * (n - 1))
    slope3 = 3 * m**2 + h**2 * (3 * n**2 - 7) / 20
    icpt3 = m**3 + 3 * m * var - slope3 * m
    return slope2, icpt2, slope3, icpt3


def test_moments_by_hand_match_a_direct_fit():
    # the hand formulas of the module docstring, checked once against numpy.polyfit
    s = np.linspace(0.0, 0.3, 7)
    slope2, icpt2, slope3, icpt3 = _line_moments(7, 0.3)
    assert np.polyfit(s, s**2, 1) == pytest.approx([slope2, icpt2], rel=1e-12)
    assert np.polyfit(s, s**3, 1) == pytest.approx([slope3, icpt3], rel=1e-12)


def test_line_fit_in_theoretical_slip_is_the_projection_of_the_brush_cubic():
    sigma = np.linspace(0.0, 1.5 / THETA, 1501)         # evenly spaced theoretical slip
    f = cf.force(sigma, KB, A, MU, FZ)
    ch = characterize(sigma, f)
    n, w = ch.stiffness_points, ch.stiffness_window
    assert sigma[n - 1] == w                             # the window is the first n points
    slope2, icpt2, slope3, icpt3 = _line_moments(n, w)
    expected_c = C_A * (1 - THETA * slope2 + THETA**2 / 3 * slope3)
    expected_f0 = C_A * (-THETA * icpt2 + THETA**2 / 3 * icpt3)
    assert ch.stiffness == pytest.approx(expected_c, rel=1e-9)
    assert ch.offset == pytest.approx(expected_f0, rel=1e-6, abs=1e-12 * MUFZ)
    # and the error is within the bound u_w = theta w of the docstring
    assert C_A * (1 - THETA * w) <= ch.stiffness <= C_A


def test_cornering_stiffness_of_a_lat100_alpha_sweep():
    # one-sided sweep in slip angle, 0.1 deg steps: C (1 - theta tan w) <= C_fit <= C
    alpha = np.radians(np.linspace(0.0, 60.0, 601))
    ch = characterize(alpha, cf.lateral_force(alpha, KB, A, MU, FZ))
    u_w = THETA * math.tan(ch.stiffness_window)
    assert ch.stiffness_within_tolerance
    assert C_A * (1 - u_w) <= ch.stiffness <= C_A
    assert u_w < 0.02                                    # so C is known to 2 %
    # offset of a one-sided window: 0 <= F_0 <= C theta sigma_w^2 / 6 (= u_w^2/2 of mu F_z)
    assert 0.0 < ch.offset <= C_A * THETA * math.tan(ch.stiffness_window) ** 2 / 6


def test_shifted_curve_returns_the_imposed_offset():
    alpha = np.radians(np.linspace(0.0, 60.0, 601))
    f = cf.lateral_force(alpha, KB, A, MU, FZ)
    plain, shifted = characterize(alpha, f), characterize(alpha, f + 2.5)
    assert shifted.stiffness == pytest.approx(plain.stiffness, rel=1e-12)
    assert shifted.stiffness_window == plain.stiffness_window
    bound = C_A * THETA * math.tan(shifted.stiffness_window) ** 2 / 6
    assert 0.0 < shifted.offset - 2.5 <= bound
    assert shifted.peak_force == pytest.approx(MUFZ + 2.5, rel=1e-14)


def test_peak_and_sliding_of_a_lat100_alpha_sweep():
    step = math.radians(0.1)
    alpha = np.radians(np.linspace(0.0, 60.0, 601))
    tol = 0.01
    ch = characterize(alpha, cf.lateral_force(alpha, KB, A, MU, FZ), sliding_tolerance=tol)
    alpha_s = math.atan(1 / THETA)                       # 48.3544 deg
    assert ch.peak_force == pytest.approx(MUFZ, rel=1e-14)
    assert alpha_s <= ch.peak_slip < alpha_s + step      # first sample on the plateau
    # the band F >= (1 - tol) mu F_z is entered where lambda^3 = tol:
    # u = 1 - 0.01^(1/3) = 0.784557, alpha = atan(u / theta) = 41.4204 deg
    alpha_band = math.atan((1 - tol ** (1 / 3)) / THETA)
    assert math.degrees(alpha_band) == pytest.approx(41.4204, abs=1e-4)
    # linear interpolation between samples: error ~ h^2 F''/(8 F') ~ 6e-6 rad = 0.003 h
    assert ch.sliding_slip == pytest.approx(alpha_band, abs=0.01 * step)
    assert ch.final_force == pytest.approx(MUFZ, rel=1e-14)


def test_linear_section_ends_where_the_force_departs_from_the_line():
    step = math.radians(0.1)
    alpha = np.radians(np.linspace(0.0, 60.0, 601))
    ch = characterize(alpha, cf.lateral_force(alpha, KB, A, MU, FZ), departure=0.05)

    def departure(x):
        line = ch.offset + ch.stiffness * x
        return (line - cf.lateral_force(x, KB, A, MU, FZ)) / (ch.stiffness * x) - 0.05

    root = brentq(departure, math.radians(1), math.radians(20), xtol=1e-15)
    assert ch.linear_end == pytest.approx(root, abs=1e-3 * step)
    # (with the exact C and sigma = alpha this would be u - u^2/3 = 0.05, u = 0.05086;
    # here the line is the fitted one, in alpha, so the root lies higher, at u = 0.0659)
    assert [s.name for s in ch.sections] == ["linear", "transitional", "frictional"]
    assert ch.linear.start == 0.0 and ch.linear.end == ch.linear_end
    assert ch.transitional.start == ch.linear_end and ch.transitional.end == ch.sliding_slip
    assert ch.frictional.start == ch.sliding_slip
    assert ch.frictional.end == pytest.approx(math.radians(60), rel=1e-15)


def test_symmetric_tire_sweep_has_zero_offset_and_both_branches():
    # passenger tire: k_b 9 N/mm^2, a 70 mm, mu 1, 4 kN: C = 88200 N/rad, theta = 7.35
    kb, a, mu, fz = 9e6, 0.07, 1.0, 4000.0
    c, theta = 2 * kb * a**2, 2 * kb * a**2 / (3 * mu * fz)
    assert (c, theta) == pytest.approx((88200.0, 7.35), rel=1e-12)
    step = math.radians(0.02)
    alpha = np.radians(np.linspace(-15.0, 15.0, 1501))
    f = cf.lateral_force(alpha, kb, a, mu, fz)
    pos = characterize(alpha, f)
    assert pos.branch == "positive"
    assert abs(pos.offset) <= 1e-9 * mu * fz             # odd curve, symmetric window
    assert c * (1 - theta * math.tan(pos.stiffness_window)) <= pos.stiffness <= c
    assert pos.stiffness_points % 2 == 1                 # symmetric: -k..k
    neg = characterize(alpha, f, branch="negative")
    alpha_s = math.atan(1 / theta)                       # atan(0.136054) = 7.7478 deg
    assert math.degrees(alpha_s) == pytest.approx(7.7478, abs=1e-4)
    assert pos.peak_force == pytest.approx(mu * fz, rel=1e-14)
    assert alpha_s <= pos.peak_slip < alpha_s + step
    assert neg.peak_force == pytest.approx(-mu * fz, rel=1e-14)
    assert -alpha_s - step < neg.peak_slip <= -alpha_s
    assert neg.sliding_slip == pytest.approx(-pos.sliding_slip, abs=1e-12)
    assert neg.frictional.end == pytest.approx(math.radians(-15), rel=1e-15)


def test_driving_slip_ratio_sweep_bound():
    # sigma = kappa/(1+kappa) = kappa - kappa^2 + ..: F = C (kappa - (1+theta) kappa^2 + ..)
    # with a positive cubic, so C (1 - (1+theta) w) <= C_fit <= C
    kb, a, mu, fz = 9e6, 0.07, 1.0, 4000.0
    c, theta = 2 * kb * a**2, 2 * kb * a**2 / (3 * mu * fz)
    kappa = np.linspace(0.0, 0.3, 601)
    ch = characterize(kappa, cf.longitudinal_force(kappa, kb, a, mu, fz))
    assert c * (1 - (1 + theta) * ch.stiffness_window) <= ch.stiffness <= c
    kappa_s = cf.sliding_slip_ratio(kb, a, mu, fz)       # s/(1-s), s = 1/theta: 0.157407
    assert float(kappa_s) == pytest.approx((1 / 7.35) / (1 - 1 / 7.35), rel=1e-12)
    assert kappa_s <= ch.peak_slip < kappa_s + 0.0005


def test_curved_fit_removes_the_second_order_bias():
    # with c2 s|s| in the fit, only the cubic C theta^2 s^3/3 is left: the slope is
    # C (1 + theta^2/3 k3), k3 = slope coefficient of s^3 projected on {1, s, s^2}
    sigma = np.linspace(0.0, 1.5 / THETA, 1501)
    ch = characterize(sigma, cf.force(sigma, KB, A, MU, FZ), stiffness_fit="curved")
    n, w = ch.stiffness_points, ch.stiffness_window
    t = np.linspace(0.0, w, n)
    k3 = np.linalg.lstsq(np.column_stack([np.ones(n), t, t**2]), t**3, rcond=None)[0][1]
    assert k3 == pytest.approx(-0.6 * w**2, rel=0.05)    # continuous value: -0.6 w^2
    assert ch.stiffness == pytest.approx(C_A * (1 + THETA**2 / 3 * k3), rel=1e-9)


def test_straight_line_and_elastic_plastic_curves():
    s = np.linspace(0.0, 0.5, 51)
    ch = characterize(s, 3.0 + 100.0 * s)
    assert ch.stiffness == pytest.approx(100.0, rel=1e-12)
    assert ch.offset == pytest.approx(3.0, rel=1e-12)
    # window capped at half the force rise: |F - F(0)| <= 25 N, i.e. s <= 0.25
    assert ch.stiffness_window == pytest.approx(0.25, rel=1e-12)
    assert ch.stiffness_points == 26
    assert ch.linear_end == 0.5 and ch.sliding_slip is None
    assert ch.transitional is None and ch.frictional is None

    # F = min(100 s, 30): sliding band 29.7 N entered at s = 0.297 exactly (linear
    # between samples); departure 5 % at 0.3/0.95 = 0.3158 > 0.297, so there is no
    # transition: the linear section ends where full sliding starts
    ch = characterize(s, np.minimum(100.0 * s, 30.0))
    assert ch.stiffness == pytest.approx(100.0, rel=1e-12)
    assert ch.peak_slip == pytest.approx(0.30, abs=1e-15)
    assert ch.sliding_slip == pytest.approx(0.297, rel=1e-12)
    assert ch.linear_end == ch.sliding_slip
    assert ch.transitional is None
    assert (ch.frictional.start, ch.frictional.end) == (ch.sliding_slip, 0.5)


def test_a_falling_force_is_characterised_with_its_sign():
    alpha = np.radians(np.linspace(0.0, 60.0, 601))
    f = cf.lateral_force(alpha, KB, A, MU, FZ)
    up, down = characterize(alpha, f), characterize(alpha, -f)
    assert down.stiffness == pytest.approx(-up.stiffness, rel=1e-12)
    assert down.peak_force == pytest.approx(-MUFZ, rel=1e-14)
    assert down.sliding_slip == up.sliding_slip


def test_decreasing_input_order_gives_the_same_result():
    alpha = np.radians(np.linspace(0.0, 60.0, 601))
    f = cf.lateral_force(alpha, KB, A, MU, FZ)
    assert characterize(alpha[::-1], f[::-1]) == characterize(alpha, f)


@pytest.mark.parametrize("slip, force, message", [
    ([0, 1, 2, 3], [0, 1, 2], "1-D of equal length"),
    ([0, 1, 1, 3, 4], [0, 1, 2, 3, 4], "strictly monotone"),
    ([0, 1, 2], [0, 1, 2], "at least 4 points"),
    ([0, 1, 2, 3, np.nan], [0, 1, 2, 3, 4], "finite"),
])
def test_bad_input(slip, force, message):
    with pytest.raises(ValueError, match=message):
        characterize(slip, force)


# --------------------------------------------------------------------------- full sliding

E_KB, E_A, E_MU = 4.5e6, 3.1e-3, 1.0          # compound E: C = 86.49 N/rad, mu F_z = 65 N
ALPHA_05 = np.radians(np.linspace(0.0, 60.0, 121))   # the LAT100 sweep of the example data


def test_hand_values_of_compound_e():
    c = 2 * E_KB * E_A**2
    assert c == pytest.approx(86.49, rel=1e-12)
    assert math.degrees(math.atan(3 * E_MU * FZ / c)) == pytest.approx(66.0809, abs=1e-4)


def test_near_peak_band_is_not_full_sliding_and_the_brush_estimate_is():
    # noise-free compound A, 0.5 deg steps (as `treadsim run` of the closed form gives it)
    f = cf.lateral_force(ALPHA_05, KB, A, MU, FZ)
    alpha_s = math.atan(1 / THETA)                                   # 48.3544 deg
    for fit in ("line", "curved"):
        ch = characterize(ALPHA_05, f, stiffness_fit=fit, slip_kind="slip_angle")
        # within 1 % of the peak from atan((1 - 0.01^(1/3)) / theta) = 41.4204 deg (the old
        # "full sliding"), well before the brush slides fully
        assert math.degrees(ch.peak_band_slip) == pytest.approx(41.4204, abs=0.02)
        assert ch.sliding_slip == ch.peak_band_slip                  # the old name
        # the estimate is atan(3 (F_peak - F_0) / C) of the fitted C ...
        assert ch.sliding_sigma == pytest.approx(3 * (ch.peak_force - ch.offset) / ch.stiffness,
                                                 rel=1e-14)
        assert ch.sliding_estimate == pytest.approx(math.atan(ch.sliding_sigma), rel=1e-14)
        # ... so it is high by the bias of C, which is below u_w = theta tan(w) (module
        # docstring): alpha_s <= estimate <= atan(tan(alpha_s) / (1 - u_w))
        u_w = THETA * math.tan(ch.stiffness_window)
        assert alpha_s <= ch.sliding_estimate <= math.atan(math.tan(alpha_s) / (1 - u_w))
        assert ch.sliding_beyond_sweep is False
    assert math.degrees(ch.sliding_estimate) == pytest.approx(48.3544, abs=0.25)   # curved


def test_a_curve_still_rising_at_the_end_has_no_band_and_slides_beyond_the_sweep():
    # noise-free compound E: full sliding at 66.08 deg, beyond the 60 deg sweep
    f = cf.lateral_force(ALPHA_05, E_KB, E_A, E_MU, FZ)
    for fit in ("line", "curved"):
        ch = characterize(ALPHA_05, f, stiffness_fit=fit, slip_kind="slip_angle")
        assert ch.peak_slip == ALPHA_05[-1]                          # still rising
        assert ch.peak_band_slip is None and ch.frictional is None
        assert ch.transitional.end == ALPHA_05[-1]
        assert ch.sliding_beyond_sweep is True
        assert math.degrees(ch.sweep_end) == pytest.approx(60.0, rel=1e-14)
        assert math.degrees(ch.sliding_estimate) == pytest.approx(66.0809, abs=0.5)


def test_estimate_in_theoretical_slip_and_slip_ratio():
    # finely sampled brush in theoretical slip: only the cubic C theta^2 s^3/3 is left to
    # the curved fit, whose slope is C (1 + theta^2/3 k3) and intercept C theta^2/3 i3
    # (k3, i3: projection of s^3 on {1, s, s^2} over the window, as in
    # test_curved_fit_removes_the_second_order_bias); the estimate is 3 (mu F_z - F_0) / C
    sigma = np.linspace(0.0, 1.5 / THETA, 1501)
    ch = characterize(sigma, cf.force(sigma, KB, A, MU, FZ), stiffness_fit="curved",
                      slip_kind="theoretical")
    n, w = ch.stiffness_points, ch.stiffness_window
    t = np.linspace(0.0, w, n)
    i3, k3, _ = np.linalg.lstsq(np.column_stack([np.ones(n), t, t**2]), t**3, rcond=None)[0]
    c_fit, f0 = C_A * (1 + THETA**2 / 3 * k3), C_A * THETA**2 / 3 * i3
    assert ch.offset == pytest.approx(f0, rel=1e-6)
    assert ch.sliding_estimate == ch.sliding_sigma
    assert ch.sliding_sigma == pytest.approx(3 * (MUFZ - f0) / c_fit, rel=1e-9)
    assert ch.sliding_sigma == pytest.approx(1 / THETA, rel=0.01)      # 1/theta = 1.124524
    assert characterize(sigma, cf.force(sigma, KB, A, MU, FZ)).sliding_estimate is None
    # tire kappa sweep: s = 1/7.35 gives kappa = s/(1-s) = 0.157407 (driving) and
    # s/(1-s) with s = -1/7.35: -0.119760 (braking)
    kb, a, mu, fz = 9e6, 0.07, 1.0, 4000.0
    kappa = np.linspace(-0.3, 0.3, 1201)
    f = cf.longitudinal_force(kappa, kb, a, mu, fz)
    pos = characterize(kappa, f, stiffness_fit="curved", slip_kind="slip_ratio")
    neg = characterize(kappa, f, stiffness_fit="curved", slip_kind="slip_ratio",
                       branch="negative")
    for ch in (pos, neg):
        s_sl = 3 * (ch.peak_force - ch.offset) / ch.stiffness
        assert ch.sliding_estimate == pytest.approx(s_sl / (1 - s_sl), rel=1e-12)
    # the fitted C is low (0.5 % here), so the estimates lie beyond the exact values
    assert 0.157407 < pos.sliding_estimate < 0.157407 * 1.02
    assert -0.119760 * 1.02 < neg.sliding_estimate < -0.119760
    assert pos.sliding_beyond_sweep is False and neg.sliding_beyond_sweep is False


def test_a_noisy_plateau_ending_on_its_largest_sample_is_not_rising():
    # F = min(100 s, 30) with +-0.01 N alternating on the plateau and the last sample the
    # largest: the in-band points do not rise, so the band is reported (at s = 0.297)
    s = np.linspace(0.0, 0.5, 51)
    f = np.minimum(100.0 * s, 30.0)
    f[30:] += 0.01 * (-1.0) ** np.arange(21)
    f[-1] = 30.02
    ch = characterize(s, f)
    assert ch.peak_slip == 0.5
    assert ch.peak_band_slip == pytest.approx(0.2973, abs=1e-3)
    # while a straight line to the end still rises
    assert characterize(s, 100.0 * s).peak_band_slip is None


def test_curved_fit_linear_section_ends_where_its_curvature_leaves_the_line():
    # inside the window, |c_2| s^2 = departure C s: s = departure C / |c_2|
    ch = characterize(ALPHA_05, cf.lateral_force(ALPHA_05, KB, A, MU, FZ),
                      stiffness_fit="curved")
    assert ch.linear_end < ch.stiffness_window
    # by hand from the brush in tan(alpha): c_2 ~ -C theta, so s ~ 0.05 / theta = 0.0562
    # rad (3.22 deg); the fit's c_2 also absorbs the cubic, so allow 0.5 deg
    assert math.degrees(ch.linear_end) == pytest.approx(math.degrees(0.05 / THETA), abs=0.5)


def test_a_saturated_curve_creeping_to_its_last_sample_has_its_band_entry():
    """The brush F = mu F_z (1 - lambda^3) up to full sliding (theta tan alpha = 1), then
    creeping up by 1e-4 mu F_z per degree to 60 deg (as an exported bristle curve on the
    LAT100 did): the peak is the last sample, yet the force is saturated. Its 1 % band
    F >= 0.99 F_peak is entered where 1 - lambda^3 = 0.99 F_peak / (mu F_z), by hand;
    it was "still rising at the end". A curve that has not saturated by the end stays so."""
    mu_fz, theta = 78.0, 1.0 / math.tan(math.radians(48.0))
    alpha = np.radians(np.arange(0.0, 60.25, 0.25))
    lam = 1.0 - np.minimum(theta * np.tan(alpha), 1.0)
    creep = 1e-4 * mu_fz * np.maximum(np.degrees(alpha) - 48.0, 0.0)
    force = mu_fz * (1.0 - lam ** 3) + creep
    ch = characterize(alpha, force, sliding_tolerance=0.01)
    peak = mu_fz + 1e-4 * mu_fz * 12.0
    lam_band = (1.0 - 0.99 * peak / mu_fz) ** (1.0 / 3.0)
    want = math.atan((1.0 - lam_band) / theta)
    assert ch.peak_band_slip == pytest.approx(want, abs=math.radians(0.01))
    # full sliding at 70 deg, beyond the sweep: still rising at 60 deg
    theta_late = 1.0 / math.tan(math.radians(70.0))
    rising = mu_fz * (1.0 - (1.0 - theta_late * np.tan(alpha)) ** 3)
    assert characterize(alpha, rising, sliding_tolerance=0.01).peak_band_slip is None
