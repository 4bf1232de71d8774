"""Figures of treadsim.plots: files written, and the plotted data is the data given.

Results are built by hand from the closed-form brush model, compound A of the seed
(Table 2): k_b = 7.6 N/mm^2, a = 3.7 mm, mu = 1.2, F_z = 65 N, alpha 0..45 deg.
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from treadsim import closed_form as cf
from treadsim import plots
from treadsim.plots import files as plot_files
from treadsim.result import ContactFields, Result, RunStats, Status
from treadsim.result import TestKind as Kind  # aliased: pytest would try to collect "Test*"
from treadsim.result import TestResult as TResult

KB, A, MU, FZ = 7.6e6, 3.7e-3, 1.2, 65.0
ALPHA = np.radians(np.linspace(0.0, 45.0, 16))
PNG = b"\x89PNG\r\n\x1a\n"


def make_test(name: str, alpha, kappa=0.0, load=FZ, swept=("slip_angle",),
              method: str = "closed-form", kind: Kind = Kind.STEADY,
              **extra) -> TResult:
    """A test of closed-form values at the points (alpha, kappa, load), broadcast flat."""
    alpha, kappa, load = (np.asarray(v, dtype=np.float64)
                          for v in np.broadcast_arrays(alpha, kappa, load))
    fx, fy = cf.combined_forces(alpha, kappa, KB, A, MU, load)
    mz = cf.combined_aligning_moment(alpha, kappa, KB, A, MU, load)
    with np.errstate(divide="ignore", invalid="ignore"):
        trail = np.where(fy != 0, -mz / fy, np.nan)  # NaN where Fy = 0, as in Result
    sx, sy = cf.theoretical_slip(alpha, kappa)
    n = alpha.size
    return TResult(
        name=name, kind=kind, method=method, swept=tuple(swept), slip_angle=alpha,
        slip_ratio=kappa, camber=np.zeros(n), speed=np.full(n, 3.7 / 3.6), load=load,
        fx=fx, fy=fy, fz=load.copy(), mz=mz, pneumatic_trail=trail,
        stationary_fraction=cf.stationary_fraction(np.hypot(sx, sy), KB, A, MU, load),
        frictional_power=np.zeros(n), passes=np.zeros(n, dtype=np.int64),
        converged=np.ones(n, dtype=bool), **extra)


def make_fields(alpha, n_x: int = 30, n_y: int = 5):
    """Brush-grid fields of pure side slip and the friction bound mu q_z / k [m]."""
    x = np.linspace(-A, A, n_x + 1)[:-1] + A / n_x     # cell centres
    y = np.linspace(-4e-3, 4e-3, n_y)
    qz = np.broadcast_to(3 * FZ / (4 * A) * (1 - (x / A) ** 2) / 8e-3, (n_y, n_x))  # [Pa]
    k = KB / 8e-3                                                                  # [N/m^3]
    limit = MU * qz / k
    ey = np.stack([np.minimum((A - x) * np.tan(al), limit) for al in alpha])
    stick = ey < limit
    zeros = np.zeros_like(ey)
    n = len(alpha)
    fields = ContactFields(x=np.tile(x, (n, 1)), y=np.tile(y, (n, 1)), ex=zeros, ey=ey,
                           stick=stick, qz=np.broadcast_to(qz, ey.shape).copy(), vsx=zeros,
                           vsy=zeros, limit=np.broadcast_to(limit, ey.shape).copy())
    return fields, limit[0]


def make_result(*tests: TResult) -> Result:
    return Result(success=True, status=Status.SUCCESS, message="", tests=tests,
                  stats=RunStats(), scenario_name="compound A", scenario_text="",
                  scenario_sha256="", treadsim_version="0", created="")


# --------------------------------------------------------------------------- steady


def test_steady_figure_plots_the_given_arrays():
    test = make_test("sweep", ALPHA)
    assert np.isnan(test.pneumatic_trail[0])                 # Fy = 0 at alpha = 0
    fig = plots.steady_figure(test, "compound A")
    ax_f, ax_m, ax_t = fig.axes[:3]
    assert len(fig.axes) == 3
    (line,) = ax_f.get_lines()
    np.testing.assert_allclose(line.get_xdata(), np.degrees(ALPHA))
    np.testing.assert_array_equal(line.get_ydata(), test.fy)
    np.testing.assert_array_equal(ax_m.get_lines()[0].get_ydata(), test.mz)
    np.testing.assert_array_equal(ax_t.get_lines()[0].get_ydata(), test.pneumatic_trail * 1e3)
    assert "F_y" in ax_f.get_ylabel() and "[N]" in ax_f.get_ylabel()
    assert "[N m]" in ax_m.get_ylabel() and "[mm]" in ax_t.get_ylabel()
    assert "[deg]" in ax_t.get_xlabel()
    assert "compound A" in fig.texts[0].get_text() and "sweep" in fig.texts[0].get_text()
    # signs of the convention: alpha > 0 gives Fy > 0, Mz < 0, t_p > 0
    assert test.fy[1] > 0 > test.mz[1] and test.pneumatic_trail[1] > 0


def test_trail_is_not_drawn_near_a_zero_of_fy():
    """|F_y| below 5 % of its peak: t_p = -M_z/F_y is left out of the figure (a gap)."""
    test = make_test("sweep", ALPHA)
    fy = test.fy.copy()
    fy[1] = 0.04 * np.max(np.abs(fy))               # small, not zero: t_p is finite
    trail = np.where(fy != 0, -test.mz / np.where(fy != 0, fy, 1.0), np.nan)
    test = dataclasses.replace(test, fy=fy, pneumatic_trail=trail)
    drawn = plots.steady_figure(test).axes[2].get_lines()[0].get_ydata()
    assert np.isnan(drawn[1]) and np.isfinite(trail[1])
    np.testing.assert_array_equal(drawn[2:], trail[2:] * 1e3)


def test_slip_ratio_sweep_plots_fx():
    kappa = np.linspace(0.0, 0.5, 11)
    fig = plots.steady_figure(make_test("drive", 0.0, kappa, swept=("slip_ratio",)))
    # F_x and M_z; F_y = 0 everywhere, so t_p is undefined: no empty panel, a note instead
    assert len(fig.axes) == 2 and "F_x" in fig.axes[0].get_ylabel()
    assert "M_z" in fig.axes[1].get_ylabel() and "[-]" in fig.axes[1].get_xlabel()
    assert any("t_p" in t.get_text() and "undefined" in t.get_text() for t in fig.axes[1].texts)
    np.testing.assert_array_equal(fig.axes[0].get_lines()[0].get_xdata(), kappa)


def _notes(ax) -> str:
    return " | ".join(t.get_text() for t in ax.texts)


def test_rounding_noise_is_drawn_as_zero_in_a_transient():
    """F_x of a pure slip-angle step is zero by construction; noise of 1e-15 N must not show
    as a chattering signal: below the zero floor tied to the force scale it gets no panel
    (issue 16), only a note."""
    dist = np.linspace(0.0, 0.02, 41)
    step = make_test("step", np.radians(5.0) * (dist > 0.002), kind=Kind.TRANSIENT, swept=(),
                     distance=dist)
    assert np.all(step.fx == 0.0)                         # closed form: no F_x without kappa
    noise = 6.2e-15 * np.sin(np.arange(dist.size) * 1.7)
    step = dataclasses.replace(step, fx=noise)
    force = max(FZ, np.max(np.abs(step.fy)))             # the largest force of the test [N]
    assert force == FZ                                    # F_y(5 deg) < F_z here
    fig = plots.transient_figure(step, length=A)
    # issue 16: no panel for F_x = 0 to rounding (below 1e-6 F_z); the input programme on
    # top says so and how small it was
    ax_in, ax_y, ax_m = fig.axes
    np.testing.assert_allclose(ax_in.get_lines()[0].get_ydata(), 5.0 * (dist > 0.002))
    assert np.max(np.abs(noise)) < 1e-6 * FZ
    assert "F_x" in _notes(ax_in) and "= 0" in _notes(ax_in) and "6.2e-15" in _notes(ax_in)
    assert "not drawn" in _notes(ax_in)
    # F_x above the floor keeps its panel, drawn as it is
    signal = 1e-3 * np.sin(np.arange(dist.size) * 1.7)
    fig4 = plots.transient_figure(dataclasses.replace(step, fx=signal), length=A)
    assert len(fig4.axes) == 4
    np.testing.assert_array_equal(fig4.axes[1].get_lines()[0].get_ydata(), signal)
    # real signals keep their automatic span and get no note
    lo, hi = ax_y.get_ylim()
    assert lo <= 0.0 and hi >= np.max(step.fy) and hi - lo < 2 * np.max(step.fy)
    assert not ax_y.texts and not ax_m.texts
    lo, hi = ax_m.get_ylim()
    assert lo <= np.min(step.mz) and hi - lo < 2 * np.ptp(step.mz)
    # exact zero (issue 16): no F_x panel, the programme panel says so
    fig = plots.transient_figure(dataclasses.replace(step, fx=np.zeros(dist.size)), length=A)
    assert [ax.get_ylabel() for ax in fig.axes[1:]] == ["$F_y$ [N]", "$M_z$ [N m]"]
    assert "exactly" in _notes(fig.axes[0]) and "not drawn" in _notes(fig.axes[0])


def test_rounding_noise_of_mz_is_drawn_as_zero_in_a_slip_ratio_sweep():
    """Pure slip ratio: M_z = F_y = 0 by construction. M_z noise spans 1e-6 of F a; t_p is
    undefined (also when F_y is noise itself) and its panel is left out."""
    kappa = np.linspace(-0.5, 0.5, 21)
    drive = make_test("drive", 0.0, kappa, swept=("slip_ratio",), method="grid")
    assert np.all(drive.mz == 0.0) and np.all(drive.fy == 0.0)
    force = max(FZ, np.max(np.abs(drive.fx)))
    mz = 1.4e-14 * np.sign(kappa)
    fy = 3e-14 * np.cos(kappa * 40.0)                     # noise: t_p = -M_z/F_y is garbage
    drive = dataclasses.replace(drive, mz=mz, fy=fy, pneumatic_trail=-mz / fy)
    fig = plots.steady_figure(drive, length=A)
    assert len(fig.axes) == 2
    ax_f, ax_m = fig.axes
    np.testing.assert_array_equal(ax_m.get_lines()[0].get_ydata(), mz)
    assert ax_m.get_ylim() == pytest.approx((-1e-6 * force * A, 1e-6 * force * A))
    assert "M_z" in _notes(ax_m) and "t_p" in _notes(ax_m)
    assert not ax_f.texts and ax_f.get_ylim()[1] >= np.max(drive.fx)
    # the reference (exact zeros) is drawn on the same span
    fig = plots.steady_figure(drive, reference=make_test("drive", 0.0, kappa,
                                                         swept=("slip_ratio",)), length=A)
    assert fig.axes[1].get_ylim() == pytest.approx((-1e-6 * force * A, 1e-6 * force * A))


def test_overlay_leaves_out_an_undefined_trail_and_flattens_noise():
    from treadsim.overlay import overlay_figure
    kappa = np.linspace(-0.5, 0.5, 21)
    a = make_test("drive", 0.0, kappa, swept=("slip_ratio",))
    b = dataclasses.replace(a, mz=1e-14 * np.sign(kappa))
    fig = overlay_figure("drive", [("one", a), ("two", b)])
    assert [ax.get_ylabel() for ax in fig.axes] == ["$F_x$ [N]", "$M_z$ [N m]"]
    floor = 1e-6 * max(FZ, np.max(np.abs(a.fx))) * plots.DEFAULT_LENGTH   # no fields, no a
    assert fig.axes[1].get_ylim() == pytest.approx((-floor, floor))
    assert "undefined" in _notes(fig.axes[1])


def test_combined_slip_plots_both_forces():
    grid_k, grid_a = np.meshgrid([0.0, 0.1], ALPHA, indexing="ij")
    test = make_test("combined", grid_a.ravel(), grid_k.ravel(),
                     swept=("slip_ratio", "slip_angle"))
    fig = plots.steady_figure(test)
    assert len(fig.axes) == 4
    assert ["F_x" in fig.axes[0].get_ylabel(), "F_y" in fig.axes[1].get_ylabel()] == [True, True]


def test_grid_gives_one_curve_per_first_input():
    loads = np.array([35.0, 65.0, 115.0])
    # stored alpha-major although swept = (load, slip_angle): grouping must not rely on order
    grid_a, grid_l = np.meshgrid(ALPHA, loads, indexing="ij")
    test = make_test("grid", grid_a.ravel(), 0.0, grid_l.ravel(), swept=("load", "slip_angle"))
    fig = plots.steady_figure(test)
    lines = fig.axes[0].get_lines()
    assert len(lines) == len(loads)
    labels = [ln.get_label() for ln in lines]
    assert all(f"{fz:g} N" in lab for fz, lab in zip(loads, labels, strict=True))
    for fz, ln in zip(loads, lines, strict=True):
        np.testing.assert_allclose(ln.get_xdata(), np.degrees(ALPHA))
        np.testing.assert_allclose(ln.get_ydata(), cf.lateral_force(ALPHA, KB, A, MU, fz))
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert legend == labels


def test_closed_form_label_names_the_lat100_simplification(monkeypatch, tmp_path):
    """On the LAT100 the closed-form legend says it leaves out the disk curvature."""
    figures = {}
    monkeypatch.setattr(plot_files, "save_figure",
                        lambda fig, path: figures.setdefault(path.name, fig) and path)
    num, ref = make_test("sweep", ALPHA, method="grid"), make_test("sweep", ALPHA)
    for kind, label in (("lat100", "closed form (contact-centre slip, no disk curvature)"),
                        ("flat", "closed form")):
        result = dataclasses.replace(make_result(num), machine_kind=kind)
        assert plots.machine_kind(result) == kind
        figures.clear()
        plots.plot_result(result, tmp_path, {"sweep": ref})
        for name in ("sweep_forces.png", "sweep_stationary.png"):
            ax = figures[name].axes[0]
            dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
            assert dashed[0].get_label() == label
            assert label in [t.get_text().replace("\n", " ") for t in ax.get_legend().get_texts()]
        np.testing.assert_array_equal(dashed[0].get_ydata(), ref.stationary_fraction)
    # a result that does not say, or says something unknown, is on the flat machine
    assert plots.machine_kind(make_result(num)) == "flat"
    assert plots.machine_kind(dataclasses.replace(make_result(num), machine_kind="?")) == "flat"


def test_plot_result_overlays_the_references_of_the_result(monkeypatch, tmp_path):
    """Without a reference argument the overlay is ``result.references``; the zero floor
    uses the test's half length a (not the 10 mm default)."""
    figures = {}
    monkeypatch.setattr(plot_files, "save_figure",
                        lambda fig, path: figures.setdefault(path.name, fig) and path)
    kappa = np.linspace(-0.5, 0.5, 21)
    num = make_test("drive", 0.0, kappa, swept=("slip_ratio",), method="grid",
                    half_length=np.full(kappa.size, A))
    num = dataclasses.replace(num, mz=1e-16 * np.sign(kappa))      # zero to rounding
    ref = make_test("drive", 0.0, kappa, swept=("slip_ratio",))
    result = dataclasses.replace(make_result(num), references={"drive": ref},
                                 machine_kind="lat100")
    plots.plot_result(result, tmp_path)
    ax_f, ax_m = figures["drive_forces.png"].axes
    (dashed,) = [ln for ln in ax_f.get_lines() if ln.get_linestyle() == "--"]
    assert dashed.get_label() == plots.LAT100_CLOSED_FORM_LABEL
    np.testing.assert_array_equal(dashed.get_ydata(), ref.fx)
    force = max(FZ, np.max(np.abs(num.fx)))
    assert ax_m.get_ylim() == pytest.approx((-1e-6 * force * A, 1e-6 * force * A))
    # an explicit (empty) reference argument wins over the result's
    figures.clear()
    plots.plot_result(result, tmp_path, {})
    assert not [ln for ln in figures["drive_forces.png"].axes[0].get_lines()
                if ln.get_linestyle() == "--"]


