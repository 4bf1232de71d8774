"""Force curves of a test: a steady sweep, its stationary share, a transient.

Each function builds one :class:`~matplotlib.figure.Figure`; :func:`steady_figure` and
:func:`stationary_figure` draw a steady test against its swept input (or the
theoretical slip), :func:`transient_figure` a transient against the rolled distance. A
closed-form ``reference`` of the same points is drawn dashed black. An ill-posed test
(status ``ill-posed``: its bristles chatter) has "ILL-POSED" across every panel and its
title says so; a steady test's chattering points are circled in red squares.
"""

from __future__ import annotations

import logging

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from numpy.typing import NDArray

from treadsim.result import TestResult

from .common import (
    CHATTER_STYLE,
    CLOSED_FORM_LABEL,
    DISPLAY,
    LAT100_CLOSED_FORM_LABEL,
    LAT100_OFFSET_NOTE,
    OUTPUTS,
    REFERENCE_STYLE,
    apply_min_span,
    chattering_points,
    displayed_output,
    figure_title,
    force_scale,
    length_scale,
    mark_ill_posed,
    note_trail_gap,
    peak_magnitude,
    place_legend,
    sweep_groups,
    swept_inputs,
    zero_floor,
)

__all__ = ["steady_figure", "stationary_figure", "transient_figure"]

logger = logging.getLogger(__name__)

_PRIMARY_FORCE = {"slip_angle": "fy", "camber": "fy", "slip_ratio": "fx"}
_DOMINANCE = 0.1  # the other force is drawn too when its peak exceeds this share [-]


def _matching(reference: TestResult | None, test: TestResult) -> TestResult | None:
    """``reference`` if it has the points of ``test`` (or is None), else None, warned."""
    if reference is None or reference.n_points == test.n_points:
        return reference
    logger.warning("reference of test %r has %d points, not %d: not drawn", test.name,
                   reference.n_points, test.n_points)
    return None


def _force_names(test: TestResult, xname: str) -> list[str]:
    """Forces to draw: the one of the x input, both when it does not dominate."""
    peak = {k: peak_magnitude(getattr(test, k)) for k in ("fx", "fy")}
    primary = _PRIMARY_FORCE.get(xname) or max(peak, key=lambda k: peak[k])
    other = "fx" if primary == "fy" else "fy"
    return ["fx", "fy"] if peak[other] > _DOMINANCE * peak[primary] else [primary]


def _reference_style(label: str, j: int, n_groups: int) -> dict[str, object]:
    """Style and legend of the closed-form curve of group ``j``: dashed black for a single
    curve; for several (a load sweep) dashed in the group's colour without a legend entry
    of its own (the colour names the group, :func:`_legend_reference` the line style;
    five entries "closed form ..., F_z = 35 N" .. had squeezed the panels to a third)."""
    if n_groups == 1:
        return {"label": label, **REFERENCE_STYLE}
    return {**REFERENCE_STYLE, "color": f"C{j % 10}", "label": "_nolegend_"}


def _legend_reference(ax, label: str, n_groups: int) -> None:
    """One legend entry, dashed grey, for the reference curves of several groups."""
    if n_groups > 1:
        ax.plot([], [], **{**REFERENCE_STYLE, "color": "0.4", "label": label})


def zero_angle_values(test: TestResult, name: str, xname: str) -> NDArray[np.float64]:
    """``test.<name>`` at the points with zero slip angle (and zero slip ratio) of a slip
    angle sweep; empty when there are none."""
    if xname != "slip_angle":
        return np.empty(0)
    at = (np.asarray(test.slip_angle) == 0.0) & (np.asarray(test.slip_ratio) == 0.0)
    return np.asarray(getattr(test, name), dtype=np.float64)[at]


