"""``treadsim validate``: the bristle solver against the closed form and exact results.

Every case builds its scenario as TOML text (:mod:`~treadsim.validation.builders`) and
runs it through the public path (:func:`treadsim.loads_scenario` -> :func:`treadsim.solve`,
:mod:`~treadsim.validation.runs`), so what is validated is what users run. Errors are
normalised: forces by ``mu F_z``, moments by ``mu F_z a``. The observed order of
convergence is the mean of ``log2(e(n) / e(2n))`` over the doublings of the grid sizes run
(which should double: 50, 100, 200, 400). The test suite runs the same cases on smaller
grids.

Modules: :mod:`~treadsim.validation.rigid` (rigid carcass: closed form, symmetry, exact
transient step, LAT100 kinematics, grid convergence of falling friction),
:mod:`~treadsim.validation.elastic` (elastic carcass) with its independent references
:mod:`~treadsim.validation.carcass_reference`, :mod:`~treadsim.validation.thermal`
(flash temperature against exact conduction, heat balance, tread period, zero WLF shift),
:mod:`~treadsim.validation.registry` (all cases in table order, :func:`run_validation`)
and :mod:`~treadsim.validation.table` (:class:`CaseResult`, :func:`format_table`).
"""

from .builders import scenario_text
from .registry import CASES, run_validation
from .table import CaseResult, format_table, table_header, table_row

__all__ = ["CaseResult", "CASES", "run_validation", "format_table", "table_header",
           "table_row", "scenario_text"]
