"""Issue 16's plot fixes, checked on the figure objects (labels, masks, data arrays)."""

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

from treadsim import plots
from treadsim.plots import files as plot_files
from treadsim.plots.patch import tip_sliding_velocity

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "io"))
from test_plots import ALPHA, make_fields, make_result, make_test  # noqa: E402


def _texts(fig) -> str:
    return " | ".join(t.get_text() for ax in fig.axes for t in ax.texts)


def test_load_sweep_closed_form_curves_are_labelled_by_load():
    loads = np.array([35.0, 65.0, 115.0])
    grid_l, grid_a = np.meshgrid(loads, ALPHA, indexing="ij")
    num = make_test("grid", grid_a.ravel(), 0.0, grid_l.ravel(), swept=("load", "slip_angle"),
                    method="grid")
    ref = make_test("grid", grid_a.ravel(), 0.0, grid_l.ravel(), swept=("load", "slip_angle"))
    fig = plots.steady_figure(num, reference=ref)
    lines = [ln for ln in fig.axes[0].get_lines() if len(ln.get_xdata())]
    dashed = [ln for ln in lines if ln.get_linestyle() == "--"]
    solid = [ln for ln in lines if ln.get_linestyle() != "--"]
    # each closed-form curve has the colour of its load's curve and its load's points
    assert [ln.get_color() for ln in dashed] == [ln.get_color() for ln in solid]
    for ln, fz in zip(dashed, loads, strict=True):
        np.testing.assert_allclose(ln.get_ydata(), ref.fy[ref.load == fz])
    # the legend names each load once (its colour) and the closed form once (its style):
    # an entry per load and curve had squeezed the panels to a third of the figure
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert legend == [f"$F_z$ = {fz:g} N" for fz in loads] + ["closed form"]


def test_lat100_figure_names_the_zero_slip_offset_as_path_curvature():
    num = make_test("sweep", ALPHA, method="bristle")
    num = dataclasses.replace(num, fy=num.fy - 2.56, mz=num.mz - 0.052)
    fig = plots.steady_figure(num, reference=make_test("sweep", ALPHA),
                              reference_label=plots.LAT100_CLOSED_FORM_LABEL)
    notes = _texts(fig)
    assert "= -2.56 N" in notes and "-0.052 N m" in notes and "path curvature" in notes
    # on the flat machine there is no such note
    flat = plots.steady_figure(num, reference=make_test("sweep", ALPHA))
    assert "path curvature" not in _texts(flat)


def test_titles_give_the_speed_and_load():
    fig = plots.steady_figure(make_test("sweep", ALPHA), "compound A")
    assert "V = 3.7 km/h, F_z = 65 N" in fig.get_suptitle()
    loads = np.array([35.0, 115.0])
    grid_l, grid_a = np.meshgrid(loads, ALPHA, indexing="ij")
    grid = make_test("grid", grid_a.ravel(), 0.0, grid_l.ravel(), swept=("load", "slip_angle"))
    assert "F_z = 35..115 N" in plots.stationary_figure(grid).get_suptitle()


def test_stationary_figure_plots_the_frictional_power_in_watts():
    power = np.linspace(0.0, 30.0, ALPHA.size)
    test = dataclasses.replace(make_test("sweep", ALPHA), frictional_power=power)
    fig = plots.stationary_figure(test)
    ax_p = fig.axes[1]
    assert ax_p.get_ylabel() == "frictional power [W]"
    np.testing.assert_array_equal(ax_p.get_lines()[0].get_ydata(), power)
    np.testing.assert_allclose(ax_p.get_lines()[0].get_xdata(), np.degrees(ALPHA))


def _ellipse_case(n_x=21, n_y=11):
    x, y = np.linspace(-3e-3, 3e-3, n_x), np.linspace(-2e-3, 2e-3, n_y)
    inside = (x[None, :] / 3.2e-3) ** 2 + (y[:, None] / 2.2e-3) ** 2 <= 1.0
    vs = np.zeros((n_y, n_x, 2))
    vs[..., 0] = 0.3                                   # 0.3 m/s = 1.08 km/h in +x
    vs[..., 1] = 0.4 * inside                          # 0.5 m/s inside, 0.3 outside
    return x, y, vs, inside


def test_slip_speed_map_is_masked_to_the_contact_and_has_a_scale_key():
    x, y, vs, inside = _ellipse_case()
    fig = plots.slip_speed_figure(x, y, vs, "ellipse", contact=inside)
    ax = fig.axes[0]
    mesh = ax.collections[0]
    data = mesh.get_array().reshape(inside.shape)
    np.testing.assert_array_equal(np.ma.getmaskarray(data), ~inside)
    np.testing.assert_allclose(data.compressed(), 1.8)          # 0.5 m/s inside
    quiver = [c for c in ax.collections if c.__class__.__name__ == "Quiver"][0]
    # arrows outside the contact are zero; inside they are the velocity itself
    sub = inside[::1, ::2].ravel()                    # 21 columns -> every 2nd arrow
    assert np.array_equal(np.ravel(quiver.Umask), ~sub)   # no arrows outside the contact
    np.testing.assert_allclose(np.asarray(quiver.V)[sub], 0.4)
    np.testing.assert_allclose(np.asarray(quiver.U)[sub], 0.3)
    keys = [a for a in ax.artists if a.__class__.__name__ == "QuiverKey"]
    assert len(keys) == 1 and keys[0].text.get_text() == "arrow: 1 km/h"   # 1.8 km/h -> 1
    assert keys[0].U == pytest.approx(1.0 / 3.6)


