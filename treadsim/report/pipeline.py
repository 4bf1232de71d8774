"""The work of ``treadsim report``: fit a LAT100 curve, then predict the road.

:func:`check_inputs` reads and checks every input before any solving;
:func:`run_pipeline` then does the stages in order, calling ``progress`` with a line for
each:

1. the closed-form fit of the base scenario to the curves (the start values);
2. the bristle fit on the scenario's kinematics (for a LAT100 scenario the disk: the
   path curvature of the track), started from the closed-form values;
3. the road scenario with the fitted compound written in, solved: its steady tests that
   sweep slip angle or slip ratio (tire alpha and kappa sweeps at road conditions).

"The fitted compound" is every fitted value under ``tread.`` or ``friction.`` (the
rubber); a fitted geometry (``contact.``, ``wheel.``, ``machine.``) belongs to the lab
wheel and is not carried to the road. A compound key the road file lacks is added to it.
"""

from __future__ import annotations

import copy
import logging
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..analysis.fit import FitResult, dumps_toml, fit_scenario
from ..analysis.fit.core import check_distinct
from ..analysis.measured import MeasuredCurve, read_curve
from ..errors import ScenarioError, TreadsimError
from ..result import TestResult
from ..scenario_schema import Scenario
from ..solve import load_scenario, loads_scenario, solve

__all__ = ["ReportInputs", "ReportData", "RoadSweep", "check_inputs", "run_pipeline",
           "COMPOUND_SECTIONS", "road_scenario_text"]

log = logging.getLogger(__name__)

COMPOUND_SECTIONS = ("tread", "friction")
"""Sections of the fitted values that describe the rubber and go to the road scenario."""

_SLIPS = ("slip_angle", "slip_ratio")


@dataclass(frozen=True)
class ReportInputs:
    """What ``treadsim report`` was given (paths as given; ``params`` dotted keys)."""

    data: tuple[Path, ...]
    scenario: Path
    road: Path
    params: tuple[str, ...]
    tests: tuple[str, ...] = ("alpha-sweep",)
    grid: tuple[int, int] | None = None
    sigma: tuple[float, ...] | None = None
    threads: int | None = None


@dataclass
class ReportData:
    """Everything the page shows.

    Attributes:
        inputs: the inputs; curves: the measured curves read.
        base, road: the base and road scenarios as given.
        closed_form: the closed-form fit (the start; None when the closed form cannot
            honour the base scenario); bristle: the bristle fit.
        road_text: the road scenario with the fitted compound (TOML).
        sweeps: the road tests solved (slip-angle and slip-ratio sweeps).
        carried: the compound values written into the road scenario, key -> text.
        notes: one-line notes for the page (e.g. no closed-form start).
    """

    inputs: ReportInputs
    curves: list[MeasuredCurve]
    base: Scenario
    road: Scenario
    closed_form: FitResult | None = None
    bristle: FitResult | None = None
    road_text: str = ""
    sweeps: list[RoadSweep] = field(default_factory=list)
    carried: dict[str, str] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class RoadSweep:
    """One solved road test: ``test`` (a :class:`~treadsim.result.TestResult`) and the
    slip input it sweeps (``"slip_angle"`` or ``"slip_ratio"``)."""

    test: TestResult
    slip_kind: str


def check_inputs(inputs: ReportInputs) -> ReportData:
    """Read the curves and both scenarios and check they fit together, before any work.

    Raises:
        ScenarioError / TreadsimError: an unreadable or invalid file, a curve from another
            machine than the base scenario's, a parameter not in the base file, a road
            scenario without a steady slip-angle or slip-ratio sweep.
        FileNotFoundError: a missing file.
    """
    if not inputs.params:
        raise ScenarioError("needs at least one parameter to fit (--params tread.kb,...)")
    check_distinct(inputs.params)      # as the fits would refuse them, before any work
    curves = [read_curve(p) for p in inputs.data]
    base = load_scenario(inputs.scenario)
    road = load_scenario(inputs.road)
    from ..analysis.fit.model import base_scenario, check_machine, match_test
    from ..analysis.fit.parameters import parameter_spec

    _, data = base_scenario(base)
    for c in curves:
        check_machine(base, c)
        match_test(base, data, list(inputs.tests), c)
    specs = [parameter_spec(data, name, None, None, True) for name in inputs.params]
    if not road_tests(road):
        raise ScenarioError("has no steady test sweeping slip_angle or slip_ratio to "
                            "predict", file=str(inputs.road))
    # the compound values carried into the road scenario, at the base file's values now
    # (the fit changes the numbers, not whether the road scenario takes the keys)
    values = [(".".join(spec.path), spec.initial, spec.unit) for spec in specs]
    predicted_scenario(*_road_text(road, values), inputs.road)
    return ReportData(inputs=inputs, curves=curves, base=base, road=road)