def test_reference_overlay_is_dashed_black():
    ref = make_test("sweep", ALPHA)
    num = make_test("sweep", ALPHA, method="grid")
    fig = plots.steady_figure(num, reference=ref)
    overlay = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "closed form"]
    assert len(overlay) == 1 and overlay[0].get_linestyle() == "--"
    assert overlay[0].get_color() == "k"
    np.testing.assert_array_equal(overlay[0].get_ydata(), ref.fy)


def test_stationary_figure_against_the_swept_input():
    """Issue 16: the shares are drawn against the swept input in the force plots' units
    (deg), with the theoretical slip on a top axis; a kappa sweep stays signed."""
    test = make_test("sweep", ALPHA)
    fig = plots.stationary_figure(test)
    stick, slide = fig.axes[0].get_lines()
    np.testing.assert_allclose(stick.get_xdata(), np.degrees(ALPHA))
    (top,) = fig.axes[0].child_axes
    assert "tan" in top.get_xlabel()
    np.testing.assert_array_equal(stick.get_ydata(), test.stationary_fraction)
    np.testing.assert_allclose(slide.get_ydata(), 1 - test.stationary_fraction)
    assert stick.get_label() == "stationary (adhesion)"
    assert slide.get_label() == "non-stationary (sliding)"
    # slip ratio: kappa itself, braking and driving apart (not folded onto |sigma|)
    kappa = np.linspace(-0.5, 1.0, 7)
    fig = plots.stationary_figure(make_test("drive", 0.0, kappa, swept=("slip_ratio",)))
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_xdata(), kappa)
    assert "kappa/(1+" in fig.axes[0].child_axes[0].get_xlabel()


