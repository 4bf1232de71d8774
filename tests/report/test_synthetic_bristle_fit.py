"""The bristle-made synthetic data (examples/synthetic_bristle.py): the bristle fit on the
disk kinematics recovers the true parameters within its stated uncertainties."""

import importlib.util
import sys
from pathlib import Path

import pytest

from treadsim import units as u
from treadsim.analysis import read_curve
from treadsim.analysis.fit import fit_scenario

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "examples" / "data" / "bristle"


def _module():
    sys.path.insert(0, str(ROOT / "examples"))
    spec = importlib.util.spec_from_file_location("synthetic_bristle",
                                                  ROOT / "examples" / "synthetic_bristle.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_shipped_set_has_the_twelve_curves_with_their_truth():
    files = sorted(SHIPPED.glob("*.csv"))
    assert len(files) == 12
    for path in files:
        c = read_curve(path)
        assert len(c) == 121 and c.extra["model"] == "bristle"
        assert c.extra["grid"] == ("100x10" if c.machine == "LAT100" else "200x8")


def test_lat100_curve_carries_the_disk_offset_at_zero_slip():
    # the mean of the first five points of A (0..2 deg) against the noise-free line
    # through F_y(0) with slope C = 2 k_b a^2: the closed form (no curvature) has
    # F_y(0) = 0, the disk gives about -2.6 N; the noise of the mean is 0.78/sqrt(5) N
    c = read_curve(SHIPPED / "lat100_A_alpha.csv")
    kb, a = u.to_si(c.extra["kb"], u.STIFFNESS_PER_LENGTH), u.to_si(c.extra["half_length"],
                                                                    u.LENGTH)
    offset = (c.force[:5] - 2 * kb * a**2 * c.slip[:5]).mean()
    assert -4.0 < offset < -1.0


@pytest.mark.slow
def test_bristle_fit_recovers_the_truth_on_a_small_grid(tmp_path):
    grid = (24, 4)
    written = _module().make_bristle(tmp_path, compounds="A", grid_lat100=grid, n_points=31,
                                     tire=False)
    curve = read_curve(written[0])
    assert len(curve) == 31 and curve.machine == "LAT100"
    fit = fit_scenario(ROOT / "scenarios" / "lat100_compound_A.toml", curve, "alpha-sweep",
                       ["tread.kb", "friction.mu"], "bristle", grid=grid, threads=1)
    kb, mu = fit.param("tread.kb"), fit.param("friction.mu")
    assert abs(kb.value - 7.6) <= 3 * kb.stderr      # N/mm^2, the base file's unit
    assert abs(mu.value - 1.20) <= 3 * mu.stderr
    # the noise sd is 0.78 N: the residual RMS is that within sampling (31 points)
    assert 0.78 * 0.6 < fit.residual_rms < 0.78 * 1.4
