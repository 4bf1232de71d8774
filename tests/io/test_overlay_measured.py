"""``treadsim overlay`` with measured curves beside results files, and ill-posed marks.

The measured curve is the shipped ``examples/data/lat100_A_alpha.csv`` (compound A,
sidecar noise 0.78 N); the solved one compound A's closed form. Expected values are the
CSV's own numbers, its sidecar's noise and a noise of known deviation.
"""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import treadsim
from treadsim.analysis import read_curve
from treadsim.cli import main
from treadsim.overlay import overlay_figure
from treadsim.plots.common import ILL_POSED_MARK
from treadsim.plots.measured import curve_noise, noise_estimate
from treadsim.result import Status

ROOT = Path(__file__).parents[2]
CSV = ROOT / "examples" / "data" / "lat100_A_alpha.csv"


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    scenario = treadsim.load_scenario(ROOT / "scenarios" / "lat100_compound_A.toml")
    result = treadsim.solve(scenario, method="closed-form")
    return treadsim.write_result(result, tmp_path_factory.mktemp("A") / "A.h5"), result


def test_noise_estimate_recovers_a_known_deviation():
    rng = np.random.default_rng(7)
    x = np.linspace(0.0, 1.0, 4001)
    y = 80.0 * np.tanh(6.0 * x) + rng.normal(0.0, 0.5, x.size)
    assert noise_estimate(y) == pytest.approx(0.5, rel=0.05)
    assert noise_estimate(np.arange(2.0)) == 0.0
    assert noise_estimate(3.0 * x + 1.0) == pytest.approx(0.0, abs=1e-12)   # a line


def test_sidecar_noise_is_used_when_given():
    curve = read_curve(CSV)
    assert curve_noise(curve, "force") == (pytest.approx(0.78), False)
    bare = dataclasses.replace(curve, extra={})
    sigma, estimated = curve_noise(bare, "force")
    assert estimated and 0.2 < sigma < 3.0         # of the order of the 0.78 N added


def test_measured_curve_is_drawn_as_points_with_its_band(solved):
    _, result = solved
    curve = read_curve(CSV)
    test = result.test("alpha-sweep")
    fig = overlay_figure("alpha-sweep", [("A", test)], [curve])
    force_ax = fig.axes[0]
    points = [ln for ln in force_ax.get_lines() if ln.get_marker() == "o"]
    assert len(points) == 1 and "noise +-0.78 N" in points[0].get_label()
    assert_array_equal(points[0].get_ydata(), curve.force)
    assert_array_equal(points[0].get_xdata(), np.degrees(curve.slip))
    band = force_ax.collections[0].get_paths()[0].vertices[:, 1]
    assert band.max() == pytest.approx(curve.force.max() + 0.78)
    assert band.min() == pytest.approx(curve.force.min() - 0.78)
    assert "A (measured)" in fig._suptitle.get_text()


def test_two_curves_of_one_compound_are_named_by_their_files(solved):
    # the same compound twice: "A (measured)" twice in the legend said nothing; each entry
    # then names its file
    _, result = solved
    curve = read_curve(CSV)
    other = dataclasses.replace(curve, source=Path("/data/second_run.csv"))
    fig = overlay_figure("alpha-sweep", [("A", result.test("alpha-sweep"))], [curve, other])
    names = [ln.get_label() for ln in fig.axes[0].get_lines() if ln.get_marker() == "o"]
    assert names == ["A (lat100_A_alpha.csv), noise +-0.78 N",
                     "A (second_run.csv), noise +-0.78 N"]
    assert "A (lat100_A_alpha.csv) vs A (second_run.csv)" in fig._suptitle.get_text()


def test_overlay_command_takes_csv_beside_a_results_file(tmp_path, solved, capsys):
    path, _ = solved
    out = tmp_path / "o"
    assert main(["overlay", str(path), str(CSV), "-o", str(out)]) == 0
    assert [p.name for p in out.iterdir()] == ["overlay_alpha-sweep.png"]
    assert main(["overlay", str(CSV), "-o", str(tmp_path / "p")]) == 2
    assert "at least one results file" in capsys.readouterr().err


def test_ill_posed_test_is_marked_in_the_overlay(solved):
    _, result = solved
    test = result.test("alpha-sweep")
    ill = dataclasses.replace(test, status=Status.ILL_POSED)
    fig = overlay_figure("alpha-sweep", [("fine", test), ("chatter", ill)])
    for ax in fig.axes:
        assert ILL_POSED_MARK in [t.get_text() for t in ax.texts]
    labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
    assert labels == ["fine", "chatter (ill-posed)"]
    assert "ill-posed" in fig._suptitle.get_text()
    clean = overlay_figure("alpha-sweep", [("fine", test), ("again", test)])
    assert not any(ILL_POSED_MARK in [t.get_text() for t in ax.texts] for ax in clean.axes)
