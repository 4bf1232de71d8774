"""The kernels give the same bits wherever their arrays lie in memory and on any number
of threads (issue 12 item 7).

The cause found (``docs/physics.md``, "Repeatability"): LLVM guards a vectorised loop
that writes memory with a run-time test that its arrays do not overlap and falls back to
the scalar loop, which sums in another order, when they might. Indexed with a possibly
negative index, the elastic kernel's radial-return loop compared ranges wider than its
arrays, so arrays that lay next to each other in memory (as the heap happened to place
them: another result run to run, and between a compiling and a cached run) took the
scalar loop. Here every array is placed back to back in one buffer, in two orders, and
apart; the results must be the same bytes.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numba
import numpy as np
import pytest
import treadsim_kernels as tk
from treadsim_kernels import layout as L

from benchmarks.problem import A, make_problem

LAYOUTS = ("apart", "adjacent", "adjacent-reversed")


def placed(arrays: list[np.ndarray], layout: str) -> list[np.ndarray]:
    """Copies of ``arrays``: each in its own allocation with 4 kB around it ("apart"), or
    all back to back in one buffer (8-byte aligned, in list order or reversed)."""
    if layout == "apart":
        out = []
        for a in arrays:
            buf = np.zeros(a.nbytes + 8192, dtype=np.uint8)
            start = 4096 + (-buf.ctypes.data) % 8
            view = buf[start:start + a.nbytes].view(a.dtype).reshape(a.shape)
            view[...] = a
            out.append(view)
        return out
    order = list(range(len(arrays)))[::-1 if layout == "adjacent-reversed" else 1]
    size = sum(a.nbytes + 8 for a in arrays) + 64
    buf = np.zeros(size, dtype=np.uint8)
    pos = (-buf.ctypes.data) % 8
    out = [None] * len(arrays)
    for k in order:
        a = arrays[k]
        view = buf[pos:pos + a.nbytes].view(a.dtype).reshape(a.shape)
        view[...] = a
        out[k] = view
        pos += a.nbytes
        pos += (-(buf.ctypes.data + pos)) % 8
    return out


def _elastic_args(law: str, nx: int, ny: int, carcass_values: dict[int, float],
                  passes: float) -> list:
    p = make_problem(law, nx, ny, passes=passes)
    carcass = np.zeros(L.N_CARCASS)
    for index, value in carcass_values.items():
        carcass[index] = value
    carcass[L.C_TOL], carcass[L.C_MAX_ITER] = 1e-12, 50
    ex, ey, sliding = p.fresh_state()
    n = p.drive.shape[0]
    return [ex, ey, sliding, 0, p.x, p.y, p.qz, p.entry, p.entry_frac, np.full(p.ny, A),
            p.params, p.friction, carcass, np.zeros(L.S_W + p.nx),
            tk.new_predictor(p.nx), p.drive,
            np.zeros((p.ny, p.nx, 2)), np.zeros((p.ny, p.nx)), np.zeros((n, L.N_OUT)),
            np.zeros((n, L.N_EOUT))]


def _rigid_args(law: str, nx: int, ny: int, passes: float) -> list:
    p = make_problem(law, nx, ny, passes=passes)
    ex, ey, sliding = p.fresh_state()
    row_out, out = p.outputs()
    return [ex, ey, sliding, 0, p.x, p.y, p.qz, p.entry, p.entry_frac, p.params, p.friction,
            p.drive, row_out, out]


def _run(kernel, args: list, layout: str) -> bytes:
    """Call ``kernel`` on copies of ``args`` placed by ``layout``; every array after."""
    arrays = [a for a in args if isinstance(a, np.ndarray)]
    copies = iter(placed(arrays, layout))
    call = [next(copies) if isinstance(a, np.ndarray) else a for a in args]
    kernel(*call)
    return b"".join(a.tobytes() for a in call if isinstance(a, np.ndarray))


STEADY = {L.C_KPSI: 6.0}                       # shifts held, yaw twist (steady driver)
TRANSIENT = {L.C_KX: 1.9e5, L.C_KY: 1.9e5, L.C_KPSI: 20.8}
STRING = {L.C_KX: 1.9e5, L.C_KY: 1.9e5, L.C_KPSI: 20.8, L.C_TENSION: 50.0,
          L.C_FOUNDATION: 2.0e7}


@pytest.mark.parametrize("carcass", [STEADY, TRANSIENT, STRING],
                         ids=["steady", "transient", "string"])
def test_elastic_kernel_bits_do_not_depend_on_memory_layout(carcass) -> None:
    numba.set_num_threads(1)
    args = _elastic_args("coulomb", 60, 6, carcass, passes=1.5)
    runs = {layout: _run(tk.advance_elastic, args, layout) for layout in LAYOUTS}
    assert runs["adjacent"] == runs["apart"]
    assert runs["adjacent-reversed"] == runs["apart"]
    eout = np.frombuffer(runs["apart"][-args[-1].nbytes:]).reshape(args[-1].shape)
    assert np.all(eout[:, L.E_ITER] >= 1)                     # the carcass was solved
    assert np.all(np.isfinite(eout))


@pytest.mark.parametrize("law", ["coulomb", "exponential"])
def test_rigid_kernel_bits_do_not_depend_on_memory_layout(law: str) -> None:
    numba.set_num_threads(1)
    args = _rigid_args(law, 60, 6, passes=1.5)
    runs = {layout: _run(tk.advance_rigid, args, layout) for layout in LAYOUTS}
    assert runs["adjacent"] == runs["apart"]
    assert runs["adjacent-reversed"] == runs["apart"]


THREADS_CHILD = textwrap.dedent("""
    import numba, sys
    sys.path.insert(0, {here!r})
    sys.path.append({root!r})
    import treadsim_kernels as tk
    from test_kernel_repeatability import TRANSIENT, _elastic_args, _rigid_args, _run
    # every kernel from the cache, as in a treadsim run: the plain-loop and the parallel
    # variants of the elastic kernel are compiled apart, and a process that compiles one
    # of them runs other bits than the cache of the other (docs/physics.md, Repeatability)
    tk.ensure_compiled(("rigid", "elastic", "elastic-parallel"))
    cases = [(tk.advance_elastic, _elastic_args("coulomb", 200, 100, TRANSIENT, 0.1)),
             (tk.advance_rigid, _rigid_args("coulomb", 100, 60, 0.5)),
             (tk.advance_rigid, _rigid_args("exponential", 100, 60, 0.2))]
    for kernel, args in cases:
        bits = set()
        for threads in (1, 2, 3):
            numba.set_num_threads(threads)
            bits.add(_run(kernel, args, "apart"))
        assert len(bits) == 1, kernel
    print("ok")
""")


@pytest.mark.slow
def test_kernels_give_the_same_bits_on_1_2_and_3_threads() -> None:
    """Grids above the kernels' parallel thresholds (elastic 200 x 100 = 20000 bristles,
    rigid 100 x 60), in a child started with NUMBA_NUM_THREADS=3 (this box has 2 cores),
    the kernels loaded from the cache (one thread runs the elastic kernel's plain-loop
    variant, two and three its parallel one)."""
    from pathlib import Path
    here = Path(__file__).resolve()
    code = THREADS_CHILD.format(here=str(here.parent), root=str(here.parents[2]))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**__import__("os").environ, "NUMBA_NUM_THREADS": "3"},
                          timeout=1800)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip().endswith("ok")
