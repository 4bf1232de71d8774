"""Shared test inputs: compound A's scenario text, written once by
:mod:`treadsim.validation.builders` (k_b 7.6 N/mm^2, a 3.7 mm, b 9 mm, mu 1.2)."""

from treadsim.blas import one_thread_environment

# BLAS on one thread, as the treadsim command runs it (treadsim.blas): set before NumPy and
# SciPy load theirs (the tests of that module set their own counts)
one_thread_environment()

import pytest  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402

from treadsim.validation.builders import scenario_text, steady_test  # noqa: E402

# the property tests assert values, not speed: no per-example deadline and no health check
# on slow input generation (this machine's two cores are shared; timing is benchmarked)
settings.register_profile("treadsim", deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("treadsim")


@pytest.fixture
def compound_a_text() -> str:
    """Compound A on the flat road, solver "closed-form", parabolic pressure, one steady
    test "alpha-sweep" of 10 slip angles 0..45 deg at 3.7 km/h and 65 N (no slip_ratio
    line: the text ends in the test table). The scenario-error tests pin its line numbers:
    line 15 is ``kb``, 19 ``mu``, 21 ``[machine]``, 27 ``load``, 28 ``slip_angle``."""
    return scenario_text(None, steady_test(name="alpha-sweep", slip_ratio=None,
                                           slip_angle='{ start = "0 deg", stop = "45 deg", '
                                                      'num = 10 }'),
                         name="base", solver="closed-form", carcass=None)


@pytest.fixture
def fit_base_text() -> str:
    """Compound A's wheel and contact with start values away from its curves (k_b
    5 N/mm^2, mu 1.0, the law's default "coulomb", the default parabolic pressure),
    solver "closed-form", one steady test "sweep" of 41 slip angles 0..40 deg at 10 km/h
    and 65 N with slip_ratio 0; no grid table."""
    return scenario_text(None, steady_test(name="sweep", speed="10 km/h",
                                           slip_angle='{ start = "0 deg", stop = "40 deg", '
                                                      'num = 41 }'),
                         name="base", solver="closed-form", pressure=None, kb="5 N/mm^2",
                         friction="mu = 1.0", carcass=None)


@pytest.fixture(scope="session", autouse=True)
def _early_children(request: pytest.FixtureRequest,
                    tmp_path_factory: pytest.TempPathFactory):
    """Child processes some test modules start when the session starts, to run beside
    the other tests (for the wall time on two cores; each module's ``start_early`` says
    what and why), ended (``stop_early``) when the session ends."""
    modules = {id(m): m for m in (getattr(item, "module", None)
                                  for item in request.session.items)
               if m is not None and hasattr(m, "start_early")}
    for module in modules.values():
        module.start_early(request.session, tmp_path_factory)
    yield
    for module in modules.values():
        module.stop_early()