# --------------------------------------------------------------------------- fields


def test_patch_and_profile_figures():
    fields, limit = make_fields(ALPHA[[3, 8]])
    fig = plots.profile_figure(fields, limit=limit)
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    np.testing.assert_allclose(lines["$e_y$"].get_xdata(), fields.x[-1] * 1e3)
    np.testing.assert_array_equal(lines["$e_y$"].get_ydata(), fields.ey[-1, 2] * 1e3)
    np.testing.assert_allclose(lines[r"friction limit $\pm\mu q_z/k$"].get_ydata(), limit * 1e3)
    spans = [p for p in fig.axes[0].patches if p.get_label() == "stick (adhesion)"]
    assert len(spans) == 1                                 # stick from the leading edge
    assert spans[0].get_x() + spans[0].get_width() == pytest.approx(A * 1e3)
    with pytest.raises(ValueError):
        plots.profile_figure(fields, limit=limit[:-1])

    fig = plots.patch_figure(fields, index=0)
    mesh = fig.axes[0].collections[0]
    np.testing.assert_allclose(np.asarray(mesh.get_array()).reshape(5, 30),
                               np.hypot(fields.ex[0], fields.ey[0]) * 1e3)


def test_stick_hatch_covers_the_stick_cells_edge_to_edge():
    """The hatch is drawn on the cell edges of the colour map: rows y = -4..4 mm in steps of
    2 mm have edges -5..5 mm, and the stick run of each row ends at the leading edge +a."""
    fields, _ = make_fields(ALPHA[[8]], n_x=30, n_y=5)
    fig = plots.patch_figure(fields, index=0)
    ax = fig.axes[0]
    (hatch,) = [c for c in ax.collections if c.get_hatch() == "///"]
    boxes = np.array([p.get_extents().extents for p in hatch.get_paths()])  # x0, y0, x1, y1
    dx = 2 * A / 30 * 1e3                                  # cell length [mm]
    first = int(np.argmax(fields.stick[0, 0]))             # first stick cell of each row
    assert np.all(fields.stick[0, :, first:]) and not np.any(fields.stick[0, :, :first])
    assert len(boxes) == 5                                 # one run per row
    np.testing.assert_allclose(boxes[:, 0], -A * 1e3 + first * dx)
    np.testing.assert_allclose(boxes[:, 2], A * 1e3)
    np.testing.assert_allclose(np.sort(boxes[:, 1]), [-5.0, -3.0, -1.0, 1.0, 3.0])
    np.testing.assert_allclose(np.sort(boxes[:, 3]), [-3.0, -1.0, 1.0, 3.0, 5.0])
    mesh = ax.collections[0]                               # the colour map, same edges
    corners = mesh.get_coordinates()
    assert corners[..., 1].min() == pytest.approx(-5.0) == boxes[:, 1].min()
    assert corners[..., 1].max() == pytest.approx(5.0) == boxes[:, 3].max()
    assert corners[..., 0].max() == pytest.approx(A * 1e3) == boxes[:, 2].max()
    # the outline is the stick/slip boundary: x = first stick cell's rear edge, all rows
    outline = [c for c in ax.collections if c not in (mesh, hatch)][0]
    segs = np.array(outline.get_segments())
    np.testing.assert_allclose(segs[:, :, 0], -A * 1e3 + first * dx)
    assert segs[:, :, 1].min() == pytest.approx(-5.0) and segs[:, :, 1].max() == pytest.approx(5.0)


