"""Borrowed arrays: the same data without reference counting (Numba intrinsic).

Numba counts references to every array it holds (NRT): a view ``a[j, lo:hi]`` made in a
loop increments and decrements its parent's count with atomic instructions, as does each
array handed to a function Numba inlines. In a loop over rows that makes views of ten
arrays per row (:func:`treadsim_kernels.elastic_radial.eval_row_radial`) those updates
cost as much as the cells of a short row. :func:`borrowed` returns an array structure
with the same data, shape and strides and no owner (a null meminfo): views of it skip
the counting (NRT ignores a null meminfo).

Use it only inside a kernel, for arrays the caller keeps alive for the whole call: a
borrowed array does not keep its memory alive and must not be returned.
"""

from numba import njit
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["borrowed", "hold"]


@intrinsic
def borrowed(typingctx, arr):
    """``arr`` (any Numba array) without an owner: same type, data, shape and strides,
    null meminfo and parent."""
    def codegen(context, builder, sig, args):
        array_type = sig.args[0]
        source = context.make_array(array_type)(context, builder, value=args[0])
        view = context.make_array(array_type)(context, builder)
        for field in ("nitems", "itemsize", "data", "shape", "strides"):
            setattr(view, field, getattr(source, field))
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        view.parent = cgutils.get_null_value(view.parent.type)
        return view._getvalue()

    return arr(arr), codegen


@njit(cache=True)
def hold(arrays):
    """A use of ``arrays`` (a tuple of the owners of borrowed arrays) at the end of a
    function: the owners stay alive, and their memory with them, until here."""
    return len(arrays)
