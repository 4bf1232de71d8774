"""Figures of treadsim results, written as PNG files.

Only the object-oriented matplotlib API is used (:class:`matplotlib.figure.Figure` with a
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg`): no pyplot, no global state, so
the module is safe inside a library, in threads and on headless machines.

:func:`plot_result` writes every figure of a :class:`~treadsim.result.Result`; the
``*_figure`` functions build one :class:`~matplotlib.figure.Figure` each (for notebooks
and tests) and :func:`plot_slip_speed_map` draws a slip-speed map of the patch (seed
Fig. 25). Results are SI; figures show angles in deg, speeds in km/h, lengths in mm.
"""

from __future__ import annotations

import logging
import re
import tomllib
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Rectangle
from numpy.typing import ArrayLike, NDArray

from treadsim.closed_form import theoretical_slip
from treadsim.result import ContactFields, Result, TestResult

__all__ = [
    "plot_result",
    "plot_slip_speed_map",
    "steady_figure",
    "stationary_figure",
    "transient_figure",
    "patch_figure",
    "row_patch_figure",
    "profile_figure",
    "slip_speed_figure",
]

logger = logging.getLogger(__name__)

DPI = 150
"""Resolution of the written PNG files [dots per inch]."""

_DEG = 180.0 / np.pi
# input name -> (factor SI -> display, display unit, axis label, legend symbol)
_DISPLAY: dict[str, tuple[float, str, str, str]] = {
    "slip_angle": (_DEG, "deg", r"slip angle $\alpha$", r"$\alpha$"),
    "slip_ratio": (1.0, "-", r"slip ratio $\kappa$", r"$\kappa$"),
    "camber": (_DEG, "deg", r"camber angle $\gamma$", r"$\gamma$"),
    "speed": (3.6, "km/h", r"speed $V$", r"$V$"),
    "load": (1.0, "N", r"vertical load $F_z$", r"$F_z$"),
}
# output name -> (factor SI -> display, axis label)
_OUTPUTS: dict[str, tuple[float, str]] = {
    "fx": (1.0, r"$F_x$ [N]"),
    "fy": (1.0, r"$F_y$ [N]"),
    "mz": (1.0, r"$M_z$ [N m]"),
    "pneumatic_trail": (1e3, r"$t_p = -M_z/F_y$ [mm]"),
}
_PRIMARY_FORCE = {"slip_angle": "fy", "camber": "fy", "slip_ratio": "fx"}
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
"""Legend of the closed-form overlay on the LAT100: it uses the slip at the contact centre
and leaves out the disk curvature (which gives e.g. M_z != 0 at zero slip angle), so a gap
to the bristle result there is physics, not a solver error."""
_DOMINANCE = 0.1  # the other force is drawn too when its peak exceeds this share [-]
_REF = {"color": "k", "linestyle": "--", "linewidth": 1.2}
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
    return max((_peak(getattr(t, k)) for t in tests if t is not None
                for k in ("fx", "fy", "fz")), default=0.0)


def length_scale(test: TestResult, length: float | None = None) -> float:
    """Length scale [m] of ``test``: ``length`` (the contact half-length a) when given,
    else the half-length of its contact fields, else :data:`DEFAULT_LENGTH`."""
    if length is not None and length > 0:
        return float(length)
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


def machine_kind(scenario_text: str) -> str:
    """``machine.kind`` of a result's scenario text ("flat" when absent or unreadable)."""
    try:
        machine = tomllib.loads(scenario_text).get("machine", {})
    except tomllib.TOMLDecodeError:
        return "flat"
    kind = machine.get("kind", "flat") if isinstance(machine, dict) else "flat"
    return kind if isinstance(kind, str) else "flat"


