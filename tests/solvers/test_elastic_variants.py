"""The elastic kernel's compiled variants (rows in a plain loop or in parallel, with the
string or without): a scenario's warm-up asks for the ones its grid and carcass can call,
a call runs the one its arguments select, and every variant gives the same bits."""

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import treadsim_kernels as tk

import treadsim
from treadsim.scenario_schema import Scenario
from treadsim.solvers.bristle.binding import elastic_kinds
from treadsim.validation.builders import scenario_text

SHIFT = 'model = "elastic"\nlateral_stiffness = "3e4 N/m"'
STRING = SHIFT + '\nstring_tension = "50 N"\nstring_foundation = "1e6 N/m^2"'
TESTS = ('[[test]]\nname = "t"\nkind = "transient"\nspeed = "3.7 km/h"\nload = "65 N"\n'
         'distance = "10 mm"\nslip_angle = "1 deg"\nslip_ratio = 0.0\n')


def _scenario(carcass: str, nx: int, ny: int) -> Scenario:
    return treadsim.loads_scenario(scenario_text(nx, TESTS, ny=ny, carcass=carcass))


def test_variant_kinds_by_grid_and_string() -> None:
    """The plain loop always, the parallel one too from PARALLEL_MIN_CELLS bristles."""
    limit = tk.elastic.PARALLEL_MIN_CELLS
    assert tk.elastic.variant_kinds(limit - 1, False) == ("elastic",)
    assert tk.elastic.variant_kinds(limit - 1, True) == ("elastic-string",)
    assert tk.elastic.variant_kinds(limit, False) == ("elastic", "elastic-parallel")
    assert tk.elastic.variant_kinds(limit, True) == ("elastic-string",
                                                     "elastic-parallel-string")
    assert set(tk.elastic.VARIANT_KINDS) <= set(tk._warm.KINDS)


@pytest.mark.parametrize(("carcass", "nx", "ny", "kinds"), [
    (SHIFT, 20, 4, ("elastic",)),
    (STRING, 20, 4, ("elastic-string",)),
    (SHIFT, 200, 100, ("elastic", "elastic-parallel")),          # 20000 bristles
    (STRING + '\nlongitudinal_stiffness = "3e4 N/m"', 400, 50,
     ("elastic-string", "elastic-parallel-string")),
])
def test_a_scenario_warms_the_variants_its_grid_and_carcass_call(carcass, nx, ny,
                                                                  kinds) -> None:
    assert elastic_kinds(_scenario(carcass, nx, ny)) == kinds


CHILD = textwrap.dedent("""
    import functools, sys
    import numba
    sys.path.insert(0, {kernels_tests!r})
    import treadsim_kernels as tk
    from test_kernel_repeatability import TRANSIENT, _elastic_args, _run
    tk.ensure_compiled(("elastic", "elastic-parallel"))
    args = _elastic_args("coulomb", 30, 4, TRANSIENT, passes=1.5)
    numba.set_num_threads(1)
    plain = _run(tk.advance_elastic, args, "apart")
    numba.set_num_threads(2)
    forced = _run(functools.partial(tk.advance_elastic, parallel=True), args, "apart")
    signatures = [(str(s[0]), str(s[19])) for s in tk.elastic._advance_elastic.signatures]
    print(plain == forced, sorted(signatures))
""")

@pytest.mark.slow
def test_each_call_runs_the_variant_its_arguments_select() -> None:
    """In a child loading the kernels from the cache (as a treadsim run does): a call on
    a small grid without the string runs the plain loop only (one compiled signature,
    ``parallel`` and ``cells`` None), one forced to the parallel loop adds that variant,
    and both give the same bits."""
    kernels_tests = Path(__file__).resolve().parents[1] / "kernels"
    done = subprocess.run([sys.executable, "-c", CHILD.format(kernels_tests=str(kernels_tests))],
                          capture_output=True, text=True, timeout=1800, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    same, signatures = done.stdout.strip().split(" ", 1)
    assert same == "True"
    assert signatures == str(sorted([("bool", "none"), ("none", "none")]))
