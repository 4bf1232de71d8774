"""The bristle solver: kernel against its NumPy twin, determinism, physics limits by hand."""

import logging
import math

import numpy as np
import pytest
from treadsim_kernels import advance_rigid, advance_rigid_numpy
from treadsim_kernels import layout as L

import treadsim
from treadsim import closed_form as cf
from treadsim import kinematics as km
from treadsim.scenario_schema import Friction, Machine, Wheel
from treadsim.slip_field import slip_coefficients
from treadsim.solvers.bristle import max_falling_slope, pack_friction
from treadsim.validate import CASES, scenario_text

LAWS = {
    "coulomb": {"law": "coulomb", "mu": 1.1},
    "static-kinetic": {"law": "static-kinetic", "mu_static": 1.2, "mu_kinetic": 0.8},
    "exponential": {"law": "exponential", "mu_static": 1.2, "mu_kinetic": 0.6,
                    "v_c": "0.5 m/s", "exponent": 1.5},
    "treadsim": {"law": "treadsim", "mu0": 1.3, "a_mu": "0.4 s/m"},
    "table": {"law": "table", "speed": ["0 m/s", "0.01 m/s", "0.1 m/s", "1 m/s"],
              "mu": [1.2, 1.1, 0.9, 0.7]},
}


def kernel_inputs(law: str, anisotropic: bool, ellipse: bool, seed: int = 3,
                  damped: bool = False):
    """A 5 x 12 grid, varied inputs over 40 steps: stick, break-away and re-stick.
    Anisotropic: K_x = 0.6 K_y and C_x != C_y; else isotropic, with C = 2e6 N s/m^3 if
    ``damped`` (the kernels' isotropic row loop)."""
    rng = np.random.default_rng(seed)
    n_y, n_x, a, b = 5, 12, 3.7e-3, 9e-3
    dx, dy = 2 * a / n_x, 2 * b / n_y
    x = -a + (np.arange(n_x) + 0.5) * dx
    y = -b + (np.arange(n_y) + 0.5) * dy
    a_rows = a * np.sqrt(1 - (y / b) ** 2) if ellipse else np.full(n_y, a)
    inside = np.abs(x)[None, :] < a_rows[:, None]
    qz = np.where(inside, 1 - (x[None, :] / a_rows[:, None]) ** 2, 0.0) * 7e5
    entry = np.array([np.flatnonzero(r)[-1] for r in inside], dtype=np.int64)
    frac = (a_rows - x[entry]) / dx
    k = 4.2e8
    params = np.zeros(L.N_PARAMS)
    params[L.P_KX], params[L.P_KY] = (0.6 * k if anisotropic else k), k
    params[L.P_CX], params[L.P_CY] = ((1.2e6, 2e6) if anisotropic
                                      else (2e6, 2e6) if damped else (0.0, 0.0))
    params[L.P_DX], params[L.P_DA] = dx, dx * dy
    friction = Friction(**LAWS[law])
    params[L.P_MU_STICK] = friction.static_value
    params[L.P_MU_RESTICK] = friction.mu_kinetic if law == "static-kinetic" else friction.static_value
    n_steps = 40
    drive = np.empty((n_steps, L.N_DRIVE))
    drive[:, L.D_CX] = rng.uniform(-0.3, 0.3, n_steps)
    drive[:, L.D_CY] = rng.uniform(-0.8, 0.8, n_steps)
    drive[:, L.D_SPIN] = rng.uniform(-10, 10, n_steps)
    drive[:, L.D_DT] = dx / rng.uniform(0.5, 1.5, n_steps)
    drive[:, L.D_QSCALE] = rng.uniform(0.5, 1.5, n_steps)
    return dict(x=x, y=y, qz=qz, entry=entry, entry_frac=frac, params=params,
                friction=pack_friction(friction), drive=drive, shape=(n_y, n_x))


def run(fn, inp, phase: int = 5):
    n_y, n_x = inp["shape"]
    rng = np.random.default_rng(11)
    ex = rng.normal(0, 2e-4, (n_y, n_x))
    ey = rng.normal(0, 2e-4, (n_y, n_x))
    sliding = rng.integers(0, 2, (n_y, n_x)).astype(np.uint8)
    n_steps = inp["drive"].shape[0]
    row_out = np.empty((n_steps, n_y, L.N_OUT))
    out = np.empty((n_steps, L.N_OUT))
    fn(ex, ey, sliding, phase, inp["x"], inp["y"], inp["qz"], inp["entry"], inp["entry_frac"],
       inp["params"], inp["friction"], inp["drive"], row_out, out)
    return out, ex, ey, sliding


