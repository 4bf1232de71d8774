"""Overlay the same tests of several results files (``treadsim overlay``).

For every test name found in two or more results: a steady sweep gives the force, M_z
and t_p against its swept input, a transient the forces against the rolled distance,
one line per file (labelled with the scenario name), e.g. a rigid and an elastic
carcass side by side; transients also show the carcass shift (zero when rigid).

Measured curves (CSV with sidecar, :func:`treadsim.analysis.read_curve`) join the steady
tests that sweep their slip alone (the test their sidecar names, when a file has it),
drawn as points with their noise band (:mod:`treadsim.plots.measured`); one results file
and one measured curve make an overlay. A test whose status is ill-posed is marked as
in the single plots (:func:`treadsim.plots.common.mark_ill_posed`, "ill-posed" in its
legend label and the title).
"""

from __future__ import annotations

import logging
import re
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import NDArray

from .plots import (
    DPI,
    apply_min_span,
    displayed_output,
    force_scale,
    length_scale,
    note_trail_gap,
    zero_floor,
)
from .plots.common import ILL_POSED_NOTE, fitted_title, mark_ill_posed
from .plots.measured import draw_measured
from .result import Result, Status, TestResult

if TYPE_CHECKING:
    from .analysis.measured import MeasuredCurve

__all__ = ["overlay_figure", "plot_overlays", "measured_tests"]

logger = logging.getLogger(__name__)

_AXIS = {"slip_angle": ("slip angle [deg]", 180 / np.pi), "slip_ratio": ("slip ratio [-]", 1.0),
         "camber": ("camber [deg]", 180 / np.pi), "speed": ("speed [km/h]", 3.6),
         "load": ("load [N]", 1.0)}


def overlay_figure(name: str, tests: Sequence[tuple[str, TestResult]],
                   measured: Sequence[MeasuredCurve] = ()) -> Figure:
    """One figure of test ``name`` from several results: ``tests`` is (label, test);
    ``measured`` curves of the same slip are drawn as points with their noise band.

    Each panel spans at least its zero floor (:func:`~treadsim.plots.zero_floor` of the
    largest force of the tests), so a quantity that is zero to rounding is drawn flat,
    with a note; a t_p panel with nothing to draw (F_y = 0 everywhere) is left out.
    """
    first = tests[0][1]
    measured_labels = measured_curve_labels(measured)
    if first.kind == "transient":
        xlabel, panels = "rolled distance [mm]", [("fy", "$F_y$ [N]", 1.0),
                                                  ("mz", "$M_z$ [N m]", 1.0),
                                                  ("carcass_v", "carcass shift $v$ [mm]",
                                                   1e3)]
    else:
        xname = first.swept[-1] if first.swept else "slip_angle"
        xlabel = _AXIS[xname][0]
        force = "fx" if xname == "slip_ratio" else "fy"
        panels = [(force, f"$F_{force[1]}$ [N]", 1.0), ("mz", "$M_z$ [N m]", 1.0),
                  ("pneumatic_trail", "$t_p$ [mm]", 1e3)]
    curves: list[tuple[str, NDArray[np.float64], list[NDArray[np.float64]]]] = []
    for label, test in tests:
        if test.kind == "transient":
            x = np.asarray(test.distance) * 1e3
        else:
            xname = test.swept[-1] if test.swept else "slip_angle"
            x = getattr(test, xname) * _AXIS[xname][1]
        ys = []
        for attr, _, scale in panels:
            if getattr(test, attr) is None:          # a rigid carcass does not shift
                values = np.zeros_like(x)
            else:
                values = displayed_output(test, attr)
            ys.append(values * scale)
        curves.append((label, x, ys))
    empty = [k for k, (attr, _, _) in enumerate(panels)
             if attr == "pneumatic_trail" and not any(np.isfinite(c[2][k]).any() for c in curves)]
    keep = [k for k in range(len(panels)) if k not in empty]
    fig = Figure(figsize=(7.5, 2.6 * len(keep) + 0.2), layout="constrained")
    axes = fig.subplots(len(keep), 1, sharex=True, squeeze=False)[:, 0]
    force_size = force_scale(*(t for _, t in tests))
    length = max(length_scale(t) for _, t in tests)
    for ax, k in zip(axes, keep, strict=True):
        attr, ylabel, scale = panels[k]
        for (label, x, ys), (_, test) in zip(curves, tests, strict=True):
            ill = test.status == Status.ILL_POSED
            ax.plot(x, ys[k], label=f"{label} (ill-posed)" if ill else label)
        for curve, label in zip(measured, measured_labels, strict=True):
            what = {"fx": "force", "fy": "force", "mz": "moment"}.get(attr)
            if what is not None and first.kind != "transient":
                unit = re.search(r"\[([^\]]+)\]\s*$", ylabel)
                draw_measured(ax, curve, what, _AXIS[curve.slip_kind][1], scale, label=label,
                              unit=unit.group(1) if unit else "")
        for _, test in tests:
            if mark_ill_posed(ax, test):
                break
        ax.set_ylabel(ylabel)
        if attr == "pneumatic_trail":
            note_trail_gap(ax, *(test for _, test in tests))
        apply_min_span(ax, attr, [ys[k] for _, _, ys in curves],
                       zero_floor(attr, force_size, length) * scale)
        ax.grid(True, alpha=0.4)
    if empty:
        axes[-1].text(0.99, 0.04, r"$F_y$ = 0 at every point: $t_p = -M_z/F_y$ undefined, "
                      "not drawn", transform=axes[-1].transAxes, ha="right", va="bottom",
                      fontsize="small", color="0.35")
    axes[0].legend(fontsize="small")
    axes[-1].set_xlabel(xlabel)
    labels = [label for label, _ in tests] + measured_labels
    title = f"{name}: " + " vs ".join(labels)
    if any(t.status == Status.ILL_POSED for _, t in tests):
        title += f"\n({ILL_POSED_NOTE})"
    fig.suptitle(fitted_title(title, fig))     # wrapped: several files' names run long
    return fig


