"""The elastic kernel's carcass predictor is passed in and out (``predictor``), so a call
split in two gives bitwise the result of one call; the NumPy twin likewise.

The reference is one call over every step; the split calls are independent call
patterns of the same kernel, so bitwise equality is the check (no copied numbers)."""

import numpy as np
import pytest
from test_bristle import kernel_inputs
from treadsim_kernels import advance_elastic
from treadsim_kernels import layout as L
from treadsim_kernels.elastic import PRED_INFO, TANGENT_REFRESH_STEPS, new_predictor
from treadsim_kernels.numpy_twin_elastic import advance_elastic_numpy


def _carcass() -> np.ndarray:
    car = np.zeros(L.N_CARCASS)
    car[[L.C_KX, L.C_KY, L.C_KPSI]] = 3e4, 2e4, 2.0
    car[[L.C_DX, L.C_DY, L.C_DPSI]] = 5.0, 8.0, 1e-3
    car[[L.C_TENSION, L.C_FOUNDATION]] = 40.0, 2e6
    car[L.C_TOL], car[L.C_MAX_ITER] = 1e-12, 60
    return car


def _run(fn, inp, splits, carcass=None):
    """``fn`` over the steps of ``inp`` in calls ending at ``splits`` (carcass
    :func:`_carcass` unless given); every array after."""
    n_y, n_x = inp["shape"]
    rng = np.random.default_rng(5)
    ex, ey = rng.normal(0, 2e-4, (n_y, n_x)), rng.normal(0, 2e-4, (n_y, n_x))
    sliding = rng.integers(0, 2, (n_y, n_x)).astype(np.uint8)
    cstate = np.zeros(L.S_W + n_x)
    predictor = new_predictor(n_x)
    drive = inp["drive"]
    n_steps = drive.shape[0]
    out, eout = np.empty((n_steps, L.N_OUT)), np.empty((n_steps, L.N_EOUT))
    start = 0
    for stop in (*splits, n_steps):
        fn(ex, ey, sliding, (3 + start) % n_x, inp["x"], inp["y"], inp["qz"], inp["entry"],
           inp["entry_frac"], np.full(n_y, 3.7e-3), inp["params"], inp["friction"],
           _carcass() if carcass is None else carcass, cstate, predictor, drive[start:stop].copy(), np.zeros((n_y, n_x, 2)),
           np.zeros((n_y, n_x)), out[start:stop], eout[start:stop])
        start = stop
    return dict(out=out, eout=eout, ex=ex, ey=ey, sliding=sliding, cstate=cstate,
                predictor=predictor)


@pytest.mark.parametrize("law", ["coulomb", "exponential"])
@pytest.mark.parametrize("fn", [advance_elastic, advance_elastic_numpy],
                         ids=["kernel", "twin"])
def test_split_call_with_the_predictor_is_bitwise_one_call(fn, law):
    inp = kernel_inputs(law, anisotropic=False, ellipse=True)
    one = _run(fn, inp, ())
    split = _run(fn, inp, (1, 2, 14, 15, 27))     # 2: the first call to start with the parabola
    for name, value in one.items():
        assert value.tobytes() == split[name].tobytes(), name
    n_steps = inp["drive"].shape[0]
    # the record: steps taken, the last step's iterations, its committed carcass
    assert one["predictor"][PRED_INFO, 0] == n_steps
    assert one["predictor"][PRED_INFO, 1] == one["eout"][-1, L.E_ITER]
    assert np.all(one["eout"][:, L.E_ITER] <= 60)        # every step converged
    assert np.abs(one["cstate"][:L.S_W]).max() > 1e-8    # the carcass moved



STEADY_STEPS = 120