@pytest.mark.parametrize("law", list(LAWS))
@pytest.mark.parametrize("anisotropic,ellipse,damped", [(False, False, False),
                                                        (False, True, True),
                                                        (True, True, False)])
def test_kernel_equals_numpy_twin(law, anisotropic, ellipse, damped):
    """Every row loop of the kernel (coulomb radial return, isotropic, general) against
    the NumPy twin, which has one general loop."""
    out_np = assert_equals_twin(kernel_inputs(law, anisotropic, ellipse, damped=damped))
    # the inputs exercise both states: some bristles stick, some slide, on every law
    assert 0 < out_np[:, L.O_STICK_AREA].sum() < out_np[:, L.O_LOADED_AREA].sum()


def assert_equals_twin(inp: dict) -> np.ndarray:
    """The kernel on ``inp`` equals the NumPy twin (forces, deflections, flags); returns
    the twin's outputs."""
    out_nb, ex_nb, ey_nb, sl_nb = run(advance_rigid, inp)
    out_np, ex_np, ey_np, sl_np = run(advance_rigid_numpy, inp)
    scale = np.abs(out_np).max(axis=0) + 1e-300
    np.testing.assert_allclose(out_nb / scale, out_np / scale, rtol=0, atol=1e-12)
    # the sliding speed is solved to 1e-12 of |e*|/D (kernels/contact.py REL_TOL): a
    # deflection may differ by that share of the deflections where the two stop apart
    scale_e = 1e-11 * max(np.abs(ex_np).max(), np.abs(ey_np).max())
    np.testing.assert_allclose(ex_nb, ex_np, rtol=0, atol=scale_e)
    np.testing.assert_allclose(ey_nb, ey_np, rtol=0, atol=scale_e)
    np.testing.assert_array_equal(sl_nb, sl_np)
    return out_np


@pytest.mark.parametrize("law", ["coulomb", "exponential"])
@pytest.mark.parametrize("anisotropic,damped", [(False, False), (False, True), (True, False)])
def test_entry_past_the_last_cell_is_no_entering_bristle(law, anisotropic, damped):
    """An entry index at or past n_x (a row whose n_x cells are all behind its entry: no
    bristle enters this step) read as the NumPy twin and the elastic kernel read it, by
    every row loop of the kernel (coulomb radial return, isotropic lockstep, general):
    no pressure read past the row, forces and state equal to the twin's. (The grid
    builder never makes such an entry; the kernels are public.)"""
    inp = kernel_inputs(law, anisotropic, ellipse=False, damped=damped)
    n_y, n_x = inp["shape"]
    inp["entry"] = inp["entry"].copy()
    inp["entry"][[1, 3]] = n_x, n_x + 2
    assert_equals_twin(inp)


@pytest.mark.parametrize("d", [(2.0e6, 2.0e6), (1.2e6, 3.5e6)])
def test_sliding_bristle_obeys_the_friction_law(d):
    """A sliding tip: stress balance tau = e* + D w, |tau| = mu(v) q_z with the exponential
    law written out by hand, tau against the sliding velocity w (also when k_x != k_y)."""
    from treadsim_kernels.contact import sliding_speed
    mu_s, mu_k, v_c, n = 1.2, 0.6, 0.5, 1.5
    friction = np.array([L.F_EXPONENTIAL, mu_s, mu_k, v_c, n])
    q, esx, esy = 7e5, 5.0e5, 9.0e5            # |e*| = 1.03e6 Pa > mu_s q = 8.4e5 Pa
    v, mu = sliding_speed(esx, esy, d[0], d[1], q, friction)
    assert v > 0.0
    assert mu == pytest.approx(mu_k + (mu_s - mu_k) * math.exp(-((v / v_c) ** n)), rel=1e-14)
    m = mu * q
    w = np.array([-v * esx / (d[0] * v + m), -v * esy / (d[1] * v + m)])
    assert np.linalg.norm(w) == pytest.approx(v, rel=1e-12)          # |w| = v
    tau = -m * w / v                                                  # against sliding
    np.testing.assert_allclose(tau - np.array(d) * w, [esx, esy], rtol=1e-12)
    if d[0] != d[1]:   # anisotropic: sliding is not along the trial stress
        assert abs(math.atan2(w[1], w[0]) - math.atan2(-esy, -esx)) > 1e-3


def test_thread_count_gives_bitwise_identical_results():
    import numba
    inp = kernel_inputs("exponential", anisotropic=True, ellipse=True)
    results = []
    for threads in (1, 2, 1):
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        results.append(run(advance_rigid, inp)[0])
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert all(np.array_equal(results[0], r) for r in results[1:])


