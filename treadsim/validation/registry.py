"""Every ``treadsim validate`` case by name, in the order of the table, and the run."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from . import elastic, rigid, thermal
from .table import Case, CaseResult

__all__ = ["CASES", "run_validation"]

CASES: dict[str, Case] = {**rigid.CASES, **elastic.CASES, **thermal.CASES}
"""The rigid cases, then the elastic-carcass cases, then the thermal ones."""


def run_validation(sizes: Sequence[int] = (50, 100, 200, 400),
                   names: Sequence[str] | None = None, *,
                   on_start: Callable[[str], None] | None = None,
                   on_result: Callable[[CaseResult], None] | None = None
                   ) -> list[CaseResult]:
    """Run the named cases (default all) on the grids ``sizes`` (n_x), in table order.

    ``on_start(name)`` is called before each case and ``on_result(result)`` as soon as it
    is done (``treadsim validate`` prints each row then)."""
    results = []
    for name in names or list(CASES):
        if on_start is not None:
            on_start(name)
        results.append(CASES[name](sizes))
        if on_result is not None:
            on_result(results[-1])
    return results