def predicted_scenario(text: str, carried: dict[str, str], path: Path) -> Scenario:
    """The road scenario with the compound written in (``text`` and ``carried`` of
    :func:`road_scenario_text`), read; one line naming the road file and the values
    carried when it does not take them (a fitted ``friction.mu`` into a road scenario
    whose law has no ``mu``): the error's own line would be one of the generated text."""
    schema_log = logging.getLogger("treadsim.scenario_schema")
    level = schema_log.level
    schema_log.setLevel(logging.ERROR)  # the road file's warnings were given as it was read
    try:
        return loads_scenario(text, source=str(path))
    except ScenarioError as err:
        raise ScenarioError(f"cannot take the fitted compound values ({', '.join(carried)}) "
                            f"into its scenario: {err.what}", file=str(path)) from None
    finally:
        schema_log.setLevel(level)


def road_tests(road: Scenario) -> list[tuple[str, str]]:
    """(test name, swept slip) of the road scenario's steady pure slip sweeps."""
    out = []
    for t in road.test:
        if t.kind != "steady":
            continue
        swept = [s for s in t.swept() if s in _SLIPS]
        if len(swept) == 1:
            out.append((t.name, swept[0]))
    return out


def run_pipeline(report: ReportData, progress: Callable[[str], None]) -> ReportData:
    """Do the stages (module docstring) on checked inputs; fills and returns ``report``."""
    i = report.inputs
    n = sum(len(c) for c in report.curves)
    progress(f"[1/3] closed-form fit of {', '.join(i.params)} to {n} points")
    start: dict[str, float] | None = None
    try:
        report.closed_form = fit_scenario(report.base, report.curves, list(i.tests),
                                          list(i.params), "closed-form",
                                          sigma=_sigma(i.sigma))
        start = {p.name: p.value for p in report.closed_form.params}
        began = ", ".join(f"{p.name} = {p.text()}" for p in report.closed_form.params)
    except TreadsimError as err:   # e.g. an elastic carcass: the closed form cannot honour it
        report.closed_form = None
        report.notes.append(f"no closed-form start ({err}); the bristle fit started from "
                            "the base scenario's values")
        began = "the base scenario's values (no closed-form start)"
    progress(f"[2/3] bristle fit on the {report.base.machine.kind} kinematics, started from "
             + began)
    report.bristle = fit_scenario(report.base, report.curves, list(i.tests), list(i.params),
                                  "bristle", initial=start, grid=i.grid, warm_start=False,
                                  sigma=_sigma(i.sigma), threads=i.threads)
    report.road_text, report.carried = road_scenario_text(report.road, report.bristle)
    friction = [k for k in report.carried if k.startswith("friction.")]
    if friction and report.base.machine.kind == "lat100":   # the disk's is not the road's
        report.notes.append(
            f"{', '.join(friction)} fitted on the LAT100 disk is carried to the road "
            "unchanged: a road's friction differs from a test disk's (corundum, asphalt, "
            "wet or dry), so the road forces beyond the linear range scale with it; the "
            "stiffness values carry over as they are")
    names = road_tests(report.road)
    progress(f"[3/3] road prediction: {', '.join(t for t, _ in names)} of {i.road.name} with "
             f"the fitted compound")
    scenario = predicted_scenario(report.road_text, report.carried, i.road)
    result = solve(scenario, threads=i.threads, quiet=True)
    kinds = dict(names)
    report.sweeps = [RoadSweep(t, kinds[t.name]) for t in result.tests if t.name in kinds]
    if not result.success:
        log.warning("road prediction: %s", result.message)
    return report


def _sigma(sigma: Sequence[float] | None) -> list[float] | None:
    return list(sigma) if sigma else None


def road_scenario_text(road: Scenario, fit: FitResult) -> tuple[str, dict[str, str]]:
    """The road scenario with the fitted compound values written in, only its slip sweeps
    (without fields), and the values carried (dotted key -> value as written)."""
    return _road_text(road, [(p.key, p.value, p.unit) for p in fit.params])


def _road_text(road: Scenario, values: Sequence[tuple[str, float, str]]
               ) -> tuple[str, dict[str, str]]:
    """:func:`road_scenario_text` of ``values``: (dotted key, value, unit of the base
    file, ``""`` for a plain number); those outside :data:`COMPOUND_SECTIONS` stay."""
    data: dict[str, Any] = tomllib.loads(road.source_text)
    carried: dict[str, str] = {}
    for key, number, unit in values:
        path = key.split(".")
        if path[0] not in COMPOUND_SECTIONS:
            continue
        node = data
        for k in path[:-1]:
            node = node.setdefault(k, {})
        value: Any = f"{number:.6g} {unit}" if unit else float(f"{number:.6g}")
        node[path[-1]] = value
        carried[key] = str(value)
    keep = {t for t, _ in road_tests(road)}
    tests = []
    for t in data.get("test", []):
        if t.get("name") in keep:
            t = copy.deepcopy(t)
            t["fields"] = False
            tests.append(t)
    data["test"] = tests
    data.setdefault("scenario", {})["name"] = f"{road.scenario.name}-predicted"
    head = (f"# {road.source_path or 'road scenario'} with the compound fitted by treadsim "
            "report\n" + "".join(f"#   {k} = {v}\n" for k, v in carried.items()))
    return head + dumps_toml(data), carried
