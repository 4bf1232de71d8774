"""What every figure of :mod:`treadsim.plots` shares: display units, scales, labels, saving.

Results are SI; figures show angles in deg, speeds in km/h, lengths in mm (the factors
are in :data:`DISPLAY` and :data:`OUTPUTS`). Values that are zero to rounding are drawn
as a flat zero on a span tied to the test's physical scale (:func:`zero_floor`,
:func:`apply_min_span`).
"""

from __future__ import annotations

import logging
import re
import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib import rcParams
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from numpy.typing import ArrayLike, NDArray

from treadsim.result import CHATTER_ALTERNATIONS, Result, Status, TestResult

logger = logging.getLogger(__name__)

DPI = 150
"""Resolution of the written PNG files [dots per inch]."""

DEG = 180.0 / np.pi
# input name -> (factor SI -> display, display unit, axis label, legend symbol)
DISPLAY: dict[str, tuple[float, str, str, str]] = {
    "slip_angle": (DEG, "deg", r"slip angle $\alpha$", r"$\alpha$"),
    "slip_ratio": (1.0, "-", r"slip ratio $\kappa$", r"$\kappa$"),
    "camber": (DEG, "deg", r"camber angle $\gamma$", r"$\gamma$"),
    "speed": (3.6, "km/h", r"speed $V$", r"$V$"),
    "load": (1.0, "N", r"vertical load $F_z$", r"$F_z$"),
}
# output name -> (factor SI -> display, axis label)
OUTPUTS: dict[str, tuple[float, str]] = {
    "fx": (1.0, r"$F_x$ [N]"),
    "fy": (1.0, r"$F_y$ [N]"),
    "mz": (1.0, r"$M_z$ [N m]"),
    "pneumatic_trail": (1e3, r"$t_p = -M_z/F_y$ [mm]"),
}
TRAIL_MIN_SHARE = 0.05
"""t_p = -M_z/F_y is drawn only where |F_y| >= this share of the test's peak |F_y| [-]:
near a zero of F_y the ratio is dominated by rounding and by the M_z offset (e.g. the
LAT100 disk spin's M_z at zero slip angle) and would swamp the axis."""
ZERO_SHARE = 1e-6
"""Values below this share of the test's physical scale are zero to rounding [-]: every
panel spans at least +- this share of its scale (:func:`zero_floor`), so rounding noise
(e.g. F_x ~ 1e-15 N of a pure side slip) is drawn as the flat zero it is, not as a signal;
t_p is not drawn where |F_y| is below it."""
DEFAULT_LENGTH = 0.01
"""Length scale [m] of a test whose contact half-length is unknown (no fields, none
given): between a Grosch wheel's 3.7 mm and a passenger tire's 70 mm; it only sets the
zero floor of moments and lengths, so it need be right within orders of magnitude."""
CLOSED_FORM_LABEL = "closed form"
LAT100_CLOSED_FORM_LABEL = "closed form (contact-centre slip, no disk curvature)"
LAT100_OFFSET_NOTE = "the disk's path curvature (turn slip), not in the closed form"
"""Said on a LAT100 force figure next to the bristle result's F_y and M_z at zero slip
angle: that offset is the curvature of the disk track, which the closed form leaves out."""
"""Legend of the closed-form overlay on the LAT100: it uses the slip at the contact centre
and leaves out the disk curvature (which gives e.g. M_z != 0 at zero slip angle), so a gap
to the bristle result there is physics, not a solver error."""
REFERENCE_STYLE = {"color": "k", "linestyle": "--", "linewidth": 1.2}
# output name -> (symbol, display unit) for the "= 0 to rounding" note
_SYMBOLS: dict[str, tuple[str, str]] = {
    "fx": ("$F_x$", "N"), "fy": ("$F_y$", "N"), "mz": ("$M_z$", "N m"),
    "pneumatic_trail": ("$t_p$", "mm"), "carcass_v": ("$v$", "mm"),
}


# --------------------------------------------------------------------------- helpers