def note_trail_gap(ax: Axes, *tests: TestResult) -> None:
    """Say on the axes that t_p has been left out near F_y = 0 (when it has, in any of
    ``tests``)."""
    if any(np.isnan(displayed_output(t, "pneumatic_trail")).sum()
           > np.isnan(np.asarray(t.pneumatic_trail, dtype=float)).sum() for t in tests):
        ax.text(0.99, 0.96, f"not drawn where $|F_y|$ < {TRAIL_MIN_SHARE:.0%} of its peak",
                transform=ax.transAxes, ha="right", va="top", fontsize="x-small",
                color="0.35")


def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=DPI)
    logger.info("wrote %s", path)
    return path


def _safe(name: str) -> str:
    """A file-name stem for a test name."""
    return re.sub(r"[^\w.-]+", "_", name).strip("_") or "test"


def _peak(a: ArrayLike) -> float:
    v = np.abs(np.asarray(a, dtype=np.float64))
    return float(np.max(v[np.isfinite(v)], initial=0.0))


def _edges(c: NDArray[np.float64], width: float = 1.0) -> NDArray[np.float64]:
    """Cell edges from cell centres (``width`` for a single cell)."""
    c = np.asarray(c, dtype=np.float64)
    if c.size == 1:
        return np.array([c[0] - width / 2, c[0] + width / 2])
    mid = (c[1:] + c[:-1]) / 2
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


def _map_figure(x: NDArray[np.float64], y: NDArray[np.float64]) -> Figure:
    """A figure sized for an equal-aspect map over the spans of x and y [any unit]."""
    xs, ys = max(float(np.ptp(x)), 1e-12), max(float(np.ptp(y)), 1e-12)
    scale = min(6.0 / xs, 4.5 / ys)
    size = (max(xs * scale, 1.5) + 2.4, max(ys * scale, 1.0) + 1.8)
    return Figure(figsize=size, layout="constrained")


def _swept(test: TestResult) -> tuple[str, ...]:
    """Swept inputs of a steady test; guessed from the data if none are recorded."""
    swept = tuple(s for s in test.swept if s in _DISPLAY)
    if swept:
        return swept
    varying = [n for n in _DISPLAY if test.n_points and np.ptp(getattr(test, n)) > 0]
    return (varying[0],) if varying else ("slip_angle",)


def _groups(test: TestResult, swept: tuple[str, ...],
            key: NDArray[np.float64] | None = None) -> list[tuple[str, NDArray[np.intp]]]:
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
            factor, unit, _, sym = _DISPLAY[name]
            parts.append(f"{sym} = {v * factor:g}" + ("" if unit == "-" else f" {unit}"))
        out.append((", ".join(parts), idx[np.argsort(key[idx], kind="stable")]))
    return out


def _legend(ax: Axes, outside: bool = False) -> None:
    """Legend inside at the best place, or right of the axes when crowded or asked."""
    n = len(ax.get_legend_handles_labels()[1])
    if outside or n > 4:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    else:
        ax.legend(loc="best", fontsize="small")


def _title(scenario: str, test: TestResult, extra: str = "") -> str:
    head = f"{scenario}: {test.name}" if scenario else test.name
    if test.status != "success":
        head += f" ({test.status})"
    return head + (f"\n{extra}" if extra else "")


def _matching(reference: TestResult | None, test: TestResult) -> TestResult | None:
    if reference is None or reference.n_points == test.n_points:
        return reference
    logger.warning("reference of test %r has %d points, not %d: not drawn", test.name,
                   reference.n_points, test.n_points)
    return None


def _force_names(test: TestResult, xname: str) -> list[str]:
    """Forces to draw: the one of the x input, both when it does not dominate."""
    peak = {k: _peak(getattr(test, k)) for k in ("fx", "fy")}
    primary = _PRIMARY_FORCE.get(xname) or max(peak, key=lambda k: peak[k])
    other = "fx" if primary == "fy" else "fy"
    return ["fx", "fy"] if peak[other] > _DOMINANCE * peak[primary] else [primary]


