"""``treadsim compare`` draws a measured sweep as points with its noise band.

The sweeps are the shipped tire curves of compound A (sidecar noise given); the solved
one compound A's closed form. Expected: the CSV's own points, the sidecar's noise.
"""

import argparse
from pathlib import Path

import numpy as np
import pytest

from treadsim.analysis import read_curve
from treadsim.analysis.figures import modality_forces_figure
from treadsim.analysis.modalities import compare_modalities
from treadsim.cli import main
from treadsim.cli_compare import _measured_as_points
from treadsim.readers import modality_curve

DATA = Path(__file__).parents[2] / "examples" / "data"
ALPHA, KAPPA = DATA / "tire_A_alpha.csv", DATA / "tire_A_kappa.csv"


def test_measured_sweeps_become_points_with_the_sidecar_band():
    a, k = modality_curve(str(ALPHA), "alpha"), modality_curve(str(KAPPA), "kappa")
    fig = modality_forces_figure(compare_modalities(a, k))
    args = argparse.Namespace(alpha=str(ALPHA), kappa=str(KAPPA))
    fig = _measured_as_points(fig, args)
    measured = read_curve(ALPHA)
    noise = float(str(measured.extra["noise_force"]).split()[0])
    for ax in fig.axes[:2]:
        lines = ax.get_lines()
        assert [ln.get_marker() for ln in lines[:2]] == ["o", "o"]
        assert all(ln.get_linestyle() == "None" for ln in lines[:2])
        assert f"noise +-{noise:.3g} N" in lines[0].get_label()
        np.testing.assert_array_equal(lines[0].get_ydata(), measured.force)
        top = ax.collections[-2].get_paths()[0].vertices[:, 1].max()
        assert top == pytest.approx(measured.force.max() + noise)


def test_compare_with_plots_runs_on_measured_curves(tmp_path):
    out = tmp_path / "plots"
    assert main(["compare", "--alpha", str(ALPHA), "--kappa", str(KAPPA),
                 "--plots", str(out)]) == 0
    assert (out / "modality_forces.png").is_file()