def displayed_output(test: TestResult, name: str) -> NDArray[np.float64]:
    """``test.<name>`` for drawing: the pneumatic trail is NaN (a gap) where |F_y| is
    below :data:`TRAIL_MIN_SHARE` of its peak or is zero to rounding (below
    :data:`ZERO_SHARE` of :func:`force_scale`); other outputs unchanged."""
    values = np.asarray(getattr(test, name), dtype=float)
    if name != "pneumatic_trail":
        return values
    fy = np.abs(np.asarray(test.fy, dtype=float))
    peak = float(np.nanmax(fy)) if fy.size else 0.0
    threshold = max(TRAIL_MIN_SHARE * peak, zero_floor("fy", force_scale(test), 0.0))
    return np.where(fy >= threshold, values, np.nan)


def force_scale(*tests: TestResult | None) -> float:
    """Physical force scale [N] of ``tests``: the largest |F_x|, |F_y| or F_z of any point
    (about mu F_z); ``None`` entries are skipped."""
    return max((peak_magnitude(getattr(t, k)) for t in tests if t is not None
                for k in ("fx", "fy", "fz")), default=0.0)


def length_scale(test: TestResult, length: float | None = None) -> float:
    """Length scale [m] of ``test``: ``length`` (the contact half-length a) when given,
    else the largest ``test.half_length``, else the half-length of its contact fields,
    else :data:`DEFAULT_LENGTH`."""
    if length is not None and length > 0:
        return float(length)
    if test.half_length is not None and np.size(test.half_length):
        largest = float(np.nanmax(test.half_length))
        if largest > 0:
            return largest
    f = test.fields
    if f is not None and np.size(f.x):
        x = np.asarray(f.x, dtype=np.float64)
        if x.shape[-1] > 1:
            cell = float(np.max(np.ptp(x, axis=-1))) / (x.shape[-1] - 1)
            return float(np.max(np.abs(x))) + cell / 2
    return DEFAULT_LENGTH


def zero_floor(name: str, force: float, length: float) -> float:
    """Below this magnitude [SI] output ``name`` is zero to rounding: :data:`ZERO_SHARE`
    of ``force`` [N] for forces, of ``force * length`` [N m] for M_z, of ``length`` [m]
    for the pneumatic trail and the carcass shift."""
    if name in ("fx", "fy"):
        return ZERO_SHARE * force
    if name == "mz":
        return ZERO_SHARE * force * length
    return ZERO_SHARE * length


def apply_min_span(ax: Axes, name: str, values: Sequence[ArrayLike], floor: float) -> None:
    """Give ``ax`` a y span of at least ``floor`` [display units] either side of its data.

    ``values`` are the arrays drawn on ``ax`` (display units, NaN ignored). When all of
    them are within ``floor`` of zero the axis spans +-``floor`` with the flat zero line
    in the middle and a note says so; when they vary by less than ``floor`` about a
    non-zero level the axis spans ``floor`` either side of it. Otherwise nothing changes.
    """
    flat = [np.asarray(v, dtype=np.float64).ravel() for v in values]
    data = np.concatenate(flat) if flat else np.empty(0)
    data = data[np.isfinite(data)]
    if data.size == 0 or not floor > 0:
        return
    lo, hi = float(data.min()), float(data.max())
    peak = max(abs(lo), abs(hi))
    if peak < floor:
        ax.set_ylim(-floor, floor)
        symbol, unit = _SYMBOLS.get(name, (name, ""))
        size = "exactly" if peak == 0 else rf"to rounding, |{symbol}| $\leq$ {peak:.2g} {unit}"
        ax.text(0.01, 0.96, f"{symbol} = 0 ({size})", transform=ax.transAxes, ha="left",
                va="top", fontsize="small", color="0.35")
    elif hi - lo < floor:
        mid = (lo + hi) / 2
        ax.set_ylim(mid - floor, mid + floor)


def closed_form_label(machine_kind: str) -> str:
    """Legend of the closed-form overlay on ``machine_kind`` ("flat" or "lat100")."""
    return LAT100_CLOSED_FORM_LABEL if machine_kind == "lat100" else CLOSED_FORM_LABEL



def machine_kind(result: Result) -> str:
    """``machine.kind`` of the scenario of ``result`` ("flat" unless it is "lat100")."""
    return "lat100" if result.machine_kind == "lat100" else "flat"


