"""The front door: ``solve(scenario)`` runs every test with the scenario's method.

Also here: :func:`check_scenario`, whether the scenario's method can honour it (what
``treadsim check`` and :func:`solve` run), and the package's :func:`load_scenario` /
:func:`loads_scenario`, which read a scenario (:mod:`treadsim.scenario`) and check it so.
"""

from __future__ import annotations

import hashlib
import logging
import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from . import blas, interrupts
from ._version import __version__
from .errors import ScenarioError
from .result import Result, RunStats, Status, TestResult, worst_status
from .scenario import load_scenario as read_scenario
from .scenario import loads_scenario as reads_scenario
from .scenario import locate
from .scenario_schema import Scenario
from .solvers import Method, get_method

__all__ = ["solve", "check_scenario", "load_scenario", "loads_scenario", "resolved_values"]

logger = logging.getLogger(__name__)


def solve(scenario: Scenario, *, method: str | None = None, threads: int | None = None,
          progress: Callable[[str, int, int], None] | None = None, reference: bool = False,
          **options: Any) -> Result:
    """Solve every test of ``scenario``.

    Args:
        scenario: from :func:`treadsim.load_scenario`.
        method: a registered method name; default the scenario's ``solver``.
        threads: threads for the numerical kernels (default: all cores).
        progress: ``progress(test_name, n_done_increment, n_points)`` as points complete.
        reference: also give the closed-form reference of every steady test it can
            honour (``Result.references``, for plot overlays).
        options: for the method's constructor, e.g. ``quiet=True`` (log no warnings).

    Returns:
        A :class:`Result`. Numerical failure is reported there (``success`` False,
        ``status`` "failed", a ``message``), not raised; so is chatter (``status``
        "ill-posed": every point solved, but the forces depend on the grid). SIGINT
        (Ctrl-C), SIGTERM or SIGHUP (:mod:`treadsim.interrupts`, installed for the call
        in the main thread) stops the run at once, also during the start-up or the
        kernel compilation, and returns the points completed so far (no test when none)
        with ``status`` "interrupted". The run's status is the most severe of its tests'
        (:func:`treadsim.result.worst_status`: interrupted, failed, ill-posed, success),
        its message that of the first test with that status. NumPy's and SciPy's BLAS
        run on one thread during the call (:mod:`treadsim.blas`).

    Raises:
        ScenarioError: the method cannot honour the scenario (checked before solving).
    """
    from .output_checks import checked
    from .points import steady_points

    with interrupts.handling(), blas.one_thread():     # small matrices (treadsim.blas)
        solver = _method(scenario, method, threads=threads, **options)
        _check(scenario, solver)
        solver.warn(scenario)
        tests: list[TestResult] = []
        times: dict[str, float] = {}
        status, message = Status.SUCCESS, ""
        start = time.perf_counter()
        test = None
        try:
            interrupts.check()          # a signal swallowed during the start-up still stops
            solver.prepare(scenario)
            start = time.perf_counter()
            for test in scenario.test:
                interrupts.check()
                n = steady_points(test, scenario).n_points if test.kind == "steady" else 1
                t0 = time.perf_counter()
                out = solver.solve_test(
                    scenario, test,
                    progress=None if progress is None else (lambda k, _t=test.name, _n=n:
                                                            progress(_t, k, _n)))
                times[test.name] = time.perf_counter() - t0
                out = checked(out)          # a non-finite or impossible output: failed
                tests.append(out)
                if out.status is Status.INTERRUPTED:
                    status, message = _stopped(test.name, len(tests) - 1)
                    break
                if worst_status(status, out.status) is not status:   # the first of the worst
                    status, message = out.status, f"test {test.name!r}: {out.message}"
            else:
                test = None
        except KeyboardInterrupt as err:
            status, message = _stopped(None if test is None else test.name, len(tests), err)
        except MemoryError:
            from .resources import out_of_memory_message
            where = f"while solving test {test.name!r}" if test is not None else "while solving"
            status, message = Status.FAILED, out_of_memory_message(scenario, where)
            logger.error("%s; keeping %d completed test(s)", message, len(tests))
        run_time = time.perf_counter() - start
        references: dict[str, TestResult] = {}
        if reference and status is not Status.INTERRUPTED:
            from .reference import closed_form_reference
            try:
                references = closed_form_reference(scenario)
            except KeyboardInterrupt as err:
                status, message = _stopped(None, len(tests), err)
        text = scenario.source_text
        return Result(
            success=status is Status.SUCCESS, status=status, message=message,
            tests=tuple(tests),
            stats=RunStats(compile_time=solver.compile_time, run_time=run_time,
                           test_times=times),
            scenario_name=scenario.name, scenario_text=text,
            scenario_sha256=hashlib.sha256(text.encode("utf-8")).hexdigest(),
            treadsim_version=__version__,
            created=datetime.now(UTC).isoformat(timespec="seconds"),
            machine_kind=scenario.machine.kind, resolved=resolved_values(scenario),
            references=references)


