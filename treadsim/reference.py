"""Closed-form reference curves of a scenario's steady tests (overlaid on plots)."""

from __future__ import annotations

import logging

from .errors import ScenarioError
from .result import TestResult
from .scenario_schema import Scenario, SteadyTest
from .solvers.brush_formula import ClosedForm

__all__ = ["closed_form_reference"]

logger = logging.getLogger(__name__)


def closed_form_reference(scenario: Scenario) -> dict[str, TestResult]:
    """The closed-form result of every steady test the closed form can honour.

    Tests it cannot honour (a friction law that is not coulomb, a pressure other than
    parabolic or uniform, camber, ...) are left out. On the LAT100 the closed form uses
    the slip at the contact centre, so the overlay shows what the disk curvature adds;
    :func:`treadsim.plots.plot_result` labels it so ("closed form (contact-centre slip,
    no disk curvature)", from the result's ``machine.kind``), lest the gap be read as a
    solver error.
    """
    method = ClosedForm(quiet=True)
    out: dict[str, TestResult] = {}
    for test in scenario.test:
        if not isinstance(test, SteadyTest):
            continue
        single = scenario.model_copy(update={"test": [test]})
        try:
            method.check(single)
        except ScenarioError as err:
            logger.info("no closed-form overlay for test %r: %s", test.name, err.what)
            continue
        out[test.name] = method.solve_test(single, test)
    return out