def _note_disk_offset(ax, test: TestResult, name: str, xname: str) -> None:
    """On a LAT100 figure: the F_y or M_z of ``test`` at zero slip angle, and that it is
    the disk's path curvature (:data:`~.common.LAT100_OFFSET_NOTE`)."""
    values = zero_angle_values(test, name, xname)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return
    symbol, unit = ("$F_y$", "N") if name == "fy" else ("$M_z$", "N m")
    lo, hi = float(values.min()), float(values.max())
    value = f"{lo:.3g} {unit}" if lo == hi else f"{lo:.3g} .. {hi:.3g} {unit}"
    # lower right, on two lines: F_y rises from the lower left, M_z has its minimum at
    # small angles; in one line at the lower left the note ran through both and past a
    # narrow panel's edge
    ax.annotate(rf"{symbol}($\alpha$ = 0) = {value}:" + "\n" + LAT100_OFFSET_NOTE,
                xy=(0.99, 0.03), xycoords="axes fraction", ha="right", va="bottom",
                fontsize="x-small", color="C3")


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
    swept = swept_inputs(test)
    xname = swept[-1]
    factor, unit, xlabel, _ = DISPLAY[xname]
    reference = _matching(reference, test)
    force, size = force_scale(test, reference), length_scale(test, length)
    names = _force_names(test, xname) + ["mz"]
    trail_defined = any(np.isfinite(displayed_output(t, "pneumatic_trail")).any()
                        for t in (test, reference) if t is not None)
    if trail_defined:
        names.append("pneumatic_trail")
    fig = Figure(figsize=(7.0, 2.3 * len(names) + 0.7), layout="constrained")
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    groups = sweep_groups(test, swept)
    ref_groups = sweep_groups(reference, swept) if reference is not None else []
    bad = ~np.asarray(test.converged, dtype=bool)
    chatter = chattering_points(test)
    for ax, name in zip(axes, names, strict=True):
        scale, ylabel = OUTPUTS[name]
        x, y = getattr(test, xname) * factor, displayed_output(test, name) * scale
        drawn = [y]
        for i, (label, idx) in enumerate(groups):
            ax.plot(x[idx], y[idx], "-o", ms=3, color=f"C{i % 10}", label=label or test.method)
        for j, (_, idx) in enumerate(ref_groups):
            ry = displayed_output(reference, name)[idx] * scale
            drawn.append(ry)
            ax.plot(getattr(reference, xname)[idx] * factor, ry,
                    **_reference_style(reference_label, j, len(ref_groups)))
        _legend_reference(ax, reference_label, len(ref_groups))
        if name == "pneumatic_trail":
            note_trail_gap(ax, test)
        if reference_label == LAT100_CLOSED_FORM_LABEL and name in ("fy", "mz"):
            _note_disk_offset(ax, test, name, xname)
        if bad.any():
            ax.plot(x[bad], y[bad], "rx", ms=7, label="not converged")
        if chatter.any():
            ax.plot(x[chatter], y[chatter], label="chatter (ill-posed)", **CHATTER_STYLE)
        mark_ill_posed(ax, test)
        apply_min_span(ax, name, drawn, zero_floor(name, force, size) * scale)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.4)
    if not trail_defined:
        axes[-1].text(0.99, 0.04, r"$F_y$ = 0 at every point: $t_p = -M_z/F_y$ undefined, "
                      "not drawn", transform=axes[-1].transAxes, ha="right", va="bottom",
                      fontsize="small", color="0.35")
    place_legend(axes[0])
    axes[-1].set_xlabel(f"{xlabel} [{unit}]")
    fig.suptitle(figure_title(scenario_name, test))
    return fig