def _slip_magnitude(test: TestResult) -> NDArray[np.float64]:
    """Theoretical slip ``|(sigma_x, sigma_y)|`` [-]; NaN for a locked wheel."""
    sx, sy = theoretical_slip(test.slip_angle, test.slip_ratio)
    s = np.hypot(sx, sy)
    return np.where(np.isfinite(s), s, np.nan)


# --------------------------------------------------------------------------- figures


def steady_figure(test: TestResult, scenario_name: str = "",
                  reference: TestResult | None = None,
                  reference_label: str = CLOSED_FORM_LABEL,
                  length: float | None = None) -> Figure:
    """Force(s) [N], M_z [N m] and pneumatic trail [mm] of a steady test, stacked.

    The x axis is the last swept input (in display units); a two-input grid gives one
    curve per value of the first input. The force is F_y against slip or camber angle and
    F_x against slip ratio; the other force gets its own panel when its peak exceeds 10 %
    of the first (combined slip). ``reference`` (same points) is drawn dashed black and
    labelled ``reference_label``. Each panel spans at least its zero floor
    (:func:`zero_floor` of :func:`force_scale` and :func:`length_scale` with ``length``,
    the contact half-length [m]), so rounding noise shows as zero; the t_p panel is left
    out, with a note, when F_y = 0 at every point.
    """
    swept = _swept(test)
    xname = swept[-1]
    factor, unit, xlabel, _ = _DISPLAY[xname]
    reference = _matching(reference, test)
    force, size = force_scale(test, reference), length_scale(test, length)
    names = _force_names(test, xname) + ["mz"]
    trail_defined = any(np.isfinite(displayed_output(t, "pneumatic_trail")).any()
                        for t in (test, reference) if t is not None)
    if trail_defined:
        names.append("pneumatic_trail")
    fig = Figure(figsize=(7.0, 2.3 * len(names) + 0.7), layout="constrained")
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    groups = _groups(test, swept)
    ref_groups = _groups(reference, swept) if reference is not None else []
    bad = ~np.asarray(test.converged, dtype=bool)
    for ax, name in zip(axes, names, strict=True):
        scale, ylabel = _OUTPUTS[name]
        x, y = getattr(test, xname) * factor, displayed_output(test, name) * scale
        drawn = [y]
        for i, (label, idx) in enumerate(groups):
            ax.plot(x[idx], y[idx], "-o", ms=3, color=f"C{i % 10}", label=label or test.method)
        for j, (_, idx) in enumerate(ref_groups):
            ry = displayed_output(reference, name)[idx] * scale
            drawn.append(ry)
            ax.plot(getattr(reference, xname)[idx] * factor, ry,
                    label="_nolegend_" if j else reference_label, **_REF)
        if name == "pneumatic_trail":
            note_trail_gap(ax, test)
        if bad.any():
            ax.plot(x[bad], y[bad], "rx", ms=7, label="not converged")
        apply_min_span(ax, name, drawn, zero_floor(name, force, size) * scale)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.4)
    if not trail_defined:
        axes[-1].text(0.99, 0.04, r"$F_y$ = 0 at every point: $t_p = -M_z/F_y$ undefined, "
                      "not drawn", transform=axes[-1].transAxes, ha="right", va="bottom",
                      fontsize="small", color="0.35")
    _legend(axes[0])
    axes[-1].set_xlabel(f"{xlabel} [{unit}]")
    fig.suptitle(_title(scenario_name, test))
    return fig


