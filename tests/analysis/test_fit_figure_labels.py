"""`fit --plots`' figure (treadsim.analysis.figures.fit_figure), checked on the figure
objects: the model curve names the method it is (bristle solver on the LAT100 disk with
its track radius and grid, or the closed form without disk curvature), the data label
and titles name the data set, the residual panel gives its unit and the value of s, and a
LAT100 figure says what the model's side force at zero slip angle is."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from treadsim import analysis as ta
from treadsim.analysis.figures import fit_figure, fit_model_label

ROOT = Path(__file__).resolve().parents[2]
LAT100 = ROOT / "scenarios" / "lat100_compound_A.toml"
TIRE = ROOT / "scenarios" / "passenger_tire_flat.toml"
DATA = ROOT / "examples" / "data"


def _legend(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()]


@pytest.fixture(scope="module")
def lat100_cf():
    curve = ta.read_curve(DATA / "bristle" / "lat100_A_alpha.csv")
    return ta.fit_scenario(LAT100, curve, "alpha-sweep", ["tread.kb", "friction.mu"])


def test_closed_form_lat100_figure_names_method_data_set_and_zero_offset(lat100_cf):
    fig = fit_figure(lat100_cf)
    top, bottom = fig.axes[0], fig.axes[1]
    cf = "closed form (contact-centre slip, no disk curvature)"
    assert fig.get_suptitle() == f"Fit of tread.kb, friction.mu: {cf}"
    legend = _legend(top)
    # the folder tells the bristle-made set from the closed-form-made one (same file names)
    assert legend[0] == "data: bristle/lat100_A_alpha.csv"
    assert legend[1] == f"model: {cf}"
    # the closed form at the contact centre gives F_y = 0 at zero slip angle
    assert legend[2] == (r"model at $\alpha$ = 0: $F_y$ = 0 N, no path curvature in the "
                         "closed form")
    title = top.get_title()
    assert title.startswith("bristle/lat100_A_alpha.csv: compound A, LAT100, 65 N, 3.7 km/h")
    assert "bristle solver on the LAT100 disk" in title          # the sidecar's notes
    assert top.get_ylabel() == "$F_y$ [N]"
    assert bottom.get_ylabel() == "data - model, $F_y$ [N]"
    assert bottom.get_xlabel() == r"slip angle $\alpha$ [deg]"
    # s = sqrt(RSS / (n - p)), computed here from the data and the model line
    res = lat100_cf.curves[0].measured - lat100_cf.curves[0].model
    s = np.sqrt(np.sum(res**2) / (res.size - 2))
    assert _legend(bottom) == [rf"$\pm 2s$, s = {s:.3g} N", "data - model"]


def test_bristle_lat100_figure_names_track_radius_grid_and_path_curvature(lat100_cf):
    # the labels depend on the method, the fitted scenario and the model line only: a
    # bristle result is the closed-form one relabelled, with a model offset put in by hand
    c = lat100_cf.curves[0]
    model = c.model - 2.5
    bristle = dataclasses.replace(
        lat100_cf, method="bristle",
        curves=(dataclasses.replace(c, model=model, residuals=c.measured - model),))
    disk = "bristle solver on the LAT100 disk (track radius 100 mm, grid 100 x 10)"
    assert fit_model_label(bristle) == disk                     # the scenario's 100 mm, 100 x 10
    fig = fit_figure(bristle)
    legend = _legend(fig.axes[0])
    assert legend[1] == f"model: {disk}"
    assert legend[2] == (r"model at $\alpha$ = 0: $F_y$ = -2.5 N, the disk's path "
                         "curvature (turn slip)")
    assert disk in fig.get_suptitle()
    # a fit run on another grid (--grid) says so
    coarse = dataclasses.replace(bristle, grid=(40, 6))
    assert fit_model_label(coarse).endswith("(track radius 100 mm, grid 40 x 6)")


def test_flat_road_figure_has_no_disk_note_and_one_column_per_curve():
    curves = [ta.read_curve(DATA / "tire_A_alpha.csv"), ta.read_curve(DATA / "tire_A_kappa.csv")]
    fit = ta.fit_scenario(TIRE, curves, ["alpha-sweep", "kappa-sweep"],
                          ["tread.kb", "friction.mu"])
    assert fit_model_label(fit) == "closed form"
    fig = fit_figure(fit)
    tops, bottoms = fig.axes[:2], fig.axes[2:]                    # rows: fits, residuals
    assert [_legend(ax)[:2] for ax in tops] == [
        ["data: data/tire_A_alpha.csv", "model: closed form"],
        ["data: data/tire_A_kappa.csv", "model: closed form"]]
    assert all(len(_legend(ax)) == 2 for ax in tops)               # no zero-slip note
    assert [ax.get_ylabel() for ax in bottoms] == ["data - model, $F_y$ [N]",
                                                  "data - model, $F_x$ [N]"]
    assert [ax.get_xlabel() for ax in bottoms] == [r"slip angle $\alpha$ [deg]",
                                                  r"slip ratio $\kappa$ [-]"]
    bristle = dataclasses.replace(fit, method="bristle")
    assert fit_model_label(bristle) == "bristle solver, flat road (grid 200 x 8)"


def test_a_bristle_fit_on_another_grid_is_labelled_with_it():
    # a real bristle fit on the disk (one parameter, a coarse grid): FitResult.grid records
    # the grid, the label names it, and the marked zero-angle force is the model's own
    curve = ta.read_curve(DATA / "bristle" / "lat100_A_alpha.csv")
    fit = ta.fit_scenario(LAT100, curve, "alpha-sweep", ["friction.mu"], method="bristle",
                          grid=(30, 2), warm_start=False, max_nfev=3)
    assert fit.grid == (30, 2)
    assert fit_model_label(fit) == ("bristle solver on the LAT100 disk (track radius 100 mm, "
                                    "grid 30 x 2)")
    f0 = fit.curves[0].model[np.asarray(fit.curves[0].slip) == 0.0][0]
    assert f0 < 0.0                      # the path curvature pushes F_y(0) below zero
    legend = _legend(fit_figure(fit).axes[0])
    assert legend[2] == (rf"model at $\alpha$ = 0: $F_y$ = {f0:.3g} N, the disk's path "
                         "curvature (turn slip)")
    # the closed form has no grid
    cf = ta.fit_scenario(LAT100, curve, "alpha-sweep", ["friction.mu"], grid=(30, 2))
    assert cf.grid is None
