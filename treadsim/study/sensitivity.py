r"""Variance-based (Sobol') sensitivity of a study's outputs to its factors.

For an output ``Y = f(X_1, ..., X_d)`` of independent factors, with ``V = Var(Y)``:

* first-order index ``S_i = Var(E[Y | X_i]) / V``: the share of the variance that
  ``X_i`` explains alone;
* total index ``S_Ti = E[Var(Y | X_~i)] / V``: the share involving ``X_i`` at all (alone
  or with others); ``S_Ti - S_i`` is its interactions; ``sum S_i <= 1`` and
  ``S_Ti >= S_i``.

Two estimators:

* :func:`grid_indices`, for the ``grid`` design: on a full factorial the formulas are
  evaluated *exactly* for the factors' discrete uniform distribution over their levels:
  ``E[Y | X_i]`` is the mean over every other axis, ``Var(Y | X_~i)`` the variance along
  axis ``i`` (population variances, ``ddof = 0``). With few levels per factor this is
  the sensitivity *to the levels studied*, not to a continuous range.
* :func:`saltelli_indices`, for sampled inputs laid out as Saltelli's matrices
  (:func:`saltelli_samples`): ``A`` and ``B`` (``N x d``, independent) and ``AB_i``
  (``A`` with its column ``i`` from ``B``); with ``f_A``, ``f_B``, ``f_ABi`` the outputs
  and ``V`` the variance of ``f_A`` and ``f_B`` together (every ``f`` first less the
  mean of ``f_A`` and ``f_B``, so that an offset does not add to the first-order
  estimator's error):

  .. math::

     S_i = \frac{1}{N V} \sum_j f_B^{(j)} (f_{AB_i}^{(j)} - f_A^{(j)})
     \quad\text{(Saltelli et al. 2010, eq. (b))}, \qquad
     S_{Ti} = \frac{1}{2 N V} \sum_j (f_A^{(j)} - f_{AB_i}^{(j)})^2
     \quad\text{(Jansen 1999)}.

  It costs ``N (d + 2)`` evaluations; its error falls as ``N^-1/2`` (faster with
  Sobol' points).

Both are checked on the Ishigami function against its analytic indices
(``tests/study/test_sensitivity.py``, :func:`ishigami_indices`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Indices", "sensitivity_plan", "grid_indices", "saltelli_samples", "saltelli_indices",
           "ishigami", "ishigami_indices", "study_sensitivity", "sensitivity_figure"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Indices:
    """First-order and total Sobol' indices of one output, one value per factor [-]."""

    factors: tuple[str, ...]
    first: FloatArray
    total: FloatArray
    variance: float

    def table(self, output: str) -> str:
        """A small text table: factor, S_i, S_Ti."""
        lines = [f"{output}: variance {self.variance:.4g}",
                 f"  {'factor':<24} {'S_i':>7} {'S_Ti':>7}"]
        lines += [f"  {f:<24} {s:7.3f} {t:7.3f}"
                  for f, s, t in zip(self.factors, self.first, self.total, strict=True)]
        return "\n".join(lines)


def grid_indices(values: ArrayLike, factors: Sequence[str]) -> Indices:
    """Exact indices of ``values`` on a full factorial: shape ``(n_1, ..., n_d)``, axis i
    the levels of ``factors[i]`` (equally likely). NaN cells are not allowed.

    Raises:
        ValueError: a NaN, or a shape that does not match ``factors``.
    """
    y = np.asarray(values, dtype=np.float64)
    if y.ndim != len(factors):
        raise ValueError(f"{y.ndim} axes for {len(factors)} factors")
    if not np.all(np.isfinite(y)):
        raise ValueError("every cell of the grid must be finite (a run failed, is "
                         "missing or was dropped)")
    v = float(y.var())
    d = y.ndim
    first, total = np.zeros(d), np.zeros(d)
    if v > 0:
        for i in range(d):
            others = tuple(j for j in range(d) if j != i)
            first[i] = float(y.mean(axis=others).var()) / v if others else 1.0
            total[i] = float(y.var(axis=i).mean()) / v
    return Indices(tuple(factors), first, total, v)


def saltelli_samples(n: int, d: int, *, seed: int = 0) -> tuple[FloatArray, FloatArray]:
    """``(A, B)``: two independent ``(n, d)`` samples of the unit cube, the halves of one
    scrambled Sobol' sample of dimension ``2 d`` (:class:`scipy.stats.qmc.Sobol`; ``n``
    a power of 2 keeps its balance)."""
    from scipy.stats import qmc

    u = qmc.Sobol(d=2 * d, scramble=True, seed=seed).random(n)
    return u[:, :d], u[:, d:]


def saltelli_rows(a: FloatArray, b: FloatArray) -> FloatArray:
    """The ``n (d + 2)`` input rows to evaluate, in the order ``A``, ``B``, ``AB_1``,
    ..., ``AB_d`` (what :func:`saltelli_indices` expects)."""
    d = a.shape[1]
    blocks = [a, b]
    for i in range(d):
        ab = a.copy()
        ab[:, i] = b[:, i]
        blocks.append(ab)
    return np.vstack(blocks)