def stationary_figure(test: TestResult, scenario_name: str = "",
                      reference: TestResult | None = None,
                      reference_label: str = CLOSED_FORM_LABEL) -> Figure:
    """Stationary (adhesion) and sliding shares against theoretical slip |sigma| (Figs. 19, 23).

    ``|sigma| = |(kappa, tan alpha)| / (1 + kappa)`` [-]. When it does not vary (a camber
    or speed sweep) the swept input is used as x axis instead. ``reference`` is drawn
    dashed black, labelled ``reference_label``.
    """
    swept = _swept(test)
    s, xlabel = _slip_magnitude(test), r"theoretical slip $|\sigma|$ [-]"
    finite = s[np.isfinite(s)]
    by_input = finite.size == 0 or np.ptp(finite) == 0
    reference = _matching(reference, test)
    if by_input:
        factor, unit, label, _ = _DISPLAY[swept[-1]]
        s, xlabel = getattr(test, swept[-1]) * factor, f"{label} [{unit}]"
        rs = getattr(reference, swept[-1]) * factor if reference is not None else None
    else:
        rs = _slip_magnitude(reference) if reference is not None else None
    fig = Figure(figsize=(9.0, 4.5), layout="constrained")
    ax = fig.subplots()
    groups = _groups(test, swept, key=np.nan_to_num(s, nan=np.inf))
    lam = np.asarray(test.stationary_fraction, dtype=np.float64)
    for i, (label, idx) in enumerate(groups):
        tail = f", {label}" if label else ""
        c_stick, c_slide = ("C2", "C3") if len(groups) == 1 else (f"C{i % 10}",) * 2
        ax.plot(s[idx], lam[idx], "-o", ms=3, color=c_stick, label="stationary (adhesion)" + tail)
        ax.plot(s[idx], 1.0 - lam[idx], ":^", ms=3, color=c_slide,
                label="non-stationary (sliding)" + tail)
    if reference is not None and rs is not None:
        rlam = np.asarray(reference.stationary_fraction, dtype=np.float64)
        for j, (_, idx) in enumerate(_groups(reference, swept, np.nan_to_num(rs, nan=np.inf))):
            ax.plot(rs[idx], rlam[idx], label="_nolegend_" if j else reference_label,
                    **_REF)
            ax.plot(rs[idx], 1.0 - rlam[idx], label="_nolegend_", **_REF)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("share of the loaded area [-]")
    ax.set_ylim(-0.04, 1.04)
    ax.grid(True, alpha=0.4)
    _legend(ax, outside=True)  # the two shares cross: no free corner
    fig.suptitle(_title(scenario_name, test))
    return fig


def transient_figure(test: TestResult, scenario_name: str = "",
                     reference: TestResult | None = None,
                     reference_label: str = CLOSED_FORM_LABEL,
                     length: float | None = None) -> Figure:
    """F_x, F_y [N] and M_z [N m] of a transient test against rolled distance [mm].

    Each panel spans at least its zero floor (see :func:`steady_figure`), so a force that
    is zero to rounding (F_x of a pure slip-angle step) is drawn flat, with a note.
    """
    if test.distance is None:
        raise ValueError(f"test {test.name!r} has no rolled distance")
    x = np.asarray(test.distance) * 1e3
    reference = _matching(reference, test)
    force, size = force_scale(test, reference), length_scale(test, length)
    fig = Figure(figsize=(7.0, 7.6), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for ax, name in zip(axes, ("fx", "fy", "mz"), strict=True):
        scale, ylabel = _OUTPUTS[name]
        drawn = [getattr(test, name) * scale]
        ax.plot(x, drawn[0], "-", color="C0", label=test.method)
        if reference is not None:
            drawn.append(getattr(reference, name) * scale)
            ax.plot(x, drawn[-1], label=reference_label, **_REF)
        apply_min_span(ax, name, drawn, zero_floor(name, force, size) * scale)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.4)
    _legend(axes[0])
    axes[-1].set_xlabel("rolled distance [mm]")
    fig.suptitle(_title(scenario_name, test))
    return fig


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """``(start, stop)`` index pairs of the runs of True in the 1-D ``mask``."""
    steps = np.diff(np.concatenate([[0], np.asarray(mask, dtype=np.int8), [0]]))
    return list(zip(np.flatnonzero(steps == 1).tolist(), np.flatnonzero(steps == -1).tolist(),
                    strict=True))


