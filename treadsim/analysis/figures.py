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
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from ..plots import DPI as _RUN_DPI
from ..plots.heat import KELVIN_AT_0C
from .characteristics import Characteristics
from .fit import FitResult
from .magic_formula import MagicFormulaFit
from .modalities import ModalityComparison, ModalityCurve
from .ranking import RankComparison
from .slip import SlipKind

__all__ = ["fit_figure", "fit_model_label", "modality_forces_figure", "modality_temperature_panel",
           "modality_shares_figure",
           "modality_ratio_figure", "ranking_figure", "characteristics_figure",
           "save_figure", "full_sliding_sigma", "DPI"]

log = logging.getLogger(__name__)

DPI = _RUN_DPI
"""Resolution of the written PNG files [dots per inch]: that of ``treadsim run``'s plots
(:data:`treadsim.plots.DPI`)."""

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


def _slip_axis(kind: SlipKind) -> tuple[float, str]:
    """(factor SI -> display, label) of a slip kind."""
    if kind == "slip_angle":
        return _DEG, r"slip angle $\alpha$ [deg]"
    return 1.0, r"slip ratio $\kappa$ [-]"


# --------------------------------------------------------------------------- fit


def fit_model_label(fit: FitResult) -> str:
    """What the model curve of ``fit`` is: the method, and on the LAT100 whether it has
    the disk's path curvature (the bristle solver with the track radius and grid it ran
    on) or not (the closed form, slip at the contact centre)."""
    sc = fit.scenario()
    lat100 = sc.machine.kind == "lat100"
    if fit.method != "bristle":
        return "closed form (contact-centre slip, no disk curvature)" if lat100 else \
            "closed form"
    nx, ny = fit.grid or (sc.grid.nx, sc.grid.ny)
    if lat100:
        return (f"bristle solver on the LAT100 disk (track radius "
                f"{sc.machine.track_radius * 1e3:.4g} mm, grid {nx} x {ny})")
    return f"bristle solver, flat road (grid {nx} x {ny})"


def _data_set(c) -> str:
    """The curve's file with its folder (``bristle/lat100_A_alpha.csv``): the shipped
    data sets share file names."""
    src = Path(c.curve.source)
    return f"{src.parent.name}/{src.name}" if src.parent.name else src.name


def _model_at_zero(c) -> float | None:
    """The model force at zero slip [N], or None when the sweep does not reach 0."""
    slip, model = np.asarray(c.slip), np.asarray(c.model)
    at = slip == 0.0
    if at.any():
        return float(model[at][0])
    order = np.argsort(slip)
    if slip[order[0]] < 0.0 < slip[order[-1]]:
        return float(np.interp(0.0, slip[order], model[order]))
    return None


