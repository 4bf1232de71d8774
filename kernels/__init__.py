"""treadsim_kernels: Numba compute kernels of treadsim.

This package never imports ``treadsim``: kernels take plain float64 arrays, scalars and
preallocated outputs, and return nothing. Array layouts are in
:mod:`treadsim_kernels.layout`. Each kernel has a pure-NumPy twin with the same
signature, written independently as the reference of the tests (it agrees to rounding,
not bitwise): :mod:`treadsim_kernels.numpy_twin` (rigid carcass) and
:mod:`treadsim_kernels.numpy_twin_elastic`. Row-loop pieces shared by the two kernels are
in :mod:`treadsim_kernels.row_pieces`. Axis order is ``(row, x[, component])``.
:func:`ensure_compiled` has a child process compile the kernels into the cache, so that
every run executes cached code (:mod:`treadsim_kernels._warm`).
"""

from ._cache import use_source_keyed_cache

use_source_keyed_cache()   # before any kernel module is imported (see _cache)

from ._warm import ensure_compiled  # noqa: E402
from .advance import advance_rigid  # noqa: E402
from .elastic import advance_elastic, new_predictor  # noqa: E402
from .numpy_twin import advance_rigid_numpy  # noqa: E402

__all__ = ["advance_rigid", "advance_elastic", "advance_rigid_numpy", "ensure_compiled",
           "new_predictor"]
