"""Dense linear algebra (BLAS) on one thread.

treadsim's dense matrices are small: the tread conduction's propagators are matrix
exponentials of 122 x 122 (:mod:`treadsim.thermal.tread_conduction`), the fits' Jacobians
a few hundred rows. OpenBLAS, the BLAS of NumPy's and SciPy's wheels (each loads a copy
of its own), runs such products on every core by default, and beside another busy
process every product then waits for a thread to be scheduled. Measured on this
project's 2-core machine (2026-12-25, another job running beside, load average ~3): one
``scipy.linalg.expm`` of the tread's 122 x 122 matrix 0.12-0.26 s on the default threads,
2 ms on one; ``scenarios/lat100_compound_A_thermal.toml`` (``treadsim run``, three runs
each, the solver's time) 1.3-5.9 s before, 0.31-0.37 s on one BLAS thread; beside one
more process spinning 5.6-15.1 s against 0.32-0.81 s, beside two 12.9-18.4 s against
1.15-1.21 s. The numerical kernels' threads are Numba's (``--threads``), not BLAS's.

:func:`one_thread_environment` is for the ``treadsim`` command before anything loads a
BLAS (OpenBLAS reads ``OPENBLAS_NUM_THREADS`` when it is loaded, also in child
processes); :func:`one_thread` limits the BLAS copies already loaded, for the time of a
``with`` block (:func:`treadsim.solve`).
"""

from __future__ import annotations

import os
from contextlib import AbstractContextManager

__all__ = ["BLAS_THREAD_VARIABLES", "USER_THREAD_VARIABLES", "one_thread",
           "one_thread_environment"]

BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
"""Variables that set the threads of OpenBLAS and of MKL (a NumPy built on MKL)."""

USER_THREAD_VARIABLES = (*BLAS_THREAD_VARIABLES, "GOTO_NUM_THREADS", "OMP_NUM_THREADS")
"""Variables by which a user sets a BLAS's threads (OpenBLAS also reads GotoBLAS's and,
without its own, OpenMP's; MKL OpenMP's)."""


def one_thread_environment() -> None:
    """One BLAS thread for every BLAS loaded from now on in this process and its children,
    unless the environment sets a count of its own (:data:`USER_THREAD_VARIABLES`; the
    solves still run on one, :func:`one_thread`)."""
    if any(os.environ.get(name) for name in USER_THREAD_VARIABLES):
        return
    for name in BLAS_THREAD_VARIABLES:
        os.environ[name] = "1"


def one_thread() -> AbstractContextManager:
    """A context in which every BLAS loaded (NumPy's and SciPy's: SciPy's linear algebra
    is imported first) runs on one thread; the counts before are restored after it."""
    import scipy.linalg  # noqa: F401  (loads SciPy's own BLAS, so that it is limited too)
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")