def _steady() -> tuple[dict, np.ndarray]:
    """Kernel inputs with the last drive row held and a carcass without dampers (yaw and
    the string, as the steady solver's): from step ~70 on every step is accepted at its
    predictor, i.e. a chord step with an earlier tangent."""
    inp = kernel_inputs("coulomb", anisotropic=False, ellipse=True)
    car = np.zeros(L.N_CARCASS)
    car[[L.C_KPSI, L.C_TENSION, L.C_FOUNDATION]] = 2.0, 40.0, 2e6
    car[L.C_TOL], car[L.C_MAX_ITER] = 1e-12, 60
    return dict(inp, drive=np.tile(inp["drive"][-1], (STEADY_STEPS, 1))), car


@pytest.mark.parametrize("fn", [advance_elastic, advance_elastic_numpy],
                         ids=["kernel", "twin"])
def test_split_call_keeps_the_chord_tangent(fn):
    """A step accepted at its predictor keeps the tangent of an earlier evaluation; the
    predictor carries it (and its age) over a split, so a split inside a run of such
    steps is bitwise one call."""
    inp, car = _steady()
    one = _run(fn, inp, (), car)
    split = _run(fn, inp, (3, 80, 81, 80 + TANGENT_REFRESH_STEPS + 3), car)
    for name, value in one.items():
        assert value.tobytes() == split[name].tobytes(), name
    iters = one["eout"][:, L.E_ITER]
    assert np.all(iters[80:] == 1)          # the splits fall in a run of chord steps


def test_chord_steps_equal_the_twin():
    """The kernel and the NumPy twin take the same iterations with the same tangent
    policy, to the twin tolerances of ``test_elastic``."""
    inp, car = _steady()
    kernel, twin = _run(advance_elastic, inp, (), car), _run(advance_elastic_numpy, inp, (), car)
    np.testing.assert_array_equal(kernel["eout"][:, L.E_ITER], twin["eout"][:, L.E_ITER])
    scale = np.abs(twin["out"]).max(axis=0) + 1e-300
    np.testing.assert_allclose(kernel["out"] / scale, twin["out"] / scale, rtol=0, atol=1e-10)
    np.testing.assert_allclose(kernel["cstate"], twin["cstate"], rtol=1e-8, atol=1e-15)


def _at_phase(state: np.ndarray, phase: int) -> np.ndarray:
    """A state in cell order (cell i at column i) stored at ring phase ``phase``."""
    return np.roll(state, phase, axis=1)


@pytest.mark.parametrize("law", ["coulomb", "exponential"])
def test_kernel_result_does_not_depend_on_the_ring_phase(law):
    """The ring phase is only where a row's cells are stored: the same bristles stored at
    another phase give the same bits (the kernel works in cell order between steps, so
    no sum is split at the ring's wrap), and the final state is the same one stored at
    the phase the steps leave."""
    inp = kernel_inputs(law, anisotropic=False, ellipse=True)
    n_y, n_x = inp["shape"]
    rng = np.random.default_rng(11)
    cells = (rng.normal(0, 2e-4, (n_y, n_x)), rng.normal(0, 2e-4, (n_y, n_x)),
             rng.integers(0, 2, (n_y, n_x)).astype(np.uint8))
    drive = inp["drive"]
    n_steps = drive.shape[0]
    results = []
    for phase in (0, 1, 5, n_x - 1):
        ex, ey, sliding = (_at_phase(a, phase) for a in cells)
        cstate = np.zeros(L.S_W + n_x)
        out, eout = np.empty((n_steps, L.N_OUT)), np.empty((n_steps, L.N_EOUT))
        advance_elastic(ex, ey, sliding, phase, inp["x"], inp["y"], inp["qz"], inp["entry"],
                        inp["entry_frac"], np.full(n_y, 3.7e-3), inp["params"],
                        inp["friction"], _carcass(), cstate, new_predictor(n_x), drive,
                        np.zeros((n_y, n_x, 2)), np.zeros((n_y, n_x)), out, eout)
        end = phase + n_steps
        results.append((out, eout, cstate,
                        *(_at_phase(a, -end) for a in (ex, ey, sliding))))
    for other in results[1:]:
        for a, b in zip(results[0], other, strict=True):
            assert a.tobytes() == b.tobytes()
    assert np.abs(results[0][0][:, L.O_FY]).max() > 0.0
