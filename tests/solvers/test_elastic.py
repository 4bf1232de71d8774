"""Elastic carcass: energy bookkeeping, stability over decades, kernel = NumPy twin.

The rigid limit and the small-slip results derived by hand (yaw twist, relaxation length
of a shift, stretched string) are the ``elastic:`` cases of ``treadsim validate``
(:mod:`treadsim.validation.elastic`), run on small grids by ``tests/test_bristle.py``."""


import numpy as np
import pytest
from treadsim_kernels import new_predictor

import treadsim
from treadsim.validate import scenario_text

KB, A, MU_FZ = 7.6e6, 3.7e-3, 1.2 * 65.0
STICK = 'law = "coulomb"\nmu = 5.0'


def transient(nx, carcass, distance="60 mm", alpha="1 deg", friction=STICK,
              pressure='"uniform"', tread_extra=""):
    tests = ('[[test]]\nname = "t"\nkind = "transient"\nspeed = "3.7 km/h"\nload = "65 N"\n'
             f'distance = "{distance}"\nslip_angle = "{alpha}"\nslip_ratio = 0.0\n')
    text = scenario_text(nx, tests, friction=friction, pressure=pressure, carcass=carcass,
                         tread_extra=tread_extra)
    return treadsim.solve(treadsim.loads_scenario(text)).tests[0]


def energy_residual(nx):
    """Work in minus (dissipated + stored + carried out) over a transient, relative."""
    from treadsim_kernels import layout as L

    import treadsim.solvers.bristle.transient as bristle
    captured = {}
    original = bristle.run_kernel

    def spy(state, setup, drive):
        out = original(state, setup, drive)
        if state.eout is not None and len(drive) > 1:     # not the kernels' warm-up call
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


@pytest.mark.parametrize("modes,law,ellipse,anisotropic", [
    ("shift-yaw", "coulomb", False, True),
    ("string", "exponential", True, True),
    ("all", "exponential", False, True),
    # the radial return (isotropic, no bristle damping) and its consistent tangent
    ("shift-yaw", "coulomb", False, False),
    ("all", "static-kinetic", True, False)])
@pytest.mark.slow
def test_elastic_kernel_equals_numpy_twin(modes, law, ellipse, anisotropic):
    from test_bristle import kernel_inputs
    from treadsim_kernels import advance_elastic
    from treadsim_kernels import layout as L
    from treadsim_kernels.numpy_twin_elastic import advance_elastic_numpy

    inp = kernel_inputs(law, anisotropic=anisotropic, ellipse=ellipse)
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
           a_rows, inp["params"], inp["friction"], car, cstate, new_predictor(n_x),
           inp["drive"],
           np.zeros((n_y, n_x, 2)), np.zeros((n_y, n_x)), out, eout)
        return out, eout, ex, cstate

    o1, e1, ex1, c1 = run(advance_elastic)
    o2, e2, ex2, c2 = run(advance_elastic_numpy)
    scale = np.abs(o2).max(axis=0) + 1e-300
    np.testing.assert_allclose(o1 / scale, o2 / scale, rtol=0, atol=1e-10)
    np.testing.assert_allclose(ex1, ex2, rtol=0, atol=1e-13)
    np.testing.assert_allclose(c1, c2, rtol=1e-8, atol=1e-15)
    np.testing.assert_array_equal(e1[:, L.E_ITER], e2[:, L.E_ITER])
    escale = np.abs(e2).max(axis=0) + 1e-300          # carcass, energy and power outputs
    np.testing.assert_allclose(e1 / escale, e2 / escale, rtol=0, atol=1e-12)


