"""treadsim_kernels: Numba compute kernels of treadsim.

This package never imports ``treadsim``: kernels take plain float64 arrays, scalars and
preallocated outputs, and return nothing else. Array layouts are documented in
``treadsim_kernels.layout``. Axis order is ``(row, x[, component])`` everywhere.
"""