def stationary_figure(test: TestResult, scenario_name: str = "",
                      reference: TestResult | None = None,
                      reference_label: str = CLOSED_FORM_LABEL) -> Figure:
    """Stationary (adhesion) and sliding shares, and the frictional power, against the
    swept input (Figs. 19, 23).

    The x axis is that of :func:`steady_figure` (the last swept input in display units:
    slip angle in deg, slip ratio signed, so braking and driving stay apart); a pure
    slip-angle or slip-ratio sweep also gets the theoretical slip ``sigma`` on a top axis
    (``tan(alpha)``, ``kappa / (1 + kappa)``). Top panel: the shares [-]; bottom panel:
    the frictional power [W]. ``reference`` is drawn dashed, labelled ``reference_label``.
    """
    swept = swept_inputs(test)
    xname = swept[-1]
    factor, unit, label, _ = DISPLAY[xname]
    xlabel = f"{label} [{unit}]"
    s = np.asarray(getattr(test, xname), dtype=np.float64) * factor
    reference = _matching(reference, test)
    rs = (np.asarray(getattr(reference, xname), dtype=np.float64) * factor
          if reference is not None else None)
    fig = Figure(figsize=(9.0, 6.8), layout="constrained")
    ax, ax_p = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    groups = sweep_groups(test, swept)
    lam = np.asarray(test.stationary_fraction, dtype=np.float64)
    power = np.asarray(test.frictional_power, dtype=np.float64)
    single = len(groups) == 1
    for i, (glabel, idx) in enumerate(groups):
        # one curve: green and red, each labelled; several: the colour names the group
        # (one entry each) and the line style the share (two entries in grey)
        c_stick, c_slide = ("C2", "C3") if single else (f"C{i % 10}",) * 2
        ax.plot(s[idx], lam[idx], "-o", ms=3, color=c_stick,
                label="stationary (adhesion)" if single else glabel)
        ax.plot(s[idx], 1.0 - lam[idx], ":^", ms=3, color=c_slide,
                label="non-stationary (sliding)" if single else "_nolegend_")
        ax_p.plot(s[idx], power[idx], "-o", ms=3, color=f"C{i % 10}",
                  label=(glabel or test.method))
    if not single:
        ax.plot([], [], "-o", ms=3, color="0.4", label="stationary (adhesion)")
        ax.plot([], [], ":^", ms=3, color="0.4", label="non-stationary (sliding)")
    if reference is not None and rs is not None:
        rlam = np.asarray(reference.stationary_fraction, dtype=np.float64)
        rpow = np.asarray(reference.frictional_power, dtype=np.float64)
        ref_groups = sweep_groups(reference, swept)
        for j, (_, idx) in enumerate(ref_groups):
            style = _reference_style(reference_label, j, len(ref_groups))
            ax.plot(rs[idx], rlam[idx], **style)
            ax.plot(rs[idx], 1.0 - rlam[idx], **{**style, "label": "_nolegend_"})
            if np.isfinite(rpow[idx]).any():
                ax_p.plot(rs[idx], rpow[idx], **style)
        _legend_reference(ax, reference_label, len(ref_groups))
        if np.isfinite(rpow).any():
            _legend_reference(ax_p, reference_label, len(ref_groups))
    for a in (ax, ax_p):
        mark_ill_posed(a, test)
        a.grid(True, alpha=0.4)
    _theoretical_slip_axis(ax, test, swept)
    ax.set_ylabel("share of the loaded area [-]")
    ax.set_ylim(-0.04, 1.04)
    ax_p.set_ylabel("frictional power [W]")
    ax_p.set_xlabel(xlabel)
    place_legend(ax, outside=True)  # the two shares cross: no free corner
    place_legend(ax_p, outside=True)
    fig.suptitle(figure_title(scenario_name, test))
    return fig


def _theoretical_slip_axis(ax, test: TestResult, swept: tuple[str, ...]) -> None:
    """A top axis of theoretical slip sigma for a pure slip-angle (``tan alpha``, alpha
    in deg) or slip-ratio (``kappa / (1 + kappa)``) sweep; nothing for other sweeps."""
    if len(swept) != 1 or swept[0] not in ("slip_angle", "slip_ratio"):
        return
    other = test.slip_ratio if swept[0] == "slip_angle" else test.slip_angle
    if np.any(np.asarray(other) != 0.0):
        return
    if swept[0] == "slip_angle":
        def forward(deg):
            return np.tan(np.radians(np.clip(deg, -89.9, 89.9)))

        def inverse(sig):
            return np.degrees(np.arctan(sig))
        name = r"theoretical slip $\sigma_y = \tan\alpha$ [-]"
    else:
        def forward(k):
            k = np.asarray(k, dtype=np.float64)
            return k / np.maximum(1.0 + k, 1e-3)

        def inverse(sig):
            sig = np.asarray(sig, dtype=np.float64)
            return sig / np.maximum(1.0 - sig, 1e-3)
        name = r"theoretical slip $\sigma_x = \kappa/(1+\kappa)$ [-]"
    top = ax.secondary_xaxis("top", functions=(forward, inverse))
    top.xaxis.set_major_locator(SpacedLocator(ax, inverse))
    top.set_xlabel(name)


class SpacedLocator(MaxNLocator):
    """Ticks of a secondary axis (``MaxNLocator``'s in view, in its own values) without
    those that fall closer than ``gap`` of the primary axis's span to the tick kept before
    them: on a top axis of tan(alpha) over alpha, 1.25, 1.5 and 1.75 lie within a few
    degrees and their labels ran into each other. ``inverse`` maps the secondary values
    to the primary coordinate of ``ax``."""

    def __init__(self, ax, inverse, gap: float = 0.08) -> None:
        super().__init__(nbins="auto", steps=[1, 2, 2.5, 5, 10])
        self._primary, self._inverse, self._gap = ax, inverse, gap

    def tick_values(self, vmin: float, vmax: float) -> NDArray[np.float64]:
        ticks = np.asarray(super().tick_values(vmin, vmax), dtype=np.float64)
        low, high = sorted((vmin, vmax))
        slack = 1e-9 * (high - low)
        ticks = ticks[(ticks >= low - slack) & (ticks <= high + slack)]   # those in view
        lo, hi = sorted(self._primary.get_xlim())
        least = self._gap * (hi - lo)
        kept: list[float] = []
        last = -np.inf
        for tick in ticks:
            at = float(self._inverse(tick))
            if at - last >= least:
                kept.append(float(tick))
                last = at
        return np.asarray(kept)