def fit_figure(fit: FitResult) -> Figure:
    """Data and fitted model of every curve (top), residuals with +-2 s (bottom).

    The suptitle and the model curve's label name the model
    (:func:`fit_model_label`: bristle solver or closed form, and on the LAT100 with or
    without the disk's path curvature); each column's title and the data label name the
    data file with its folder and the sidecar's notes. On a slip-angle curve of the
    LAT100 whose sweep reaches 0 the model's F_y at zero slip angle is marked and said to
    be the disk's path curvature (bristle solver) or absent from the model (closed
    form). The residual
    panel is data minus model [N], with the band +-2 s (s [N], from the fit).
    """
    n = len(fit.curves)
    model_label = fit_model_label(fit)
    lat100 = fit.scenario().machine.kind == "lat100"
    fig = Figure(figsize=(max(6.4, 5.2 * n), 5.8), layout="constrained")
    axes = fig.subplots(2, n, sharex="col", squeeze=False,
                        gridspec_kw={"height_ratios": [3, 1.3]})
    fig.suptitle(f"Fit of {', '.join(fit.names)}: {model_label}", fontsize=9)
    for j, c in enumerate(fit.curves):
        factor, label = _slip_axis(c.curve.slip_kind)
        x = c.slip * factor
        sym = f"${c.curve.force_name[0]}_{c.curve.force_name[1]}$"
        top, bottom = axes[0, j], axes[1, j]
        top.plot(x, c.measured, "o", ms=2.5, color="0.45", label=f"data: {_data_set(c)}")
        top.plot(x, c.model, "-", color=_ALPHA, lw=1.6, label=f"model: {model_label}")
        if lat100 and c.curve.slip_kind == "slip_angle":
            f0 = _model_at_zero(c)
            if f0 is not None:
                what = ("the disk's path curvature (turn slip)" if fit.method == "bristle"
                        else "no path curvature in the closed form")
                top.plot([0.0], [f0], "D", ms=5, color="C3",
                         label=rf"model at $\alpha$ = 0: {sym} = {f0:.3g} N, {what}")
        top.set_ylabel(f"{sym} [N]")
        notes = f"\n{c.curve.notes}" if c.curve.notes else ""
        top.set_title(f"{_data_set(c)}: compound {c.curve.compound}, "
                      f"{c.curve.machine}, {c.curve.load:g} N, {c.curve.speed * 3.6:.3g} km/h"
                      f"{notes}", fontsize=8)
        top.grid(alpha=0.3)
        legend_title = None
        if j == 0:
            lines = [f"{p.name} = {p.text()}" for p in fit.params]
            lines += [d.text() for d in fit.derived]
            lines.append(f"RMS {fit.residual_rms:.3g} N")
            legend_title = "\n".join(lines)
        top.legend(title=legend_title, fontsize=7, title_fontsize=7, loc="lower right")
        sd = c.sigma * fit.residual_sd if c.sigma else fit.residual_sd
        bottom.axhspan(-2 * sd, 2 * sd, color="0.9", label=rf"$\pm 2s$, s = {sd:.3g} N")
        bottom.plot(x, c.residuals, ".", ms=3, color="0.3", label="data - model")
        bottom.axhline(0.0, color="k", lw=0.8)
        bottom.set_xlabel(label)
        bottom.set_ylabel(f"data - model, {sym} [N]", fontsize=8)
        bottom.grid(alpha=0.3)
        bottom.legend(fontsize=7, loc="upper right")
    return fig


# --------------------------------------------------------------------------- modalities


def _conditions(c: ModalityCurve) -> str:
    """``"4000 N, 60 km/h"`` of a curve (what is known)."""
    parts = []
    if c.load is not None:
        parts.append(f"{c.load:g} N")
    if c.speed is not None:
        parts.append(f"{c.speed * 3.6:.3g} km/h")
    return ", ".join(parts)


def _pair_title(cmp: ModalityComparison) -> str:
    """``"A tire alpha vs A tire kappa (4000 N, 60 km/h)"``."""
    a, k = cmp.alpha, cmp.kappa
    ca, ck = _conditions(a), _conditions(k)
    if ca == ck:
        return f"{a.label} vs {k.label}" + (f" ({ca})" if ca else "")
    return f"{a.label} ({ca or '-'}) vs {k.label} ({ck or '-'})"


def _shares_source(cmp: ModalityComparison) -> str:
    """Where the stationary shares come from, for a title."""
    a, k = cmp.alpha.shares_from or "-", cmp.kappa.shares_from or "-"
    if a == k == "brush fit to the data":
        return "shares from a closed-form brush fitted to each sweep (C and mu)"
    if a == k:
        return f"shares from: {a}"
    return f"shares from: {a} (alpha), {k} (kappa)"


def full_sliding_sigma(cmp: ModalityComparison, kind: str) -> float | None:
    """Theoretical slip [-] at which the ``kind`` (``"alpha"``/``"kappa"``) sweep's
    stationary share vanishes on the compared branch, or None if it does not.

    For a measured curve that is the full sliding of its brush fit, ``3 mu F_z / C``; for
    a result, the first compared slip with no stationary share.
    """
    curve = cmp.alpha if kind == "alpha" else cmp.kappa
    share = cmp.stationary_alpha if kind == "alpha" else cmp.stationary_kappa
    sign = 1.0 if cmp.sigma[-1] > 0 or cmp.sigma[0] > 0 else -1.0
    reach = float(np.max(np.abs(cmp.sigma)))
    if curve.brush is not None:
        b = curve.brush
        s_sl = 3.0 * b.mu * b.fz / b.C
        return sign * s_sl if s_sl <= reach else None
    if share is None:
        return None
    gone = np.nonzero(share <= 0.0)[0]
    return float(cmp.sigma[gone[0]]) if gone.size else None


