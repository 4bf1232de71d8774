"""The elastic kernel's compiled variants (rows in a plain loop or in parallel, with the
string or without): a scenario's warm-up asks for the ones its grid and carcass can call,
a call runs the one its arguments select, and every variant gives the same bits."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numba
import numpy as np
import pytest
import treadsim_kernels as tk
from treadsim_kernels import layout as L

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


def test_variant_kinds_by_grid_string_and_threads() -> None:
    """The plain loop always, the parallel one too from PARALLEL_MIN_CELLS bristles when
    more than one thread may run."""
    limit = tk.elastic.PARALLEL_MIN_CELLS
    assert tk.elastic.variant_kinds(limit - 1, False, 2) == ("elastic",)
    assert tk.elastic.variant_kinds(limit - 1, True, 2) == ("elastic-string",)
    assert tk.elastic.variant_kinds(limit, False, 2) == ("elastic", "elastic-parallel")
    assert tk.elastic.variant_kinds(limit, True, 8) == ("elastic-string",
                                                        "elastic-parallel-string")
    assert tk.elastic.variant_kinds(limit, False, 1) == ("elastic",)
    assert set(tk.elastic.VARIANT_KINDS) <= set(tk._warm.KINDS)


def test_the_loop_a_call_takes_is_among_the_warmed_variants() -> None:
    """advance_elastic's choice (rows_in_parallel, has_string) for every grid size around
    the limit, thread count and string is one of variant_kinds for the most threads."""
    limit = tk.elastic.PARALLEL_MIN_CELLS
    for cells in (1, limit - 1, limit, 5 * limit):
        for max_threads in (1, 2, 4):
            for threads in range(1, max_threads + 1):
                for string in (False, True):
                    carcass = np.zeros(L.N_CARCASS)
                    carcass[[L.C_TENSION, L.C_FOUNDATION]] = (50.0, 1e6) if string else 0.0
                    kind = tk.elastic.variant_kind(
                        tk.elastic.rows_in_parallel(cells, threads),
                        tk.elastic.has_string(carcass))
                    assert kind in tk.elastic.variant_kinds(cells, string, max_threads)


@pytest.mark.parametrize(("carcass", "nx", "ny", "threads", "kinds"), [
    (SHIFT, 20, 4, 2, ("elastic",)),
    (STRING, 20, 4, 2, ("elastic-string",)),
    (SHIFT, 200, 100, 2, ("elastic", "elastic-parallel")),          # 20000 bristles
    (SHIFT, 200, 100, 1, ("elastic",)),              # NUMBA_NUM_THREADS=1: never parallel
    (STRING + '\nlongitudinal_stiffness = "3e4 N/m"', 400, 50, 3,
     ("elastic-string", "elastic-parallel-string")),
])
def test_a_scenario_warms_the_variants_its_grid_and_carcass_call(
        monkeypatch, carcass, nx, ny, threads, kinds) -> None:
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", threads)
    assert elastic_kinds(_scenario(carcass, nx, ny)) == kinds


CHILD = textwrap.dedent("""
    import functools, json, sys
    import numba
    sys.path.insert(0, {kernels_tests!r})
    import treadsim_kernels as tk
    from test_kernel_repeatability import STRING, TRANSIENT, _elastic_args, _run
    tk.ensure_compiled(("elastic", "elastic-string", "elastic-parallel"))
    dispatcher = tk.elastic._advance_elastic

    def signatures():
        return sorted([str(s[0]), str(s[19])[:5]] for s in dispatcher.signatures)

    args = _elastic_args("coulomb", 30, 4, TRANSIENT, passes=1.5)
    numba.set_num_threads(2)            # a small grid: the plain loop on two threads
    plain = _run(tk.advance_elastic, args, "apart")
    after_plain = signatures()
    forced = _run(functools.partial(tk.advance_elastic, parallel=True), args, "apart")
    after_forced = signatures()
    _run(tk.advance_elastic, _elastic_args("coulomb", 30, 4, STRING, passes=1.5), "apart")
    print(json.dumps({{"same": plain == forced, "after_plain": after_plain,
                      "after_forced": after_forced, "after_string": signatures(),
                      "misses": len(dispatcher.stats.cache_misses),
                      "hits": sum(dispatcher.stats.cache_hits.values())}}))
""")


@pytest.mark.slow
def test_each_call_runs_the_variant_its_arguments_select() -> None:
    """In a child that has the warm-up compile the variants (as a treadsim run does) and
    then loads them from the cache: a call on a small grid with two threads runs the
    plain loop only (one compiled signature, ``parallel`` and ``cells`` None), one forced
    to the parallel loop adds that variant with the same bits, one with the string the
    string's variant; no variant is compiled in the child itself."""
    kernels_tests = Path(__file__).resolve().parents[1] / "kernels"
    done = subprocess.run([sys.executable, "-c", CHILD.format(kernels_tests=str(kernels_tests))],
                          capture_output=True, text=True, timeout=1800, check=False,
                          env={**os.environ, "NUMBA_NUM_THREADS": "2"})
    assert done.returncode == 0, done.stderr[-2000:]
    seen = json.loads(done.stdout.strip().splitlines()[-1])
    assert seen["after_plain"] == [["none", "none"]]
    assert seen["after_forced"] == [["bool", "none"], ["none", "none"]]
    assert seen["after_string"] == [["bool", "none"], ["none", "Tuple"], ["none", "none"]]
    assert seen["same"]
    assert seen["misses"] == 0 and seen["hits"] == 3