_INPUT_PANEL = (("slip_angle", "C0"), ("slip_ratio", "C1"), ("camber", "C4"))


def _programme_inputs(test: TestResult) -> list[str]:
    """The inputs of a transient that vary or are non-zero over the programme (slip
    angle if none)."""
    names = [n for n, _ in _INPUT_PANEL
             if np.any(np.asarray(getattr(test, n), dtype=np.float64) != 0.0)]
    return names or ["slip_angle"]


def _zero_throughout(name: str, floor: float, *tests: TestResult | None) -> float | None:
    """The largest |output ``name``| of the tests given when it is zero to rounding
    (below ``floor``) at every point of each, else None."""
    peak = max((peak_magnitude(getattr(t, name)) for t in tests if t is not None),
               default=0.0)
    return peak if peak < floor or peak == 0.0 else None


def transient_figure(test: TestResult, scenario_name: str = "",
                     reference: TestResult | None = None,
                     reference_label: str = CLOSED_FORM_LABEL,
                     length: float | None = None) -> Figure:
    """The input programme, and F_x, F_y [N] and M_z [N m] of a transient test, against
    rolled distance [mm].

    Top panel: the inputs that are not 0 throughout (slip angle [deg], slip ratio [-],
    camber [deg]; a second input on a right-hand axis). A force that is 0 at every step
    of the test and its reference, exactly or to rounding (below its zero floor: F_x of a
    pure slip-angle step), gets no panel; a note in the top panel says so and how small
    it was. Each other panel spans at least its zero floor (see
    :func:`steady_figure`), so a force that is zero to rounding is drawn flat, with a
    note.
    """
    if test.distance is None:
        raise ValueError(f"test {test.name!r} has no rolled distance")
    x = np.asarray(test.distance) * 1e3
    reference = _matching(reference, test)
    force, size = force_scale(test, reference), length_scale(test, length)
    zero = {n: _zero_throughout(n, zero_floor(n, force, size), test, reference)
            for n in ("fx", "fy")}
    outputs = [n for n in ("fx", "fy") if zero[n] is None]
    left_out = {n: peak for n, peak in zero.items() if peak is not None}
    outputs.append("mz")
    fig = Figure(figsize=(7.0, 2.3 * (len(outputs) + 1) + 0.7), layout="constrained")
    axes = fig.subplots(len(outputs) + 1, 1, sharex=True)
    _programme_panel(axes[0], test, x, left_out)
    mark_ill_posed(axes[0], test)
    for ax, name in zip(axes[1:], outputs, strict=True):
        scale, ylabel = OUTPUTS[name]
        drawn = [getattr(test, name) * scale]
        ax.plot(x, drawn[0], "-", color="C0", label=test.method)
        if reference is not None:
            drawn.append(getattr(reference, name) * scale)
            ax.plot(x, drawn[-1], label=reference_label, **REFERENCE_STYLE)
        apply_min_span(ax, name, drawn, zero_floor(name, force, size) * scale)
        mark_ill_posed(ax, test)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.4)
    place_legend(axes[1])
    axes[-1].set_xlabel("rolled distance [mm]")
    fig.suptitle(figure_title(scenario_name, test))
    return fig


def _programme_panel(ax, test: TestResult, x: NDArray[np.float64],
                     left_out: dict[str, float]) -> None:
    """The input programme of a transient on ``ax`` (see :func:`transient_figure`)."""
    names = _programme_inputs(test)
    target = ax
    for k, name in enumerate(names[:2]):
        factor, unit, label, _ = DISPLAY[name]
        color = dict(_INPUT_PANEL)[name]
        if k == 1:
            target = ax.twinx()
        target.plot(x, np.asarray(getattr(test, name)) * factor, "-", color=color,
                    label=label)
        target.set_ylabel(f"{label} [{unit}]", color=color)
    ax.set_title("input programme", fontsize="small")
    ax.grid(True, alpha=0.4)
    notes = []
    for n, peak in left_out.items():
        symbol = {"fx": "$F_x$", "fy": "$F_y$"}[n]
        size = "exactly" if peak == 0.0 else rf"to rounding, |{symbol}| $\leq$ {peak:.2g} N"
        notes.append(f"{symbol} = 0 ({size}) at every step: not drawn")
    if notes:
        ax.text(0.99, 0.04, "\n".join(notes), transform=ax.transAxes, ha="right",
                va="bottom", fontsize="small", color="0.35")