def test_sliding_tangent_equals_finite_differences():
    """The consistent tangent of the radial return (coulomb, K_x = K_y, no damping) is the
    derivative of the bristle stress with respect to its base displacement: central
    differences of the contact law, d tau / d dd = -G; a stuck bristle gives G = K I."""
    from test_bristle import kernel_inputs
    from treadsim_kernels.numpy_twin import update_bristles_numpy
    from treadsim_kernels.numpy_twin_elastic import bristle_tangent

    inp = kernel_inputs("coulomb", anisotropic=False, ellipse=False)
    params, friction = inp["params"], inp["friction"]
    k, mu = params[1], friction[1]
    rng = np.random.default_rng(7)
    n = 200
    q = rng.uniform(1e5, 7e5, n)
    eox, eoy = rng.normal(0, 1.5 * mu * q / k), rng.normal(0, 1.5 * mu * q / k)
    zero, h = np.zeros(n), np.full(n, 2e-5)
    vsx, vsy = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    active, was = np.ones(n, bool), rng.integers(0, 2, n).astype(bool)

    def stress(ddx, ddy):
        _, _, tx, ty, slide, _ = update_bristles_numpy(eox, eoy, was, vsx, vsy, ddx, ddy, h,
                                                       q, active, params, friction)
        return tx, ty, slide

    _, _, slide = stress(zero, zero)
    assert 20 < slide.sum() < n - 20                  # both branches
    g_xx, g_xy, g_yy = bristle_tangent(eox - vsx * h, eoy - vsy * h, slide, ~slide, q,
                                       1.0 / h, params, mu, True)
    step = 1e-9 * mu * q / k
    txp, typ, sp = stress(step, zero)
    txm, tym, sm = stress(-step, zero)
    same = (sp == slide) & (sm == slide)              # no stick/slip switch inside the step
    np.testing.assert_allclose((-(txp - txm) / (2 * step))[same], g_xx[same], rtol=0,
                               atol=1e-5 * k)
    np.testing.assert_allclose((-(typ - tym) / (2 * step))[same], g_xy[same], rtol=0,
                               atol=1e-5 * k)
    txp, typ, sp = stress(zero, step)
    txm, tym, sm = stress(zero, -step)
    same = (sp == slide) & (sm == slide)
    np.testing.assert_allclose((-(typ - tym) / (2 * step))[same], g_yy[same], rtol=0,
                               atol=1e-5 * k)
    np.testing.assert_allclose((-(txp - txm) / (2 * step))[same], g_xy[same], rtol=0,
                               atol=1e-5 * k)
    assert np.all(g_xx[~slide] == k) and np.all(g_yy[~slide] == k)
    assert np.all(g_xy[~slide] == 0.0)


@pytest.mark.slow
@pytest.mark.parametrize("law", ["coulomb", "exponential"])
def test_elastic_thread_count_gives_bitwise_identical_results(law):
    """Rows are evaluated in parallel above PARALLEL_MIN_CELLS and summed in row order: the
    same numbers for any thread count (radial-return and general contact law)."""
    import numba
    from treadsim_kernels import advance_elastic
    from treadsim_kernels import layout as L
    from treadsim_kernels.elastic import PARALLEL_MIN_CELLS

    n_x, n_y, a, b = 200, 100, 3.7e-3, 9e-3
    assert n_x * n_y >= PARALLEL_MIN_CELLS
    dx, dy = 2 * a / n_x, 2 * b / n_y
    x = -a + (np.arange(n_x) + 0.5) * dx
    y = -b + (np.arange(n_y) + 0.5) * dy
    qz = np.tile(1 - (x / a) ** 2, (n_y, 1)) * 7e5
    params = np.zeros(L.N_PARAMS)
    params[[L.P_KX, L.P_KY, L.P_DX, L.P_DA, L.P_MU_STICK, L.P_MU_RESTICK]] = (
        4.2e8, 4.2e8, dx, dx * dy, 1.2, 1.2)
    if law == "coulomb":
        friction = np.array([L.F_COULOMB, 1.2])
    else:
        friction = np.array([L.F_EXPONENTIAL, 1.2, 0.6, 0.5, 1.0])
        params[[L.P_CX, L.P_CY]] = 2e6
    car = np.zeros(L.N_CARCASS)
    car[[L.C_KX, L.C_KY, L.C_KPSI, L.C_TENSION, L.C_FOUNDATION]] = 1.9e5, 1.9e5, 20.8, 40, 2e6
    car[L.C_TOL], car[L.C_MAX_ITER] = 1e-12, 50
    drive = np.tile([0.0, -0.18, -10.0, dx / 1.0, 1.0], (60, 1))
    results = []
    for threads in (1, 2, 1):
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        ex, ey = np.zeros((n_y, n_x)), np.zeros((n_y, n_x))
        sliding, cstate = np.zeros((n_y, n_x), np.uint8), np.zeros(L.S_W + n_x)
        out, eout = np.empty((60, L.N_OUT)), np.empty((60, L.N_EOUT))
        advance_elastic(ex, ey, sliding, 0, x, y, qz, np.full(n_y, n_x - 1),
                        np.full(n_y, 0.5), np.full(n_y, a), params, friction, car, cstate,
                        new_predictor(n_x), drive, np.zeros((n_y, n_x, 2)), np.zeros((n_y, n_x)), out, eout)
        results.append(np.concatenate([out.ravel(), eout.ravel(), ex.ravel(), cstate]))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert np.all(np.isfinite(results[0])) and np.max(results[0][:60 * L.N_OUT]) > 0
    assert all(np.array_equal(results[0], r) for r in results[1:])