def stick_cells(xe: NDArray[np.float64], ye: NDArray[np.float64],
                stick: NDArray[np.bool_]) -> tuple[PatchCollection, LineCollection]:
    """Hatching and outline of the stick cells of a map with cell edges ``xe``, ``ye``.

    ``stick`` is (n_y, n_x). The hatching is one rectangle per run of stick cells along a
    row, from cell edge to cell edge (the edges of the colour map, so it reaches the
    patch boundary); the outline is the cell edges between stick and other cells.
    """
    rects = [Rectangle((xe[i0], ye[j]), xe[i1] - xe[i0], ye[j + 1] - ye[j])
             for j in range(stick.shape[0]) for i0, i1 in _runs(stick[j])]
    hatch = PatchCollection(rects, facecolor="none", edgecolor="white", hatch="///",
                            linewidth=0.0, label="stick (adhesion)")
    jj, ii = np.nonzero(stick[:, 1:] != stick[:, :-1])         # between columns i, i + 1
    segments = [((xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1])) for j, i in zip(jj, ii, strict=True)]
    jj, ii = np.nonzero(stick[1:, :] != stick[:-1, :])         # between rows j, j + 1
    segments += [((xe[i], ye[j + 1]), (xe[i + 1], ye[j + 1])) for j, i in zip(jj, ii, strict=True)]
    return hatch, LineCollection(segments, colors="white", linewidths=1.0)


def patch_figure(fields: ContactFields, index: int = -1, title: str = "") -> Figure:
    """Map of the deflection magnitude sqrt(ex^2 + ey^2) [mm] of point ``index``.

    x [mm] horizontal with the leading edge (+a) on the right, y [mm] vertical; cells
    without pressure are blank, stick cells hatched and outlined in white, cell by cell
    on the edges of the colour map. A single row (the closed form, uniform across the
    width) gives :func:`row_patch_figure` instead.
    """
    if np.asarray(fields.y[index]).size == 1:
        return row_patch_figure(fields, index, title)
    x, y = np.asarray(fields.x[index]) * 1e3, np.asarray(fields.y[index]) * 1e3
    mag = np.hypot(fields.ex[index], fields.ey[index]) * 1e3
    contact = np.asarray(fields.qz[index]) > 0
    stick = np.asarray(fields.stick[index], dtype=bool) & (contact if contact.any() else True)
    data = np.ma.masked_where(~contact, mag) if contact.any() else np.ma.asarray(mag)
    width = float(np.ptp(x)) / 10 if x.size > 1 else 1.0   # of a single cell [mm]
    xe, ye = _edges(x, width), _edges(y, width)
    fig = _map_figure(xe, ye)
    ax = fig.subplots()
    mesh = ax.pcolormesh(xe, ye, data, cmap="viridis", shading="flat")
    fig.colorbar(mesh, ax=ax, label="deflection $|e|$ [mm]")
    if stick.any():
        hatch, outline = stick_cells(xe, ye, stick)
        ax.add_collection(hatch, autolim=False)
        ax.add_collection(outline, autolim=False)
        fig.legend(handles=[Patch(facecolor="0.4", edgecolor="white", hatch="///",
                                  label="stick (adhesion)")],
                   loc="outside lower center", fontsize="small")
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]  (rolling direction, leading edge +a on the right)")
    ax.set_ylabel("y [mm]")
    ax.set_title(title or "contact patch")
    return fig


