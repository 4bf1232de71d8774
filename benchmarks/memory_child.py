"""Child process of the memory measurement: one full 2-pass call on an nx x ny grid.

``python -m benchmarks.memory_child LAW NX NY THREADS`` prints one JSON line with the
wall time of the call, the bytes of the kernel's arrays and this process's peak RSS
(VmHWM from /proc/self/status).
With NX = 0 only the imports and a tiny call run (the baseline).
"""

from __future__ import annotations

import json
import resource
import sys
import time


def main(argv: list[str]) -> None:
    law, nx, ny, threads = argv[0], int(argv[1]), int(argv[2]), int(argv[3])
    import numba
    import treadsim_kernels as tk

    from .problem import make_problem

    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    tiny = make_problem(law, 8, 2)
    tiny.call(tk.advance_rigid, tiny.fresh_state())
    report = {"law": law, "nx": nx, "ny": ny, "threads": threads}
    if nx > 0:
        p = make_problem(law, nx, ny)
        state = p.fresh_state()
        row_out, out = p.outputs()
        arrays = [*state, p.x, p.y, p.qz, p.entry, p.entry_frac, p.params, p.friction,
                  p.drive, row_out, out]
        t0 = time.perf_counter()
        tk.advance_rigid(*state, 0, p.x, p.y, p.qz, p.entry, p.entry_frac, p.params,
                         p.friction, p.drive, row_out, out)
        report["call_s"] = time.perf_counter() - t0
        report["updates"] = p.updates
        report["array_bytes"] = int(sum(a.nbytes for a in arrays))
        report["row_out_bytes"] = int(row_out.nbytes)
    # VmHWM: peak RSS of this program image (reset at exec). ru_maxrss is not: Linux
    # carries the parent's RSS at fork over into the child's maximum.
    report["vmhwm_kib"] = _vmhwm_kib()
    report["self_maxrss_kib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps(report))


def _vmhwm_kib() -> int | None:
    try:
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    except OSError:
        pass
    return None


if __name__ == "__main__":
    main(sys.argv[1:])