def test_single_row_patch_is_a_profile_of_the_deflection():
    """The closed form has one row: the patch is drawn as |e| along x, stick shaded on
    cell edges, no fake y axis and no colour bar."""
    fields, limit = make_fields(ALPHA[[8]], n_x=30, n_y=1)
    assert fields.y.shape == (1, 1)
    fig = plots.patch_figure(fields, index=0, title="closed form")
    assert len(fig.axes) == 1                              # no colour bar
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    e = lines["deflection $|e|$"]
    np.testing.assert_allclose(e.get_xdata(), fields.x[0] * 1e3)
    np.testing.assert_allclose(e.get_ydata(), np.hypot(fields.ex[0, 0], fields.ey[0, 0]) * 1e3)
    np.testing.assert_allclose(lines[r"friction limit $\mu q_z/k$"].get_ydata(), limit * 1e3)
    (span,) = [p for p in ax.patches if p.get_label() == "stick (adhesion)"]
    first = int(np.argmax(fields.stick[0, 0]))
    x0 = span.get_path().get_extents(span.get_transform()).x0
    x0 = ax.transData.inverted().transform((x0, 0))[0]
    assert x0 == pytest.approx(-A * 1e3 + first * 2 * A / 30 * 1e3)
    assert ax.get_xlim() == pytest.approx((-A * 1e3, A * 1e3))
    assert "deflection" in ax.get_ylabel() and "[mm]" in ax.get_ylabel()
    assert "closed form" in ax.get_title() and "one row" in ax.get_title()


