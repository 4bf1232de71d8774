"""Sobol' indices: the Saltelli/Jansen estimator and the exact grid formulas against the
Ishigami function's analytic indices, and the grid formulas on sums checkable by hand."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from treadsim.study.sensitivity import (
    grid_indices,
    ishigami,
    ishigami_indices,
    saltelli_indices,
    saltelli_rows,
    saltelli_samples,
    sensitivity_figure,
)


def test_ishigami_analytic_indices_are_the_literature_values() -> None:
    # Saltelli et al. (2008), Global Sensitivity Analysis, Sect. 4.6, a = 7, b = 0.1
    first, total = ishigami_indices()
    np.testing.assert_allclose(first, [0.3139, 0.4424, 0.0], atol=1e-4)
    np.testing.assert_allclose(total, [0.5576, 0.4424, 0.2437], atol=1e-4)


def test_saltelli_jansen_estimator_on_ishigami() -> None:
    a, b = saltelli_samples(2 ** 14, 3, seed=1)
    x = -math.pi + 2 * math.pi * saltelli_rows(a, b)
    ix = saltelli_indices(ishigami(x), 3)
    first, total = ishigami_indices()
    np.testing.assert_allclose(ix.first, first, atol=0.02)
    np.testing.assert_allclose(ix.total, total, atol=0.02)


def test_grid_formulas_on_ishigami_midpoint_grid() -> None:
    n = 60
    u = -math.pi + 2 * math.pi * (np.arange(n) + 0.5) / n
    x1, x2, x3 = np.meshgrid(u, u, u, indexing="ij")
    y = np.sin(x1) + 7 * np.sin(x2) ** 2 + 0.1 * x3 ** 4 * np.sin(x1)
    ix = grid_indices(y, ["x1", "x2", "x3"])
    first, total = ishigami_indices()
    np.testing.assert_allclose(ix.first, first, atol=2e-3)
    np.testing.assert_allclose(ix.total, total, atol=2e-3)


def test_grid_formulas_on_an_additive_and_a_product_grid() -> None:
    # additive y = a_i + b_j: S = ST = var(a) / (var(a) + var(b)); var([0,1,2]) = 2/3,
    # var([0, 3]) = 9/4 -> S_a = (2/3) / (2/3 + 9/4) = 8/35
    a, b = np.array([0.0, 1.0, 2.0]), np.array([0.0, 3.0])
    ix = grid_indices(a[:, None] + b[None, :], ["a", "b"])
    np.testing.assert_allclose(ix.first, [8 / 35, 27 / 35])
    np.testing.assert_allclose(ix.total, [8 / 35, 27 / 35])
    # y = x1 x2 on {-1, 1}^2: no main effect, all interaction: S = 0, ST = 1
    s = np.array([-1.0, 1.0])
    ix = grid_indices(s[:, None] * s[None, :], ["x1", "x2"])
    np.testing.assert_allclose(ix.first, [0, 0], atol=1e-15)
    np.testing.assert_allclose(ix.total, [1, 1])


def test_a_missing_cell_is_refused() -> None:
    with pytest.raises(ValueError, match="finite"):
        grid_indices(np.array([[1.0, np.nan], [2.0, 3.0]]), ["a", "b"])


def test_the_figure_is_written(tmp_path: Path) -> None:
    ix = grid_indices(np.array([[0.0, 3.0], [1.0, 4.0]]), ["a", "b"])
    path = sensitivity_figure({"peak_Fy": ix}, tmp_path / "s.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_study_sensitivity_of_a_saltelli_layout(study_dir: Path) -> None:
    # y = kb / 1e6 + 10 mu, kb ~ U(5e6, 1e7), mu ~ U(0.8, 1.4): Var = 25/12 + 100 (0.36/12)
    # -> S_kb = (25/12) / (25/12 + 3) = 0.4098, S_mu = 0.5902, additive: S_T = S
    import xarray as xr
    from study_builders import study_text

    from treadsim.study.expand import expand
    from treadsim.study.sensitivity import study_sensitivity
    from treadsim.study.study_file import load_study

    body = ('[[factor]]\nkey = "tread.kb"\nbounds = ["5 N/mm^2", "10 N/mm^2"]\n\n'
            '[[factor]]\nkey = "friction.mu"\nbounds = [0.8, 1.4]\n')
    path = study_dir / "s.toml"
    path.write_text(study_text(body, design="sobol", extra="samples = 256\n"
                                                         "sensitivity = true"))
    plan = expand(load_study(path), validate=False)
    x = np.array([[lv.si for lv in r.levels] for r in plan.runs])
    y = x[:, 0] / 1e6 + 10 * x[:, 1]
    ds = xr.Dataset({"peak_Fy": ("run", y), "status": ("run", ["success"] * len(y))},
                    attrs={"saltelli_n": plan.design.saltelli_n,
                           "factors": "tread_kb,friction_mu"})
    ix = study_sensitivity(ds)["peak_Fy"]
    s_kb = (25 / 12) / (25 / 12 + 3)
    assert ix.factors == ("tread_kb", "friction_mu")
    np.testing.assert_allclose(ix.first, [s_kb, 1 - s_kb], atol=0.01)
    np.testing.assert_allclose(ix.total, [s_kb, 1 - s_kb], atol=0.01)
    # the same output 1000 higher (as a peak side force sits far from zero): the same
    # indices (before the estimator was centred, S_mu came out 0.737 instead of 0.590)
    far = saltelli_indices(y + 1000.0, 2)
    np.testing.assert_allclose(far.first, ix.first, rtol=1e-9, atol=0)
    np.testing.assert_allclose(far.total, ix.total, rtol=1e-9, atol=0)