@pytest.mark.parametrize("steps", [1, 7])
def test_elastic_kernel_odd_step_count_returns_the_state(steps):
    """The new state alternates between the caller's arrays and a scratch buffer; after an
    odd number of steps it is copied back: the same state as the NumPy twin's."""
    from test_bristle import kernel_inputs
    from treadsim_kernels import advance_elastic
    from treadsim_kernels import layout as L
    from treadsim_kernels.numpy_twin_elastic import advance_elastic_numpy

    inp = kernel_inputs("coulomb", anisotropic=False, ellipse=False)
    n_y, n_x = inp["shape"]
    car = np.zeros(L.N_CARCASS)
    car[[L.C_KX, L.C_KY, L.C_KPSI]] = 3e4, 2e4, 2.0
    car[L.C_TOL], car[L.C_MAX_ITER] = 1e-12, 60
    states = []
    for fn in (advance_elastic, advance_elastic_numpy):
        rng = np.random.default_rng(5)
        ex, ey = rng.normal(0, 2e-4, (n_y, n_x)), rng.normal(0, 2e-4, (n_y, n_x))
        sliding = rng.integers(0, 2, (n_y, n_x)).astype(np.uint8)
        cstate = np.zeros(L.S_W + n_x)
        out, eout = np.empty((steps, L.N_OUT)), np.empty((steps, L.N_EOUT))
        fn(ex, ey, sliding, 3, inp["x"], inp["y"], inp["qz"], inp["entry"], inp["entry_frac"],
           np.full(n_y, 3.7e-3), inp["params"], inp["friction"], car, cstate,
           new_predictor(n_x), inp["drive"][:steps].copy(), np.zeros((n_y, n_x, 2)), np.zeros((n_y, n_x)), out,
           eout)
        states.append((ex, ey, sliding))
    np.testing.assert_allclose(states[0][0], states[1][0], rtol=0, atol=1e-13)
    np.testing.assert_allclose(states[0][1], states[1][1], rtol=0, atol=1e-13)
    np.testing.assert_array_equal(states[0][2], states[1][2])
    assert np.abs(states[0][1]).max() > 1e-6                 # the bristles are deflected


@pytest.mark.parametrize("law", ["coulomb", "exponential"])
def test_zero_slip_from_the_undeformed_state_gives_no_force(law):
    """No slip, undeformed bristles, carcass at rest: every trial deflection is exactly 0,
    so forces, carcass and state stay exactly 0 (by hand)."""
    from test_bristle import kernel_inputs
    from treadsim_kernels import advance_elastic
    from treadsim_kernels import layout as L

    inp = kernel_inputs(law, anisotropic=False, ellipse=True)
    n_y, n_x = inp["shape"]
    car = np.zeros(L.N_CARCASS)
    car[[L.C_KX, L.C_KY, L.C_KPSI, L.C_TENSION, L.C_FOUNDATION]] = 3e4, 2e4, 2.0, 40.0, 2e6
    car[L.C_TOL], car[L.C_MAX_ITER] = 1e-12, 60
    drive = inp["drive"][:5].copy()
    drive[:, [L.D_CX, L.D_CY, L.D_SPIN]] = 0.0
    ex, ey = np.zeros((n_y, n_x)), np.zeros((n_y, n_x))
    sliding, cstate = np.zeros((n_y, n_x), np.uint8), np.zeros(L.S_W + n_x)
    out, eout = np.empty((5, L.N_OUT)), np.empty((5, L.N_EOUT))
    a_rows = 3.7e-3 * np.sqrt(1 - (inp["y"] / 9e-3) ** 2)
    advance_elastic(ex, ey, sliding, 0, inp["x"], inp["y"], inp["qz"], inp["entry"],
                    inp["entry_frac"], a_rows, inp["params"], inp["friction"], car, cstate,
                    new_predictor(n_x), drive, np.zeros((n_y, n_x, 2)), np.zeros((n_y, n_x)), out, eout)
    assert np.all(out[:, [L.O_FX, L.O_FY, L.O_MZ, L.O_POWER]] == 0.0)
    assert np.all(out[:, L.O_STICK_AREA] == out[:, L.O_LOADED_AREA])
    assert np.all(ex == 0.0) and np.all(ey == 0.0) and np.all(cstate == 0.0)
    assert np.all(eout[:, L.E_ITER] == 1)


def test_an_unconverged_coulomb_point_is_not_called_chatter():
    """Two passes are too few for an elastic carcass to settle: the message says the forces
    are still changing, not 'chatter ... friction falling with sliding speed' (which a
    coulomb law cannot do; fuzz trial)."""
    import re
    from pathlib import Path

    import treadsim

    text = (Path(__file__).resolve().parents[2] / "scenarios" / "lat100_compound_A_elastic.toml"
            ).read_text(encoding="utf-8")
    text = text.replace('slip_angle = { start = "0 deg", stop = "60 deg", num = 121 }',
                        'slip_angle = ["5 deg", "20 deg"]')
    text = re.sub(r"nx = \d+", "nx = 30", text)
    text = re.sub(r"ny = \d+", "ny = 2", text) + "\n[steady_state]\nmax_passes = 2\n"
    scenario = treadsim.loads_scenario(text)
    scenario = scenario.model_copy(update={"test": scenario.test[:1]})
    result = treadsim.solve(scenario, quiet=True)
    assert result.status == "failed"
    assert "no steady state after 2 passes (forces still changing)" in result.message
    assert "chatter" not in result.message
