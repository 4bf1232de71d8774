"""An atomic fetch-and-add on an int64 array element, callable from Numba kernels.

Numba's threading layers hand the iterations of a ``prange`` loop to the threads in equal
shares fixed before the loop starts (OpenMP's static schedule), so a thread that shares its
core with another process holds up the whole call. A counter that every thread
increments atomically lets the threads take work items one at a time instead (dynamic
scheduling, :mod:`treadsim_kernels.advance_points`).
"""

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["fetch_add"]


@intrinsic
def fetch_add(typingctx, counter, value):
    """``old = counter[0]; counter[0] += value; return old`` as one atomic operation
    (``counter``: 1-D int64 array, ``value``: an integer)."""
    if not (isinstance(counter, types.Array) and counter.dtype == types.int64
            and isinstance(value, types.Integer)):
        return None
    sig = types.int64(counter, value)

    def codegen(context, builder, signature, args):
        array_type, value_type = signature.args
        array = context.make_array(array_type)(context, builder, args[0])
        pointer = cgutils.get_item_pointer(context, builder, array_type, array,
                                           [context.get_constant(types.intp, 0)])
        step = context.cast(builder, args[1], value_type, types.int64)
        return builder.atomic_rmw("add", pointer, step, "seq_cst")

    return sig, codegen
