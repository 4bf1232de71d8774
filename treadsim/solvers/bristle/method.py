"""The ``"bristle"`` method: check a scenario, warm the kernels up, hand tests to a driver."""

from __future__ import annotations

from ...errors import ScenarioError
from ...result import TestResult
from ...scenario_schema import Scenario, SteadyTest, TransientTest
from .. import Method, Progress, register
from ..well_posedness import ill_posed_warning, well_posedness_margin
from .binding import kernel_threads, warm_up
from .steady import solve_steady
from .transient import solve_transient

__all__ = ["Bristle"]


@register
class Bristle(Method):
    """Multi-row bristle grid with stick/slip, any friction law, exact machine kinematics,
    rigid or elastic carcass; steady sweeps and transient programmes."""

    name = "bristle"

    def check(self, scenario: Scenario) -> None:
        _check_heat(scenario)
        steady = any(isinstance(t, SteadyTest) for t in scenario.test)
        if (steady and scenario.carcass.model == "elastic"
                and scenario.steady_state.max_passes < 2):
            # an elastic carcass's steady state is judged by comparing whole passes
            raise ScenarioError(f"must be >= 2 with an elastic carcass (got "
                                f"{scenario.steady_state.max_passes}): its steady state is "
                                "found by comparing whole passes",
                                key="steady_state.max_passes")
        free_default = scenario.machine.kind == "lat100"
        for i, test in enumerate(scenario.test):
            if isinstance(test, TransientTest):
                if test.slip_ratio == "free" or (test.slip_ratio is None and free_default):
                    raise ScenarioError(
                        "= 'free' is not supported in transient tests; give a slip ratio "
                        "(e.g. slip_ratio = 0.0)", key=f"test[{i}].slip_ratio")
                prog = test.program
                if prog and prog.load and scenario.contact.half_length.mode != "fixed":
                    raise ScenarioError("needs a fixed contact.half_length (the grid of a "
                                        "transient keeps its size)", key=f"test[{i}].program.load")

    def advice(self, scenario: Scenario) -> list[str]:
        """A warning for each test whose sliding is ill-posed on its grid."""
        out = []
        for test in scenario.test:
            margin = well_posedness_margin(scenario, test)
            if margin < 1.0:
                out.append(ill_posed_warning(scenario, test, margin))
        return out

    def prepare(self, scenario: Scenario) -> None:
        self.compile_time += warm_up(elastic=scenario.carcass.model == "elastic",
                                     scenario=scenario)

    def solve_test(self, scenario: Scenario, test: SteadyTest | TransientTest,
                   progress: Progress | None = None) -> TestResult:
        self.prepare(scenario)
        with kernel_threads(self.threads):
            if isinstance(test, TransientTest):
                return solve_transient(scenario, test, progress, method=self.name,
                                       quiet=self.quiet)
            return solve_steady(scenario, test, progress, method=self.name, quiet=self.quiet)


def _check_heat(scenario: Scenario) -> None:
    """What the flash model and the wear cannot do yet, refused by name."""
    elastic = scenario.carcass.model != "rigid"
    transient = next((i for i, t in enumerate(scenario.test)
                      if isinstance(t, TransientTest)), None)
    if scenario.thermal is not None:
        if elastic:
            raise ScenarioError("needs carcass.model = 'rigid' (the flash model is not yet "
                                "coupled to the elastic carcass)", key="thermal.model")
        if transient is not None and scenario.thermal.bulk == "equilibrium":
            raise ScenarioError(
                "= 'equilibrium' applies to steady points (the periodic state under a "
                f"point's own heat); transient test {scenario.test[transient].name!r} "
                "needs bulk = 'fixed' (with initial_temperature) or 'history' (the tread "
                "heats revolution by revolution)", key="thermal.bulk")
    if scenario.friction.pressure_exponent and transient is not None:
        raise ScenarioError("cannot be used with a transient test yet (test "
                            f"{scenario.test[transient].name!r}); friction falling with "
                            "pressure runs in steady tests", key="friction.pressure_exponent")
    if scenario.friction.pressure_exponent and elastic:
        raise ScenarioError("needs carcass.model = 'rigid' (friction falling with pressure "
                            "is not yet in the elastic kernel)", key="friction.pressure_exponent")
    if scenario.wear is not None:
        if transient is not None and scenario.wear.energy_exponent != 1.0:
            raise ScenarioError(f"!= 1 cannot be used with a transient test yet (test "
                                f"{scenario.test[transient].name!r}): a transient's "
                                "abrasion is the abradability times the frictional work "
                                "per distance", key="wear.energy_exponent")
        if elastic and scenario.wear.energy_exponent != 1.0:
            raise ScenarioError("!= 1 needs carcass.model = 'rigid' (the elastic kernel gives "
                                "no per-row frictional work)", key="wear.energy_exponent")
