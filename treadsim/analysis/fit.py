"""Parameter identification: fit scenario parameters to measured curves.

:func:`fit_scenario` takes a base scenario, one or several measured curves
(:class:`~treadsim.analysis.measured.MeasuredCurve`) and the dotted names of the scenario
values to fit, for example ``tread.kb``, ``contact.half_length``, ``friction.mu``. For
every trial set of values it builds the scenario with those values written in, with one
steady test per curve (a copy of the named test whose slip sweep is the curve's measured
slip points and whose load and speed are the curve's metadata), solves it with
:func:`treadsim.solve` (``"closed-form"`` or ``"bristle"``) and compares the model force
(F_y for a slip-angle curve, F_x for a slip-ratio curve) with the data. The trial values
are found by ``scipy.optimize.least_squares`` (trust-region reflective).

Parameters
----------
Any number or quantity of the base scenario can be fitted by its dotted key
(``tread.kb``, ``tread.k_area``, ``tread.shear_modulus``, ``friction.mu``,
``friction.mu_static``, ``friction.mu_kinetic``, ``friction.v_c``, ``friction.mu0``,
``friction.a_mu``, ``contact.half_width``, ...); the key must be in the base file (that
gives its unit). Two aliases of the contact length:

* ``contact.half_length``: the fixed value (``half_length = "3.7 mm"`` or
  ``{ value = ... }``); for the power-law form, its ``reference`` (a at the reference
  load). The table form has no single value to fit; the dynamic form is fitted by
* ``contact.half_length.cornering_stiffness``: the seed's "dynamic" length
  ``a = sqrt(C / (2 k_b))`` (Eq. 32).

Each value v is fitted as ``x = log(v / v_0)`` (``v_0`` the initial value), so it stays
> 0 and every x is of order one (``x_scale = 1``); a value whose initial value is <= 0 is
fitted linearly as ``x = v / s - 1``. Friction coefficients are bounded by 5 (the
scenario limit); other bounds can be given.

Uncertainties
-------------
With the Jacobian J of the (weighted) residuals at the solution, ``n`` residuals and
``p`` free parameters, the covariance is ``(J^T J)^-1 s^2`` with
``s^2 = RSS / (n - p)``: linearised, for independent errors of equal variance (after
weighting by ``sigma``), scaled by the observed scatter. It is mapped from x to the
values by the chain rule (``dv/dx = v`` for a log parameter).

Identifiability
---------------
The closed form depends on ``k_b`` and ``a`` only through ``C = 2 k_b a^2`` and
``theta = C / (3 mu F_z)``, so a curve fixes ``C`` and ``mu`` but not ``k_b`` and
``a`` separately. Such a fit has a Jacobian of (nearly) dependent columns: its
covariance is huge and the correlation of the pair is -1. :func:`fit_scenario` detects
this from the singular values of the column-normalised Jacobian (smallest over largest
below ``identifiability_tol``), reports the direction (e.g. "only
tread.kb * contact.half_length^2 is determined") in :attr:`FitResult.degeneracies` and
:attr:`FitResult.warnings`, and still gives the identifiable combinations: the slip
stiffness ``C = 2 k_b a^2`` at each curve's load is in :attr:`FitResult.derived`, with
its uncertainty from the covariance restricted to the determined directions (exact for
a combination the data determine). Fix one of the pair (for example a from a pressure
film) to fit the other.

Curves must come from the scenario's machine: a sidecar ``machine`` that maps to another
``machine.kind`` (:func:`~treadsim.analysis.measured.machine_kind`: ``"tire"`` is
``"flat"``, ``"LAT100"`` is ``"lat100"``) is refused, and so is a test that does not
sweep the curve's slip.

The fitted scenario (:attr:`FitResult.scenario_text`) is the base file with the fitted
values written in (in the base file's units, 6 significant digits), ``[scenario] name``
set to ``"<base name>-fitted"`` (so that its default output file differs from the base
run's) and ``[scenario] solver`` set to the method of the fit; it runs as it is with
``treadsim run``. Comments of the base file are not kept (the file is rewritten from its
data); a header comment records the fit.
"""

from __future__ import annotations

import copy
import logging
import math
import re
import tomllib
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from .. import units as u
from ..errors import ScenarioError, TreadsimError
from ..scenario import load_scenario, loads_scenario
from ..scenario_schema import Scenario
from ..solve import solve
from .measured import MeasuredCurve

__all__ = ["FitResult", "FittedParameter", "FitCurve", "Derived", "Degeneracy",
           "fit_scenario", "dumps_toml", "METHODS"]

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
Method = Literal["closed-form", "bristle"]
METHODS = ("closed-form", "bristle")