def note_trail_gap(ax: Axes, *tests: TestResult) -> None:
    """Say on the axes that t_p has been left out near F_y = 0 (when it has, in any of
    ``tests``)."""
    if any(np.isnan(displayed_output(t, "pneumatic_trail")).sum()
           > np.isnan(np.asarray(t.pneumatic_trail, dtype=float)).sum() for t in tests):
        ax.text(0.99, 0.96, f"not drawn where $|F_y|$ < {TRAIL_MIN_SHARE:.0%} of its peak",
                transform=ax.transAxes, ha="right", va="top", fontsize="x-small",
                color="0.35")


def save_figure(fig: Figure, path: Path) -> Path:
    """Write ``fig`` to the PNG ``path`` at :data:`DPI` (logged at INFO); returns ``path``."""
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=DPI)
    logger.info("wrote %s", path)
    return path


def file_stem(name: str, default: str = "test") -> str:
    """A file-name stem for a test name (``default`` when nothing of it is usable)."""
    return re.sub(r"[^\w.-]+", "_", name).strip("_") or default


def peak_magnitude(a: ArrayLike) -> float:
    """Largest finite |a| (0 when there is none)."""
    v = np.abs(np.asarray(a, dtype=np.float64))
    return float(np.max(v[np.isfinite(v)], initial=0.0))


def cell_edges(c: NDArray[np.float64], width: float = 1.0) -> NDArray[np.float64]:
    """Cell edges from cell centres (``width`` for a single cell)."""
    c = np.asarray(c, dtype=np.float64)
    if c.size == 1:
        return np.array([c[0] - width / 2, c[0] + width / 2])
    mid = (c[1:] + c[:-1]) / 2
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


def swept_inputs(test: TestResult) -> tuple[str, ...]:
    """Swept inputs of a steady test; guessed from the data if none are recorded."""
    swept = tuple(s for s in test.swept if s in DISPLAY)
    if swept:
        return swept
    varying = [n for n in DISPLAY if test.n_points and np.ptp(getattr(test, n)) > 0]
    return (varying[0],) if varying else ("slip_angle",)


def sweep_groups(test: TestResult, swept: tuple[str, ...],
                 key: NDArray[np.float64] | None = None
                 ) -> list[tuple[str, NDArray[np.intp]]]:
    """One ``(legend label, point indices)`` per curve, indices sorted by ``key``.

    Curves are the distinct values of ``swept[:-1]`` (empty label for a single sweep);
    ``key`` defaults to the x input ``swept[-1]``.
    """
    key = getattr(test, swept[-1]) if key is None else key
    if len(swept) == 1:
        rows = [(np.arange(test.n_points), ())]
    else:
        values = np.column_stack([getattr(test, s) for s in swept[:-1]])
        rows = [(np.flatnonzero(np.all(values == u, axis=1)), tuple(u))
                for u in np.unique(values, axis=0)]
    out = []
    for idx, vals in rows:
        parts = []
        for name, v in zip(swept[:-1], vals, strict=True):
            factor, unit, _, sym = DISPLAY[name]
            parts.append(f"{sym} = {v * factor:g}" + ("" if unit == "-" else f" {unit}"))
        out.append((", ".join(parts), idx[np.argsort(key[idx], kind="stable")]))
    return out


def fitted_title(title: str, fig: Figure, size_pt: float | None = None) -> str:
    """``title`` with each line wrapped to the width of ``fig`` (a title longer than a
    narrow map, e.g. of a Grosch wheel's contact 7.4 x 18 mm, was cut off at both sides),
    for a font of ``size_pt`` [pt] (default: the figure title's, ``fig.suptitle``); a
    character is taken as 0.6 of the font size wide, a little more than most of DejaVu
    Sans's; a word longer than a line is broken."""
    if size_pt is None:
        size_pt = FontProperties(size=rcParams["figure.titlesize"]).get_size_in_points()
    chars = max(16, int(0.9 * fig.get_figwidth() * 72.0 / (0.6 * size_pt)))
    lines = []
    for line in title.split("\n"):
        # "V = 3.7 km/h" stays on one line: no break around " = " or before a unit
        kept = _NUMBER_UNIT.sub("\\1\u00a0", line.replace(" = ", "\u00a0=\u00a0"))
        wrapped = textwrap.fill(kept, chars, break_on_hyphens=False, break_long_words=True)
        lines.append((wrapped or kept).replace("\u00a0", " "))
    return "\n".join(lines)


