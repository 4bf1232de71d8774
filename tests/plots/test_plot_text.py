"""Text that fits its figure: the title of a narrow contact-patch map is wrapped, the top
axis of theoretical slip has no labels running into each other."""

import math

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from treadsim.plots.common import fitted_title
from treadsim.plots.curves import SpacedLocator

TITLE = ("lat100-compound-A: alpha-sweep (V = 3.7 km/h, F_z = 65 N)\n"
         "point 60: alpha = 30 deg, kappa = 0")


def test_a_long_title_is_wrapped_to_a_narrow_figure_and_keeps_every_word():
    # 4.4 in at a 12 pt title: 0.9 * 4.4 * 72 / (0.6 * 12) = 39 characters a line
    fig = Figure(figsize=(4.4, 6.0))
    lines = fitted_title(TITLE, fig, size_pt=12.0).split("\n")
    assert lines == ["lat100-compound-A: alpha-sweep", "(V = 3.7 km/h, F_z = 65 N)",
                     "point 60: alpha = 30 deg, kappa = 0"]
    assert all(len(line) <= 39 for line in lines)
    assert " ".join(lines).split() == TITLE.split()
    # a wide figure keeps the title's own lines
    assert fitted_title(TITLE, Figure(figsize=(10.0, 6.0)), size_pt=12.0) == TITLE


def test_ticks_of_tan_alpha_closer_than_the_gap_in_alpha_are_dropped(monkeypatch):
    # the candidates 0, 0.25, .., 1.75 (given here, not matplotlib's choice); alpha from 0
    # to 60 deg, gap 8 % of it = 4.8 deg; the tan ticks 0, 0.25, .., 1.75 lie
    # at atan(.) = 0, 14.0, 26.6, 36.9, 45.0, 51.3, 56.3, 60.3 deg: 1.5 is 5.0 deg after
    # 1.25, kept; 1.75 then 4.0 deg after 1.5, dropped
    monkeypatch.setattr(MaxNLocator, "tick_values",
                        lambda self, vmin, vmax: np.arange(8) * 0.25)
    fig = Figure()
    ax = fig.subplots()
    ax.set_xlim(0.0, 60.0)
    locator = SpacedLocator(ax, lambda s: np.degrees(np.arctan(s)), gap=0.08)
    ticks = locator.tick_values(0.0, math.tan(math.radians(60.0)))
    at = np.degrees(np.arctan(ticks))
    assert np.all(np.diff(at) >= 4.8)
    assert list(ticks) == [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5]


def test_ticks_out_of_view_do_not_push_out_ticks_in_view(monkeypatch):
    # a view of sigma from -1.3 to 1.3 (alpha -52 .. 52 deg): the candidate -1.4 lies out
    # of view; kept first, it would drop -1.2 (6.1 deg after it, of a 104 deg span: gap
    # 8.3 deg); without it -1.2 is the first tick
    monkeypatch.setattr(MaxNLocator, "tick_values",
                        lambda self, vmin, vmax: np.round(np.arange(-1.4, 1.41, 0.2), 10))
    fig = Figure()
    ax = fig.subplots()
    ax.set_xlim(-52.43, 52.43)
    locator = SpacedLocator(ax, lambda s: np.degrees(np.arctan(s)), gap=0.08)
    ticks = locator.tick_values(-1.3, 1.3)
    assert ticks[0] == -1.2 and ticks.max() <= 1.3


def test_a_word_longer_than_a_line_is_broken():
    fig = Figure(figsize=(3.0, 4.0))     # 0.9 * 3 * 72 / (0.6 * 12) = 27 characters
    name = "x" * 40
    lines = fitted_title(name, fig, size_pt=12.0).split("\n")
    assert lines == ["x" * 27, "x" * 13]


def test_the_overlay_title_of_many_files_stays_inside_its_figure():
    """Four curves' names ran past both edges of the overlay's title (new-user trial);
    rendered, every line of the wrapped title lies within the figure and the names all
    remain."""
    import dataclasses

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from tests.io.test_plots import ALPHA, make_test
    from treadsim.overlay import overlay_figure

    test = make_test("alpha-sweep", ALPHA)
    names = ["lat100-compound-A", "lat100-compound-A-elastic", "lat100-compound-A-thermal",
             "lat100-compound-A-dynamic-length"]
    fig = overlay_figure("alpha-sweep", [(n, dataclasses.replace(test)) for n in names])
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    title = fig._suptitle
    box = title.get_window_extent(renderer)
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width
    assert all(n in title.get_text().replace("\n", " ") for n in names)


def test_title_numbers_have_no_exponent_in_the_usual_range():
    from treadsim.plots.common import title_number

    assert [title_number(x) for x in (4000.0, 3.7, 65.0, 115.0, 0.00123, 12345.6)] == [
        "4000", "3.7", "65", "115", "0.00123", "12300"]
    assert title_number(0.0) == "0" and title_number(2.5e6) == "2.5e+06"
    assert title_number(1e-7) == "1e-07"