_FORCE_OF = {"slip_angle": "fy", "slip_ratio": "fx"}
_MU_KEYS = {"mu", "mu_static", "mu_kinetic", "mu0"}
_MU_MAX = 5.0
_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")
# last key -> SI unit shown in reports (values are converted with pint's base units)
_SI_UNIT = {
    "kb": "N/m^2", "k_area": "N/m^3", "shear_modulus": "Pa", "thickness": "m",
    "half_length": "m", "value": "m", "reference": "m", "half_width": "m",
    "cornering_stiffness": "N/rad", "v_c": "m/s", "a_mu": "s/m", "damping": "N*s/m^3",
    "loss_frequency": "Hz", "radius": "m", "width": "m", "reference_load": "N",
}


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class FittedParameter:
    """One fitted value.

    Attributes:
        name: the dotted name as requested (e.g. ``"contact.half_length"``).
        key: the dotted key written in the scenario (e.g.
            ``"contact.half_length.reference"`` for a power-law length).
        unit: the unit of the base file (``""`` for a plain number).
        value, stderr, initial: in ``unit``.
        si_value, si_stderr: in ``si_unit``.
        si_unit: the SI unit (``""`` for a plain number).
        at_bound: the value ended at a bound (its uncertainty is then only indicative).
    """

    name: str
    key: str
    unit: str
    value: float
    stderr: float
    initial: float
    si_value: float
    si_stderr: float
    si_unit: str
    at_bound: bool = False

    def text(self) -> str:
        """``"7.570 +- 0.027 N/mm^2"``: the value with its standard uncertainty and unit."""
        unit = f" {self.unit}" if self.unit else ""
        return f"{_pm(self.value, self.stderr)}{unit}"


@dataclass(frozen=True)
class FitCurve:
    """Model against data for one curve.

    Attributes:
        curve: the measured curve.
        test: name of the scenario test it was evaluated with.
        slip: slip values (rad or -), shape (n,).
        measured: the measured force [N], shape (n,).
        model: the fitted model force [N], shape (n,).
        residuals: measured minus model [N], shape (n,).
        rms: root mean square of the residuals [N].
        sigma: the weight (standard deviation) used for this curve [N], or None.
    """

    curve: MeasuredCurve
    test: str
    slip: FloatArray
    measured: FloatArray
    model: FloatArray
    residuals: FloatArray
    rms: float
    sigma: float | None = None


@dataclass(frozen=True)
class Derived:
    """A quantity computed from the fitted scenario, with its standard uncertainty.

    ``slip_stiffness`` (``C = 2 k_b a^2`` [N per unit slip], at ``load``) is computed for
    every distinct curve load.
    """

    name: str
    value: float
    stderr: float
    unit: str
    load: float | None = None

    def text(self) -> str:
        at = f" at {_g(self.load)} N" if self.load is not None else ""
        return f"{self.name}{at} = {_pm(self.value, self.stderr)} {self.unit}".rstrip()


@dataclass(frozen=True)
class Degeneracy:
    """A direction in parameter space that the data do not determine.

    Attributes:
        params: the names of the parameters involved.
        direction: the null direction in the normalised parameters x (unit vector over
            all fitted parameters).
        ratio: smallest over largest singular value of the column-normalised Jacobian.
        message: what it means, e.g. ``"tread.kb and contact.half_length are not
            separately identifiable: only tread.kb * contact.half_length^2 is determined"``.
    """

    params: tuple[str, ...]
    direction: FloatArray
    ratio: float
    message: str


