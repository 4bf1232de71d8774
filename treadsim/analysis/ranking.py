"""Compound rankings on two machines and the correlation between them (seed Fig. 24).

Given one characteristic value per compound on each of two machines (for example the
LAT100 cornering stiffness and the tire alpha-sweep cornering stiffness),
:func:`compare_rankings` ranks the compounds on each and reports the Pearson and
Spearman correlations between the two sets of values with confidence intervals:

* **Pearson r** with the Fisher z-transform: ``z = atanh(r)`` is close to normal with
  standard error ``1 / sqrt(n - 3)``; the interval ``tanh(z -+ z_crit / sqrt(n - 3))``,
  ``z_crit`` the two-sided normal quantile. This is the interval
  ``scipy.stats.pearsonr(x, y).confidence_interval()`` gives.
* **Spearman rho** (Pearson r of the ranks, ties averaged) with the Fisher transform and
  the Bonett-Wright (2000) standard error ``sqrt((1 + rho^2 / 2) / (n - 3))``.
* p-values from ``scipy.stats.pearsonr`` (exact, for normal data) and
  ``scipy.stats.spearmanr`` (t-distribution approximation; for n below about 10 it is
  only indicative).

With ``n <= 3`` compounds the intervals are the whole range (-1, 1); with ``|r| = 1``
they collapse to the point. The values are dimensionless; the inputs may be in any
units (the same on all compounds of one machine).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats

__all__ = ["Correlation", "RankComparison", "rank", "correlate", "compare_rankings"]


@dataclass(frozen=True)
class Correlation:
    """Pearson and Spearman correlation of two samples with confidence intervals.

    Attributes:
        n: number of pairs.
        pearson_r: Pearson's r [-].
        pearson_ci: its confidence interval (Fisher z) [-].
        pearson_p: two-sided p-value of r = 0 (``scipy.stats.pearsonr``).
        spearman_rho: Spearman's rho [-].
        spearman_ci: its confidence interval (Fisher z, Bonett-Wright standard error).
        spearman_p: two-sided p-value of rho = 0 (``scipy.stats.spearmanr``).
        confidence: the confidence level of the intervals, e.g. 0.95.
    """

    n: int
    pearson_r: float
    pearson_ci: tuple[float, float]
    pearson_p: float
    spearman_rho: float
    spearman_ci: tuple[float, float]
    spearman_p: float
    confidence: float


@dataclass(frozen=True)
class RankComparison:
    """Compounds ranked on two machines, and the correlation of their values.

    Attributes:
        compounds: compound names, sorted by their rank on machine x.
        x, y: the values on machines x and y, in the order of ``compounds``.
        rank_x, rank_y: ranks (1 = largest value when ``descending``; ties averaged).
        x_label, y_label: names of the two machines / quantities.
        correlation: Pearson and Spearman correlation of x and y.
    """

    compounds: tuple[str, ...]
    x: tuple[float, ...]
    y: tuple[float, ...]
    rank_x: tuple[float, ...]
    rank_y: tuple[float, ...]
    x_label: str
    y_label: str
    correlation: Correlation

    def table(self) -> str:
        """A plain-text table: compound, value and rank on each machine, and the correlations."""
        w = max(8, *(len(c) for c in self.compounds))
        lines = [f"{'compound':<{w}}  {self.x_label:>12} {'rank':>5}  "
                 f"{self.y_label:>12} {'rank':>5}"]
        for row in zip(self.compounds, self.x, self.rank_x, self.y, self.rank_y, strict=True):
            c, x, rx, y, ry = row
            lines.append(f"{c:<{w}}  {x:>12.5g} {rx:>5g}  {y:>12.5g} {ry:>5g}")
        k = self.correlation
        pct = f"{100 * k.confidence:g} %"
        lines.append(f"Pearson r = {k.pearson_r:.3f} ({pct} CI {k.pearson_ci[0]:.3f} .. "
                     f"{k.pearson_ci[1]:.3f}, p = {k.pearson_p:.3g})")
        lines.append(f"Spearman rho = {k.spearman_rho:.3f} ({pct} CI {k.spearman_ci[0]:.3f} "
                     f".. {k.spearman_ci[1]:.3f}, p = {k.spearman_p:.3g}), n = {k.n}")
        return "\n".join(lines)


def rank(values: Mapping[str, float], *, descending: bool = True) -> dict[str, float]:
    """Rank of each compound: 1 for the largest value (``descending``) or the smallest.

    Ties get the average of the ranks they span (``scipy.stats.rankdata``).

    Raises:
        ValueError: no values, or a value that is not finite.
    """
    names = list(values)
    v = np.array([values[c] for c in names], dtype=np.float64)
    if v.size == 0:
        raise ValueError("no values to rank")
    if not np.all(np.isfinite(v)):
        bad = [c for c, x in zip(names, v, strict=True) if not np.isfinite(x)]
        raise ValueError(f"values must be finite (not: {', '.join(bad)})")
    r = stats.rankdata(-v if descending else v, method="average")
    return {c: float(x) for c, x in zip(names, r, strict=True)}


def _fisher_ci(r: float, se: float, confidence: float) -> tuple[float, float]:
    if not math.isfinite(se):
        return (-1.0, 1.0)
    if abs(r) >= 1.0:
        return (float(r), float(r))
    z = math.atanh(r)
    half = float(stats.norm.ppf(0.5 + confidence / 2.0)) * se
    return (math.tanh(z - half), math.tanh(z + half))


def correlate(x: ArrayLike, y: ArrayLike, *, confidence: float = 0.95) -> Correlation:
    """Pearson and Spearman correlation of paired samples, shape (n,) each, n >= 3.

    Raises:
        ValueError: different lengths, fewer than 3 pairs, non-finite values, or a
            sample that is constant (its correlation is undefined).
    """
    a = np.asarray(x, dtype=np.float64)
    b = np.asarray(y, dtype=np.float64)
    if a.ndim != 1 or a.shape != b.shape:
        raise ValueError(f"x and y must be 1-D of equal length (got {a.shape}, {b.shape})")
    n = int(a.size)
    if n < 3:
        raise ValueError(f"need at least 3 pairs (got {n})")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError("x and y must be finite")
    if np.ptp(a) == 0 or np.ptp(b) == 0:
        raise ValueError("x and y must not be constant (the correlation is undefined)")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1) (got {confidence})")
    pr = stats.pearsonr(a, b)
    sr = stats.spearmanr(a, b)
    r = float(np.clip(pr.statistic, -1.0, 1.0))
    rho = float(np.clip(sr.statistic, -1.0, 1.0))
    se_r = 1.0 / math.sqrt(n - 3) if n > 3 else math.inf
    se_rho = math.sqrt((1.0 + rho**2 / 2.0) / (n - 3)) if n > 3 else math.inf
    return Correlation(n=n, pearson_r=r, pearson_ci=_fisher_ci(r, se_r, confidence),
                       pearson_p=float(pr.pvalue), spearman_rho=rho,
                       spearman_ci=_fisher_ci(rho, se_rho, confidence),
                       spearman_p=float(sr.pvalue), confidence=confidence)


def compare_rankings(x: Mapping[str, float], y: Mapping[str, float], *,
                     x_label: str = "x", y_label: str = "y", descending: bool = True,
                     confidence: float = 0.95) -> RankComparison:
    """Rank compounds on two machines and correlate their values.

    Args:
        x: compound -> value on the first machine (e.g. LAT100 cornering stiffness [N/rad]).
        y: compound -> value on the second machine (e.g. tire cornering stiffness [N/rad]).
        x_label, y_label: names for the table.
        descending: rank 1 for the largest value (default) or for the smallest.
        confidence: confidence level of the intervals.

    Raises:
        ValueError: the two mappings name different compounds, or see :func:`correlate`.
    """
    only_x, only_y = sorted(set(x) - set(y)), sorted(set(y) - set(x))
    if only_x or only_y:
        raise ValueError(f"both machines need the same compounds (only in {x_label}: "
                         f"{', '.join(only_x) or '-'}; only in {y_label}: "
                         f"{', '.join(only_y) or '-'})")
    rx, ry = rank(x, descending=descending), rank(y, descending=descending)
    names = sorted(x, key=lambda c: (rx[c], c))
    corr = correlate([x[c] for c in names], [y[c] for c in names], confidence=confidence)
    return RankComparison(
        compounds=tuple(names), x=tuple(float(x[c]) for c in names),
        y=tuple(float(y[c]) for c in names), rank_x=tuple(rx[c] for c in names),
        rank_y=tuple(ry[c] for c in names), x_label=x_label, y_label=y_label,
        correlation=corr)
