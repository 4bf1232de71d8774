"""Child process of the compile-time measurement (run with a chosen NUMBA_CACHE_DIR).

Prints one JSON line: time to import ``treadsim_kernels``, the first call of
``advance_rigid`` (coulomb, tiny grid: compilation, or loading from the cache), the first
exponential call (same signature: no second compilation expected) and a warm call.
``python -m benchmarks.compile_child rigid-coulomb`` times the kernels of one kind of
``treadsim_kernels._warm`` instead (what a coulomb scenario compiles).
"""

from __future__ import annotations

import json
import time


def main() -> None:
    t0 = time.perf_counter()
    import treadsim_kernels as tk

    from .problem import make_problem

    t1 = time.perf_counter()
    p = make_problem("coulomb", 8, 2)
    q = make_problem("exponential", 8, 2)
    t2 = time.perf_counter()
    p.call(tk.advance_rigid, p.fresh_state())
    t3 = time.perf_counter()
    q.call(tk.advance_rigid, q.fresh_state())
    t4 = time.perf_counter()
    p.call(tk.advance_rigid, p.fresh_state())
    t5 = time.perf_counter()
    print(json.dumps({"import_s": t1 - t0, "first_call_s": t3 - t2,
                      "first_exponential_call_s": t4 - t3, "warm_call_s": t5 - t4,
                      "signatures": len(tk.advance_rigid.signatures)}))


def main_kind(kind: str) -> None:
    """The first call of the kernels of one ``treadsim_kernels._warm`` kind (what a
    scenario compiles, e.g. ``rigid-coulomb``) in this process, then a second call; one
    JSON line with wall and CPU seconds."""
    t0 = time.perf_counter()
    from treadsim_kernels._warm import compile_here

    t1, c1 = time.perf_counter(), time.process_time()
    compile_here((kind,))
    t2, c2 = time.perf_counter(), time.process_time()
    compile_here((kind,))
    t3 = time.perf_counter()
    print(json.dumps({"kind": kind, "import_s": t1 - t0, "first_call_s": t2 - t1,
                      "first_call_cpu_s": c2 - c1, "second_call_s": t3 - t2}))


if __name__ == "__main__":
    import sys

    if len(sys.argv) > 1:
        main_kind(sys.argv[1])
    else:
        main()
