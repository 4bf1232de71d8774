"""The results of the validation cases: one :class:`CaseResult` per case, and the table.

A case is a function of the grid sizes (n_x, doubling: 50, 100, 200, 400) returning a
:class:`CaseResult`; each case module collects its cases in a dict with
:func:`register_in`, in the order they are defined, which is the order of the table.
"""

from __future__ import annotations

from collections.abc import Callable, MutableMapping, Sequence
from dataclasses import dataclass

__all__ = ["CaseResult", "Case", "register_in", "format_table", "table_header", "table_row"]


@dataclass(frozen=True)
class CaseResult:
    """One row of the table.

    Attributes:
        name: the case.
        max_error: the error on the finest grid (or the quantity the case checks), as a
            share of ``mu F_z`` or relative, as the case's detail says.
        order: observed order of convergence, None where not meaningful.
        passed: the case's criterion holds.
        detail: what was compared, with the errors on every grid.
    """

    name: str
    max_error: float
    order: float | None
    passed: bool
    detail: str


Case = Callable[[Sequence[int]], CaseResult]
"""A validation case: the grid sizes n_x in, its result out."""


def register_in(cases: MutableMapping[str, Case]) -> Callable[[str], Callable[[Case], Case]]:
    """A decorator ``@case("name")`` that adds the function to ``cases`` under ``name``."""
    def case(name: str) -> Callable[[Case], Case]:
        def register(fn: Case) -> Case:
            cases[name] = fn
            return fn
        return register
    return case


def format_table(results: Sequence[CaseResult]) -> str:
    """Plain text: case, max error, order, pass/FAIL and detail, one line per case."""
    width = max(len(r.name) for r in results)
    return "\n".join([table_header(width), *(table_row(r, width) for r in results)])


def table_header(width: int) -> str:
    """The table's first line, for case names of up to ``width`` characters."""
    return f"{'case':<{width}}  {'max error':>9}  {'order':>5}  result  detail"


def table_row(r: CaseResult, width: int) -> str:
    """The table's line of one case (names padded to ``width``), as soon as it is run."""
    order = "-" if r.order is None else f"{r.order:.2f}"
    return (f"{r.name:<{width}}  {r.max_error:9.2e}  {order:>5}  "
            f"{'pass' if r.passed else 'FAIL':<6}  {r.detail}")