@dataclass(frozen=True)
class FitResult:
    """Result of :func:`fit_scenario` (see the module docstring).

    Attributes:
        params: the fitted values, in the order requested.
        covariance: covariance of the values in SI units, shape (p, p) (huge or inf for
            directions the data do not determine).
        correlation: correlation matrix, shape (p, p) (NaN where a variance is inf).
        curves: model against data for every curve.
        residual_rms: RMS of all residuals [N] (unweighted).
        residual_sd: ``s = sqrt(RSS / (n - p))`` of the (weighted) residuals.
        dof: n - p.
        method: ``"closed-form"`` or ``"bristle"``.
        derived: derived quantities (slip stiffness at each curve load).
        degeneracies: directions not determined by the data (empty when all are).
        warnings: one-line warnings (degeneracies, values at a bound, ...).
        scenario_text: the fitted scenario file (TOML), runs as it is.
        success, message: from ``scipy.optimize.least_squares``.
        nfev: model evaluations (solver runs), the finite-difference ones included.
        warm_start: the closed-form fit the bristle fit started from, or None.
    """

    params: tuple[FittedParameter, ...]
    covariance: FloatArray
    correlation: FloatArray
    curves: tuple[FitCurve, ...]
    residual_rms: float
    residual_sd: float
    dof: int
    method: str
    derived: tuple[Derived, ...]
    degeneracies: tuple[Degeneracy, ...]
    warnings: tuple[str, ...]
    scenario_text: str
    success: bool
    message: str
    nfev: int
    warm_start: FitResult | None = None

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params)

    @property
    def identifiable(self) -> bool:
        """True when the data determine every fitted parameter."""
        return not self.degeneracies

    def param(self, name: str) -> FittedParameter:
        """The fitted parameter called ``name`` (as requested, or its written key)."""
        for p in self.params:
            if name in (p.name, p.key):
                return p
        raise KeyError(f"no fitted parameter {name!r} (fitted: {', '.join(self.names)})")

    def scenario(self) -> Scenario:
        """The fitted scenario, validated."""
        return loads_scenario(self.scenario_text, source="<fitted scenario>")

    def table(self) -> str:
        """Plain text: values +- standard uncertainties, derived values, fit quality."""
        w = max(len(p.name) for p in self.params)
        lines = [f"fit ({self.method}): {len(self.curves)} curve(s), "
                 f"{sum(c.slip.size for c in self.curves)} points, {len(self.params)} "
                 f"parameter(s), {self.nfev} model evaluations"]
        for p in self.params:
            si = (f"  ({_pm(p.si_value, p.si_stderr)} {p.si_unit})"
                  if p.si_unit and p.si_unit != p.unit else "")
            flag = "  [at bound]" if p.at_bound else ""
            lines.append(f"  {p.name:<{w}} = {p.text()}{si}{flag}")
        for d in self.derived:
            lines.append(f"  {d.text()}")
        if len(self.params) > 1:
            lines.append("correlation:")
            for i, p in enumerate(self.params):
                row = " ".join(f"{c:+7.3f}" if math.isfinite(c) else "    nan"
                               for c in self.correlation[i])
                lines.append(f"  {p.name:<{w}} {row}")
        lines.append(f"residual RMS {_g(self.residual_rms)} N, s = {_g(self.residual_sd)}, "
                     f"dof {self.dof}")
        for c in self.curves:
            lines.append(f"  {c.curve.source.name}: {c.slip.size} points, RMS "
                         f"{_g(c.rms)} N (test {c.test!r})")
        for text in self.warnings:
            lines.append(f"warning: {text}")
        return "\n".join(lines)


# --------------------------------------------------------------------------- fit


@dataclass
class _Param:
    name: str
    path: tuple[str, ...]
    unit: str            # "" for a plain number
    initial: float       # in unit
    si_per_unit: float   # SI value of 1 unit
    log: bool
    scale: float         # linear: v = scale (1 + x)
    lo: float            # bounds in x
    hi: float
    si_unit: str = ""

    def value(self, x: float) -> float:
        return self.initial * math.exp(x) if self.log else self.scale * (1.0 + x)

    def dvalue(self, x: float) -> float:
        return self.value(x) if self.log else self.scale

    def text(self, v: float, digits: int | None = None) -> Any:
        number = repr(float(v)) if digits is None else f"{v:.{digits}g}"
        if not self.unit:
            return float(number)
        return f"{number} {self.unit}"