def test_slip_field_equals_disk_kinematics():
    """The solver's affine field is the rigid-body disk field of treadsim.kinematics."""
    machine = Machine(kind="lat100", track_radius="100 mm")
    wheel = Wheel(radius="41 mm", width="19 mm")
    vt, alpha, vr = 6.5 / 3.6, math.radians(25), 1.5
    coeffs = slip_coefficients(machine, wheel, vt, alpha, 0.0, 0.0, vr)
    xx, yy = np.meshgrid(np.linspace(-4e-3, 4e-3, 9), np.linspace(-9e-3, 9e-3, 7))
    np.testing.assert_allclose(coeffs.at(xx, yy),
                               km.base_slip_velocity(xx, yy, alpha, 0.1, vt, vr),
                               rtol=0, atol=1e-15)
    mirrored = Machine(kind="lat100", track_radius="100 mm", disk_centre="right")
    coeffs = slip_coefficients(mirrored, wheel, vt, alpha, 0.0, 0.0, vr)
    np.testing.assert_allclose(coeffs.at(xx, yy),
                               km.base_slip_velocity(xx, yy, alpha, 0.1, vt, vr, side=-1),
                               rtol=0, atol=1e-15)


def small_camber_force(nx: int, camber_deg: float) -> float:
    tests = ('[[test]]\nname = "c"\nspeed = "3.7 km/h"\nload = "65 N"\n'
             f'camber = "{camber_deg} deg"\nslip_ratio = 0.0\n')
    result = treadsim.solve(treadsim.loads_scenario(scenario_text(nx, tests,
                                                                  pressure='"uniform"')))
    return float(result.tests[0].fy[0])


def test_camber_thrust_by_hand():
    """Pure camber spin s = -Omega sin(gamma), Omega = V_r / r, all stick (small gamma):
    a bristle collects e_y = s (a^2 - x^2) / (2 V_r) (midpoint rule exact for the linear
    slip), so F_y = k sum_i e_y(x_i) dA = k_b s / (2 V_r) sum_i (a^2 - x_i^2) dx."""
    nx, gamma, kb, a, r = 40, math.radians(0.2), 7.6e6, 3.7e-3, 0.041
    vr = 3.7 / 3.6
    s = -(vr / r) * math.sin(gamma)
    dx = 2 * a / nx
    xi = -a + (np.arange(nx) + 0.5) * dx
    want = kb * s / (2 * vr) * float(np.sum(a**2 - xi**2) * dx)
    got = small_camber_force(nx, 0.2)
    assert want < 0.0          # positive camber leans the top to -y: thrust towards -y
    assert got == pytest.approx(want, rel=1e-12)
    assert small_camber_force(nx, -0.2) == pytest.approx(-want, rel=1e-12)


def test_free_rolling_drives_fx_to_zero(tmp_path):
    """An asymmetric pressure map on the LAT100 makes F_x(kappa = 0) != 0 (the disk spin
    slips the rows longitudinally in opposite senses); free rolling finds the kappa where
    F_x vanishes."""
    rows = ["x [mm],y [mm],pressure [kPa]"]
    for x in np.linspace(-3.7, 3.7, 9):
        for y in np.linspace(-9, 9, 7):
            rows.append(f"{x},{y},{(1 - (x / 3.7) ** 2) * (1.5 + y / 9) * 100}")
    (tmp_path / "p.csv").write_text("\n".join(rows) + "\n")
    text = scenario_text(40, '[[test]]\nname = "t"\nspeed = "3.7 km/h"\nload = "65 N"\n'
                             'slip_angle = "20 deg"\n', ny=6, pressure='{ map = "p.csv" }',
                         machine='kind = "lat100"\ntrack_radius = "100 mm"')
    path = tmp_path / "s.toml"
    path.write_text(text)
    free = treadsim.solve(treadsim.load_scenario(path)).tests[0]
    held_path = tmp_path / "held.toml"
    held_path.write_text(text.replace('slip_angle = "20 deg"',
                                      'slip_angle = "20 deg"\nslip_ratio = 0.0'))
    held = treadsim.solve(treadsim.load_scenario(held_path)).tests[0]
    assert abs(held.fx[0]) > 0.05                    # N: the map makes F_x(0) non-zero
    assert abs(free.fx[0]) <= 1e-7 * 1.2 * 65        # FX_TOLERANCE * mu F_z
    assert free.slip_ratio[0] != 0.0 and free.converged[0]