def test_slip_speed_map(tmp_path):
    x, y = np.linspace(-3e-3, 3e-3, 13), np.linspace(-9e-3, 9e-3, 19)
    vs = np.zeros((y.size, x.size, 2))
    vs[..., 1] = -1.0 - 10.0 * y[:, None]                 # LAT100-like: speed varies with y
    fig = plots.slip_speed_figure(x, y, vs, "disk")
    mesh = fig.axes[0].collections[0]
    assert np.max(mesh.get_array()) == pytest.approx(3.6 * 1.09)
    path = plots.plot_slip_speed_map(x, y, vs, tmp_path / "sub" / "vs.png", "disk")
    assert path.read_bytes().startswith(PNG)
    with pytest.raises(ValueError):
        plots.slip_speed_figure(x, y, vs[:, :-1])


def test_slip_speed_of_one_row_is_a_profile():
    """One row (closed form): |v_s| in km/h and its direction along x, no fake y axis.
    v_s = (0.3, -0.4) m/s everywhere: 0.5 m/s = 1.8 km/h at atan2(-0.4, 0.3) = -53.13 deg."""
    x = np.linspace(-3e-3, 3e-3, 7)
    vs = np.zeros((1, x.size, 2))
    vs[0, :, 0], vs[0, :, 1] = 0.3, -0.4
    fig = plots.slip_speed_figure(x, [0.0], vs, "cf")
    speed, direction = (ax.get_lines()[0] for ax in fig.axes)
    np.testing.assert_allclose(speed.get_xdata(), x * 1e3)
    np.testing.assert_allclose(speed.get_ydata(), 1.8)
    np.testing.assert_allclose(direction.get_ydata(), math.degrees(math.atan2(-0.4, 0.3)))
    assert len(fig.axes) == 2                       # no colour bar