def test_tip_sliding_velocity_from_the_power_density():
    """p = mu q_z v: with mu = 1.2, q_z = 1e5 Pa and v = 0.5 m/s, p = 6e4 W/m^2; the tip
    slides along -e: e = (0, 1e-4) m gives (0, -0.5) m/s; stick cells (p = 0): 0."""
    fields, _ = make_fields(ALPHA[[8]], n_x=4, n_y=3)
    shape = fields.ex.shape
    qz = np.full(shape, 1e5)
    power = np.full(shape, 6e4)
    power[..., 0] = 0.0                                # the first column sticks
    f = dataclasses.replace(fields, qz=qz, ex=np.zeros(shape), ey=np.full(shape, 1e-4),
                            frictional_power_density=power)
    v = tip_sliding_velocity(f, 0, 1.2)
    np.testing.assert_allclose(v[..., 1:, 0], 0.0, atol=1e-15)
    np.testing.assert_allclose(v[..., 1:, 1], -0.5)
    np.testing.assert_allclose(v[:, 0], 0.0)
    assert tip_sliding_velocity(fields, 0, 1.2) is None          # no power density


def _keep_figures(monkeypatch) -> dict:
    """The figures :func:`plots.plot_result` draws, by file name, instead of their files."""
    figures: dict = {}
    monkeypatch.setattr(plot_files, "save_figure",
                        lambda fig, path: figures.setdefault(path.name, fig) and path)
    monkeypatch.setattr(plot_files, "plot_slip_speed_map",
                        lambda x, y, vs, path, title, contact=None, label="":
                        figures.setdefault(Path(path).name,
                                           plots.slip_speed_figure(x, y, vs, title, contact,
                                                                   label)) and path)
    return figures


def test_plot_result_maps_the_tips_sliding_speed_for_coulomb(monkeypatch, tmp_path):
    figures = _keep_figures(monkeypatch)
    fields, _ = make_fields(ALPHA[[4, 8]], n_x=10, n_y=3)
    power = np.where(fields.stick, 0.0, 1.2 * fields.qz * 0.25)   # v = 0.25 m/s sliding
    fields = dataclasses.replace(fields, frictional_power_density=power,
                                 ey=np.where(fields.ey > 0, fields.ey, 1e-6))
    test = make_test("sweep", ALPHA[[4, 8]], method="grid", fields=fields)
    result = dataclasses.replace(make_result(test),
                                 resolved={"friction.law": "coulomb", "friction.mu": 1.2})
    plots.plot_result(result, tmp_path, {})
    fig = figures["sweep_slip_speed.png"]
    assert "tips" in fig.axes[0].get_title()
    assert "tip sliding speed" in fig.axes[1].get_ylabel()         # the colour bar
    data = fig.axes[0].collections[0].get_array()
    assert np.nanmax(data) == pytest.approx(0.25 * 3.6)
    # another law: the bases' slip, said so
    figures.clear()
    other = dataclasses.replace(result, resolved={"friction.law": "exponential"})
    plots.plot_result(other, tmp_path, {})
    assert "bases" in figures["sweep_slip_speed.png"].axes[0].get_title()



def test_plot_result_maps_the_stored_tip_velocity_for_any_law(monkeypatch, tmp_path):
    """Fields with ``tip_vx``, ``tip_vy`` (written since the tips' velocity is stored):
    the map shows |v_t| = 0.5 m/s = 1.8 km/h from (0.3, -0.4) m/s, whatever the law."""
    figures = _keep_figures(monkeypatch)
    fields, _ = make_fields(ALPHA[[4, 8]], n_x=10, n_y=3)
    sliding = ~fields.stick & (fields.qz > 0)
    fields = dataclasses.replace(fields, tip_vx=np.where(sliding, 0.3, 0.0),
                                 tip_vy=np.where(sliding, -0.4, 0.0))
    test = make_test("sweep", ALPHA[[4, 8]], method="grid", fields=fields)
    result = dataclasses.replace(make_result(test), resolved={"friction.law": "exponential"})
    plots.plot_result(result, tmp_path, {})
    fig = figures["sweep_slip_speed.png"]
    assert "tips" in fig.axes[0].get_title()
    assert np.nanmax(fig.axes[0].collections[0].get_array()) == pytest.approx(1.8)
