"""What :func:`~treadsim.analysis.fit.fit_scenario` returns: the fitted values with their
uncertainties, model against data per curve, derived values and the directions the data
do not determine; and the plain-text table of it."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...scenario_schema import Scenario
from ...solve import loads_scenario
from ..measured import MeasuredCurve

__all__ = ["FitResult", "FittedParameter", "FitCurve", "Derived", "Degeneracy",
           "plus_minus", "short"]

FloatArray = NDArray[np.float64]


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
        return f"{plus_minus(self.value, self.stderr)}{unit}"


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
        at = f" at {short(self.load)} N" if self.load is not None else ""
        return f"{self.name}{at} = {plus_minus(self.value, self.stderr)} {self.unit}".rstrip()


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
    """Result of :func:`fit_scenario` (see :mod:`treadsim.analysis.fit`).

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
        grid: ``(nx, ny)`` the bristle evaluations were run on when ``fit_scenario`` was
            given another grid than the scenario's; None otherwise (the scenario's grid,
            or the closed form, which has none).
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
    grid: tuple[int, int] | None = None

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
            si = (f"  ({plus_minus(p.si_value, p.si_stderr)} {p.si_unit})"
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
        lines.append(f"residual RMS {short(self.residual_rms)} N, s = {short(self.residual_sd)}, "
                     f"dof {self.dof}")
        for c in self.curves:
            lines.append(f"  {c.curve.source.name}: {c.slip.size} points, RMS "
                         f"{short(c.rms)} N (test {c.test!r})")
        for text in self.warnings:
            lines.append(f"warning: {text}")
        return "\n".join(lines)


def plus_minus(v: float, se: float) -> str:
    """``value +- stderr`` with two significant digits of the uncertainty."""
    if not (math.isfinite(v) and math.isfinite(se)) or se <= 0 or se >= abs(v):
        return f"{short(v)} +- {short(se)}"
    exp = math.floor(math.log10(se)) - 1
    if -8 <= exp <= 0:
        return f"{v:.{-exp}f} +- {se:.{-exp}f}"
    if 0 < exp <= 6:
        return f"{round(v, -exp):.0f} +- {round(se, -exp):.0f}"
    return f"{v:.4e} +- {se:.1e}"


def short(v: float) -> str:
    """Four significant digits (``str`` of a non-finite value)."""
    if v is None or not math.isfinite(v):
        return str(v)
    return f"{v:.4g}"