def _mark_full_sliding(ax, cmp: ModalityComparison, label: bool = True) -> list[float]:
    """Dotted vertical lines where each sweep's stationary share vanishes; their slips."""
    out = []
    for kind, color in (("alpha", _ALPHA), ("kappa", _KAPPA)):
        s_sl = full_sliding_sigma(cmp, kind)
        if s_sl is None:
            continue
        out.append(s_sl)
        sym = r"\alpha" if kind == "alpha" else r"\kappa"
        ax.axvline(s_sl, color=color, ls=":", lw=1.2,
                   label=(rf"full sliding, ${sym}$ sweep: $\sigma$ = {s_sl:.4g}"
                          if label else None))
    return out


def modality_forces_figure(cmp: ModalityComparison) -> Figure:
    """Forces against each sweep's own slip (left) and against theoretical slip (middle);
    when both sweeps carry temperatures (``cmp.has_temperatures``), a third panel
    (:func:`modality_temperature_panel`): flash and tread entry temperatures [degC]
    against theoretical slip."""
    a, k = cmp.alpha, cmp.kappa
    heat = cmp.has_temperatures
    fig = Figure(figsize=(15, 4.4) if heat else (10, 4.4), layout="constrained")
    axes = fig.subplots(1, 3 if heat else 2)
    left, right = axes[0], axes[1]
    left.plot(a.slip_angle, a.force, color=_ALPHA, label=r"$F_y$ vs $\alpha$ [rad]")
    left.plot(k.slip_ratio, k.force, color=_KAPPA, label=r"$F_x$ vs $\kappa$")
    left.set_xlabel(r"slip: $\alpha$ [rad], $\kappa$ [-]")
    left.set_ylabel("force [N]")
    left.set_title("against the swept slip", fontsize=10)
    right.plot(a.sigma, a.force, color=_ALPHA, label=rf"{a.label}: $F_y$ vs $s_y$")
    right.plot(k.sigma, k.force, color=_KAPPA, ls="--", label=rf"{k.label}: $F_x$ vs $s_x$")
    right.axvspan(min(cmp.sigma[0], cmp.sigma[-1]), max(cmp.sigma[0], cmp.sigma[-1]),
                  color="0.93", zorder=0, label="compared range")
    right.set_xlabel(r"theoretical slip $s_y = \tan\alpha$, $s_x = \kappa/(1+\kappa)$ [-]")
    right.set_ylabel("force [N]")
    right.set_title("against theoretical slip", fontsize=10)
    for ax in (left, right):
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.legend(fontsize=8)
    if heat:
        modality_temperature_panel(axes[2], cmp)
    fig.suptitle(f"{'Forces and temperatures' if heat else 'Forces'}: {_pair_title(cmp)}",
                 fontsize=11)
    return fig