def fit_scenario(scenario: Scenario | str | Path, curves: MeasuredCurve | Sequence[MeasuredCurve],
                 test_name: str | Sequence[str], params: str | Sequence[str],
                 method: Method = "closed-form", *,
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
        params: dotted keys to fit (a list or ``"a,b,c"``), see the module docstring.
        method: ``"closed-form"`` or ``"bristle"``.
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
    with _quiet_repeats():
        return _fit(scenario, curves, test_name, params, method, initial=initial,
                    bounds=bounds, sigma=sigma, log_params=log_params, grid=grid,
                    warm_start=warm_start, diff_step=diff_step, max_nfev=max_nfev,
                    identifiability_tol=identifiability_tol, threads=threads)


def _fit(scenario: Scenario | str | Path, curves: MeasuredCurve | Sequence[MeasuredCurve],
         test_name: str | Sequence[str], params: str | Sequence[str], method: str, *,
         initial: Mapping[str, float] | None, bounds: Mapping[str, tuple[float, float]] | None,
         sigma: float | Sequence[float] | None, log_params: bool,
         grid: tuple[int, int] | None, warm_start: bool, diff_step: float | None,
         max_nfev: int | None, identifiability_tol: float, threads: int | None) -> FitResult:
    base, data = _base(scenario)
    curves = [curves] if isinstance(curves, MeasuredCurve) else list(curves)
    if not curves:
        raise ScenarioError("needs at least one measured curve")
    names = [p.strip() for p in (params.split(",") if isinstance(params, str) else params)]
    names = [n for n in names if n]
    if not names:
        raise ScenarioError("needs at least one parameter to fit (e.g. friction.mu)")
    if len(set(names)) != len(names):
        raise ScenarioError(f"parameters repeat: {', '.join(names)}")
    if method not in METHODS:
        raise ScenarioError(f"method must be one of {', '.join(METHODS)} (got {method!r})")
    sigmas = _sigmas(sigma, len(curves))
    tests = [test_name] if isinstance(test_name, str) else list(test_name)
    unchecked = [w for w in (_check_machine(base, c) for c in curves) if w]
    matched = [_match_test(base, data, tests, c) for c in curves]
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

    specs = [_param_spec(data, n, start.get(n), (bounds or {}).get(n), log_params)
             for n in names]
    evaluator = _Evaluator(base, data, curves, matched, specs, method, grid, threads)
    weights = np.concatenate([np.full(len(c), 1.0 / s if s else 1.0)
                              for c, s in zip(curves, sigmas, strict=True)])
    measured = np.concatenate([c.force for c in curves])

    last: list[FloatArray] = []

    def residual(x: FloatArray) -> FloatArray:
        try:
            r = (evaluator.model(x) - measured) * weights
        except _Rejected:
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
    cov_x, degenerate, ratio_of = _covariance(jac, s2, identifiability_tol)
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
            cov_x, degenerate, ratio_of = _covariance(jac, s2, identifiability_tol)
    dv = np.array([s.dvalue(xi) * s.si_per_unit for s, xi in zip(specs, x, strict=True)])
    cov = cov_x * np.outer(dv, dv)
    derived = _derived(evaluator, x, jac, s2, identifiability_tol, curves, step, degenerate)
    with np.errstate(invalid="ignore", divide="ignore"):
        sd = np.sqrt(np.diag(cov))
        corr = cov / np.outer(sd, sd)
    corr[~np.isfinite(corr)] = np.nan
    np.fill_diagonal(corr, [1.0 if math.isfinite(v) else np.nan for v in sd])
    sd_x = np.sqrt(np.diag(cov_x))

    warnings: list[str] = list(unchecked)
    degeneracies = tuple(_degeneracy(v, r, specs) for v, r in zip(degenerate, ratio_of,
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
            warnings.append(f"{s.name} ended at a bound ({_g(v)} {s.unit}".rstrip()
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
    text = _fitted_text(base, data, specs, x, method, fitted, derived)
    return FitResult(
        params=tuple(fitted), covariance=cov, correlation=corr, curves=tuple(fit_curves),
        residual_rms=float(np.sqrt(np.mean(resid**2))), residual_sd=math.sqrt(s2), dof=dof,
        method=method, derived=derived, degeneracies=degeneracies,
        warnings=tuple(warnings), scenario_text=text, success=bool(res.success),
        message=str(res.message), nfev=evaluator.evaluations,
        warm_start=warm)


# --------------------------------------------------------------------------- the model


class _Rejected(TreadsimError):
    """The scenario refuses a trial set of values."""


class _Evaluator:
    """Builds and solves the trial scenario for normalised parameters x."""

    def __init__(self, base: Scenario, data: dict[str, Any], curves: list[MeasuredCurve],
                 matched: list[int], specs: list[_Param], method: str,
                 grid: tuple[int, int] | None, threads: int | None) -> None:
        self.base = base
        self.specs = specs
        self.method = method
        self.threads = threads
        self.curves = curves
        self.evaluations = 0
        self.rejected = 0
        self.note = ""
        template = copy.deepcopy(data)
        template.setdefault("scenario", {})["solver"] = method
        template["test"] = [_curve_test(data["test"][t], c, i)
                            for i, (c, t) in enumerate(zip(curves, matched, strict=True))]
        if grid is not None:
            nx, ny = grid
            template["grid"] = {**template.get("grid", {}), "nx": int(nx), "ny": int(ny)}
        self.template = template
        self.kinds = [c.slip_kind for c in curves]
        if method == "closed-form" and data.get("machine", {}).get("kind") == "lat100":
            self.note = ("the closed form uses the slip at the contact centre on the LAT100 "
                         "(disk curvature ignored)")

    def scenario_at(self, x: FloatArray) -> Scenario:
        d = copy.deepcopy(self.template)
        for s, xi in zip(self.specs, x, strict=True):
            _set(d, s.path, s.text(s.value(float(xi))))
        text = dumps_toml(d)
        try:
            return loads_scenario(text, source=self.base.source_path or "<fit>")
        except ScenarioError as err:
            trial = ", ".join(f"{s.name} = {_g(s.value(float(xi)))} {s.unit}".rstrip()
                              for s, xi in zip(self.specs, x, strict=True))
            raise _Rejected(f"trial values rejected by the scenario ({trial}): "
                            f"{err.detail}") from None

    def model(self, x: FloatArray) -> FloatArray:
        self.evaluations += 1
        scenario = self.scenario_at(x)
        result = solve(scenario, threads=self.threads)
        if not result.success:
            raise TreadsimError(f"model evaluation failed ({self.method}): {result.message}")
        out = [getattr(t, _FORCE_OF[k]) for t, k in zip(result.tests, self.kinds, strict=True)]
        return np.concatenate(out).astype(np.float64)


def _curve_test(test: dict[str, Any], curve: MeasuredCurve, i: int) -> dict[str, Any]:
    """A copy of ``test`` sweeping the curve's slip points at its load and speed."""
    t = copy.deepcopy(test)
    name = test.get("name", "test")
    if t.get("kind", "steady") != "steady":
        raise ScenarioError(f"test {name!r} is {t.get('kind')!r}; fit curves need a steady "
                            "test")
    t["name"] = f"fit{i}-{name}"
    t["fields"] = False
    t["load"] = f"{curve.load!r} N"
    t["speed"] = f"{curve.speed!r} m/s"
    kind = curve.slip_kind
    other = "slip_ratio" if kind == "slip_angle" else "slip_angle"
    if _n_values(t.get(other)) > 1:
        log.info("test %r: %s set to 0 for the pure-slip curve %s", name, other, curve.source)
        t[other] = 0.0 if other == "slip_ratio" else "0 deg"
    if _n_values(t.get("camber")) > 1:
        raise ScenarioError(f"test {name!r} sweeps camber; a fit curve needs one camber")
    t[kind] = _sweep_of(curve.slip, "rad" if kind == "slip_angle" else None)
    return t


def _sweep_of(values: FloatArray, unit: str | None) -> Any:
    """A ``{start, stop, num}`` table for evenly spaced values, else a list."""
    v = np.asarray(values, dtype=np.float64)

    def q(x: float) -> Any:
        return f"{float(x)!r} {unit}" if unit else float(x)

    if v.size >= 3:
        even = np.linspace(v[0], v[-1], v.size)
        if np.allclose(even, v, rtol=0.0, atol=1e-12 * max(1.0, float(np.abs(v).max()))):
            return {"start": q(v[0]), "stop": q(v[-1]), "num": int(v.size)}
    return [q(x) for x in v]


def _n_values(v: Any) -> int:
    if isinstance(v, list):
        return len(v)
    if isinstance(v, dict):
        return int(v.get("num", 1))
    return 0 if v is None else 1


# --------------------------------------------------------------------------- parameters


def _base(scenario: Scenario | str | Path) -> tuple[Scenario, dict[str, Any]]:
    base = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    try:
        data = tomllib.loads(base.source_text)
    except tomllib.TOMLDecodeError as exc:   # pragma: no cover - it validated
        raise ScenarioError(f"is not valid TOML: {exc}", file=base.source_path) from None
    pressure = data.get("contact", {}).get("pressure")
    if isinstance(pressure, dict) and "map" in pressure and base.source_path:
        p = Path(pressure["map"])
        if not p.is_absolute():
            pressure["map"] = str((Path(base.source_path).parent / p).resolve())
    return base, data


def _check_machine(base: Scenario, curve: MeasuredCurve) -> str:
    """Refuse a curve measured on another machine than the scenario's ``machine.kind``.

    Returns a warning when the sidecar's ``machine`` is a spelling treadsim does not know
    (then it cannot be checked), else ``""``.

    Raises:
        ScenarioError: the sidecar's machine maps to another kind (e.g. ``"tire"`` data
            and a ``kind = "lat100"`` scenario).
    """
    want = base.machine.kind
    have = curve.machine_kind
    if have is None:
        return (f"{curve.sidecar.name}: machine {curve.machine!r} is not a known machine "
                f"('LAT100' or 'tire', see treadsim.analysis.measured); not checked against "
                f"the scenario's machine.kind {want!r}")
    if have != want:
        where = base.source_path or "the scenario"
        raise ScenarioError(f"= {curve.machine!r} (machine.kind {have!r}) but the scenario "
                            f"{where} has machine.kind {want!r}: fit {curve.source.name} "
                            f"with a {have!r} scenario", file=str(curve.sidecar),
                            key="machine")
    return ""


def _match_test(base: Scenario, data: dict[str, Any], names: list[str],
                curve: MeasuredCurve) -> int:
    index = {t.name: i for i, t in enumerate(base.test)}
    for n in names:
        if n not in index:
            known = ", ".join(repr(t.name) for t in base.test)
            raise ScenarioError(f"has no test {n!r} (tests: {known})",
                                file=base.source_path or None)
    kind = curve.slip_kind
    if len(names) == 1:
        swept = base.test[index[names[0]]].swept()
        if kind not in swept:
            raise ScenarioError(f"test {names[0]!r} sweeps {', '.join(swept) or 'nothing'} "
                                f"but {curve.source.name} is a {kind} curve: name a test "
                                f"that sweeps {kind}", file=base.source_path or None)
        return index[names[0]]
    fits = [n for n in names if kind in base.test[index[n]].swept()]
    if len(fits) != 1:
        raise ScenarioError(f"{curve.source}: {len(fits)} of the tests {', '.join(names)} "
                            f"sweep {kind}; name exactly one test per slip kind")
    return index[fits[0]]


def _param_spec(data: dict[str, Any], name: str, start: float | None,
                bound: tuple[float, float] | None, log_params: bool) -> _Param:
    path = _resolve(data, name)
    raw = _get(data, path)
    if isinstance(raw, bool) or not isinstance(raw, str | int | float):
        raise ScenarioError(f"{name} is {raw!r} in the base scenario; only a number or a "
                            "quantity with a unit can be fitted")
    if isinstance(raw, str):
        m = _NUMBER.match(raw)
        if not m or not m.group(2):
            raise ScenarioError(f"{name} = {raw!r} in the base scenario is not a number "
                                "with a unit")
        value, unit = float(m.group(1)), m.group(2)
        try:
            si_per_unit = float(u.ureg.Quantity(1.0, unit).to_base_units().magnitude)
        except Exception as exc:  # noqa: BLE001 - pint raises many kinds
            raise ScenarioError(f"{name}: unit {unit!r} not understood ({exc})") from None
        si_unit = _SI_UNIT.get(path[-1], str(u.ureg.Quantity(1.0, unit).to_base_units().units))
    else:
        value, unit, si_per_unit, si_unit = float(raw), "", 1.0, ""
    if start is not None:
        value = float(start)
    use_log = log_params and value > 0
    scale = abs(value) if value != 0 else 1.0
    lo_v, hi_v = (0.0, math.inf)
    if path[-1] in _MU_KEYS:
        hi_v = _MU_MAX
    if bound is not None:
        lo_v, hi_v = float(bound[0]), float(bound[1])
        if not lo_v < hi_v:
            raise ScenarioError(f"bounds of {name} must be low < high (got {bound})")
    if not lo_v <= value <= hi_v:
        raise ScenarioError(f"start value {_g(value)} of {name} lies outside its bounds "
                            f"[{_g(lo_v)}, {_g(hi_v)}]")
    if use_log:
        lo = math.log(lo_v / value) if lo_v > 0 else -math.inf
        hi = math.log(hi_v / value) if math.isfinite(hi_v) else math.inf
    else:
        lo, hi = lo_v / scale - 1.0, hi_v / scale - 1.0
    return _Param(name=name, path=path, unit=unit, initial=value, si_per_unit=si_per_unit,
                  log=use_log, scale=scale, lo=lo, hi=hi, si_unit=si_unit)


def _resolve(data: dict[str, Any], name: str) -> tuple[str, ...]:
    """The TOML path of the dotted parameter ``name`` (aliases of the contact length)."""
    path = tuple(name.split("."))
    if path == ("contact", "half_length"):
        hl = data.get("contact", {}).get("half_length")
        if isinstance(hl, str | int | float):
            return path
        if isinstance(hl, dict):
            if "value" in hl:
                return (*path, "value")
            if "reference" in hl:
                return (*path, "reference")
            if "cornering_stiffness" in hl:
                raise ScenarioError("contact.half_length is the dynamic form in the base "
                                    "scenario; fit contact.half_length.cornering_stiffness")
            if "length" in hl:
                raise ScenarioError("contact.half_length is a measured table in the base "
                                    "scenario; give a fixed value or a power law to fit it")
    try:
        _get(data, path)
    except KeyError:
        raise ScenarioError(_missing(data, path)) from None
    return path


def _missing(data: dict[str, Any], path: tuple[str, ...]) -> str:
    name = ".".join(path)
    table = data
    for part in path[:-1]:
        if not isinstance(table, dict) or part not in table:
            return f"{name} is not in the base scenario (no table {part!r})"
        table = table[part]
    if isinstance(table, dict):
        have = ", ".join(k for k, v in table.items() if not isinstance(v, dict | list)) or "-"
        return (f"{name} is not in the base scenario; fit a key it has "
                f"({'.'.join(path[:-1])}: {have})")
    return f"{name} is not in the base scenario"


def _get(data: dict[str, Any], path: Sequence[str]) -> Any:
    node: Any = data
    for part in path:
        if not isinstance(node, dict) or part not in node:
            raise KeyError(part)
        node = node[part]
    return node


def _set(data: dict[str, Any], path: Sequence[str], value: Any) -> None:
    node = data
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value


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


# --------------------------------------------------------------------------- uncertainties


def _covariance(jac: FloatArray, s2: float, tol: float
                ) -> tuple[FloatArray, list[FloatArray], list[float]]:
    """``(J^T J)^-1 s^2`` in x, and the null directions of the column-normalised J."""
    p = jac.shape[1]
    norms = np.linalg.norm(jac, axis=0)
    live = norms > tol * (float(norms.max()) if p else 0.0)
    safe = np.where(live, norms, 1.0)
    _, sv, vt = np.linalg.svd(jac[:, live] / safe[live], full_matrices=False)
    top = sv[0] if sv.size and sv[0] > 0 else 1.0
    degenerate, ratios = [], []
    biggest = float(norms.max()) if p else 0.0
    for k in range(p):
        if norms[k] <= tol * biggest:
            e = np.zeros(p)
            e[k] = 1.0
            degenerate.append(e)
            ratios.append(float(norms[k] / biggest) if biggest > 0 else 0.0)
    for k in range(sv.size):
        if sv[k] / top < tol:
            v = np.zeros(p)
            v[live] = vt[k] / safe[live]
            v = v / np.linalg.norm(v)
            if not any(abs(float(v @ d)) > 0.999 for d in degenerate):
                degenerate.append(v)
                ratios.append(float(sv[k] / top))
    _, sj, vtj = np.linalg.svd(jac, full_matrices=False)
    cov = np.zeros((p, p))
    for k in range(sj.size):
        w = 1.0 / sj[k] ** 2 if sj[k] > 0 else math.inf
        outer = np.outer(vtj[k], vtj[k])
        with np.errstate(invalid="ignore"):
            cov = cov + np.where(outer != 0, outer * w, 0.0)
    return cov * s2, degenerate, ratios


def _restricted_covariance(jac: FloatArray, s2: float, tol: float) -> FloatArray:
    """The covariance with the undetermined directions left out (pseudo-inverse)."""
    p = jac.shape[1]
    norms = np.linalg.norm(jac, axis=0)
    live = norms > tol * (float(norms.max()) if p else 0.0)
    safe = norms[live]
    _, sv, vt = np.linalg.svd(jac[:, live] / safe, full_matrices=False)
    top = sv[0] if sv.size and sv[0] > 0 else 1.0
    keep = sv / top >= tol
    inv = (vt[keep].T / sv[keep] ** 2) @ vt[keep]
    out = np.zeros((p, p))
    out[np.ix_(live, live)] = inv / np.outer(safe, safe) * s2
    return out


def _degeneracy(v: FloatArray, ratio: float, specs: list[_Param]) -> Degeneracy:
    big = [k for k in range(v.size) if abs(v[k]) > 0.05 * np.abs(v).max()]
    names = tuple(specs[k].name for k in big)
    if len(big) == 1:
        msg = f"{names[0]} has (almost) no effect on the curves: it is not determined"
    elif len(big) == 2 and all(specs[k].log for k in big):
        i, j = big
        e = -v[i] / v[j]
        msg = (f"{names[0]} and {names[1]} are not separately identifiable: only "
               f"{names[0]} * {names[1]}^{_exponent(e)} is determined (correlation -> "
               f"{'-' if e > 0 else '+'}1); fix one of them")
    else:
        terms = ", ".join(f"{specs[k].name} {v[k]:+.3f}" for k in big)
        msg = f"the curves do not determine the combination along ({terms}) of the parameters"
    if ratio > 0:
        msg += f" (singular value ratio {ratio:.1e})"
    return Degeneracy(params=names, direction=v, ratio=ratio, message=msg)


def _exponent(e: float) -> str:
    for d in (1, 2, 3, 4):
        if abs(e * d - round(e * d)) < 1e-3 * d:
            n = round(e * d)
            return f"{n}" if d == 1 else f"({n}/{d})"
    return f"{e:.3g}"


def _derived(evaluator: _Evaluator, x: FloatArray, jac: FloatArray, s2: float, tol: float,
             curves: list[MeasuredCurve], step: float | None,
             degenerate: list[FloatArray]) -> tuple[Derived, ...]:
    """Slip stiffness C = 2 k_b a^2 at each distinct curve load, with its uncertainty.

    The uncertainty is inf when C changes along a direction the data do not determine.
    """
    loads = sorted({c.load for c in curves})

    def stiffness(xv: FloatArray) -> FloatArray:
        sc = evaluator.scenario_at(xv)
        b = sc.contact.half_width
        kb = sc.tread.stiffness_per_length(b)
        return np.array([2.0 * kb * sc.contact.half_length.at(f, kb) ** 2 for f in loads])

    c0 = stiffness(x)
    h = 1e-6 if step is None else min(step, 1e-6)
    grad = np.empty((len(loads), x.size))
    for k in range(x.size):
        dx = np.zeros_like(x)
        dx[k] = h
        try:
            grad[:, k] = (stiffness(x + dx) - stiffness(x - dx)) / (2 * h)
        except _Rejected:          # at a bound: one-sided
            try:
                grad[:, k] = (stiffness(x + dx) - c0) / h
            except _Rejected:
                grad[:, k] = (c0 - stiffness(x - dx)) / h
    cov = _restricted_covariance(jac, s2, tol)
    unit = "N/rad" if all(c.slip_kind == "slip_angle" for c in curves) else "N per unit slip"
    out = []
    for i, f in enumerate(loads):
        var = float(grad[i] @ cov @ grad[i])
        size = float(np.linalg.norm(grad[i]))
        if any(abs(float(grad[i] @ v)) > 1e-2 * size for v in degenerate):
            var = math.inf
        out.append(Derived(name="slip stiffness C = 2 kb a^2", value=float(c0[i]),
                           stderr=math.sqrt(max(var, 0.0)), unit=unit, load=f))
    return tuple(out)


# --------------------------------------------------------------------------- output


def _fitted_text(base: Scenario, data: dict[str, Any], specs: list[_Param], x: FloatArray,
                 method: str, fitted: list[FittedParameter],
                 derived: tuple[Derived, ...]) -> str:
    d = copy.deepcopy(data)
    for s, xi in zip(specs, x, strict=True):
        _set(d, s.path, s.text(s.value(float(xi)), digits=6))
    base_solver = d.setdefault("scenario", {}).get("solver", "bristle")
    d["scenario"]["solver"] = method
    # its own name, so `treadsim run` of the fitted file does not collide with the base
    # run's default output <name>.h5
    d["scenario"]["name"] = f"{base.scenario.name}-fitted"
    head = [f"# fitted by treadsim fit ({method}) from {base.source_path or 'a scenario'}",
            *(f"#   {p.name} = {p.text()}" for p in fitted),
            *(f"#   {q.text()}" for q in derived)]
    text = "\n".join(head) + "\n" + dumps_toml(d)
    try:
        loads_scenario(text, source="<fitted scenario>")
    except ScenarioError as err:
        if base_solver == method:
            raise
        log.warning("the fitted scenario does not validate with solver %r (%s); keeping "
                    "solver %r", method, err.detail, base_solver)
        d["scenario"]["solver"] = base_solver
        text = "\n".join(head) + "\n" + dumps_toml(d)
    return text


def _pm(v: float, se: float) -> str:
    """``value +- stderr`` with two significant digits of the uncertainty."""
    if not (math.isfinite(v) and math.isfinite(se)) or se <= 0 or se >= abs(v):
        return f"{_g(v)} +- {_g(se)}"
    exp = math.floor(math.log10(se)) - 1
    if -8 <= exp <= 0:
        return f"{v:.{-exp}f} +- {se:.{-exp}f}"
    if 0 < exp <= 6:
        return f"{round(v, -exp):.0f} +- {round(se, -exp):.0f}"
    return f"{v:.4e} +- {se:.1e}"


def _g(v: float) -> str:
    if v is None or not math.isfinite(v):
        return str(v)
    return f"{v:.4g}"


# --------------------------------------------------------------------------- TOML writer


_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def dumps_toml(data: Mapping[str, Any]) -> str:
    """TOML text of ``data`` (strings, numbers, booleans, lists, tables, arrays of tables).

    Top-level tables become ``[table]`` headers, top-level lists of tables ``[[table]]``
    headers; tables inside them are written inline (``{ start = ..., num = ... }``), as
    are tables inside lists. ``tomllib.loads(dumps_toml(d)) == d`` for such data.

    Raises:
        TypeError: a value of another type (dates, None, ...).
    """
    lines: list[str] = []
    scalars = {k: v for k, v in data.items() if not _is_table(v) and not _is_table_array(v)}
    for k, v in scalars.items():
        lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in data.items():
        if _is_table(v):
            _table(lines, [k], v)
        elif _is_table_array(v):
            for item in v:
                if lines:
                    lines.append("")
                lines.append(f"[[{_key(k)}]]")
                _body(lines, [k], item, array=True)
    return "\n".join(lines) + "\n"


def _table(lines: list[str], path: list[str], table: Mapping[str, Any]) -> None:
    if lines:
        lines.append("")
    lines.append(f"[{'.'.join(_key(p) for p in path)}]")
    _body(lines, path, table, array=False)


def _body(lines: list[str], path: list[str], table: Mapping[str, Any], array: bool) -> None:
    subtables = []
    for k, v in table.items():
        if _is_table(v) and any(_is_table(x) or _is_table_array(x) for x in v.values()):
            subtables.append((k, v))
        elif _is_table_array(v) and any(_is_table(x) or _is_table_array(x)
                                        for item in v for x in item.values()):
            raise TypeError(f"nested arrays of tables are not supported ({'.'.join(path)}.{k})")
        else:
            lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in subtables:
        _table(lines, [*path, k], v)


def _is_table(v: Any) -> bool:
    return isinstance(v, Mapping)


def _is_table_array(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, Mapping) for x in v)


def _key(k: str) -> str:
    return k if _BARE_KEY.match(k) else _string(k)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, np.floating | np.integer):
        return _value(v.item())
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, Mapping):
        if not v:
            return "{}"
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} {v!r} as TOML")


_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f",
            "\r": "\\r"}


def _string(s: str) -> str:
    out = []
    for ch in s:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


@contextmanager
def _quiet_repeats() -> Iterator[None]:
    """Show each warning of the solvers once during a fit (they repeat every evaluation)."""
    seen: set[tuple[str, str]] = set()

    class _Once(logging.Filter):
        def filter(self, record: logging.LogRecord) -> bool:
            if "uses the slip at the contact centre" in str(record.msg):
                return False        # FitResult.warnings says it once
            key = (record.name, str(record.msg))
            if key in seen:
                return False
            seen.add(key)
            return True

    loggers = [logging.getLogger(n) for n in ("treadsim.solvers.closed_form",
                                              "treadsim.solvers.bristle")]
    once = _Once()
    for lg in loggers:
        lg.addFilter(once)
    try:
        yield
    finally:
        for lg in loggers:
            lg.removeFilter(once)