# --------------------------------------------------------------------------- files


@pytest.mark.slow
def test_plot_result_writes_every_file(tmp_path, caplog):
    fields, _ = make_fields(ALPHA)
    steady = make_test("cornering A", ALPHA, method="grid", fields=fields)
    dist = np.linspace(0.0, 0.02, 41)
    alpha_t = np.radians(5.0) * (dist > 0.002)
    transient = make_test("step", alpha_t, kind=Kind.TRANSIENT, swept=(), distance=dist)
    nothing = make_test("flat", np.zeros(5))                # Fy = 0, t_p all NaN
    reference = {"cornering A": make_test("cornering A", ALPHA)}
    out = tmp_path / "a" / "b"
    with caplog.at_level("INFO", logger="treadsim.plots"):
        paths = plots.plot_result(make_result(steady, transient, nothing), out, reference)
    names = [p.name for p in paths]
    assert names == ["cornering_A_forces.png", "cornering_A_stationary.png",
                     "cornering_A_patch.png", "cornering_A_profile.png", "cornering_A_slip_speed.png",
                     "step_transient.png",
                     "flat_forces.png", "flat_stationary.png"]
    for p in paths:
        assert isinstance(p, Path) and p.parent == out
        assert p.stat().st_size > 1000 and p.read_bytes().startswith(PNG)
    assert sum("wrote" in r.getMessage() for r in caplog.records) == len(paths)

    fig = plots.transient_figure(transient)
    assert len(fig.axes) == 3 and "distance [mm]" in fig.axes[-1].get_xlabel()
    np.testing.assert_allclose(fig.axes[1].get_lines()[0].get_xdata(), dist * 1e3)
    np.testing.assert_array_equal(fig.axes[1].get_lines()[0].get_ydata(), transient.fy)