def modality_temperature_panel(ax: Axes, cmp: ModalityComparison) -> None:
    """Draw on ``ax`` the flash temperature (highest tip temperature, solid, lines 0-1)
    and the tread entry temperature (dashed, lines 2-3) of the alpha and kappa sweeps
    against theoretical slip [degC], at each sweep's own points, the compared range
    shaded.

    Raises:
        ValueError: a sweep without temperatures.
    """
    a, k = cmp.alpha, cmp.kappa
    if not (a.has_temperatures and k.has_temperatures):
        raise ValueError("both sweeps need flash and bulk temperatures")
    assert a.flash_temperature_max is not None and k.flash_temperature_max is not None
    assert a.bulk_temperature is not None and k.bulk_temperature is not None
    ax.plot(a.sigma, a.flash_temperature_max - KELVIN_AT_0C, "o-", ms=3, color=_ALPHA,
            label=r"flash (max), $\alpha$ sweep")
    ax.plot(k.sigma, k.flash_temperature_max - KELVIN_AT_0C, "s-", ms=3, color=_KAPPA,
            label=r"flash (max), $\kappa$ sweep")
    ax.plot(a.sigma, a.bulk_temperature - KELVIN_AT_0C, "o--", ms=3, color=_ALPHA,
            alpha=0.6, label=r"tread entry, $\alpha$ sweep")
    ax.plot(k.sigma, k.bulk_temperature - KELVIN_AT_0C, "s--", ms=3, color=_KAPPA,
            alpha=0.6, label=r"tread entry, $\kappa$ sweep")
    ax.axvspan(min(cmp.sigma[0], cmp.sigma[-1]), max(cmp.sigma[0], cmp.sigma[-1]),
               color="0.93", zorder=0, label="compared range")
    ax.set_xlabel(r"theoretical slip $\sigma$ [-]")
    ax.set_ylabel("temperature [°C]")
    ax.set_title("flash and tread entry temperatures", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def modality_shares_figure(cmp: ModalityComparison) -> Figure:
    """Stationary and sliding shares of the alpha and kappa sweeps against theoretical slip,
    with the full-sliding slip of each."""
    fig = Figure(figsize=(6.4, 4.6), layout="constrained")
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
    _mark_full_sliding(ax, cmp)
    ax.set_xlabel(r"theoretical slip $\sigma$ [-]")
    ax.set_ylabel("share of the contact length [-]")
    ax.set_ylim(-0.02, 1.02)
    fig.suptitle(f"Stationary and sliding shares: {_pair_title(cmp)}", fontsize=10)
    ax.set_title(_shares_source(cmp), fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="center right")
    return fig


def modality_ratio_figure(cmp: ModalityComparison) -> Figure:
    """Stationary / sliding share of each sweep (left, log) and the alpha / kappa ratio of
    the stationary shares (right), with the full-sliding slip of each sweep.

    Beyond the first full-sliding slip one stationary share is 0: the ratio alpha / kappa
    is 0 up to the other sweep's full sliding and undefined (0 / 0) after it; near full
    sliding it is the ratio of two vanishing shares and depends strongly on the two
    estimates of where they vanish. That region is shaded and labelled.
    """
    fig = Figure(figsize=(10, 4.6), layout="constrained")
    left, right = fig.subplots(1, 2)
    if cmp.stick_slip_alpha is None or cmp.stick_slip_kappa is None:
        left.text(0.5, 0.5, "no stationary share", ha="center", transform=left.transAxes)
        return fig
    s = cmp.sigma
    left.semilogy(s, cmp.stick_slip_alpha, color=_ALPHA, label=r"$\alpha$ sweep")
    left.semilogy(s, cmp.stick_slip_kappa, color=_KAPPA, ls="--", label=r"$\kappa$ sweep")
    left.set_xlabel(r"theoretical slip $\sigma$ [-]")
    left.set_ylabel("stationary / sliding share [-]")
    left.set_title("stationary / sliding share of each sweep", fontsize=10)
    right.plot(s, cmp.stationary_ratio, color="k",
               label=r"stationary share, $\alpha$ / $\kappa$ sweep")
    right.axhline(1.0, color="0.6", lw=0.8)
    right.set_xlabel(r"theoretical slip $\sigma$ [-]")
    right.set_ylabel(r"stationary share $\alpha$ / $\kappa$ [-]")
    right.set_title(r"ratio of the stationary shares, $\alpha$ / $\kappa$", fontsize=10)
    finite = cmp.stationary_ratio[np.isfinite(cmp.stationary_ratio)]
    if finite.size and np.ptp(finite) < 1e-6:
        right.set_ylim(finite[0] - 0.5, finite[0] + 0.5)
    slides = _mark_full_sliding(left, cmp)
    _mark_full_sliding(right, cmp, label=False)
    if slides:
        first = min(slides, key=abs)
        edge = s[-1] if abs(s[-1]) > abs(s[0]) else s[0]
        for ax in (left, right):
            ax.axvspan(min(first, edge), max(first, edge), color="0.92", zorder=0)
        note = (f"shaded: beyond $\\sigma$ = {first:.4g} a sweep slides\nfully (dotted: "
                "full sliding of each sweep),\nno stationary zone is left: the ratio\n"
                "drops to 0, then is undefined (0 / 0)")
        right.text(0.03, 0.30, note, transform=right.transAxes, fontsize=7.5, va="bottom",
                   bbox={"facecolor": "white", "edgecolor": "0.7", "alpha": 0.9})
    for ax in (left, right):
        ax.grid(alpha=0.3, which="both")
    left.legend(fontsize=7.5)
    right.legend(fontsize=7.5, loc="upper right" if s[-1] < 0 else "upper left")
    fig.suptitle(f"Stationary shares: {_pair_title(cmp)}; {_shares_source(cmp)}",
                 fontsize=10)
    return fig


# --------------------------------------------------------------------------- ranking


def ranking_figure(rc: RankComparison, *, title: str | None = None,
                   names: tuple[str, str] | None = None,
                   x_err: ArrayLike | None = None, y_err: ArrayLike | None = None) -> Figure:
    """Compound values on the two machines, labelled, with a least-squares line; Pearson r
    and Spearman rho with their confidence intervals in the legend.

    Args:
        rc: the comparison; its ``x_label`` and ``y_label`` are the axis labels (give
            them with units, e.g. ``"LAT100 stiffness [N/rad]"``).
        title: figure title (default ``"compound ranking: <x_label> vs <y_label>"``).
        names: short names of the two machines for the point labels ``"A (1 / 2)"``
            (default: the axis labels).
        x_err, y_err: standard errors of the values, in the order of ``rc.compounds``
            (drawn as error bars; default none).
    """
    fig = Figure(figsize=(6.0, 4.8), layout="constrained")
    ax = fig.subplots()
    x, y = np.asarray(rc.x), np.asarray(rc.y)
    k = rc.correlation
    pct = f"{100 * k.confidence:g} %"
    ax.plot(x, y, "o", color=_ALPHA,
            label=(f"Pearson r = {k.pearson_r:.3f} [{k.pearson_ci[0]:.2f}, "
                   f"{k.pearson_ci[1]:.2f}]\nSpearman rho = {k.spearman_rho:.3f} "
                   f"[{k.spearman_ci[0]:.2f}, {k.spearman_ci[1]:.2f}]\n({pct} CI, n = {k.n})"))
    if x_err is not None or y_err is not None:
        ax.errorbar(x, y, xerr=x_err, yerr=y_err, fmt="none", ecolor=_ALPHA, elinewidth=0.9,
                    capsize=2.5, label="\u00b1 1 standard error")
    for c, xi, yi, rx, ry in zip(rc.compounds, x, y, rc.rank_x, rc.rank_y, strict=True):
        ax.annotate(f"{c} ({rx:g} / {ry:g})", (xi, yi), textcoords="offset points",
                    xytext=(5, 4), fontsize=8)
    if np.ptp(x) > 0:
        b1, b0 = np.polyfit(x, y, 1)
        xs = np.linspace(x.min(), x.max(), 2)
        ax.plot(xs, b0 + b1 * xs, color="0.5", lw=1, ls="--", label="least-squares line")
    ax.margins(0.12)
    ax.set_xlabel(rc.x_label)
    ax.set_ylabel(rc.y_label)
    nx, ny = names if names is not None else (rc.x_label, rc.y_label)
    fig.suptitle(title or f"compound ranking: {rc.x_label} vs {rc.y_label}", fontsize=10)
    ax.set_title(f"point labels: compound (rank on {nx} / rank on {ny}; 1 = "
                 f"{'largest' if _descending(rc) else 'smallest'})", fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _descending(rc: RankComparison) -> bool:
    """Whether rank 1 is the largest value of x."""
    i = int(np.argmin(rc.rank_x))
    return bool(rc.x[i] == max(rc.x))


# --------------------------------------------------------------------------- characteristics


def characteristics_figure(slip: ArrayLike, force: ArrayLike, ch: Characteristics, *,
                           mf: MagicFormulaFit | None = None, slip_kind: SlipKind = "slip_angle",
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
    c_unit = "N/rad" if slip_kind == "slip_angle" else "N"
    ax.plot(xs * factor, ch.offset + ch.stiffness * xs, color="k", lw=1.2,
            label=(f"zero-slip {ch.stiffness_fit} fit: C = {ch.stiffness:.4g} {c_unit}, "
                   f"F_0 = {ch.offset:.3g} N"))
    if mf is not None:
        fine = np.linspace(s.min(), s.max(), 400)
        ax.plot(fine * factor, mf.params(fine), color=_KAPPA, lw=1.2,
                label=f"Magic Formula (RMS {mf.residual_rms:.3g} N)")
    ax.plot([ch.peak_slip * factor], [ch.peak_force], "v", color="k", label="peak")
    unit = "deg" if slip_kind == "slip_angle" else "-"
    if ch.peak_band_slip is not None:
        ax.axvline(ch.peak_band_slip * factor, color="0.3", ls=":",
                   label=f"within {100 * ch.sliding_tolerance:g} % of the peak from "
                         f"{ch.peak_band_slip * factor:.4g} {unit}")
    if ch.sliding_estimate is not None:
        est = ch.sliding_estimate * factor
        if ch.sliding_beyond_sweep:
            ax.plot([], [], " ", label=f"full sliding (brush estimate) {est:.4g} {unit}: "
                                       "beyond the sweep")
        else:
            ax.axvline(est, color=_ALPHA, ls="--", lw=1.0,
                       label=f"full sliding (brush estimate) {est:.4g} {unit}")
    ax.set_xlabel(label)
    ax.set_ylabel("force [N]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    return fig
