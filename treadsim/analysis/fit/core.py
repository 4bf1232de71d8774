"""The least-squares driver of :func:`fit_scenario` (see the module docstring of
:mod:`treadsim.analysis.fit`)."""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from ...errors import ScenarioError, TreadsimError
from ...scenario_schema import Scenario
from ..measured import MeasuredCurve
from .model import Evaluator, Rejected, base_scenario, check_machine, fitted_text, match_test
from .parameters import parameter_spec
from .results import FitCurve, FitResult, FittedParameter, short
from .uncertainty import covariance, degeneracy, slip_stiffnesses

__all__ = ["fit_scenario", "FIT_MODELS", "FitModel"]

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
FitModel = Literal["closed-form", "bristle"]
FIT_MODELS: tuple[FitModel, ...] = ("closed-form", "bristle")
"""The solver methods a fit evaluates its model with (names in :data:`treadsim.solvers.METHODS`)."""


def check_distinct(names: Sequence[str]) -> None:
    """Refuse parameter names given more than once (ScenarioError)."""
    if len(set(names)) != len(names):
        raise ScenarioError(f"parameters repeat: {', '.join(names)}")


def fit_scenario(scenario: Scenario | str | Path, curves: MeasuredCurve | Sequence[MeasuredCurve],
                 test_name: str | Sequence[str], params: str | Sequence[str],
                 method: FitModel = "closed-form", *,
                 initial: Mapping[str, float] | None = None,
                 bounds: Mapping[str, tuple[float, float]] | None = None,
                 sigma: float | Sequence[float] | None = None,
                 log_params: bool = True, grid: tuple[int, int] | None = None,
                 warm_start: bool = True, diff_step: float | None = None,
                 max_nfev: int | None = None, identifiability_tol: float = 1e-3,
                 threads: int | None = None) -> FitResult:
    """Fit dotted scenario values to measured curves by least squares.

    Args:
        scenario: the base scenario (from :func:`treadsim.load_scenario`) or its file.
        curves: one or several measured curves. Each is evaluated with its own load and
            speed (from its metadata) and its own slip points.
        test_name: the test to evaluate the curves with, or several tests: then each
            curve takes the one whose slip sweep is of the curve's kind (slip angle or
            slip ratio). A swept slip input of the other kind is set to 0 (pure slip).
        params: dotted keys to fit (a list or ``"a,b,c"``), see :mod:`treadsim.analysis.fit`.
        method: the model, ``"closed-form"`` or ``"bristle"`` (:data:`FIT_MODELS`).
        initial: start values in the base file's units (default: the base file's values).
        bounds: ``{name: (low, high)}`` in the base file's units (default: > 0, and
            friction coefficients <= 5).
        sigma: standard deviation of the data [N], one for all curves or one per curve:
            residuals are divided by it (default: unweighted).
        log_params: fit ``log(v / v_0)`` (default) instead of ``v``.
        grid: ``(nx, ny)`` for the bristle evaluations (default: the scenario's grid).
            The fitted scenario keeps the base grid.
        warm_start: start a bristle fit from the closed-form fit (when the closed form
            can honour the scenario and no ``initial`` is given).
        diff_step: relative finite-difference step (default: scipy's for the closed
            form, 1e-3 for the bristle solver, whose forces are only piecewise smooth
            in the parameters on a finite grid).
        max_nfev: most model evaluations (default 100 per parameter).
        identifiability_tol: a direction with a singular value below this share of the
            largest (column-normalised Jacobian) counts as not determined.
        threads: threads of the bristle kernels.

    Returns:
        The fit (see :class:`FitResult`).

    Raises:
        ScenarioError: an unknown test or parameter, a parameter that is not in the base
            file, a curve that no test can take, bad bounds.
        TreadsimError: a model evaluation failed (a trial scenario that does not
            validate, or a solver failure).
    """
    base, data = base_scenario(scenario)
    curves = [curves] if isinstance(curves, MeasuredCurve) else list(curves)
    if not curves:
        raise ScenarioError("needs at least one measured curve")
    names = [p.strip() for p in (params.split(",") if isinstance(params, str) else params)]
    names = [n for n in names if n]
    if not names:
        raise ScenarioError("needs at least one parameter to fit (e.g. friction.mu)")
    check_distinct(names)
    if method not in FIT_MODELS:
        raise ScenarioError(f"method must be one of {', '.join(FIT_MODELS)} (got {method!r})")
    sigmas = _sigmas(sigma, len(curves))
    tests = [test_name] if isinstance(test_name, str) else list(test_name)
    unchecked = [w for w in (check_machine(base, c) for c in curves) if w]
    matched = [match_test(base, data, tests, c) for c in curves]
    n_points = sum(len(c) for c in curves)
    if n_points <= len(names):
        raise ScenarioError(f"{n_points} data points cannot determine {len(names)} parameters")

    warm: FitResult | None = None
    start = dict(initial or {})
    if method == "bristle" and warm_start and not initial:
        try:
            warm = fit_scenario(base, curves, tests, names, "closed-form", bounds=bounds,
                                sigma=sigma, log_params=log_params, warm_start=False,
                                identifiability_tol=identifiability_tol)
            start = {p.name: p.value for p in warm.params}
            log.info("bristle fit warm-started from the closed form: %s",
                     ", ".join(f"{p.name} = {p.text()}" for p in warm.params))
        except TreadsimError as err:
            log.info("no closed-form warm start (%s); starting from the base values", err)

    specs = [parameter_spec(data, n, start.get(n), (bounds or {}).get(n), log_params)
             for n in names]
    evaluator = Evaluator(base, data, curves, matched, specs, method, grid, threads)
    weights = np.concatenate([np.full(len(c), 1.0 / s if s else 1.0)
                              for c, s in zip(curves, sigmas, strict=True)])
    measured = np.concatenate([c.force for c in curves])

    last: list[FloatArray] = []

    def residual(x: FloatArray) -> FloatArray:
        try:
            r = (evaluator.model(x) - measured) * weights
        except Rejected:
            if not last:
                raise
            # A trial the scenario refuses (e.g. mu_kinetic > mu_static): ten times the
            # last residual, so the step is rejected and the trust region shrinks.
            evaluator.rejected += 1
            return 10.0 * last[-1] + 10.0 * np.sign(last[-1] + 0.5) * weights
        last[:] = [r]
        return r

    x0 = np.zeros(len(specs))
    lo = np.array([s.lo for s in specs])
    hi = np.array([s.hi for s in specs])
    step = diff_step if diff_step is not None else (1e-3 if method == "bristle" else None)
    # The bristle forces are piecewise smooth on a finite grid: stop when the values move
    # by less than 1e-6 relative (far below any uncertainty) rather than chase rounding.
    tol = 1e-6 if method == "bristle" else 1e-10
    res = least_squares(residual, x0, bounds=(lo, hi), method="trf", x_scale=1.0,
                        diff_step=step, max_nfev=max_nfev or 100 * len(specs),
                        xtol=tol, ftol=tol, gtol=tol)
    x = res.x
    model = evaluator.model(x)
    jac = res.jac
    rw = (model - measured) * weights
    dof = n_points - len(specs)
    s2 = float(rw @ rw) / dof
    cov_x, degenerate, ratio_of = covariance(jac, s2, identifiability_tol)
    projected = False
    if degenerate:
        # The data do not fix x along the null directions: stay as near the start as they
        # allow (the model is unchanged there, e.g. k_b a^2 fixed in log space).
        basis = np.linalg.qr(np.column_stack(degenerate))[0]
        xp = np.clip(x - basis @ (basis.T @ x), lo, hi)
        mp = evaluator.model(xp)
        rp = (mp - measured) * weights
        if float(rp @ rp) <= float(rw @ rw) * (1.0 + 1e-6) + 1e-300:
            x, model, rw, projected = xp, mp, rp, True
            s2 = float(rw @ rw) / dof
            cov_x, degenerate, ratio_of = covariance(jac, s2, identifiability_tol)
    dv = np.array([s.dvalue(xi) * s.si_per_unit for s, xi in zip(specs, x, strict=True)])
    cov = cov_x * np.outer(dv, dv)
    derived = slip_stiffnesses(evaluator, x, jac, s2, identifiability_tol, curves, step, degenerate)
    with np.errstate(invalid="ignore", divide="ignore"):
        sd = np.sqrt(np.diag(cov))
        corr = cov / np.outer(sd, sd)
    corr[~np.isfinite(corr)] = np.nan
    np.fill_diagonal(corr, [1.0 if math.isfinite(v) else np.nan for v in sd])
    sd_x = np.sqrt(np.diag(cov_x))

    warnings: list[str] = list(unchecked)
    degeneracies = tuple(degeneracy(v, r, specs) for v, r in zip(degenerate, ratio_of,
                                                                  strict=True))
    warnings += [d.message for d in degeneracies]
    if projected:
        warnings.append("along the undetermined direction(s) the values were kept as near "
                        "their start values as the data allow")
    at_bound = [bool(res.active_mask[k] != 0) for k in range(len(specs))]
    fitted = []
    for k, s in enumerate(specs):
        v = s.value(x[k])
        se = float(sd_x[k] * s.dvalue(x[k]))
        if at_bound[k]:
            warnings.append(f"{s.name} ended at a bound ({short(v)} {s.unit}".rstrip()
                            + "): its uncertainty is only indicative")
        fitted.append(FittedParameter(
            name=s.name, key=".".join(s.path), unit=s.unit, value=v, stderr=se,
            initial=s.initial, si_value=v * s.si_per_unit, si_stderr=se * s.si_per_unit,
            si_unit=s.si_unit, at_bound=at_bound[k]))
    if not res.success:
        warnings.append(f"least_squares did not converge: {res.message}")
    if evaluator.note:
        warnings.append(evaluator.note)
    if evaluator.rejected:
        warnings.append(f"{evaluator.rejected} trial step(s) were refused by the scenario "
                        "(e.g. mu_kinetic > mu_static) and rejected")

    fit_curves = []
    k0 = 0
    for c, s, t in zip(curves, sigmas, matched, strict=True):
        m = model[k0:k0 + len(c)]
        k0 += len(c)
        r = c.force - m
        fit_curves.append(FitCurve(curve=c, test=data["test"][t]["name"], slip=c.slip,
                                   measured=c.force, model=m, residuals=r,
                                   rms=float(np.sqrt(np.mean(r**2))), sigma=s))
    resid = measured - model
    text = fitted_text(base, data, specs, x, method, fitted, derived)
    return FitResult(
        params=tuple(fitted), covariance=cov, correlation=corr, curves=tuple(fit_curves),
        residual_rms=float(np.sqrt(np.mean(resid**2))), residual_sd=math.sqrt(s2), dof=dof,
        method=method, derived=derived, degeneracies=degeneracies,
        warnings=tuple(warnings), scenario_text=text, success=bool(res.success),
        message=str(res.message), nfev=evaluator.evaluations,
        warm_start=warm,
        grid=(int(grid[0]), int(grid[1])) if grid is not None and method == "bristle" else None)


def _sigmas(sigma: float | Sequence[float] | None, n: int) -> list[float | None]:
    if sigma is None:
        return [None] * n
    if isinstance(sigma, int | float):
        values = [float(sigma)] * n
    else:
        values = [float(s) for s in sigma]
        if len(values) != n:
            raise ScenarioError(f"sigma needs one value per curve ({n}), got {len(values)}")
    if any(not (s > 0 and math.isfinite(s)) for s in values):
        raise ScenarioError(f"sigma must be > 0 N (got {values})")
    return list(values)