def test_overlay_plots_the_tests_of_each_file(tmp_path):
    """Two results sharing a steady test: one line per result, with its own data."""
    from treadsim.overlay import overlay_figure, plot_overlays
    stiff, soft = make_test("sweep", ALPHA), make_test("sweep", ALPHA)
    soft = dataclasses.replace(soft, fy=soft.fy * 0.9)
    fig = overlay_figure("sweep", [("rigid", stiff), ("elastic", soft)])
    lines = fig.axes[0].get_lines()
    assert [ln.get_label() for ln in lines] == ["rigid", "elastic"]
    np.testing.assert_allclose(lines[1].get_ydata(), stiff.fy * 0.9)
    np.testing.assert_allclose(lines[0].get_xdata(), np.degrees(ALPHA))
    paths = plot_overlays([make_result(stiff), make_result(soft)], tmp_path)
    assert [p.name for p in paths] == ["overlay_sweep.png"]
    assert paths[0].read_bytes().startswith(PNG)


def test_heat_figure_draws_temperatures_in_celsius_and_abrasion_in_mg_per_km():
    from treadsim.plots.heat import heat_figure

    n = ALPHA.size
    t_max = 300.0 + np.arange(n)           # K
    mass = 1e-6 * np.arange(n)             # kg/m -> 1000 mg/km per step
    test = make_test("alpha", ALPHA, flash_temperature_max=t_max,
                     flash_temperature_mean=t_max - 1.0, bulk_temperature=t_max - 2.0,
                     heat_to_rubber=np.ones(n), heat_to_surface=2.0 * np.ones(n),
                     abrasion_rate=mass / 1150.0, abrasion_mass_rate=mass)
    fig = heat_figure(test, "s")
    temperature, heat, abrasion = fig.axes[:3]
    np.testing.assert_allclose(temperature.lines[0].get_ydata(), t_max - 273.15)
    np.testing.assert_allclose(temperature.lines[2].get_ydata(), t_max - 2.0 - 273.15)
    np.testing.assert_allclose(heat.lines[1].get_ydata(), 2.0)
    np.testing.assert_allclose(abrasion.lines[0].get_ydata(), 1000.0 * np.arange(n))
    np.testing.assert_allclose(abrasion.lines[0].get_xdata(), np.degrees(ALPHA))
    assert abrasion.get_ylabel() == "abrasion [mg/km]"