def measured_curve_labels(measured: Sequence[MeasuredCurve]) -> list[str]:
    """The legend name of each measured curve: ``"A (measured)"``, or with its file's name,
    ``"A (lat100_A_alpha.csv)"``, where two curves are of one compound (their entries
    were the same)."""
    counts = Counter(c.compound for c in measured)
    return [f"{c.compound} ({Path(c.source).name if counts[c.compound] > 1 else 'measured'})"
            for c in measured]


def measured_tests(curve: MeasuredCurve, names: dict[str, list[tuple[str, TestResult]]]
                   ) -> list[str]:
    """The test names ``curve`` is drawn with: of the steady tests that sweep its slip
    alone, the one its sidecar names if there is one, else all of them."""
    fits = [n for n, tests in names.items()
            if all(t.kind == "steady" and tuple(t.swept) == (curve.slip_kind,)
                   for _, t in tests)]
    return [curve.test] if curve.test in fits else fits


def plot_overlays(results: Sequence[Result], out_dir: Path | str, *,
                  overwrite: bool = True,
                  measured: Sequence[MeasuredCurve] = ()) -> list[Path]:
    """Write ``overlay_<test>.png`` for every test shared by two or more results (or by
    one result and a ``measured`` curve, :func:`measured_tests`), each file whole (a
    signal is held back until it is written).

    Raises:
        FileExistsError: ``overwrite`` is False and a file to be written exists (checked
            before any is written).
        OSError: a file could not be written (e.g. a full disk).
    """
    from .interrupts import deferred
    from .plots.files import refuse_existing_files

    out = Path(out_dir)
    machines = sorted({r.machine_kind for r in results} | {
        kind for kind in (c.machine_kind for c in measured) if kind is not None})
    if len(machines) > 1:       # a Grosch wheel's 65 N beside a tyre's 4 kN on one axis
        logger.warning("overlaying results of different machines (%s): their forces share "
                       "one axis, at their own loads and speeds", ", ".join(machines))
    names: dict[str, list[tuple[str, TestResult]]] = {}
    for r in results:
        for t in r.tests:
            names.setdefault(t.name, []).append((r.scenario_name, t))
    with_curves: dict[str, list[MeasuredCurve]] = {}
    for curve in measured:
        for name in measured_tests(curve, names):
            with_curves.setdefault(name, []).append(curve)
    shared = {}
    for name, tests in names.items():
        kinds = {t.kind for _, t in tests}
        if len(tests) + len(with_curves.get(name, [])) < 2 or len(kinds) > 1:
            logger.info("test %r: %d result(s) of kind(s) %s, nothing to overlay", name,
                        len(tests), ", ".join(sorted(kinds)))
            continue
        shared[name] = tests
    if not overwrite:
        refuse_existing_files([out / f"overlay_{name}.png" for name in shared])
    if shared:
        out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, tests in shared.items():
        fig = overlay_figure(name, tests, with_curves.get(name, []))
        path = out / f"overlay_{name}.png"
        FigureCanvasAgg(fig)
        with deferred():
            fig.savefig(path, dpi=DPI)
        logger.info("wrote %s", path)
        paths.append(path)
    return paths
