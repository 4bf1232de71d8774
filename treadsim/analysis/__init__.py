"""Lab-road analytics: measured curves in, characteristic values, Magic Formula, rankings.

Everything is SI inside (slip angle in rad, forces in N, moments in N m, speeds in m/s)::

    from treadsim import analysis as ta

    curve = ta.read_curve("examples/data/lat100_A_alpha.csv")   # + lat100_A_alpha.toml
    ch = ta.characterize(curve.slip, curve.force)               # stiffness, peak, sections
    mf = ta.fit_magic_formula(curve.slip, curve.force)          # B, C, D, E, Sh, Sv +- stderr
    cmp = ta.compare_rankings({"A": 210.0, "B": 180.0, "C": 150.0, "E": 90.0},
                              {"A": 9.1e4, "B": 8.4e4, "C": 8.6e4, "E": 6.0e4},
                              x_label="LAT100 C_Fa", y_label="tire C_Fa")
    print(cmp.table())

Modules: :mod:`~treadsim.analysis.measured` (CSV + sidecar TOML),
:mod:`~treadsim.analysis.characteristics`, :mod:`~treadsim.analysis.magic_formula`,
:mod:`~treadsim.analysis.ranking`.
"""

from .characteristics import Characteristics, Section, characterize
from .magic_formula import (
    PARAMETERS,
    MagicFormula,
    MagicFormulaFit,
    fit_magic_formula,
    initial_guess,
    magic_formula,
)
from .measured import MIN_POINTS, MeasuredCurve, read_curve, sidecar_path
from .ranking import Correlation, RankComparison, compare_rankings, correlate, rank

__all__ = [
    "MeasuredCurve", "read_curve", "sidecar_path", "MIN_POINTS",
    "Characteristics", "Section", "characterize",
    "MagicFormula", "MagicFormulaFit", "magic_formula", "fit_magic_formula",
    "initial_guess", "PARAMETERS",
    "Correlation", "RankComparison", "rank", "correlate", "compare_rankings",
]
