"""The isotropic rows of the thermal rigid kernel (K_x = K_y, C_x = C_y: the two-pass
loop of ``advance_thermal._row_isotropic``) against the NumPy twin, with the WLF shift
and the pressure factor on and off: forces, thermal totals, deflections, flags and heat
states to rounding; and with no shift and no pressure factor against ``advance_rigid``'s
own isotropic rows (the same reassociated sums) to rounding."""

import numpy as np
import pytest
from treadsim_kernels import advance_rigid
from treadsim_kernels import layout as L
from treadsim_kernels.advance_thermal import advance_rigid_thermal
from treadsim_kernels.numpy_twin_advance_thermal import advance_rigid_thermal_numpy

from tests.kernels.test_thermal_kernel import (
    SHIFTED_LAWS,
    kernel_inputs,
    run_thermal,
    start_state,
    thermal_scalars,
)


def isotropic(law: str) -> dict:
    """The twin test's inputs with K_x = K_y and C_x = C_y (damped)."""
    inp = kernel_inputs(law)
    params = inp["params"].copy()
    params[L.P_KX], params[L.P_CX] = params[L.P_KY], params[L.P_CY]
    return dict(inp, params=params)


@pytest.mark.parametrize("wlf, pressure", [(True, True), (True, False), (False, False)])
@pytest.mark.parametrize("law", SHIFTED_LAWS)
def test_isotropic_rows_equal_the_numpy_twin(law, wlf, pressure):
    assert_equals_twin(isotropic(law), thermal_scalars(wlf, pressure))


@pytest.mark.parametrize("rows", ["isotropic", "general"])
def test_entry_past_the_last_cell_is_no_entering_bristle(rows):
    """An entry index at or past n_x (all n_x cells of the row behind it: no bristle
    enters this step) read as the NumPy twin reads it, by the isotropic and the general
    rows: no pressure read past the row. (The grid builder never makes such an entry;
    the kernel is public.)"""
    inp = isotropic("exponential") if rows == "isotropic" else kernel_inputs("exponential")
    n_x = inp["shape"][1]
    entry = inp["entry"].copy()
    entry[[1, 3]] = n_x, n_x + 2
    assert_equals_twin(dict(inp, entry=entry), thermal_scalars(True, True))


def assert_equals_twin(inp: dict, th: np.ndarray) -> None:
    """The kernel on ``inp`` and ``th`` equals the NumPy twin to rounding (forces,
    thermal totals, deflections, flags, heat states)."""
    out_nb, tout_nb, ex_nb, ey_nb, sl_nb, z_nb = run_thermal(advance_rigid_thermal, inp, th)
    out_np, tout_np, ex_np, ey_np, sl_np, z_np = run_thermal(advance_rigid_thermal_numpy,
                                                             inp, th)
    scale = np.abs(out_np[:, :3]).max()
    np.testing.assert_allclose(out_nb[:, :3], out_np[:, :3], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(out_nb[:, 3:], out_np[:, 3:], rtol=1e-12,
                               atol=1e-12 * np.abs(out_np[:, 3:]).max())
    for col in (L.TO_HEAT_RUBBER, L.TO_HEAT_SURFACE, L.TO_T_AREA):
        np.testing.assert_allclose(tout_nb[:, col], tout_np[:, col], rtol=0,
                                   atol=1e-12 * np.abs(tout_np[:, col]).max())
    np.testing.assert_allclose(tout_nb[:, L.TO_T_MAX], tout_np[:, L.TO_T_MAX], rtol=1e-13)
    e_scale = max(np.abs(ex_np).max(), np.abs(ey_np).max())
    np.testing.assert_allclose(ex_nb, ex_np, rtol=0, atol=1e-12 * e_scale)
    np.testing.assert_allclose(ey_nb, ey_np, rtol=0, atol=1e-12 * e_scale)
    np.testing.assert_array_equal(sl_nb, sl_np)
    np.testing.assert_allclose(z_nb, z_np, rtol=0, atol=1e-11 * np.abs(z_np).max())


@pytest.mark.parametrize("law", ["coulomb", "exponential", "grosch"])
def test_without_shift_or_pressure_it_is_advance_rigid_to_rounding(law):
    inp = isotropic(law)
    out_th, _, ex_th, ey_th, sl_th, _ = run_thermal(advance_rigid_thermal, inp,
                                                    thermal_scalars(False, False))
    n_y, n_x = inp["shape"]
    ex, ey, sliding, _ = start_state(n_y, n_x, inp["modes"].shape[1])
    n_steps = inp["drive"].shape[0]
    out = np.empty((n_steps, L.N_OUT))
    advance_rigid(ex, ey, sliding, 5, inp["x"], inp["y"], inp["qz"], inp["entry"],
                  inp["entry_frac"], inp["params"], inp["friction"], inp["drive"],
                  np.empty((n_steps, n_y, L.N_OUT)), out)
    scale = np.abs(out[:, :3]).max()
    np.testing.assert_allclose(out_th, out, rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(ex_th, ex, rtol=0, atol=1e-12 * np.abs(ex).max())
    np.testing.assert_allclose(ey_th, ey, rtol=0, atol=1e-12 * np.abs(ey).max())
    np.testing.assert_array_equal(sl_th, sliding)