def row_patch_figure(fields: ContactFields, index: int = -1, title: str = "") -> Figure:
    """Deflection magnitude |e| [mm] along x [mm] of a single-row patch (the closed form).

    The row stands for the whole width (the closed form is uniform across it), so the
    patch is drawn as a profile: |e| against x with the stick cells shaded (from cell
    edge to cell edge) and the friction bound mu q_z / k dotted.
    """
    x = np.asarray(fields.x[index]) * 1e3
    mag = np.hypot(fields.ex[index, 0], fields.ey[index, 0]) * 1e3
    stick = np.asarray(fields.stick[index, 0], dtype=bool)
    limit = np.asarray(fields.limit[index, 0], dtype=np.float64) * 1e3
    edges = _edges(x, float(np.ptp(x)) / 10 if x.size > 1 else 1.0)
    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    ax = fig.subplots()
    for k, (i0, i1) in enumerate(_runs(stick)):
        ax.axvspan(edges[i0], edges[i1], color="C2", alpha=0.15, lw=0,
                   label="_nolegend_" if k else "stick (adhesion)")
    ax.plot(x, limit, ":", color="C3", lw=1.5, label=r"friction limit $\mu q_z/k$")
    ax.plot(x, mag, "-", color="C0", lw=2.0, label="deflection $|e|$")
    ax.set_xlim(edges[0], edges[-1])
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("x [mm]  (rolling direction, leading edge +a on the right)")
    ax.set_ylabel("deflection $|e|$ [mm]")
    ax.grid(True, alpha=0.4)
    ax.legend(loc="best", fontsize="small")
    note = "contact patch: one row, the same across the width"
    ax.set_title(f"{title}\n{note}" if title else note)
    return fig


def profile_figure(fields: ContactFields, index: int = -1, row: int | None = None,
                   limit: ArrayLike | None = None, title: str = "") -> Figure:
    """Deflections ey, ex and |e| [mm] along x [mm] of one row (default ``n_y // 2``).

    ``limit`` (n_x,) [m] is the friction bound of |e|, mu q_z / k, drawn as +- limit
    when given. Stick cells of the row are shaded.
    """
    x = np.asarray(fields.x[index]) * 1e3
    y = np.asarray(fields.y[index])
    j = y.shape[0] // 2 if row is None else row
    ex, ey = fields.ex[index, j] * 1e3, fields.ey[index, j] * 1e3
    stick = np.asarray(fields.stick[index, j], dtype=bool)
    fig = Figure(figsize=(7.0, 4.5), layout="constrained")
    ax = fig.subplots()
    edges = _edges(x, 1.0)
    labelled = False
    runs = np.diff(np.concatenate([[0], stick.astype(np.int8), [0]]))
    for start, stop in zip(np.flatnonzero(runs == 1), np.flatnonzero(runs == -1), strict=True):
        ax.axvspan(edges[start], edges[stop], color="C2", alpha=0.15, lw=0,
                   label="_nolegend_" if labelled else "stick (adhesion)")
        labelled = True
    ax.plot(x, np.hypot(ex, ey), "-", color="0.6", lw=3.0, alpha=0.6, label="$|e|$")
    ax.plot(x, ey, "-", color="C0", label="$e_y$")
    ax.plot(x, ex, "-", color="C1", label="$e_x$")
    if limit is not None:
        lim = np.asarray(limit, dtype=np.float64) * 1e3
        if lim.shape != x.shape:
            raise ValueError(f"limit has shape {lim.shape}, expected {x.shape}")
        ax.plot(x, lim, ":", color="C3", lw=1.5, label=r"friction limit $\pm\mu q_z/k$")
        ax.plot(x, -lim, ":", color="C3", lw=1.5, label="_nolegend_")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("x [mm]  (leading edge +a on the right)")
    ax.set_ylabel("deflection [mm]")
    ax.grid(True, alpha=0.4)
    ax.legend(loc="best", fontsize="small")
    row_text = f"deflection profile of row {j} (y = {y[j] * 1e3:g} mm)"
    ax.set_title(f"{title}\n{row_text}" if title else row_text)
    return fig