def _stopped(test: str | None, kept: int, err: BaseException | None = None
             ) -> tuple[Status, str]:
    """Status and message of a run stopped by a signal during ``test`` (None: before or
    after the tests), ``kept`` tests completed before it; logged as a warning when some
    were kept (with none, the result's status and message say all there is: the command
    line prints them as its one line)."""
    signum = (err.signum if isinstance(err, interrupts.Interrupted)
              else interrupts.caught_signal())
    how = f" by {interrupts.signal_name(signum)}" if signum is not None else ""
    message = (f"interrupted{how} during test {test!r}" if test is not None
               else f"interrupted{how}")
    if kept:
        logger.warning("%s; keeping %d completed test(s)", message, kept)
    return Status.INTERRUPTED, message


def check_scenario(scenario: Scenario, *, method: str | None = None,
                   quiet: bool = False) -> Scenario:
    """Check that ``method`` (default: the scenario's ``solver``) can honour the scenario
    and log its advice (unless ``quiet``); the scenario, for chaining.

    Also refuses a scenario that cannot run on this machine (its peak memory estimate
    above the limit of :func:`treadsim.resources.memory_limit`, counts beyond int64).

    Raises:
        ScenarioError: an option the method cannot honour, or a scenario too large for
            this machine, located at the file and line of its key.
    """
    solver = _method(scenario, method, quiet=quiet)
    _check(scenario, solver)
    solver.warn(scenario)
    return scenario


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario file (:func:`treadsim.scenario.load_scenario`) and check it against
    its method (:func:`check_scenario`, without logging advice): what ``treadsim run``
    accepts."""
    return _checked(read_scenario(path))


def loads_scenario(text: str, source: str = "<string>") -> Scenario:
    """:func:`load_scenario` for scenario text; ``source`` names it in messages."""
    return _checked(reads_scenario(text, source=source))


def _checked(scenario: Scenario) -> Scenario:
    _check(scenario, _method(scenario, None, quiet=True))
    _log_long_run(scenario)
    return scenario


def _method(scenario: Scenario, name: str | None, **options: Any) -> Method:
    """The method called ``name``, else the scenario's own (an unknown one located at
    ``scenario.solver``)."""
    if name is not None:
        return get_method(name, **options)
    try:
        return get_method(scenario.scenario.solver, **options)
    except ScenarioError as err:
        raise locate(err, scenario) from None


def _check(scenario: Scenario, solver: Method) -> None:
    try:
        solver.check(scenario)
    except ScenarioError as err:
        raise locate(err, scenario) from None
    _check_resources(scenario)


def _check_resources(scenario: Scenario) -> None:
    """Refuse a scenario that cannot fit in this machine's memory or whose counts the
    kernels cannot index (:func:`treadsim.resources.check_resources`), located."""
    from .resources import check_resources

    try:
        check_resources(scenario)
    except ScenarioError as err:
        raise locate(err, scenario) from None


def _log_long_run(scenario: Scenario) -> None:
    """Log the estimate of a run expected to take long (before it is solved)."""
    from .resources import estimate_scenario, long_run_notice

    line = long_run_notice(scenario, estimate_scenario(scenario))
    if line:
        logger.warning("%s", line)


def resolved_values(scenario: Scenario) -> dict[str, float | int | str | bool]:
    """The validated scenario as flat dotted keys -> SI values, e.g.
    ``"contact.half_width": 0.009``, ``"test[0].slip_angle[3]": 0.0524``: tables joined
    with ".", list items with ``[i]``; unset (None) values and the source text and path
    left out."""
    out: dict[str, float | int | str | bool] = {}

    def walk(key: str, value: Any) -> None:
        if value is None:
            return
        if isinstance(value, dict):
            for k, v in value.items():
                walk(f"{key}.{k}" if key else str(k), v)
        elif isinstance(value, list | tuple):
            for i, v in enumerate(value):
                walk(f"{key}[{i}]", v)
        elif isinstance(value, bool | int | float):
            out[key] = value
        else:
            out[key] = str(value)

    walk("", scenario.model_dump(exclude={"source_text", "source_path"}))
    return out
