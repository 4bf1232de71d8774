"""The report's figures, as matplotlib Figures and as PNG bytes for embedding.

Object-oriented matplotlib (Agg canvas, no pyplot). Slip angles in deg, slip ratios as
plain numbers, forces in N, moments in N m.
"""

from __future__ import annotations

import io

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..analysis.fit import FitResult
from .pipeline import RoadSweep

__all__ = ["fit_comparison_figure", "road_figure", "png_bytes", "DPI"]

DPI = 110
"""Resolution of the embedded PNG figures [dots per inch]."""

_DEG = 180.0 / np.pi


def png_bytes(fig: Figure, dpi: int = DPI) -> bytes:
    """The figure as PNG bytes."""
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _slip(kind: str) -> tuple[float, str]:
    return (_DEG, r"slip angle $\alpha$ [deg]") if kind == "slip_angle" else (
        1.0, r"slip ratio $\kappa$ [-]")


def fit_comparison_figure(closed: FitResult | None, bristle: FitResult) -> Figure:
    """Data, both fitted models and both residuals, one column per curve.

    Top: measured points and the two fitted curves (closed form labelled "at the contact
    centre, no path curvature"; bristle "on the scenario's kinematics"). Bottom: the
    residuals (data - model) of both fits with the bristle fit's +-2 s band. Without a
    closed-form fit (None) only the bristle fit is drawn.
    """
    n = len(bristle.curves)
    fig = Figure(figsize=(6.4 * n, 6.0), layout="constrained")
    axes = fig.subplots(2, n, sharex="col", squeeze=False, height_ratios=(3, 1.4))
    closed_curves = closed.curves if closed is not None else (None,) * n
    for j, (cc, bc) in enumerate(zip(closed_curves, bristle.curves, strict=True)):
        f, xlabel = _slip(bc.curve.slip_kind)
        top, bottom = axes[0, j], axes[1, j]
        x = bc.slip * f
        top.plot(x, bc.measured, ".", color="0.35", ms=4, label="data")
        if cc is not None:
            top.plot(x, cc.model, "--", color="tab:orange",
                     label="closed form fit (at the contact centre, no path curvature)")
        top.plot(x, bc.model, "-", color="tab:blue", label="bristle fit (scenario kinematics)")
        top.set_ylabel(f"{bc.curve.force_name} [N]")
        top.set_title(f"{bc.curve.source.name}: {bc.curve.load:g} N, "
                      f"{bc.curve.speed * 3.6:.3g} km/h")
        top.legend(fontsize=8)
        top.grid(alpha=0.3)
        if cc is not None:
            bottom.plot(x, cc.residuals, ".", color="tab:orange", ms=3, label="closed form")
        bottom.plot(x, bc.residuals, ".", color="tab:blue", ms=3, label="bristle")
        s = bristle.residual_sd * (bc.sigma or 1.0)
        bottom.axhspan(-2 * s, 2 * s, color="tab:blue", alpha=0.12, label=r"bristle $\pm 2s$")
        bottom.axhline(0.0, color="0.3", lw=0.8)
        bottom.set_xlabel(xlabel)
        bottom.set_ylabel("data - model [N]")
        bottom.legend(fontsize=7, ncols=3)
        bottom.grid(alpha=0.3)
    return fig


def road_figure(sweeps: list[RoadSweep], road_name: str) -> Figure:
    """The predicted road sweeps: F_y and M_z against slip angle, F_x against slip ratio
    (one panel per quantity, every sweep of that slip kind in it)."""
    panels = [(s, q) for s in sweeps for q in
              (("fy", "mz") if s.slip_kind == "slip_angle" else ("fx",))]
    fig = Figure(figsize=(4.6 * max(1, len(panels)), 4.0), layout="constrained")
    axes = fig.subplots(1, max(1, len(panels)), squeeze=False)[0]
    labels = {"fy": "$F_y$ [N]", "mz": "$M_z$ [N m]", "fx": "$F_x$ [N]"}
    for ax, (s, q) in zip(axes, panels, strict=False):
        t = s.test
        f, xlabel = _slip(s.slip_kind)
        x = np.asarray(getattr(t, s.slip_kind), dtype=float) * f
        ax.plot(x, np.asarray(getattr(t, q), dtype=float), "-", color="tab:green")
        load = float(np.atleast_1d(t.load)[0])
        speed = float(np.atleast_1d(t.speed)[0]) * 3.6
        ax.set_title(f"{road_name} [{t.name}]: {load:g} N, {speed:.3g} km/h", fontsize=9)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(labels[q])
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.grid(alpha=0.3)
    return fig