def test_heat_figure_of_a_two_input_sweep_draws_one_curve_per_load():
    """A load x slip-angle grid stored load-major (3 loads, slip angles descending within
    each): one curve per load in each panel, against the slip angle in increasing order,
    holding that load's points only (the bug: one line through all points in storage
    order, zig-zagging between the loads)."""
    from treadsim.plots.heat import heat_figure

    loads = np.array([40.0, 65.0, 90.0])
    alpha = ALPHA[::-1]                                  # stored descending
    grid_load, grid_alpha = (a.ravel() for a in np.meshgrid(loads, alpha, indexing="ij"))
    n = grid_load.size
    t_max = 300.0 + grid_load + 10.0 * grid_alpha        # K
    test = make_test("grid", grid_alpha, load=grid_load, swept=("load", "slip_angle"),
                     flash_temperature_max=t_max, flash_temperature_mean=t_max - 1.0,
                     bulk_temperature=t_max - 2.0, heat_to_rubber=np.ones(n),
                     heat_to_surface=grid_load, abrasion_rate=1e-9 * grid_load)
    temperature, heat, abrasion = heat_figure(test, "s").axes[:3]
    assert len(temperature.lines) == 3 * 3 and len(heat.lines) == 3 * 2
    assert len(abrasion.lines) == 3
    for j, load in enumerate(loads):
        line = abrasion.lines[j]
        np.testing.assert_allclose(line.get_xdata(), np.degrees(ALPHA))   # increasing
        np.testing.assert_allclose(line.get_ydata(), 1e-9 * load * 1e12)  # mm^3/km
        flash = temperature.lines[3 * j]                 # series after series, per load
        np.testing.assert_allclose(flash.get_ydata(), 300.0 + load + 10.0 * ALPHA - 273.15)
        assert heat.lines[2 * j + 1].get_ydata().tolist() == [load] * ALPHA.size
    labels = [t.get_text() for t in abrasion.get_legend().get_texts()]
    assert labels == ["$F_z$ = 40 N", "$F_z$ = 65 N", "$F_z$ = 90 N"]


def test_overlaying_results_of_two_machines_warns(tmp_path, caplog):
    """A LAT100 result and a tyre's on one axis, without a word (new-user trial)."""
    import logging

    from treadsim.overlay import plot_overlays
    lab = dataclasses.replace(make_result(make_test("sweep", ALPHA)), machine_kind="lat100")
    road = make_result(make_test("sweep", ALPHA))                  # machine_kind "flat"
    with caplog.at_level(logging.WARNING):
        plot_overlays([lab, lab], tmp_path / "same")
    assert "different machines" not in caplog.text
    with caplog.at_level(logging.WARNING):
        plot_overlays([lab, road], tmp_path / "two")
    assert "overlaying results of different machines (flat, lat100)" in caplog.text