def test_well_posedness_warning_and_damping(caplog):
    """-dmu/dv of the exponential law peaks at (mu_s - mu_k) / v_c = 1.2 s/m at v -> 0;
    undamped, a fine grid is ill-posed: D = k dx / V_r = 4.2e8 * 3.7e-5 / 1.03 = 1.5e4
    N s/m^3, far below q_max * 1.2 = 8.8e5. A loss factor of 0.3 at 10 Hz gives
    c = 0.3 k / (2 pi 10) = 2.0e6, above it."""
    f = Friction(law="exponential", mu_static=1.2, mu_kinetic=0.6, v_c="0.5 m/s", exponent=1)
    assert max_falling_slope(f) == pytest.approx(1.2, rel=1e-4)
    exp_law = ('law = "exponential"\nmu_static = 1.2\nmu_kinetic = 0.6\nv_c = "0.5 m/s"\n'
               'exponent = 1')
    tests = '[[test]]\nname = "t"\nspeed = "3.7 km/h"\nload = "65 N"\nslip_angle = "5 deg"\n'
    with caplog.at_level(logging.WARNING):
        treadsim.check_scenario(treadsim.loads_scenario(scenario_text(200, tests,
                                                                      friction=exp_law)))
    assert "ill-posed" in caplog.text
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        treadsim.check_scenario(treadsim.loads_scenario(scenario_text(
            200, tests, friction=exp_law,
            tread_extra='loss_factor = 0.3\nloss_frequency = "10 Hz"')))
    assert "ill-posed" not in caplog.text


def test_quiet_method_logs_no_warning_but_keeps_the_chatter_note(caplog):
    """The ill-posed scenario above (undamped exponential law, fine grid): checked or
    solved quietly, nothing is logged; a chattering result still says so in its message
    (the note the default run also logs)."""
    exp_law = ('law = "exponential"\nmu_static = 1.2\nmu_kinetic = 0.6\nv_c = "0.5 m/s"\n'
               'exponent = 1')
    tests = ('[[test]]\nname = "t"\nspeed = "3.7 km/h"\nload = "65 N"\n'
             'slip_angle = "20 deg"\nslip_ratio = 0.0\n')
    scenario = treadsim.loads_scenario(scenario_text(100, tests, friction=exp_law))
    with caplog.at_level(logging.WARNING):
        treadsim.check_scenario(scenario, quiet=True)
        quiet = treadsim.solve(scenario, quiet=True)
    assert caplog.records == []
    assert "chatter at 1 of 1 point(s)" in quiet.tests[0].message
    with caplog.at_level(logging.WARNING):
        loud = treadsim.solve(scenario)
    assert "ill-posed" in caplog.text and "chatter at 1 of 1 point(s)" in caplog.text
    assert loud.tests[0].message == quiet.tests[0].message


def test_transient_reaches_the_steady_closed_form():
    """After more than one contact length the step response is the steady state."""
    tests = ('[[test]]\nname = "step"\nkind = "transient"\nspeed = "3.7 km/h"\n'
             'load = "65 N"\ndistance = "20 mm"\nslip_angle = "8 deg"\nslip_ratio = 0.0\n')
    t = treadsim.solve(treadsim.loads_scenario(scenario_text(100, tests))).tests[0]
    want = cf.lateral_force(math.radians(8), 7.6e6, 3.7e-3, 1.2, 65.0)
    assert t.fy[-1] == pytest.approx(want, rel=2e-3)
    assert t.time[-1] == pytest.approx(t.distance[-1] / (3.7 / 3.6 * math.cos(math.radians(8))))


# the validation cases of `treadsim validate`, on small grids
@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_validation_case_small(name):
    result = CASES[name]((50, 100, 200))
    assert result.passed, f"{name}: {result.detail}"


def test_chatter_is_reported_without_damping_and_gone_with_it():
    """Undamped falling friction: stick and slip alternate along the row (the bristles
    chatter); the result says so. A loss factor of 0.3 at 10 Hz removes it."""
    exp_law = ('law = "exponential"\nmu_static = 1.2\nmu_kinetic = 0.6\nv_c = "0.5 m/s"\n'
               'exponent = 1')
    tests = ('[[test]]\nname = "t"\nspeed = "3.7 km/h"\nload = "65 N"\n'
             'slip_angle = ["10 deg", "20 deg"]\nslip_ratio = 0.0\n')
    bare = treadsim.solve(treadsim.loads_scenario(scenario_text(100, tests, friction=exp_law)))
    assert "chatter at 2 of 2 point(s)" in bare.tests[0].message
    damped = treadsim.solve(treadsim.loads_scenario(scenario_text(
        100, tests, friction=exp_law, tread_extra='loss_factor = 0.3\nloss_frequency = "10 Hz"')))
    assert damped.tests[0].message == ""


