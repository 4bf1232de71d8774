"""The bristle tips' sliding velocity (fields ``tip_vx``, ``tip_vy``), from the kinematics
of the replayed step (``treadsim/solvers/bristle/patch_step.py``), against the power
density the kernel writes by its own arithmetic: a sliding tip dissipates
``p = mu(|v_t|) q_z |v_t|`` per unit area, so

- Coulomb (radial return): ``|v_t| = p / (mu q_z)``, along ``-e`` (isotropic, undamped);
- the exponential law, damped: ``mu(|v_t|) q_z |v_t| = p`` with
  ``mu(v) = mu_k + (mu_s - mu_k) exp(-v / v_c)`` evaluated here;
- a sticking tip does not move: ``|v_t|`` is rounding of the base slip.

An elliptic patch (entry cells with a share of a step below one) on the LAT100 disk (a
spin, so the middle of the entering bristle's path matters) and on the flat road.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import treadsim
from treadsim.validation.builders import COULOMB, EXPONENTIAL, FLAT, LAT100, scenario_text

TEST = ('[[test]]\nname = "sweep"\nspeed = "3.7 km/h"\nload = "65 N"\nslip_ratio = 0.0\n'
        'slip_angle = ["2 deg", "6 deg", "15 deg"]\nfields = true\n')
MU_S, MU_K, V_C = 1.2, 0.6, 0.5          # EXPONENTIAL's constants


def _fields(friction: str, machine: str, tread_extra: str = "", ellipse: bool = True,
            path=None):
    text = scenario_text(30, TEST, ny=7, friction=friction, machine=machine,
                         tread_extra=tread_extra)
    if ellipse:
        text = text.replace('half_width = "9 mm"', 'half_width = "9 mm"\nshape = "ellipse"')
    result = treadsim.solve(treadsim.loads_scenario(text), quiet=True)
    if path is not None:                   # through the results file
        treadsim.write_result(result, path)
        result = treadsim.read_result(path)
    test = result.tests[0]
    f = test.fields
    assert f is not None and f.tip_vx is not None and f.tip_vy is not None
    v = np.stack([f.tip_vx, f.tip_vy], axis=-1)
    base = np.hypot(f.vsx, f.vsy).max()
    return f, v, np.hypot(v[..., 0], v[..., 1]), base


def _sliding(f):
    return (f.qz > 0) & ~f.stick


@pytest.mark.parametrize("machine", [FLAT, LAT100], ids=["flat", "lat100"])
def test_coulomb_tip_speed_is_the_power_over_mu_q(machine):
    f, v, speed, base = _fields(COULOMB, machine)
    slides = _sliding(f)
    assert slides.sum() > 20 and (f.stick & (f.qz > 0)).sum() > 20
    expected = np.where(slides, f.frictional_power_density / (1.2 * np.where(slides, f.qz, 1)),
                        0.0)
    np.testing.assert_allclose(speed, expected, rtol=0, atol=1e-9 * base)
    # a sliding tip moves along -e (its elastic force balances friction)
    e = np.stack([f.ex, f.ey], axis=-1)[slides]
    fast = speed[slides] > 1e-3 * base
    unit_e = e / np.hypot(e[:, 0], e[:, 1])[:, None]
    unit_v = v[slides] / speed[slides][:, None]
    np.testing.assert_allclose(unit_v[fast], -unit_e[fast], rtol=0, atol=1e-8)
    # sticking tips stay put; unloaded cells are 0
    assert speed[f.stick].max() <= 1e-9 * base
    assert np.all(speed[f.qz <= 0] == 0.0)


def test_exponential_damped_tip_speed_balances_the_power():
    f, v, speed, base = _fields(EXPONENTIAL, FLAT,
                                'loss_factor = 0.3\nloss_frequency = "10 Hz"')
    slides = _sliding(f)
    assert slides.sum() > 20
    mu = MU_K + (MU_S - MU_K) * np.exp(-speed / V_C)
    np.testing.assert_allclose((mu * f.qz * speed)[slides],
                               f.frictional_power_density[slides], rtol=1e-9,
                               atol=1e-9 * float(f.frictional_power_density.max()))
    assert speed[f.stick].max() <= 1e-9 * base
    assert np.isfinite(speed).all()


def test_anisotropic_coulomb_tip_speed_is_the_power_over_mu_q(tmp_path):
    f, v, speed, base = _fields(COULOMB, FLAT, "kx_over_ky = 0.7", ellipse=False,
                                path=tmp_path / "r.h5")
    slides = _sliding(f)
    assert slides.sum() > 20
    expected = np.where(slides, f.frictional_power_density / (1.2 * np.where(slides, f.qz, 1)),
                        0.0)
    np.testing.assert_allclose(speed, expected, rtol=0, atol=1e-9 * base)


@pytest.mark.parametrize("friction,extra", [(COULOMB, ""),
                                            (EXPONENTIAL, 'loss_factor = 0.3\n'
                                                          'loss_frequency = "10 Hz"'),
                                            (COULOMB, "kx_over_ky = 0.7")],
                         ids=["coulomb", "exponential-damped", "anisotropic"])
def test_rigid_replay_power_equals_the_thermal_kernels(friction, extra):
    """Without ``[thermal]`` the replayed step is the rigid kernel's and p = -tau . w;
    the thermal kernel (no modes, no shift, no pressure factor: the same contact law, its
    own row loops) replays the same state and writes p by its arithmetic: equal to 1e-9
    of the largest p, the same tip velocities to 1e-9 of the base slip."""
    import math

    from treadsim_kernels import layout as L

    from treadsim.slip_field import rolling_speed, slip_coefficients
    from treadsim.solvers.bristle import patch_step as ps
    from treadsim.solvers.bristle.binding import (
        BristleState,
        ThermalSetup,
        modes_table,
        point_setup,
    )
    from treadsim.solvers.bristle.steady import steady_state

    text = scenario_text(30, TEST, ny=7, friction=friction, machine=LAT100,
                         tread_extra=extra).replace(
        'half_width = "9 mm"', 'half_width = "9 mm"\nshape = "ellipse"')
    scenario = treadsim.loads_scenario(text)
    setup = point_setup(scenario, 65.0, {}, None)
    speed, alpha = 3.7 / 3.6, math.radians(12.0)
    v_r = rolling_speed(speed, alpha, 0.0)
    coeffs = slip_coefficients(scenario.machine, scenario.wheel, speed, alpha, 0.0, 0.0, v_r)
    state = BristleState(7, 30)
    dt = setup.grid.dx / v_r
    out = steady_state(state, setup, coeffs, dt, 4, 1e-9, 0.0)
    assert out.converged
    rigid = ps.patch_step(state, setup, coeffs, dt)
    scalars = np.zeros(L.N_THERMAL)
    scalars[L.TH_WLF_C2] = scalars[L.TH_P_REF] = 1.0
    blind = ThermalSetup(modes=modes_table(np.empty(0), np.empty(0)), thermal=scalars,
                         entry_temperature=293.15)
    thermal = ps.patch_step(state, dataclasses.replace(setup, thermal=blind), coeffs, dt)
    assert (rigid.power > 0).sum() > 20
    np.testing.assert_allclose(rigid.power, thermal.power, rtol=0,
                               atol=1e-9 * thermal.power.max())
    base = np.hypot(coeffs.c_y, coeffs.c_x) + abs(coeffs.spin) * setup.grid.a
    np.testing.assert_allclose(rigid.tip_velocity, thermal.tip_velocity, rtol=0,
                               atol=1e-9 * base)
