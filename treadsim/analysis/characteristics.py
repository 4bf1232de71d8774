"""Characteristic values of a pure-slip force curve F(s), measured or simulated.

:func:`characterize` takes the slip ``s`` (slip angle [rad], slip ratio [-] or
theoretical slip [-]) and the force ``F`` [N] of one sweep and returns
:class:`Characteristics`:

* **slip stiffness and offset at zero slip**: a least-squares line ``F = F_0 + C s``
  through the points with ``|s| <= w`` (or, with ``stiffness_fit="curved"``, the line
  plus an odd second-order term ``c_2 s|s|``). The window ``w`` is chosen adaptively by
  the intersection-of-confidence-intervals rule: windows grow through the sampled
  ``|s|``, and the slopes of all windows up to ``w`` must agree within
  ``linear_tolerance`` (relative) plus ``z`` standard errors; the largest such window is
  used and returned. ``F_0`` is the vertical offset at zero slip (the seed's
  "pseudo-camber" shift, Sect. 4.2).
* **peak**: the largest force of the branch and the slip at which it is sampled.
* **near-peak band** (:attr:`Characteristics.peak_band_slip`): the slip at which the
  force enters, and stays in up to the peak, the band
  ``F >= F_peak - sliding_tolerance |F_peak - F_0|`` ("within 1 % of the peak from", for
  the default tolerance). It is *not* the full-sliding slip: the brush force enters the
  band well before it slides fully (below). None when the curve still rises at the end
  of the sweep: the peak is the last sample, and a line through the last half of the
  in-band points (at least 3) rises by more than ``z`` standard errors of its slope and,
  kept over all of them, would climb more than a quarter of the band (or there are
  fewer than 3 in-band points).
* **full sliding, brush estimate** (:attr:`Characteristics.sliding_estimate`): the
  closed-form brush slides fully at the theoretical slip ``sigma_sl = 3 mu F_z / C``
  (``docs/physics.md``); with ``mu F_z`` estimated by ``|F_peak - F_0|`` and C the
  fitted stiffness, ``sigma_sl = 3 |F_peak - F_0| / C``, given as a slip angle
  ``atan(sigma_sl)`` or a slip ratio ``sigma_sl / (1 - sigma_sl)`` when ``slip_kind``
  says which the slip is. It is an estimate, exact for a noise-free brush curve with the
  exact C, and it may lie beyond the sweep (then it extrapolates, and ``F_peak`` is
  still below ``mu F_z``, which makes it low; a stiffness biased low makes it high).
* **sections** (seed Fig. 16, after Pacejka): *linear* from zero slip to where the force
  departs from the line by more than ``departure`` (relative to ``C s``; inside the window
  of a curved fit whose ``c_2`` exceeds ``z`` standard errors, where its ``c_2 s|s|``
  term reaches that share, ``s = departure C / |c_2|``), *transitional*
  from there to the near-peak band, *frictional* from there to the end of the sweep.

Accuracy for the closed-form brush curve ``F = C s (1 - u + u^2/3)``, ``u = theta |s|``
(``docs/physics.md``), noise-free: the line's slope over a window ``|s| <= w`` is low by
the projection of ``C theta s|s|`` onto the line, between ``3 u_w / 4`` (symmetric
window) and ``u_w`` (one-sided), ``u_w = theta w``, raised slightly by the cubic term;
so ``C (1 - u_w) <= slope <= C``. Its intercept is 0 over a symmetric window and at most
``C theta w^2 / 6`` over a one-sided one. With ``"curved"`` only the cubic term is left:
the slope is off by about ``-0.2 theta^2 w^2`` (one-sided) and the window can be much
wider. The slope drops as the window grows, and the ICI rule stops it after a drop of
about ``linear_tolerance`` (default 0.5 %). With noise the rule trades bias for scatter:
on a 1 %-noise LAT100 curve sampled every 0.5 deg (the example data) the line is low by
about 12 % with 6 % scatter, the curved fit unbiased with 14 % scatter; the standard
errors reported are those of the chosen window's fit (scatter only, no bias).

The brush force approaches its plateau as ``lambda^3`` (``lambda = 1 - u``): the
near-peak band is entered at ``u = 1 - sliding_tolerance^(1/3)``, i.e. well before the
true sliding slip ``1/theta`` (compound A on the LAT100, noise-free: 41.42 deg for a 1 %
band, full sliding at 48.35 deg); the peak of noise-free samples is the first sample at
or beyond ``1/theta``. For noisy data make ``sliding_tolerance`` several times the
scatter over ``|F_peak - F_0|``; the peak sample is then biased high by about two
standard deviations of the noise, and the brush estimate of full sliding with it.

The brush estimate ``tan(alpha_sl) = 3 |F_peak - F_0| / C`` inherits the relative error
of C: a line fit low by ``u_w`` puts ``tan(alpha_sl)`` high by ``u_w / (1 - u_w)``
(compound A, noise-free, 0.5 deg steps: 49.66 deg from the line fit, 48.55 deg from the
curved fit, exact 48.35 deg). For a one-sided sweep (a LAT100 curve from 0 deg) prefer
``stiffness_fit="curved"``: the line's intercept is then biased by up to
``C theta w^2 / 6`` (above), which is mistaken for an offset (1.36 N for compound A's
example data, whose true offset is 0; 0.14 +- 0.45 N from the curved fit).

All slip values in the result are in the units of the ``slip`` passed in; forces in N;
the stiffness in N per unit slip (N/rad for a slip angle in rad, N for a slip ratio).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .slip import SlipScale

__all__ = ["Characteristics", "Section", "characterize", "Branch"]

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
Branch = Literal["auto", "positive", "negative"]


@dataclass(frozen=True)
class Section:
    """One section of a force curve: ``name`` from slip ``start`` to slip ``end``.

    ``start`` is the end nearer zero slip; both in the units of the slip passed in
    (for the negative branch both are negative).
    """

    name: str
    start: float
    end: float


@dataclass(frozen=True)
class Characteristics:
    """Characteristic values of one branch of a force curve (see the module docstring).

    Slip values are in the units of the ``slip`` passed to :func:`characterize`
    (rad for a slip angle, - for a slip ratio); forces in N.

    Attributes:
        stiffness: slope C of the local fit at zero slip [N per unit slip].
        stiffness_stderr: its standard error from the line fit [N per unit slip]
            (scatter only; the curvature bias is bounded in the module docstring).
        offset: intercept F_0 of the local fit, the force at zero slip [N].
        offset_stderr: its standard error [N].
        stiffness_window: half width w of the fit window: points with ``|s| <= w``.
        stiffness_points: number of points in the window.
        stiffness_within_tolerance: False if the slopes of the two smallest windows
            already disagree (sampling too coarse near zero slip): then the smallest
            window (``min_points`` points) is used.
        peak_force: the extreme force on the branch [N] (signed): the largest for a
            force that rises with slip (stiffness > 0), the smallest when it falls.
        peak_slip: slip of that sample.
        peak_band_slip: slip from which the force stays within ``sliding_tolerance`` of
            the peak (band entry, interpolated), or None if the curve still rises at the
            end of the sweep. Not the full-sliding slip (see the module docstring).
        linear_end: end of the linear section (interpolated).
        final_force: force at the largest ``|s|`` of the branch [N]; below
            ``peak_force`` when the force falls after its peak.
        linear, transitional, frictional: the sections (None if the sweep ends first).
        branch: ``"positive"`` (s >= 0) or ``"negative"`` (s <= 0).
        linear_tolerance, departure, sliding_tolerance: the tolerances used [-].
        stiffness_fit: ``"line"`` or ``"curved"``, the zero-slip fit used.
        sliding_sigma: brush estimate of the theoretical slip of full sliding,
            ``3 |F_peak - F_0| / C`` [-], signed like the branch.
        sliding_estimate: the same as a slip in the units passed in (``slip_kind``):
            ``atan(sliding_sigma)`` [rad], ``sliding_sigma / (1 - sliding_sigma)`` [-] or
            ``sliding_sigma``; None without ``slip_kind`` or when no slip reaches it
            (a slip ratio for ``sliding_sigma >= 1``). May lie beyond the sweep
            (:attr:`sliding_beyond_sweep`).

    ``sliding_slip`` is the old name of :attr:`peak_band_slip` (kept as an alias).
    """

    stiffness: float
    stiffness_stderr: float
    offset: float
    offset_stderr: float
    stiffness_window: float
    stiffness_points: int
    stiffness_within_tolerance: bool
    peak_force: float
    peak_slip: float
    peak_band_slip: float | None
    linear_end: float
    final_force: float
    linear: Section
    transitional: Section | None
    frictional: Section | None
    branch: Literal["positive", "negative"]
    linear_tolerance: float
    departure: float
    sliding_tolerance: float
    stiffness_fit: str = "line"
    sliding_sigma: float = float("nan")
    sliding_estimate: float | None = None

    @property
    def sliding_slip(self) -> float | None:
        """Old name of :attr:`peak_band_slip` (the near-peak band entry, not full sliding)."""
        return self.peak_band_slip

    @property
    def sweep_end(self) -> float:
        """The slip at the end of the branch (largest ``|s|``), signed."""
        return self.sections[-1].end

    @property
    def sliding_beyond_sweep(self) -> bool | None:
        """True if :attr:`sliding_estimate` lies beyond the end of the sweep (None if
        there is no estimate)."""
        if self.sliding_estimate is None:
            return None
        return abs(self.sliding_estimate) > abs(self.sweep_end)

    @property
    def sections(self) -> tuple[Section, ...]:
        """The sections that exist, in order from zero slip outwards."""
        return tuple(s for s in (self.linear, self.transitional, self.frictional)
                     if s is not None)


def characterize(slip: ArrayLike, force: ArrayLike, *, branch: Branch = "auto",
                 linear_tolerance: float = 0.005, departure: float = 0.05,
                 sliding_tolerance: float = 0.01, z: float = 2.0, min_points: int = 4,
                 window_cap: float = 0.5,
                 stiffness_fit: Literal["line", "curved"] = "line",
                 slip_kind: SlipScale | None = None) -> Characteristics:
    """Characteristic values of the force curve ``force(slip)`` (see the module docstring).

    Args:
        slip: slip values, shape (n,), strictly monotone (any order of the two), in
            rad for a slip angle, plain numbers for a slip ratio or theoretical slip.
        force: force [N], shape (n,).
        branch: which side of zero slip the peak, sliding and sections refer to;
            ``"auto"`` takes the side that extends further. The stiffness and offset
            use the points on both sides.
        linear_tolerance: how far the slopes of the zero-slip windows may differ,
            relative [-] (on top of ``z`` standard errors).
        departure: end of the linear section: ``|F - (F_0 + C s)| > departure |C s|`` [-].
        sliding_tolerance: width of the full-sliding band as a fraction of
            ``|F_peak - F_0|`` [-]; for noisy data make it a few times the scatter.
        z: how many standard errors of a window's slope count as noise.
        min_points: fewest points in the zero-slip fit (>= 3).
        window_cap: the window never takes points whose force differs from the force at
            the smallest ``|s|`` by more than this share of the curve's largest difference.
        stiffness_fit: ``"line"`` (default) or ``"curved"`` (line plus ``c_2 s|s|``);
            prefer ``"curved"`` for one-sided sweeps (module docstring).
        slip_kind: what ``slip`` is, ``"slip_angle"`` [rad], ``"slip_ratio"`` [-] or
            ``"theoretical"`` [-], for :attr:`Characteristics.sliding_estimate`
            (default None: no estimate in slip units, ``sliding_sigma`` only).

    Raises:
        ValueError: arrays of different or wrong shape, non-finite values, slip not
            strictly monotone, fewer than ``min_points`` points, an empty branch.
    """
    if stiffness_fit not in ("line", "curved"):
        raise ValueError(f"stiffness_fit must be 'line' or 'curved' (got {stiffness_fit!r})")
    if stiffness_fit == "curved" and min_points < 4:
        raise ValueError(f"min_points must be >= 4 for the curved fit (got {min_points})")
    for name, value in (("linear_tolerance", linear_tolerance), ("departure", departure),
                        ("sliding_tolerance", sliding_tolerance), ("window_cap", window_cap)):
        if not value > 0:
            raise ValueError(f"{name} must be > 0 (got {value!r})")
    if not z >= 0:
        raise ValueError(f"z must be >= 0 (got {z!r})")
    if slip_kind not in (None, "slip_angle", "slip_ratio", "theoretical"):
        raise ValueError("slip_kind must be 'slip_angle', 'slip_ratio', 'theoretical' or "
                         f"None (got {slip_kind!r})")
    s, f = _validated(slip, force, min_points)
    fit = _zero_slip_fit(s, f, linear_tolerance, z, min_points, window_cap,
                         stiffness_fit == "curved")
    c, f0 = fit.slope, fit.intercept
    if c < 0.0:
        # Force falling with slip (e.g. the SAE sign of F_y): characterise -F, flip back.
        r = characterize(s, -f, branch=branch, linear_tolerance=linear_tolerance,
                         departure=departure, sliding_tolerance=sliding_tolerance, z=z,
                         min_points=min_points, window_cap=window_cap,
                         stiffness_fit=stiffness_fit, slip_kind=slip_kind)
        return replace(r, stiffness=-r.stiffness, offset=-r.offset,
                       peak_force=-r.peak_force, final_force=-r.final_force)

    if branch == "auto":
        branch = "positive" if s[-1] >= -s[0] * (1.0 - 1e-9) else "negative"
    if branch not in ("positive", "negative"):
        raise ValueError(f"branch must be 'auto', 'positive' or 'negative' (got {branch!r})")
    sign = 1.0 if branch == "positive" else -1.0
    on = sign * s >= 0.0
    if np.count_nonzero(on) < 2:
        raise ValueError(f"the {branch} branch has fewer than 2 points")
    # Work on the positive branch of (sign s, sign F): increasing slip, rising force.
    bs, bf = sign * s[on], sign * f[on]
    order = np.argsort(bs)
    bs, bf = bs[order], bf[order]
    bc, bf0 = c, sign * f0          # the line sign*(f0 + c s) = bf0 + c bs

    ipk = int(np.argmax(bf))
    peak = float(bf[ipk])
    rise = abs(peak - bf0)

    # Near-peak band: enter F >= peak - tol * rise and stay in it up to the peak.
    band = peak - sliding_tolerance * rise
    below = np.nonzero(bf[: ipk + 1] < band)[0]
    sliding: float | None
    if below.size == 0:
        sliding = float(bs[0])
    else:
        j = int(below[-1])
        sliding = _crossing(bs[j], bs[j + 1], bf[j] - band, bf[j + 1] - band)
        if ipk == bs.size - 1 and _still_rising(bs[j + 1:], bf[j + 1:], z, peak,
                                                peak - band):
            sliding = None          # the peak is the last sample and the force rises to it

    # Linear section: from the window edge on, the last point within `departure` of the line.
    # Inside the window of a curved fit the fitted c_2 s|s| says where the line is left:
    # |c_2| s^2 = departure C s at s = departure C / |c_2| (if c_2 is more than noise).
    significant = abs(fit.curvature) > z * fit.curvature_stderr and fit.curvature != 0.0
    inside = departure * bc / abs(fit.curvature) if significant else math.inf
    line = bf0 + bc * bs
    with np.errstate(divide="ignore", invalid="ignore"):
        dep = np.abs(bf - line) / np.abs(bc * bs)
    stop = ipk if sliding is not None else bs.size - 1
    cand = np.nonzero((bs >= fit.window * (1 - 1e-12)) & (np.arange(bs.size) <= stop))[0]
    ok = cand[dep[cand] <= departure]
    if inside < fit.window:
        linear_end = min(inside, float(bs[-1]))
    elif cand.size == 0:
        linear_end = min(fit.window, float(bs[-1]))
    elif ok.size == 0:
        linear_end = float(bs[cand[0]])
    elif ok[-1] == bs.size - 1:
        linear_end = float(bs[-1])            # linear to the end of the sweep
    else:
        k = int(ok[-1])
        linear_end = _crossing(bs[k], bs[k + 1], dep[k] - departure, dep[k + 1] - departure)
    if sliding is not None and linear_end > sliding:
        linear_end = sliding

    end = float(bs[-1])
    start = float(bs[0])
    linear = Section("linear", sign * start, sign * linear_end)
    trans_end = sliding if sliding is not None else end
    transitional = (Section("transitional", sign * linear_end, sign * trans_end)
                    if trans_end > linear_end else None)
    frictional = (Section("frictional", sign * sliding, sign * end)
                  if sliding is not None and end > sliding else None)
    sigma_sl = 3.0 * rise / bc if bc > 0 else math.inf
    return Characteristics(
        stiffness=c, stiffness_stderr=fit.slope_stderr, offset=f0,
        offset_stderr=fit.intercept_stderr, stiffness_window=fit.window,
        stiffness_points=fit.points, stiffness_within_tolerance=fit.within_tolerance,
        peak_force=sign * peak, peak_slip=sign * float(bs[ipk]),
        peak_band_slip=None if sliding is None else sign * sliding,
        linear_end=sign * linear_end, final_force=sign * float(bf[-1]),
        linear=linear, transitional=transitional, frictional=frictional, branch=branch,
        linear_tolerance=linear_tolerance, departure=departure,
        sliding_tolerance=sliding_tolerance, stiffness_fit=stiffness_fit,
        sliding_sigma=sign * sigma_sl, sliding_estimate=_slip_of_sigma(sign * sigma_sl,
                                                                        slip_kind))


# --------------------------------------------------------------------------- helpers


@dataclass(frozen=True)
class _LineFit:
    slope: float
    intercept: float
    slope_stderr: float
    intercept_stderr: float
    window: float
    points: int
    within_tolerance: bool
    curvature: float = 0.0      # c_2 of the curved fit [N per unit slip^2], 0 for a line
    curvature_stderr: float = 0.0


def _validated(slip: ArrayLike, force: ArrayLike, min_points: int) -> tuple[FloatArray, ...]:
    s = np.asarray(slip, dtype=np.float64)
    f = np.asarray(force, dtype=np.float64)
    if s.ndim != 1 or f.shape != s.shape:
        raise ValueError(f"slip and force must be 1-D of equal length (got shapes {s.shape} "
                         f"and {f.shape})")
    if min_points < 3:
        raise ValueError(f"min_points must be >= 3 (got {min_points})")
    if s.size < min_points:
        raise ValueError(f"need at least {min_points} points (got {s.size})")
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(f))):
        raise ValueError("slip and force must be finite")
    d = np.diff(s)
    if not (np.all(d > 0) or np.all(d < 0)):
        raise ValueError("slip must be strictly monotone")
    order = np.argsort(s)
    return s[order], f[order]


def _still_rising(s: FloatArray, f: FloatArray, z: float, peak: float, width: float) -> bool:
    """Whether the in-band points ``(s, f)`` that end at the peak still rise.

    True for fewer than 3 points, or when the slope of a line through the last half of
    them (at least 3) exceeds ``z`` standard errors and, kept over all of them, would
    climb more than a quarter of the band's ``width`` [N] (and 1e-9 of the peak:
    rounding). A saturated noise-free curve that creeps up by 0.003 N/deg to its last
    sample was "still rising" (its band points had climbed 0.8 N, nearly all of it
    before saturating); a curve whose end still climbs is.
    """
    n = s.size
    if n < 3:
        return True
    k = min(n - 3, n // 2)              # the last half, at least 3 points
    ts, tf = s[k:], f[k:]
    m = ts.size
    x = np.column_stack([np.ones(m), ts - ts.mean()])
    b, *_ = np.linalg.lstsq(x, tf, rcond=None)
    resid = tf - x @ b
    se = math.sqrt(float(resid @ resid) / (m - 2) / float(np.sum((ts - ts.mean()) ** 2)))
    slope = float(b[1])
    climb = slope * float(s[-1] - s[0])
    return slope > z * se and climb > max(1e-9 * abs(peak), 0.25 * width)


def _slip_of_sigma(sigma: float, kind: SlipScale | None) -> float | None:
    """The slip of theoretical slip ``sigma`` [-]: alpha = atan(sigma), kappa = sigma /
    (1 - sigma) (None for sigma >= 1 or an infinite sigma), or sigma itself."""
    if kind is None or not math.isfinite(sigma):
        return None
    if kind == "slip_angle":
        return math.atan(sigma)
    if kind == "slip_ratio":
        return sigma / (1.0 - sigma) if sigma < 1.0 else None
    return sigma


def _crossing(x0: float, x1: float, y0: float, y1: float) -> float:
    """Where the straight line through (x0, y0), (x1, y1) crosses y = 0."""
    if y1 == y0:
        return float(x1)
    return float(x0 + (x1 - x0) * (-y0) / (y1 - y0))


def _zero_slip_fit(s: FloatArray, f: FloatArray, tol: float, z: float, min_points: int,
                   cap: float, curved: bool) -> _LineFit:
    """Least-squares line through the points with ``|s| <= w``, w by the ICI rule.

    Windows grow through the distinct values of |s|; each gives a slope b and its
    standard error se. The interval ``b +- (tol/2 |b| + z se)`` of every window so far
    must share a point with all earlier ones; the last window for which they do is used.
    """
    abs_s = np.abs(s)
    ref = f[np.argmin(abs_s)]
    span = float(np.max(np.abs(f - ref)))
    ws = np.unique(abs_s)
    # |s| values equal to rounding (a grid like -15:0.1:15) make one symmetric window
    ws = ws[np.append(np.diff(ws) > 1e-9 * ws[1:], True)]
    chosen: _LineFit | None = None
    lo, hi = -np.inf, np.inf
    accepted = 0
    for w in ws:
        inside = abs_s <= w
        n = int(np.count_nonzero(inside))
        if n < min_points or w == 0.0:
            continue
        if chosen is not None and np.max(np.abs(f[inside] - ref)) > cap * span:
            break
        fit = _line_fit(s[inside] / w, f[inside], w, n, curved)
        half = 0.5 * tol * abs(fit.slope) + z * fit.slope_stderr
        lo, hi = max(lo, fit.slope - half), min(hi, fit.slope + half)
        if lo > hi:
            break
        chosen = fit
        accepted += 1
    if chosen is None:
        raise ValueError(f"need at least {min_points} points with slip != 0 near zero slip")
    if accepted == 1:
        log.warning("zero-slip fit: the slopes of the two smallest windows (from |s| <= %.4g, "
                    "%d points) differ by more than the tolerance %.3g; using the smallest "
                    "(sample more finely near zero slip)", chosen.window, chosen.points, tol)
    return replace(chosen, within_tolerance=accepted > 1)


def _line_fit(t: FloatArray, y: FloatArray, w: float, n: int, curved: bool) -> _LineFit:
    """``y = b0 + b1 t (+ b2 t|t|)`` through scaled slip ``t = s / w``; slope per unit s."""
    cols = [np.ones(n), t, t * np.abs(t)] if curved else [np.ones(n), t]
    x1 = np.column_stack(cols)
    b, *_ = np.linalg.lstsq(x1, y, rcond=None)
    resid = y - x1 @ b
    p = len(cols)
    sigma2 = float(resid @ resid) / (n - p) if n > p else 0.0
    cov = sigma2 * np.linalg.inv(x1.T @ x1)
    return _LineFit(slope=float(b[1] / w), intercept=float(b[0]),
                    slope_stderr=float(np.sqrt(cov[1, 1]) / w),
                    intercept_stderr=float(np.sqrt(cov[0, 0])), window=float(w), points=n,
                    within_tolerance=True, curvature=float(b[2] / w**2) if curved else 0.0,
                    curvature_stderr=float(np.sqrt(cov[2, 2]) / w**2) if curved else 0.0)
