"""Load sweeps characterised against the closed-form brush, computed here independently.

The brush curve at each load is ``F = mu F_z (1 - lambda^3)``, ``lambda = 1 - min(theta
|tan alpha|, 1)``, ``theta = 2 k_b a^2 / (3 mu F_z)`` (docs/physics.md Sect. 1), with the
half length ``a = a_ref (F_z / F_ref)^n``: its slip stiffness is ``2 k_b a^2`` [N/rad],
its peak ``mu F_z``, its full sliding at ``tan alpha = 1/theta``.
"""

import math

import numpy as np
import pytest

import treadsim
from treadsim.analysis.load_sweep import characterize_load_sweep, fit_stiffness_law
from treadsim.cli import main

KB, A_REF, F_REF, MU = 7.6e6, 3.7e-3, 65.0, 1.2       # compound A [N/m^2, m, N, -]
LOADS = [35.0, 55.0, 75.0, 95.0, 115.0]
ALPHA = np.radians(np.linspace(-10.0, 70.0, 321))     # rad, 0.25 deg steps


def brush(alpha, fz, n):
    a = A_REF * (fz / F_REF) ** n
    theta = 2 * KB * a * a / (3 * MU * fz)
    lam = 1 - np.minimum(theta * np.abs(np.tan(alpha)), 1.0)
    return np.sign(alpha) * MU * fz * (1 - lam ** 3)


@pytest.mark.parametrize("n", [0.5, 0.62])
def test_law_and_per_load_values_match_the_closed_form(n):
    forces = [brush(ALPHA, fz, n) for fz in LOADS]
    ls = characterize_load_sweep(LOADS, [ALPHA] * 5, forces, kb=KB, reference_load=F_REF,
                                 stiffness_fit="curved", slip_kind="slip_angle")
    # the zero-slip fit stops when its slope has dropped by linear_tolerance (0.5 %,
    # characteristics.py): C low by up to ~1 %, a = sqrt(C / 2 k_b) by half that
    assert ls.exponent == pytest.approx(n, rel=5e-3)
    assert ls.half_length_reference == pytest.approx(A_REF, rel=5e-3)
    want_c = [2 * KB * (A_REF * (fz / F_REF) ** n) ** 2 for fz in LOADS]
    np.testing.assert_allclose(ls.stiffness, want_c, rtol=1e-2)
    np.testing.assert_allclose(ls.peak_force, MU * np.array(LOADS), rtol=1e-9)
    np.testing.assert_allclose(ls.friction, MU, rtol=1e-4)      # F_0 of the fit ~ 1e-5 F_z
    want_sl = [math.atan(3 * MU * fz / c) for fz, c in zip(LOADS, want_c, strict=True)]
    np.testing.assert_allclose(ls.sliding_estimate, want_sl, rtol=1e-2)
    np.testing.assert_allclose(ls.half_length(LOADS), A_REF * (np.array(LOADS) / F_REF) ** n,
                               rtol=1e-2)


def test_stiffness_law_fit_is_exact_on_a_power_law_and_refuses_one_load():
    fz = np.array([20.0, 40.0, 80.0])
    n, n_se, ref, c_ref = fit_stiffness_law(fz, 1000.0 * (fz / 40.0) ** 1.2)
    assert n == pytest.approx(0.6, abs=1e-12) and n_se == pytest.approx(0.0, abs=1e-9)
    assert ref == pytest.approx(40.0) and c_ref == pytest.approx(1000.0)
    with pytest.raises(ValueError, match="two or more different loads"):
        fit_stiffness_law([65.0, 65.0], [1.0, 1.1])


def test_characterize_command_fits_the_law_of_a_solved_load_sweep(tmp_path, capsys):
    """Compound A's load sweep, closed form, a = 3.7 mm (65 N / F_z)^... as in its file."""
    path = tmp_path / "A.h5"
    scenario = treadsim.load_scenario("scenarios/lat100_compound_A.toml")
    treadsim.write_result(treadsim.solve(scenario, method="closed-form"), path)
    table = tmp_path / "loads.csv"
    assert main(["characterize", str(path), "--test", "load-sweep", "--no-magic-formula",
                 "--load-table", str(table)]) == 0
    out = capsys.readouterr().out
    assert "a(F_z) law" in out and "n = 0.5" in out
    lines = table.read_text(encoding="utf-8").splitlines()
    assert lines[1].startswith("load [N],") and len(lines) == 2 + 5


def test_an_offset_that_vanishes_at_full_sliding_gives_mu_as_the_peak_over_the_load():
    """The LAT100 disk's path-curvature offset F_0 vanishes at full sliding: curves
    ``F = brush + F_0 (1 - F_brush / (mu F_z))`` (F_0 = -0.04 F_z at zero slip, 0 once
    sliding) peak at exactly mu F_z, so ``|F_peak| / F_z`` is mu, while ``|F_peak - F_0|
    / F_z`` is mu + 0.04 up to the offset fit's error (the new-user trial read it as
    load-dependent friction on a LAT100 load sweep)."""
    alpha = ALPHA[ALPHA >= 0.0]
    forces = [brush(alpha, fz, 0.5) - 0.04 * fz * (1.0 - brush(alpha, fz, 0.5) / (MU * fz))
              for fz in LOADS]
    ls = characterize_load_sweep(LOADS, [alpha] * 5, forces, kb=KB, reference_load=F_REF,
                                 stiffness_fit="curved", slip_kind="slip_angle")
    np.testing.assert_allclose(ls.peak_over_load, MU, rtol=1e-12)
    np.testing.assert_allclose(ls.friction, MU + 0.04, atol=2e-3)
