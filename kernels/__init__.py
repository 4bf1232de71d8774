"""treadsim_kernels: Numba compute kernels of treadsim.

This package never imports ``treadsim``: kernels take plain float64 arrays, scalars and
preallocated outputs, and return nothing. Array layouts are in
:mod:`treadsim_kernels.layout`; every kernel has a pure-NumPy twin with the same
signature in :mod:`treadsim_kernels.numpy_twin`. Axis order is ``(row, x[, component])``.
"""

from .advance import advance_rigid
from .elastic import advance_elastic
from .numpy_twin import advance_rigid_numpy

__all__ = ["advance_rigid", "advance_elastic", "advance_rigid_numpy"]
