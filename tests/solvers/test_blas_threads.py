"""NumPy's and SciPy's BLAS run on one thread in treadsim's solves and commands
(:mod:`treadsim.blas`)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import scipy.linalg
from threadpoolctl import threadpool_info, threadpool_limits

import treadsim
from treadsim import blas
from treadsim.solvers import get_method


def _blas_threads() -> list[int]:
    return [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"]


def test_one_thread_limits_every_loaded_blas_and_restores_the_counts():
    assert scipy.linalg is not None and np is not None
    with threadpool_limits(limits=2, user_api="blas"):
        assert set(_blas_threads()) == {2}
        with blas.one_thread():
            assert _blas_threads() and set(_blas_threads()) == {1}
        assert set(_blas_threads()) == {2}


def test_a_solve_runs_its_blas_on_one_thread(monkeypatch, compound_a_text):
    # the threads seen from inside the method's solve of a test
    seen = []
    method = type(get_method("closed-form"))

    def solve_test(self, *args, **kwargs):
        seen.append(_blas_threads())
        return original(self, *args, **kwargs)

    original = method.solve_test
    monkeypatch.setattr(method, "solve_test", solve_test)
    scenario = treadsim.loads_scenario(compound_a_text)     # closed form
    with threadpool_limits(limits=2, user_api="blas"):
        result = treadsim.solve(scenario, method="closed-form")
        assert set(_blas_threads()) == {2}
    assert result.success and seen and all(set(threads) == {1} for threads in seen)


SCENARIO = Path(__file__).parents[2] / "scenarios" / "lat100_compound_A.toml"

CHILD = ("import json, sys; from treadsim.cli import main; "
         "assert 'numpy' not in sys.modules; code = main(['check', sys.argv[1]]); "
         "import scipy.linalg; from threadpoolctl import threadpool_info; "
         "print(json.dumps([code] + [p['num_threads'] for p in threadpool_info() "
         "if p['user_api'] == 'blas']), file=sys.stderr)")


def _command_threads(**env: str) -> list[int]:
    """The BLAS threads of a fresh interpreter after ``treadsim check`` ran in it (NumPy
    loaded by the command, SciPy after it), with ``env`` over an environment without
    any thread variable; the command's exit code first."""
    clean = {k: v for k, v in os.environ.items() if k not in blas.USER_THREAD_VARIABLES}
    out = subprocess.run([sys.executable, "-c", CHILD, str(SCENARIO)], env={**clean, **env},
                         capture_output=True, text=True, check=True)
    return json.loads(out.stderr.strip().splitlines()[-1])


def test_the_command_runs_every_blas_on_one_thread_unless_the_user_set_a_count():
    # both OpenBLAS copies (NumPy's, SciPy's) load with one thread after the command; a
    # count of the user's, OpenBLAS's own or OpenMP's, is kept
    code, *threads = _command_threads()
    assert code == 0 and threads and set(threads) == {1}
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"):
        code, *threads = _command_threads(**{name: "2"})
        assert code == 0 and set(threads) == {2}, name
