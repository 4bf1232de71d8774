"""The front door: ``solve(scenario)`` runs every test with the scenario's method."""

from __future__ import annotations

import hashlib
import logging
import time
from collections.abc import Callable
from datetime import UTC, datetime

from . import __version__
from .result import Result, RunStats, Status, TestResult
from .scenario_schema import Scenario
from .solvers import get_method

__all__ = ["solve"]

logger = logging.getLogger(__name__)


def solve(scenario: Scenario, *, method: str | None = None, threads: int | None = None,
          progress: Callable[[str, int, int], None] | None = None) -> Result:
    """Solve every test of ``scenario``.

    Args:
        scenario: from :func:`treadsim.load_scenario`.
        method: a registered method name; default the scenario's ``solver``.
        threads: threads for the numerical kernels (default: all cores).
        progress: ``progress(test_name, n_done_increment, n_points)`` as points complete.

    Returns:
        A :class:`Result`. Numerical failure is reported there (``success`` False,
        ``status`` "failed", a ``message``), not raised. Ctrl-C stops the run and
        returns the tests completed so far with ``status`` "interrupted".
    """
    from .points import steady_points

    name = method or scenario.scenario.solver
    solver = get_method(name, threads=threads)
    if method is not None:
        solver.check(scenario)
    tests: list[TestResult] = []
    times: dict[str, float] = {}
    status, message = Status.SUCCESS, ""
    solver.prepare(scenario)
    start = time.perf_counter()
    for test in scenario.test:
        n = steady_points(test, scenario).n_points if test.kind == "steady" else 1
        t0 = time.perf_counter()
        try:
            out = solver.solve_test(
                scenario, test,
                progress=None if progress is None else (lambda k, _t=test.name, _n=n:
                                                        progress(_t, k, _n)))
        except KeyboardInterrupt:
            status, message = Status.INTERRUPTED, f"interrupted during test {test.name!r}"
            logger.warning("%s; keeping %d completed test(s)", message, len(tests))
            break
        times[test.name] = time.perf_counter() - t0
        tests.append(out)
        if out.status is Status.INTERRUPTED:
            status, message = Status.INTERRUPTED, f"interrupted during test {test.name!r}"
            break
        if out.status is Status.FAILED and status is Status.SUCCESS:
            status, message = Status.FAILED, f"test {test.name!r}: {out.message}"
    run_time = time.perf_counter() - start
    text = scenario.source_text
    return Result(
        success=status is Status.SUCCESS, status=status, message=message, tests=tuple(tests),
        stats=RunStats(compile_time=solver.compile_time, run_time=run_time, test_times=times),
        scenario_name=scenario.name, scenario_text=text,
        scenario_sha256=hashlib.sha256(text.encode("utf-8")).hexdigest(),
        treadsim_version=__version__, created=datetime.now(UTC).isoformat(timespec="seconds"))