_NUMBER_UNIT = re.compile(r"(\d) (?=[A-Za-z\u00b0])")


LEGEND_LINE_CHARS = 30
"""Longest line of a legend entry beside the axes (a longer label is wrapped): the
closed form's label on the LAT100 (53 characters) had taken half a figure's width."""


def place_legend(ax: Axes, outside: bool = False) -> None:
    """Legend inside at the best place, or right of the axes when crowded or asked."""
    handles, labels = ax.get_legend_handles_labels()
    if outside or len(labels) > 4:      # beside the axes: long labels on two lines or more
        ax.legend(handles, [textwrap.fill(label, LEGEND_LINE_CHARS) for label in labels],
                  loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    else:
        ax.legend(loc="best", fontsize="small")


def figure_title(scenario: str, test: TestResult, extra: str = "") -> str:
    """``"<scenario>: <test>"`` with a status other than success and an ``extra`` line;
    an ill-posed test's says that its forces depend on the grid."""
    head = f"{scenario}: {test.name}" if scenario else test.name
    conditions = conditions_text(test)
    if conditions:
        head += f" ({conditions})"
    if test.status == Status.ILL_POSED:
        head += f" ({ILL_POSED_NOTE})"
    elif test.status != "success":
        head += f" ({test.status})"
    return head + (f"\n{extra}" if extra else "")


def _span(values: ArrayLike, factor: float, unit: str, symbol: str) -> str:
    """``"V = 3.7 km/h"`` for one value, ``"V = 1..5 km/h"`` for a swept one."""
    v = np.asarray(values, dtype=np.float64) * factor
    v = v[np.isfinite(v)]
    if v.size == 0:
        return ""
    lo, hi = float(v.min()), float(v.max())
    if np.isclose(lo, hi, rtol=1e-9, atol=0.0):
        return f"{symbol} = {title_number(lo)} {unit}"
    return f"{symbol} = {title_number(lo)}..{title_number(hi)} {unit}"


def title_number(x: float) -> str:
    """``x`` to 3 significant digits without an exponent from 1e-3 to 1e6 (a tire's load
    ``4000``, not ``4e+03``; ``3.7``, ``65``), with one outside."""
    if x == 0 or not 1e-3 <= abs(x) < 1e6:
        return f"{x:.3g}"
    return np.format_float_positional(x, precision=3, unique=False, fractional=False,
                                      trim="-")


def conditions_text(test: TestResult) -> str:
    """The speed and load of ``test`` for a title: ``"V = 3.7 km/h, F_z = 65 N"`` (a
    range where they vary); ``""`` without points."""
    if test.n_points == 0:
        return ""
    parts = [_span(test.speed, 3.6, "km/h", "V"), _span(test.load, 1.0, "N", "F_z")]
    return ", ".join(p for p in parts if p)


ILL_POSED_MARK = "ILL-POSED"
"""Drawn across the axes of an ill-posed test (:func:`mark_ill_posed`)."""
ILL_POSED_NOTE = "ill-posed: chatter, forces depend on the grid"
"""The title's status note of an ill-posed test."""
CHATTER_STYLE = {"marker": "s", "ms": 7, "mfc": "none", "mec": "red", "linestyle": "none"}
"""Marker of the points whose bristles chatter (``TestResult.chatter``)."""


def mark_ill_posed(ax: Axes, test: TestResult) -> bool:
    """Write :data:`ILL_POSED_MARK` in red diagonally across ``ax`` when ``test``'s status
    is ill-posed (also when read back from a file); whether it did."""
    if test.status != Status.ILL_POSED:
        return False
    ax.text(0.5, 0.5, ILL_POSED_MARK, transform=ax.transAxes, ha="center", va="center",
            rotation=30, fontsize=28, fontweight="bold", color="red", alpha=0.35,
            zorder=0)
    return True


def chattering_points(test: TestResult) -> NDArray[np.bool_]:
    """Per point, whether its bristles chatter (more than
    :data:`~treadsim.result.CHATTER_ALTERNATIONS` stick/slip changes along a row); all
    False when the test has no ``chatter`` series."""
    if test.chatter is None or np.size(test.chatter) != test.n_points:
        return np.zeros(test.n_points, dtype=bool)
    return np.asarray(test.chatter) > CHATTER_ALTERNATIONS