def test_ctrl_c_mid_sweep_keeps_completed_points(monkeypatch):
    """Ctrl-C during the fourth point of a sweep: the three completed points are kept and
    the test and the run say "interrupted"."""
    import treadsim.solvers.bristle.steady as bristle
    original = bristle.steady_state
    calls = []

    def interrupting(*args, **kwargs):
        calls.append(1)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return original(*args, **kwargs)

    monkeypatch.setattr(bristle, "steady_state", interrupting)
    tests = ('[[test]]\nname = "t"\nspeed = "3.7 km/h"\nload = "65 N"\n'
             'slip_angle = { start = "0 deg", stop = "9 deg", num = 10 }\nslip_ratio = 0.0\n')
    result = treadsim.solve(treadsim.loads_scenario(scenario_text(20, tests)))
    assert result.status == "interrupted" and not result.success
    t = result.tests[0]
    assert t.status == "interrupted" and t.n_points == 3
    np.testing.assert_allclose(np.degrees(t.slip_angle), [0.0, 1.0, 2.0])


@pytest.mark.parametrize("n", [0.5, 1.0, 1.5, 2.0, 3.0])
@pytest.mark.parametrize("v_c", [1e-3, 0.05, 0.5, 10.0])
@pytest.mark.parametrize("sliding_speed_", [1e-5, 0.01, 0.3, 5.0])
def test_exponential_sliding_speed_is_the_root(n, v_c, sliding_speed_):
    """The isotropic exponential solve (Halley) against scipy's brentq on
    g(v) = D v + mu(v) q - |e*| written out by hand, with D twice the well-posedness
    bound q max(-dmu/dv) (or more): the speed to 1e-12 of |e*|/D, and the friction
    stress mu q to 1e-12 of |e*| (the solve returns mu from the force balance)."""
    from scipy.optimize import brentq
    from treadsim_kernels.contact import sliding_speed

    mu_s, mu_k, q = 1.2, 0.6, 6e5

    def mu(v):
        return mu_k + (mu_s - mu_k) * math.exp(-((v / v_c) ** n))

    grid = np.geomspace(1e-9, 1e3, 4000) * v_c
    slope = np.max(-np.diff([mu(v) for v in grid]) / np.diff(grid))
    d = max(2.0 * q * slope, 1e4)
    e = d * sliding_speed_ + mu(sliding_speed_) * q
    friction = np.array([L.F_EXPONENTIAL, mu_s, mu_k, v_c, n])
    v, mu_v = sliding_speed(0.6 * e, 0.8 * e, d, d, q, friction)
    want = brentq(lambda s: d * s + mu(s) * q - e, 0.0, e / d, xtol=1e-16 * e / d,
                  rtol=1e-15)
    assert abs(v - want) <= 1e-12 * e / d
    assert abs(mu_v - mu(v)) * q <= 2e-12 * e


def test_ill_posed_exponential_picks_the_twins_root():
    """Undamped, steep falling friction (n = 2, v_c = 0.037 m/s, D below q max(-dmu/dv)):
    g(v) = D v + mu(v) q - |e*| has three roots; the kernel and the NumPy twin take the
    same one (the general solve, not Halley's), and it is a root."""
    from treadsim_kernels.contact import sliding_speed
    from treadsim_kernels.numpy_twin import sliding_speed_numpy

    e, d, q = 1157167.3778201342, 9219.451638382281, 964306.1458634785
    mu_s, mu_k, v_c, n = 1.2, 0.25611462123488804, 0.03675468258849331, 2.0
    friction = np.array([L.F_EXPONENTIAL, mu_s, mu_k, v_c, n])
    v, mu = sliding_speed(0.6 * e, 0.8 * e, d, d, q, friction)
    v_twin, mu_twin = sliding_speed_numpy(np.array([0.6 * e]), np.array([0.8 * e]), d, d, q,
                                          friction)
    assert v == pytest.approx(float(v_twin[0]), rel=1e-12)
    g = d * v + (mu_k + (mu_s - mu_k) * math.exp(-((v / v_c) ** n))) * q - e
    assert abs(g) <= 1e-12 * e
    # and there are other roots: g changes sign three times over (0, |e*|/D]
    grid = np.geomspace(1e-12, e / d, 200001)
    g_grid = d * grid + (mu_k + (mu_s - mu_k) * np.exp(-((grid / v_c) ** n))) * q - e
    assert np.count_nonzero(np.diff(np.sign(g_grid))) == 3
