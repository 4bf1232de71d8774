"""Pacejka's Magic Formula: evaluation and a least-squares fit to any pure-slip curve.

    F(s) = D sin(C atan(B x - E (B x - atan(B x)))) + S_v,     x = s + S_h

with ``s`` the slip (slip angle [rad] or slip ratio [-]), B the stiffness factor
[1 per unit slip], C the shape factor [-], D the peak factor [N], E the curvature factor
[-], S_h the horizontal shift [unit slip] and S_v the vertical shift [N]. The slip
stiffness at ``x = 0`` is ``B C D`` [N per unit slip]; for ``C > 1`` and ``E <= 1`` the
peak is ``D + S_v`` and the force at large slip tends to ``D sin(C pi / 2) + S_v``.

:func:`fit_magic_formula` fits the six parameters with ``scipy.optimize.least_squares``
(trust-region reflective, bounds below) from initial guesses taken from the curve's
characteristic values (:func:`~treadsim.analysis.characteristics.characterize`):
D from the peak, C from the fall after the peak (``C = 2 - (2/pi) asin(y_end / D)``,
Pacejka's rule, within [1.05, 1.9]), B from the slope ``B C D = stiffness``, E from the
slip at the peak, S_v from the zero-slip offset. Parameters can be held fixed. The
standard uncertainties are the square roots of the diagonal of
``(J^T J)^-1 * RSS / (n - p)`` at the solution (J the Jacobian of the residuals, p the
number of free parameters): linearised, for independent errors of equal variance.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares

from .characteristics import characterize

__all__ = ["MagicFormula", "MagicFormulaFit", "magic_formula", "fit_magic_formula",
           "initial_guess", "PARAMETERS"]

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

#: parameter names, in the order of :attr:`MagicFormulaFit.covariance`
PARAMETERS = ("B", "C", "D", "E", "Sh", "Sv")


def magic_formula(slip: ArrayLike, B: float, C: float, D: float, E: float,
                  Sh: float = 0.0, Sv: float = 0.0) -> FloatArray:
    """``D sin(C atan(B x - E (B x - atan(B x)))) + S_v`` with ``x = slip + S_h`` [N].

    Args:
        slip: slip, any shape (rad or -).
        B: stiffness factor [1/unit slip]; C: shape factor [-]; D: peak factor [N];
        E: curvature factor [-]; Sh: horizontal shift [unit slip]; Sv: vertical shift [N].

    Returns:
        The force [N], shape of ``slip``.
    """
    bx = B * (np.asarray(slip, dtype=np.float64) + Sh)
    return D * np.sin(C * np.arctan(bx - E * (bx - np.arctan(bx)))) + Sv


@dataclass(frozen=True)
class MagicFormula:
    """One set of Magic Formula parameters (units in :func:`magic_formula`).

    Call it on slip values to evaluate the formula.
    """

    B: float
    C: float
    D: float
    E: float
    Sh: float = 0.0
    Sv: float = 0.0

    def __call__(self, slip: ArrayLike) -> FloatArray:
        return magic_formula(slip, self.B, self.C, self.D, self.E, self.Sh, self.Sv)

    @property
    def stiffness(self) -> float:
        """Slip stiffness at ``x = 0``, ``B C D`` [N per unit slip]."""
        return self.B * self.C * self.D

    def as_dict(self) -> dict[str, float]:
        """``{"B": ..., "C": ..., "D": ..., "E": ..., "Sh": ..., "Sv": ...}``."""
        return {name: getattr(self, name) for name in PARAMETERS}


@dataclass(frozen=True)
class MagicFormulaFit:
    """Result of :func:`fit_magic_formula`.

    Attributes:
        params: the fitted parameters.
        stderr: their standard uncertainties, same units (0 for fixed parameters, NaN
            for parameters that ended at a bound).
        covariance: linearised covariance of (B, C, D, E, Sh, Sv), shape (6, 6), with
            the fixed and at-bound parameters held; zero rows and columns for fixed
            parameters, NaN for those at a bound.
        residuals: data minus fit [N], shape (n,), in the order of the slip passed in.
        residual_rms: ``sqrt(mean(residuals^2))`` [N].
        dof: degrees of freedom, n minus the number of free parameters.
        fixed: names of the parameters held fixed.
        at_bound: names of the free parameters that ended at a bound.
        success, message, nfev: from ``scipy.optimize.least_squares``.
    """

    params: MagicFormula
    stderr: MagicFormula
    covariance: FloatArray
    residuals: FloatArray
    residual_rms: float
    dof: int
    fixed: tuple[str, ...]
    at_bound: tuple[str, ...]
    success: bool
    message: str
    nfev: int

    def correlation(self) -> FloatArray:
        """Correlation matrix of the parameters, shape (6, 6) (NaN rows for fixed ones)."""
        sd = np.sqrt(np.diag(self.covariance))
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.covariance / np.outer(sd, sd)


def initial_guess(slip: ArrayLike, force: ArrayLike) -> MagicFormula:
    """Initial Magic Formula parameters from the curve's characteristic values.

    Args:
        slip: shape (n,), strictly monotone; force: [N], shape (n,).
    """
    s = np.asarray(slip, dtype=np.float64)
    ch = characterize(s, force)
    sign = 1.0 if ch.peak_force - ch.offset >= 0 else -1.0
    d = ch.peak_force - ch.offset
    if d == 0.0:
        d = sign * max(float(np.ptp(np.asarray(force, dtype=np.float64))), 1e-12)
    ratio = float(np.clip((ch.final_force - ch.offset) / d, 0.0, 1.0))
    c = float(np.clip(2.0 - 2.0 / math.pi * math.asin(ratio), 1.05, 1.9))
    stiffness = ch.stiffness if ch.stiffness * d > 0 else d / max(abs(ch.peak_slip), 1e-12)
    b = abs(stiffness / (c * d))
    xm = abs(ch.peak_slip)
    e = 0.0
    if b * xm > 0:
        num = b * xm - math.tan(math.pi / (2.0 * c))
        den = b * xm - math.atan(b * xm)
        e = float(np.clip(num / den, -5.0, 0.9)) if den > 0 else 0.0
    return MagicFormula(B=b, C=c, D=d, E=e, Sh=0.0, Sv=ch.offset)


def fit_magic_formula(slip: ArrayLike, force: ArrayLike, *,
                      initial: MagicFormula | None = None,
                      fixed: Mapping[str, float] | None = None,
                      bounds: Mapping[str, tuple[float, float]] | None = None,
                      loss: str = "linear") -> MagicFormulaFit:
    """Fit the Magic Formula to ``force(slip)`` by least squares.

    Args:
        slip: slip values, shape (n,) (rad or -), strictly monotone.
        force: force [N], shape (n,).
        initial: starting parameters; default :func:`initial_guess`. When not given,
            the fit is also started from C = 1.3 and C = 1.6 and the best is kept.
        fixed: parameters held at given values, e.g. ``{"Sh": 0.0, "Sv": 0.0}``. Default:
            none for a sweep on both sides of zero slip; ``{"Sh": 0.0}`` for a one-sided
            sweep (there S_h and S_v are nearly interchangeable); ``{}`` frees all six.
        bounds: per-parameter ``(low, high)`` replacing the defaults: B >= 0,
            0.1 <= C <= 2 (C > 2 turns the force negative at large slip), D of the sign
            of the initial D, E <= 1, ``|S_h| <= 0.1 max|slip|``, ``|S_v| <= 0.2 |D|``.
        loss: ``least_squares`` loss; ``"soft_l1"`` or ``"huber"`` for outliers (then
            the uncertainties are only indicative).

    Returns:
        The fit with parameters, uncertainties, residuals and their RMS.

    Raises:
        ValueError: mismatched or too short arrays (n must exceed the number of free
            parameters), non-finite values, unknown parameter names.
    """
    s = np.asarray(slip, dtype=np.float64)
    f = np.asarray(force, dtype=np.float64)
    if s.ndim != 1 or f.shape != s.shape:
        raise ValueError(f"slip and force must be 1-D of equal length (got {s.shape}, {f.shape})")
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(f))):
        raise ValueError("slip and force must be finite")
    if fixed is None:
        one_sided = s.min() >= -0.05 * np.abs(s).max() or s.max() <= 0.05 * np.abs(s).max()
        fixed = {"Sh": 0.0} if one_sided else {}
        if one_sided:
            log.info("Magic Formula fit: one-sided sweep, S_h held at 0 (pass fixed={} to "
                     "free it)")
    fixed = dict(fixed)
    for name in [*fixed, *(bounds or {})]:
        if name not in PARAMETERS:
            raise ValueError(f"unknown Magic Formula parameter {name!r} (known: "
                             f"{', '.join(PARAMETERS)})")
    free = [p for p in PARAMETERS if p not in fixed]
    if s.size <= len(free):
        raise ValueError(f"need more than {len(free)} points to fit {len(free)} parameters "
                         f"(got {s.size})")

    starts = [initial] if initial is not None else _starts(initial_guess(s, f))
    lo_hi = _bounds(starts[0], s, bounds or {})
    best = None
    for start in starts:
        lo = np.array([lo_hi[p][0] for p in free])
        hi = np.array([lo_hi[p][1] for p in free])
        x0 = np.clip(np.array([getattr(start, p) for p in free]), lo, hi)

        def residual(x: FloatArray) -> FloatArray:
            p = dict(fixed, **dict(zip(free, x, strict=True)))
            return magic_formula(s, **p) - f

        res = least_squares(residual, x0, bounds=(lo, hi), method="trf", x_scale="jac",
                            loss=loss, xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=2000)
        if best is None or res.cost < best.cost:
            best = res
    assert best is not None
    values = dict(fixed, **dict(zip(free, best.x, strict=True)))
    params = MagicFormula(**{k: float(v) for k, v in values.items()})
    resid = f - params(s)
    dof = s.size - len(free)
    at_bound = tuple(p for k, p in enumerate(free) if best.active_mask[k] != 0)
    if at_bound:
        log.warning("Magic Formula fit: %s at a bound (uncertainty reported as NaN)",
                    ", ".join(at_bound))
    # Linearised covariance of the free parameters off the bounds, the others held.
    rss = float(resid @ resid)
    inner = [k for k, p in enumerate(free) if p not in at_bound]
    jac = best.jac[:, inner]
    cov_inner = np.linalg.pinv(jac.T @ jac) * (rss / dof)
    cov = np.zeros((6, 6))
    idx = [PARAMETERS.index(free[k]) for k in inner]
    cov[np.ix_(idx, idx)] = cov_inner
    for p in at_bound:
        cov[PARAMETERS.index(p), :] = cov[:, PARAMETERS.index(p)] = np.nan
    sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))          # NaN stays NaN
    return MagicFormulaFit(
        params=params, stderr=MagicFormula(*(float(v) for v in sd)), covariance=cov,
        residuals=resid,
        residual_rms=float(np.sqrt(np.mean(resid**2))), dof=dof,
        fixed=tuple(p for p in PARAMETERS if p in fixed), at_bound=at_bound,
        success=bool(best.success),
        message=str(best.message), nfev=int(best.nfev))


def _starts(guess: MagicFormula) -> list[MagicFormula]:
    """The guess, and the same with C = 1.3 and C = 1.6 (B rescaled to keep B C D)."""
    out = [guess]
    for c in (1.3, 1.6):
        if abs(c - guess.C) > 0.05:
            out.append(MagicFormula(B=guess.B * guess.C / c, C=c, D=guess.D, E=0.0,
                                    Sh=guess.Sh, Sv=guess.Sv))
    return out


def _bounds(guess: MagicFormula, s: FloatArray,
            user: Mapping[str, tuple[float, float]]) -> dict[str, tuple[float, float]]:
    reach = float(np.abs(s).max())
    d = abs(guess.D) if guess.D != 0 else 1.0
    out = {
        "B": (0.0, np.inf),
        "C": (0.1, 2.0),
        "D": (0.0, np.inf) if guess.D >= 0 else (-np.inf, 0.0),
        "E": (-np.inf, 1.0),
        "Sh": (-0.1 * reach, 0.1 * reach),
        "Sv": (-0.2 * d, 0.2 * d),
    }
    out.update({k: (float(v[0]), float(v[1])) for k, v in user.items()})
    return out