def slip_speed_figure(x: ArrayLike, y: ArrayLike, vs: ArrayLike, title: str = "") -> Figure:
    """Map of the slip speed |vs| [km/h] over the patch, arrows giving its direction.

    ``x`` (n_x,), ``y`` (n_y,) cell centres [m]; ``vs`` (n_y, n_x, 2) slip velocity [m/s].
    """
    xm, ym = np.asarray(x, dtype=np.float64) * 1e3, np.asarray(y, dtype=np.float64) * 1e3
    v = np.asarray(vs, dtype=np.float64)
    if v.shape != (ym.size, xm.size, 2):
        raise ValueError(f"vs has shape {v.shape}, expected {(ym.size, xm.size, 2)}")
    speed = np.hypot(v[..., 0], v[..., 1])
    if ym.size == 1:
        return _slip_speed_profile(xm, v[0], speed[0], title)
    width = float(np.ptp(xm)) / 10 if xm.size > 1 else 1.0   # of a single cell [mm]
    xe, ye = _edges(xm, width), _edges(ym, width)
    fig = _map_figure(xe, ye)
    ax = fig.subplots()
    mesh = ax.pcolormesh(xe, ye, speed * 3.6, cmap="magma",
                         shading="flat")
    fig.colorbar(mesh, ax=ax, label="slip speed $|v_s|$ [km/h]")
    sx, sy = -(-xm.size // 15), -(-ym.size // 15)       # at most 15 arrows a side
    step = [np.ptp(c) / max(c.size - 1, 1) * k for c, k in ((xm, sx), (ym, sy)) if c.size > 1]
    length = 0.8 * min(step) if step else 1.0             # arrow length [mm]
    safe = np.where(speed > 0, speed, 1.0)
    ax.quiver(xm[::sx], ym[::sy], (v[..., 0] / safe)[::sy, ::sx], (v[..., 1] / safe)[::sy, ::sx],
              color="cyan", pivot="mid", angles="xy", scale_units="xy", scale=1.0 / length,
              width=0.004)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(title or "slip speed")
    return fig


def _slip_speed_profile(xm: NDArray[np.float64], v: NDArray[np.float64],
                        speed: NDArray[np.float64], title: str) -> Figure:
    """One row (the same across the width): slip speed [km/h] and its direction
    ``atan2(v_y, v_x)`` [deg] along x [mm]; ``v`` (n_x, 2) [m/s], ``speed`` (n_x,)."""
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    ax_s, ax_d = fig.subplots(2, 1, sharex=True)
    ax_s.plot(xm, speed * 3.6, "-o", ms=3, color="C3")
    ax_s.set_ylabel("slip speed $|v_s|$ [km/h]")
    ax_s.set_ylim(bottom=0.0)
    moving = speed > 0
    ax_d.plot(xm[moving], np.degrees(np.arctan2(v[moving, 1], v[moving, 0])), "-o", ms=3,
              color="C0")
    ax_d.set_ylabel("direction of $v_s$ [deg]")
    ax_d.set_xlabel("x [mm]  (rolling direction, leading edge +a on the right)")
    for ax in (ax_s, ax_d):
        ax.grid(True, alpha=0.4)
    fig.suptitle(f"{title or 'slip speed'}\none row, the same across the width")
    return fig


# --------------------------------------------------------------------------- files


def plot_slip_speed_map(x: ArrayLike, y: ArrayLike, vs: ArrayLike, path: Path | str,
                        title: str = "") -> Path:
    """Write :func:`slip_speed_figure` to the PNG ``path`` (parents created); returns it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return _save(slip_speed_figure(x, y, vs, title), path)


def _field_limit(fields: ContactFields, index: int, row: int) -> NDArray[np.float64]:
    """The friction bound ``mu(0) q_z / k`` [m] of one row of point ``index``, (n_x,)."""
    return np.asarray(fields.limit[index, row], dtype=np.float64)


def _half_lengths(result: Result) -> dict[str, float]:
    """Contact half-length a [m] of each test at its largest load, from the result's
    scenario text; empty when the text no longer validates (the figures then fall back
    to :func:`length_scale`). Only the schema is checked: no solver check, no warnings."""
    from treadsim.errors import TreadsimError
    from treadsim.scenario_schema import Scenario

    if not result.scenario_text:
        return {}
    try:
        scenario = Scenario.model_validate(tomllib.loads(result.scenario_text))
        kb = scenario.tread.stiffness_per_length(scenario.contact.half_width)
        return {t.name: max(scenario.contact.half_length.at(float(f), kb) for f in t.load)
                for t in result.tests if t.n_points}
    except (TreadsimError, tomllib.TOMLDecodeError, ValueError, TypeError,
            AttributeError) as err:
        logger.info("contact half-length of %s unknown (%s): default length scale",
                    result.scenario_name, err)
        return {}


def plot_result(result: Result, out_dir: Path | str,
                reference: dict[str, TestResult] | None = None,
                field_index: int | None = None) -> list[Path]:
    """Write the PNG figures (dpi 150) of every test of ``result`` into ``out_dir``.

    Per steady test ``<test>_forces.png`` and ``<test>_stationary.png``; per transient
    test ``<test>_transient.png``; with contact fields also ``<test>_patch.png`` and
    ``<test>_profile.png`` and the slip-speed map ``<test>_slip_speed.png`` (seed
    Fig. 25) of point ``field_index`` (default: the point whose stationary share is
    nearest one half, where stick and slip both show). ``reference``
    maps test names to closed-form results of the same points, overlaid dashed black on
    tests not themselves closed-form, labelled by :func:`closed_form_label` of the
    scenario's machine (on the LAT100 it says that the disk curvature is left out). Tests
    without points are skipped with a warning.

    Returns:
        The paths written, in test order.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    label = closed_form_label(machine_kind(result.scenario_text))
    half_lengths = _half_lengths(result)
    for test in result.tests:
        if test.n_points == 0:
            logger.warning("test %r has no points: no figures", test.name)
            continue
        ref = (reference or {}).get(test.name) if test.method != "closed-form" else None
        stem, name = _safe(test.name), result.scenario_name
        size = half_lengths.get(test.name)
        if test.kind == "steady":
            paths.append(_save(steady_figure(test, name, ref, label, size),
                               out / f"{stem}_forces.png"))
            paths.append(_save(stationary_figure(test, name, ref, label),
                               out / f"{stem}_stationary.png"))
        elif test.kind == "transient" and test.distance is not None:
            paths.append(_save(transient_figure(test, name, ref, label, size),
                               out / f"{stem}_transient.png"))
        else:
            logger.warning("test %r (kind %s) has no rolled distance: no force figure",
                           test.name, test.kind)
        if test.fields is not None:
            f = test.fields
            index = field_index
            if index is None:
                index = (-1 if f.ex.shape[0] != test.n_points else
                         int(np.nanargmin(np.abs(test.stationary_fraction - 0.5))))
            point = range(test.n_points)[index]
            field_index_ = index if f.ex.shape[0] == test.n_points else -1
            head = _title(name, test, f"point {point}: alpha = {test.slip_angle[point] * _DEG:.3g}"
                          f" deg, kappa = {test.slip_ratio[point]:.3g}")
            paths.append(_save(patch_figure(f, field_index_, head), out / f"{stem}_patch.png"))
            row = f.y.shape[-1] // 2
            paths.append(_save(profile_figure(f, field_index_, row,
                                              _field_limit(f, field_index_, row), head),
                               out / f"{stem}_profile.png"))
            vs = np.stack([f.vsx[field_index_], f.vsy[field_index_]], axis=-1)
            paths.append(plot_slip_speed_map(f.x[field_index_], f.y[field_index_], vs,
                                             out / f"{stem}_slip_speed.png",
                                             f"{head}\nslip speed of the bristle bases"))
    return paths
