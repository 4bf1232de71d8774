"""NumPy's and SciPy's BLAS run on one thread in treadsim's solves and commands
(:mod:`treadsim.blas`)."""

import json
import subprocess
import sys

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


def test_the_command_sets_one_thread_before_numpy_and_scipy_load_their_blas():
    # a fresh interpreter without the variables: after the command's set-up both
    # OpenBLAS copies (NumPy's, SciPy's) load with one thread; a count set by the user
    # is kept
    code = ("import treadsim.cli as cli; cli.one_thread_environment(); "
            "import numpy, scipy.linalg, json; from threadpoolctl import threadpool_info; "
            "print(json.dumps([p['num_threads'] for p in threadpool_info() "
            "if p['user_api'] == 'blas']))")
    env = {k: v for k, v in __import__("os").environ.items()
           if k not in blas.BLAS_THREAD_VARIABLES}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True)
    threads = json.loads(out.stdout)
    assert threads and set(threads) == {1}
    out = subprocess.run([sys.executable, "-c", code], env={**env, "OPENBLAS_NUM_THREADS": "2"},
                         capture_output=True, text=True, check=True)
    assert set(json.loads(out.stdout)) == {2}

