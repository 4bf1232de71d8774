"""Figures of the analysis: fits against data, test modalities, rankings, characteristics.

Object-oriented matplotlib only (:class:`~matplotlib.figure.Figure` with an Agg canvas,
no pyplot), so it is safe in libraries, threads and headless runs. Each ``*_figure``
function returns a Figure; :func:`save_figure` writes it as PNG. Slip angles are shown in
deg, slip ratios and theoretical slips as plain numbers, speeds in km/h.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from .characteristics import Characteristics
from .fit import FitResult
from .magic_formula import MagicFormulaFit
from .modalities import ModalityComparison
from .ranking import RankComparison

__all__ = ["fit_figure", "modality_forces_figure", "modality_shares_figure",
           "modality_ratio_figure", "ranking_figure", "characteristics_figure",
           "save_figure", "DPI"]

log = logging.getLogger(__name__)

DPI = 100
"""Resolution of the written PNG files [dots per inch]."""

_DEG = 180.0 / np.pi
_ALPHA, _KAPPA = "tab:blue", "tab:red"


def save_figure(fig: Figure, path: str | Path, dpi: int = DPI) -> Path:
    """Write ``fig`` as PNG to ``path`` (folders created); return the path."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    fig.savefig(p, dpi=dpi)
    log.info("wrote %s", p)
    return p


def _slip_axis(kind: str) -> tuple[float, str]:
    """(factor SI -> display, label) of a slip kind."""
    if kind == "slip_angle":
        return _DEG, r"slip angle $\alpha$ [deg]"
    return 1.0, r"slip ratio $\kappa$ [-]"


# --------------------------------------------------------------------------- fit


def fit_figure(fit: FitResult) -> Figure:
    """Data and fitted model of every curve (top), residuals with +-2 s (bottom)."""
    n = len(fit.curves)
    fig = Figure(figsize=(5.2 * n, 5.4), layout="constrained")
    axes = fig.subplots(2, n, sharex="col", squeeze=False,
                        gridspec_kw={"height_ratios": [3, 1.3]})
    for j, c in enumerate(fit.curves):
        factor, label = _slip_axis(c.curve.slip_kind)
        x = c.slip * factor
        top, bottom = axes[0, j], axes[1, j]
        top.plot(x, c.measured, "o", ms=2.5, color="0.45", label="data")
        top.plot(x, c.model, "-", color=_ALPHA, lw=1.6, label=f"fit ({fit.method})")
        top.set_ylabel(f"{c.curve.force_name} [N]")
        top.set_title(f"{c.curve.source.name}: {c.curve.compound}, {c.curve.load:g} N, "
                      f"{c.curve.speed * 3.6:.3g} km/h", fontsize=9)
        top.grid(alpha=0.3)
        if j == 0:
            lines = [f"{p.name} = {p.text()}" for p in fit.params]
            lines += [d.text() for d in fit.derived]
            lines.append(f"RMS {fit.residual_rms:.3g} N")
            top.legend(title="\n".join(lines), fontsize=8, title_fontsize=7,
                       loc="lower right")
        sd = c.sigma * fit.residual_sd if c.sigma else fit.residual_sd
        bottom.axhspan(-2 * sd, 2 * sd, color="0.9", label=r"$\pm 2s$")
        bottom.plot(x, c.residuals, ".", ms=3, color="0.3")
        bottom.axhline(0.0, color="k", lw=0.8)
        bottom.set_xlabel(label)
        bottom.set_ylabel("data - fit [N]")
        bottom.grid(alpha=0.3)
        bottom.legend(fontsize=7, loc="upper right")
    return fig


# --------------------------------------------------------------------------- modalities


def modality_forces_figure(cmp: ModalityComparison) -> Figure:
    """Forces against each sweep's own slip (left) and against theoretical slip (right)."""
    a, k = cmp.alpha, cmp.kappa
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    left, right = fig.subplots(1, 2)
    left.plot(a.slip_angle, a.force, color=_ALPHA, label=r"$F_y$ vs $\alpha$ [rad]")
    left.plot(k.slip_ratio, k.force, color=_KAPPA, label=r"$F_x$ vs $\kappa$")
    left.set_xlabel(r"slip: $\alpha$ [rad], $\kappa$ [-]")
    left.set_ylabel("force [N]")
    left.set_title("against the swept slip", fontsize=10)
    right.plot(a.sigma, a.force, color=_ALPHA, label=rf"{a.label}: $F_y$ vs $s_y$")
    right.plot(k.sigma, k.force, color=_KAPPA, ls="--", label=rf"{k.label}: $F_x$ vs $s_x$")
    right.axvspan(min(cmp.sigma[0], cmp.sigma[-1]), max(cmp.sigma[0], cmp.sigma[-1]),
                  color="0.93", zorder=0, label="compared range")
    right.set_xlabel(r"theoretical slip $s_y = \tan\alpha$, $s_x = \kappa/(1+\kappa)$")
    right.set_title("against theoretical slip", fontsize=10)
    for ax in (left, right):
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.legend(fontsize=8)
    return fig


