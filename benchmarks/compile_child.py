"""Child process of the compile-time measurement (run with a chosen NUMBA_CACHE_DIR).

Prints one JSON line: time to import ``treadsim_kernels``, the first call of
``advance_rigid`` (coulomb, tiny grid: compilation, or loading from the cache), the first
exponential call (same signature: no second compilation expected) and a warm call.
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


if __name__ == "__main__":
    main()