def saltelli_indices(y: ArrayLike, d: int, factors: Sequence[str] | None = None) -> Indices:
    """Indices from the outputs ``y`` of :func:`saltelli_rows` (length ``n (d + 2)``),
    by the estimators of the module docstring, on ``y`` less the mean of ``f_A`` and
    ``f_B`` (so that a constant added to ``y`` changes nothing).

    Raises:
        ValueError: a length that is not a multiple of ``d + 2``, or a NaN.
    """
    f = np.asarray(y, dtype=np.float64).ravel()
    if f.size % (d + 2) or f.size == 0:
        raise ValueError(f"{f.size} outputs are not n (d + 2) with d = {d}")
    if not np.all(np.isfinite(f)):
        raise ValueError("every output must be finite")
    n = f.size // (d + 2)
    # centred on the mean of f_A and f_B: the first-order estimator's expectation does not
    # depend on a constant added to f, but its sampling error grows with it (an output
    # of 71 +- 3 N, a peak side force, would swamp it); centring removes that
    f = f - float(np.mean(f[:2 * n]))
    fa, fb = f[:n], f[n:2 * n]
    v = float(np.var(np.concatenate([fa, fb])))
    first, total = np.zeros(d), np.zeros(d)
    if v > 0:
        for i in range(d):
            fab = f[(2 + i) * n:(3 + i) * n]
            first[i] = float(np.mean(fb * (fab - fa))) / v
            total[i] = float(np.mean((fa - fab) ** 2)) / (2 * v)
    names = tuple(factors) if factors is not None else tuple(f"x{i + 1}" for i in range(d))
    return Indices(names, first, total, v)


def ishigami(x: ArrayLike, a: float = 7.0, b: float = 0.1) -> FloatArray:
    """``sin x1 + a sin^2 x2 + b x3^4 sin x1`` of rows ``x`` (shape (n, 3)), x in
    [-pi, pi]^3."""
    x = np.asarray(x, dtype=np.float64)
    return np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])


def ishigami_indices(a: float = 7.0, b: float = 0.1) -> tuple[FloatArray, FloatArray]:
    """Analytic (first, total) indices of :func:`ishigami` for uniform inputs on
    [-pi, pi]: ``V_1 = (1 + b pi^4/5)^2 / 2``, ``V_2 = a^2/8``, ``V_3 = 0``,
    ``V_13 = b^2 pi^8 (1/18 - 1/50)``, ``V = V_1 + V_2 + V_13``."""
    pi4 = math.pi ** 4
    v1 = 0.5 * (1 + b * pi4 / 5) ** 2
    v2 = a * a / 8
    v13 = b * b * math.pi ** 8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / v, np.array([v1 + v13, v2, v13]) / v


OUTPUTS = ("peak_Fy", "cornering_stiffness", "abrasion_loss_total")
"""The outputs analysed when the data set has them."""


def sensitivity_plan(design: str, saltelli: bool) -> str:
    """One line saying which Sobol' indices a study of ``design`` gives (``saltelli``:
    ``sensitivity = true``, Saltelli's layout): the line that ``treadsim study check``
    and ``study run`` / ``collect`` print; ``"sensitivity: none ..."`` for a ``list``,
    ``lhs`` or ``sobol`` design without ``sensitivity = true``."""
    if design == "grid":
        return ("sensitivity: Sobol' indices S_i, S_Ti, exact over the grid's levels "
                "(every cell must finish)")
    if saltelli:
        return ("sensitivity: Sobol' indices S_i, S_Ti estimated from Saltelli's layout "
                "(every run must finish)")
    if design == "sobol":
        return ("sensitivity: none: design sobol without sensitivity = true gives no "
                "Sobol' indices (sensitivity = true lays the runs out for them: "
                "N (d + 2) runs)")
    return (f"sensitivity: none: design {design} gives no Sobol' indices (design = "
            "\"grid\" does, or design = \"sobol\" with sensitivity = true)")


def study_sensitivity(ds: Any) -> dict[str, Indices]:
    """Indices of each of :data:`OUTPUTS` the study data set ``ds`` has: exact for a
    grid design (dims = factors), Saltelli/Jansen for a Saltelli layout (dim ``run``,
    attribute ``saltelli_n``); an output with a missing value is left out (logged)."""
    import logging

    log = logging.getLogger(__name__)
    dims = list(ds["status"].dims)
    n = int(ds.attrs.get("saltelli_n", 0))
    if dims == ["run"] and not n:
        raise ValueError("the sensitivity of a study needs the grid design or the sobol "
                         "design with sensitivity = true (Saltelli's layout)")
    factors = str(ds.attrs.get("factors", "")).split(",")
    out = {}
    for name in OUTPUTS:
        if name not in ds:
            continue
        try:
            if dims == ["run"]:
                out[name] = saltelli_indices(ds[name].values, len(factors), factors)
            else:
                out[name] = grid_indices(ds[name].transpose(*dims).values, dims)
        except ValueError as err:
            log.warning("no sensitivity of %s: %s", name, err)
    return out


def sensitivity_figure(indices: dict[str, Indices], path: str | Path) -> Path:
    """A bar chart of S_i and S_Ti per factor, one panel per output, saved to ``path``."""
    from matplotlib.figure import Figure

    from ..analysis.figures import save_figure

    n = max(len(indices), 1)
    fig = Figure(figsize=(4.2 * n, 3.4))
    axes = fig.subplots(1, n, squeeze=False)
    for ax, (name, ix) in zip(axes[0], indices.items(), strict=False):
        x = np.arange(len(ix.factors))
        ax.bar(x - 0.2, ix.first, 0.4, label="first order $S_i$")
        ax.bar(x + 0.2, ix.total, 0.4, label="total $S_{Ti}$")
        ax.set_xticks(x, ix.factors, rotation=20)
        ax.set_ylim(0, 1.05)
        ax.set_title(name)
        ax.grid(axis="y", alpha=0.3)
    axes[0][0].set_ylabel("Sobol' index [-]")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path)