def modality_shares_figure(cmp: ModalityComparison) -> Figure:
    """Stationary and sliding shares of the alpha and kappa sweeps against theoretical slip."""
    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    ax = fig.subplots()
    s = cmp.sigma
    if cmp.stationary_alpha is None or cmp.stationary_kappa is None:
        ax.text(0.5, 0.5, "no stationary share", ha="center", transform=ax.transAxes)
        return fig
    ax.plot(s, cmp.stationary_alpha, color=_ALPHA, label=r"stationary, $\alpha$ sweep")
    ax.plot(s, cmp.stationary_kappa, color=_KAPPA, ls="--", label=r"stationary, $\kappa$ sweep")
    ax.plot(s, cmp.sliding_alpha, color=_ALPHA, alpha=0.5, label=r"sliding, $\alpha$ sweep")
    ax.plot(s, cmp.sliding_kappa, color=_KAPPA, alpha=0.5, ls="--",
            label=r"sliding, $\kappa$ sweep")
    ax.set_xlabel("theoretical slip [-]")
    ax.set_ylabel("share of the contact [-]")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(f"shares from: {cmp.alpha.shares_from or '-'} / "
                 f"{cmp.kappa.shares_from or '-'}", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def modality_ratio_figure(cmp: ModalityComparison) -> Figure:
    """Stationary / sliding share of each sweep (left, log) and the alpha / kappa ratio of
    the stationary shares (right)."""
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    left, right = fig.subplots(1, 2)
    if cmp.stick_slip_alpha is None or cmp.stick_slip_kappa is None:
        left.text(0.5, 0.5, "no stationary share", ha="center", transform=left.transAxes)
        return fig
    s = cmp.sigma
    left.semilogy(s, cmp.stick_slip_alpha, color=_ALPHA, label=r"$\alpha$ sweep")
    left.semilogy(s, cmp.stick_slip_kappa, color=_KAPPA, ls="--", label=r"$\kappa$ sweep")
    left.set_xlabel("theoretical slip [-]")
    left.set_ylabel("stationary / sliding [-]")
    right.plot(s, cmp.stationary_ratio, color="k")
    right.axhline(1.0, color="0.6", lw=0.8)
    right.set_xlabel("theoretical slip [-]")
    right.set_ylabel(r"stationary share $\alpha$ / $\kappa$ [-]")
    finite = cmp.stationary_ratio[np.isfinite(cmp.stationary_ratio)]
    if finite.size and np.ptp(finite) < 1e-6:
        right.set_ylim(finite[0] - 0.5, finite[0] + 0.5)
    for ax in (left, right):
        ax.grid(alpha=0.3, which="both")
    left.legend(fontsize=8)
    return fig


# --------------------------------------------------------------------------- ranking


def ranking_figure(rc: RankComparison) -> Figure:
    """Compound values on the two machines, labelled, with a least-squares line; Pearson r
    and Spearman rho with their confidence intervals in the legend."""
    fig = Figure(figsize=(5.6, 4.6), layout="constrained")
    ax = fig.subplots()
    x, y = np.asarray(rc.x), np.asarray(rc.y)
    k = rc.correlation
    pct = f"{100 * k.confidence:g} %"
    ax.plot(x, y, "o", color=_ALPHA,
            label=(f"Pearson r = {k.pearson_r:.3f} [{k.pearson_ci[0]:.2f}, "
                   f"{k.pearson_ci[1]:.2f}]\nSpearman rho = {k.spearman_rho:.3f} "
                   f"[{k.spearman_ci[0]:.2f}, {k.spearman_ci[1]:.2f}]\n({pct} CI, n = {k.n})"))
    for c, xi, yi, rx, ry in zip(rc.compounds, x, y, rc.rank_x, rc.rank_y, strict=True):
        ax.annotate(f"{c} ({rx:g}/{ry:g})", (xi, yi), textcoords="offset points",
                    xytext=(5, 4), fontsize=8)
    if np.ptp(x) > 0:
        b1, b0 = np.polyfit(x, y, 1)
        xs = np.linspace(x.min(), x.max(), 2)
        ax.plot(xs, b0 + b1 * xs, color="0.5", lw=1, ls="--", label="least-squares line")
    ax.margins(0.12)
    ax.set_xlabel(rc.x_label)
    ax.set_ylabel(rc.y_label)
    ax.set_title("compound (rank x / rank y)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


# --------------------------------------------------------------------------- characteristics


def characteristics_figure(slip: ArrayLike, force: ArrayLike, ch: Characteristics, *,
                           mf: MagicFormulaFit | None = None, slip_kind: str = "slip_angle",
                           title: str = "") -> Figure:
    """A curve with its characteristic values: zero-slip line, peak, sliding start, the
    linear / transitional / frictional sections, and a Magic Formula fit."""
    factor, label = _slip_axis(slip_kind)
    s = np.asarray(slip, dtype=np.float64)
    f = np.asarray(force, dtype=np.float64)
    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    ax = fig.subplots()
    shades = {"linear": "#e8f1fa", "transitional": "#fdf3e1", "frictional": "#fbe6e6"}
    for sec in ch.sections:
        lo, hi = sorted((sec.start * factor, sec.end * factor))
        ax.axvspan(lo, hi, color=shades[sec.name], zorder=0, label=sec.name)
    ax.plot(s * factor, f, "o", ms=2.5, color="0.45", label="data")
    w = ch.linear_end
    xs = np.linspace(0.0, w, 20)
    ax.plot(xs * factor, ch.offset + ch.stiffness * xs, color="k", lw=1.2,
            label=f"zero-slip line, C = {ch.stiffness:.4g} N per unit slip")
    if mf is not None:
        fine = np.linspace(s.min(), s.max(), 400)
        ax.plot(fine * factor, mf.params(fine), color=_KAPPA, lw=1.2,
                label=f"Magic Formula (RMS {mf.residual_rms:.3g} N)")
    ax.plot([ch.peak_slip * factor], [ch.peak_force], "v", color="k", label="peak")
    if ch.sliding_slip is not None:
        ax.axvline(ch.sliding_slip * factor, color="0.3", ls=":", label="full sliding")
    ax.set_xlabel(label)
    ax.set_ylabel("force [N]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    return fig
