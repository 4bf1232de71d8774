"""Compile the kernels in a child process, so that every run executes cached code.

A process that compiles a kernel does not run the machine code it writes to Numba's
cache: the elastic kernel compiled in this process gave other last bits than the same
kernel loaded from the cache it had just written (where inside Numba/LLVM is not
pinned down; ``docs/physics.md``, "Repeatability"). Every process that loads from the
cache runs the same code, so :func:`ensure_compiled` has a child compile the kernels
into the cache (once per source digest, see :mod:`treadsim_kernels._cache`) before this
process calls them.

``python -m treadsim_kernels._warm rigid-coulomb elastic`` is the child: one call of each
kernel of those kinds on a 1 x 2 grid, with the argument types of the solver's calls. A
scenario asks only for the kinds it calls (a coulomb scenario: ``rigid-coulomb``, one row
loop, :mod:`treadsim_kernels.advance_points`).

While the child compiles, one status line goes to the logger ``treadsim_kernels.compile``
(level INFO, set on that logger so that it shows under a root logger at WARNING, as the
command line's): "compiling the numerical kernels (first run, ~N s) ...", with N the
seconds the same kinds of the same kernel source took the last time they were compiled
here (kept beside the caches, :data:`TIMES_FILE`), else :data:`EXPECTED_S` scaled by how
fast this machine compiled other sources or kinds (:func:`expected_seconds`). A cache hit
logs nothing.
"""

from __future__ import annotations

import json
import logging
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np

from . import layout as L
from ._cache import source_digest
from .elastic import VARIANT_KINDS, VARIANTS

__all__ = ["KINDS", "ensure_compiled", "compile_here", "expected_seconds"]

logger = logging.getLogger(__name__)
status = logging.getLogger("treadsim_kernels.compile")
status.setLevel(logging.INFO)

RIGID_LOOPS = ("coulomb", "isotropic", "general")
"""The row loops of :mod:`treadsim_kernels.advance_points` (``rigid-<loop>`` kinds)."""

KINDS = ("rigid", *(f"rigid-{loop}" for loop in RIGID_LOOPS), *VARIANT_KINDS, "thermal")
"""Kernels :func:`ensure_compiled` can warm: ``advance_rigid`` (every row loop in one
kernel), the kernel of one row loop (``rigid-coulomb``, ...), each compiled variant of
``advance_elastic`` (``elastic``: rows in a plain loop, no string; ``elastic-string``,
``elastic-parallel``, ``elastic-parallel-string``, :data:`elastic.VARIANT_KINDS`), and
``advance_rigid_thermal`` with ``patch_power_thermal`` (the flash model)."""

EXPECTED_S = {"rigid": 40.0, "rigid-coulomb": 8.0, "rigid-isotropic": 12.0,
              "rigid-general": 10.0, "elastic": 35.0, "elastic-string": 35.0,
              "elastic-parallel": 25.0, "elastic-parallel-string": 25.0, "thermal": 22.0}
"""Seconds a cold compile of each kind takes on a 2-core machine with nothing else
running (estimates, for the status line before the first compile here). The elastic
variants, each in a fresh cache on this project's 2-core machine on 2026-12-25:
``elastic`` 31.7 s, ``elastic-string`` 31.7 s, ``elastic-parallel`` 36.4 s, all four in
one process 81.4 s (the parallel ones share the row functions of the plain loop's; the
kernel compiled as one, before the variants, 74.6 s the same hour); ``thermal`` 20.2 s
(38.3 s while its row functions were compiled for a signed and an unsigned row index)."""

SPEED_FACTOR_BOUND = 2.0
"""The machine's speed factor of :func:`expected_seconds` lies within [1/2, 2]: a compile
timed beside other work (4.5x its estimate in a new-user trial) had made the next kind's
estimate 95 s for a compile of 25 s."""

TIMES_FILE = "treadsim-compile-times.json"
"""The last compile of each kind, in the folder that holds the caches: ``{kind:
{"seconds": s, "expected": EXPECTED_S[kind] then, "digest": kernel source digest}}``
(older files held ``{kind: seconds}``; such entries are not used)."""

CHILD_FLAG = "TREADSIM_KERNELS_COMPILING"
"""Set in the child: it compiles, and does not start another child."""


def _marker(kind: str) -> Path:
    return Path(numba.config.CACHE_DIR) / f"compiled-{kind}"


def ensure_compiled(kinds: tuple[str, ...] = ("rigid", "elastic"),
                    timeout: float = 3600.0) -> float:
    """Have a child process compile the kernels ``kinds`` into the cache unless it holds
    them already (a marker file per kind beside the cache; :data:`KINDS`, by default the
    rigid kernel and the elastic kernel's plain-loop variant without the string, the
    others by their kinds, ``elastic-parallel`` ...). Returns the seconds spent
    (0 when nothing was compiled). When the child fails (or caching is off) this process
    compiles the kernels itself at their first call, as before, and a warning says that
    its last bits may differ from cached runs."""
    if os.environ.get(CHILD_FLAG) or os.environ.get("NUMBA_DISABLE_JIT", "0") != "0":
        return 0.0
    missing = [k for k in kinds if not _marker(k).exists()]
    if not missing:
        return 0.0
    expected = expected_seconds(missing, _load_times(), source_digest())
    status.info("compiling the numerical kernels (first run, ~%.0f s) ...", expected)
    t0 = time.perf_counter()
    env = {**os.environ, CHILD_FLAG: "1"}
    done = subprocess.run([sys.executable, "-m", "treadsim_kernels._warm", *missing],
                          env=env, capture_output=True, text=True, timeout=timeout,
                          check=False)
    if done.returncode != 0 or not all(_marker(k).exists() for k in missing):
        logger.warning("compiling the kernels in a child process failed (%s); compiling "
                       "here: this run's last bits may differ from cached runs",
                       (done.stderr.strip().splitlines() or ["no cache written"])[-1][:200])
    spent = time.perf_counter() - t0
    logger.info("kernels %s compiled in %.1f s", ", ".join(missing), spent)
    return spent


def _times_path() -> Path:
    return Path(numba.config.CACHE_DIR).parent / TIMES_FILE


def expected_seconds(kinds, records: dict[str, dict], digest: str) -> float:
    """Estimated seconds to compile ``kinds`` of the kernel source ``digest``, from the
    ``records`` of :data:`TIMES_FILE`: a kind's last time when it was of this source;
    else its :data:`EXPECTED_S` times this machine's speed, the median over the records
    of other sources or kinds of their seconds over the estimate they had
    (``expected``), within :data:`SPEED_FACTOR_BOUND`; EXPECTED_S alone without such
    records. (A kernel change can halve a
    kind's compile time: its time before would be a poor estimate.)"""
    factors = [r["seconds"] / r["expected"] for r in records.values()
               if r.get("expected", 0.0) > 0.0]
    speed = statistics.median(factors) if factors else 1.0
    speed = min(max(speed, 1.0 / SPEED_FACTOR_BOUND), SPEED_FACTOR_BOUND)
    total = 0.0
    for kind in kinds:
        record = records.get(kind, {})
        if record.get("digest") == digest:
            total += record["seconds"]
        else:
            total += EXPECTED_S.get(kind, 30.0) * speed
    return total


def _load_times() -> dict[str, dict]:
    """The records of :data:`TIMES_FILE` by kind, each with ``seconds`` [s], ``expected``
    [s] and ``digest`` ({} when none or unreadable; entries of another form are left
    out)."""
    try:
        times = json.loads(_times_path().read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(times, dict):
        return {}
    records = {}
    for kind, record in times.items():
        if (isinstance(record, dict) and isinstance(record.get("digest"), str)
                and all(isinstance(record.get(key), (int, float)) and record[key] >= 0.0
                        for key in ("seconds", "expected"))):
            records[kind] = {"seconds": float(record["seconds"]),
                             "expected": float(record["expected"]),
                             "digest": record["digest"]}
    return records


def _record_time(kind: str, seconds: float) -> None:
    """Keep ``seconds`` as the compile time of ``kind`` of this kernel source (best
    effort)."""
    times = _load_times()
    times[kind] = {"seconds": round(seconds, 2), "expected": EXPECTED_S.get(kind, 30.0),
                   "digest": source_digest()}
    try:
        _times_path().parent.mkdir(parents=True, exist_ok=True)
        _times_path().write_text(json.dumps(times, sort_keys=True) + "\n")
    except OSError:
        pass


def compile_here(kinds: tuple[str, ...]) -> None:
    """One call of each kernel of ``kinds`` on a 1 x 2 grid (compiles or loads it), then
    the marker of each kind."""
    from . import advance_elastic, advance_rigid, new_predictor
    x, y, qz = np.array([-0.5, 0.5]), np.zeros(1), np.ones((1, 2))
    entry, entry_frac = np.array([1], dtype=np.int64), np.array([0.5])
    params = np.zeros(L.N_PARAMS)
    params[[L.P_KX, L.P_KY, L.P_DX, L.P_DA, L.P_MU_STICK, L.P_MU_RESTICK]] = 1.0
    friction = np.array([0.0, 1.0])
    drive = np.zeros((1, L.N_DRIVE))
    drive[0, L.D_CY], drive[0, L.D_DT], drive[0, L.D_QSCALE] = -0.1, 1.0, 1.0

    def state():
        return np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2), dtype=np.uint8)

    for kind in kinds:
        t0 = time.perf_counter()
        if kind == "rigid":
            advance_rigid(*state(), 0, x, y, qz, entry, entry_frac, params, friction, drive,
                          np.empty((1, 1, L.N_OUT)), np.empty((1, L.N_OUT)))
        elif kind.startswith("rigid-") and kind[6:] in RIGID_LOOPS:
            from .advance_points import KERNELS
            KERNELS[kind[6:]](*(a[None] for a in state()), np.zeros(1, dtype=np.int64),
                              x[None], y[None], qz[None], entry[None], entry_frac[None],
                              params[None], friction, drive[None],
                              np.array([[0, 0, 1]], dtype=np.int64), 1,
                              np.empty((1, 1, 1, L.N_OUT)), np.empty((1, 1, L.N_OUT)))
        elif kind in VARIANTS:
            parallel, string = VARIANTS[kind]
            carcass = np.zeros(L.N_CARCASS)
            carcass[[L.C_KY, L.C_TOL, L.C_MAX_ITER]] = 1.0
            if string:
                carcass[[L.C_TENSION, L.C_FOUNDATION]] = 1.0
            advance_elastic(*state(), 0, x, y, qz, entry, entry_frac, np.ones(1), params,
                            friction, carcass, np.zeros(L.S_W + 2), new_predictor(2),
                            drive,
                            np.zeros((1, 2, 2)), np.zeros((1, 2)), np.empty((1, L.N_OUT)),
                            np.empty((1, L.N_EOUT)), parallel=parallel)
        elif kind == "thermal":
            from .advance_thermal import advance_rigid_thermal, patch_power_thermal
            modes = np.zeros((L.N_MODE_ROWS, 1))
            modes[L.MODE_TAU], modes[L.MODE_WEIGHT] = 1.0, 1e-3
            thermal = np.zeros(L.N_THERMAL)
            thermal[L.TH_RUBBER_SHARE], thermal[L.TH_T_REF] = 0.5, 293.15
            thermal[L.TH_WLF_C2], thermal[L.TH_P_REF] = 101.6, 1.0
            t_entry = np.full(1, 293.15)
            advance_rigid_thermal(*state(), np.zeros((1, 2, 1)), 0, x, y, qz, entry,
                                  entry_frac, params, friction, modes, thermal, t_entry, drive,
                                  np.empty((1, 1, L.N_OUT)), np.empty((1, 1, L.N_TOUT)),
                                  np.empty((1, L.N_OUT)), np.empty((1, L.N_TOUT)))
            patch_power_thermal(*state(), np.zeros((1, 2, 1)), 0, x, y, qz, entry,
                                entry_frac, params, friction, modes, thermal, t_entry, drive,
                                np.zeros((1, 2)))
        else:
            raise ValueError(f"unknown kernel kind {kind!r}; known: {', '.join(KINDS)}")
        _marker(kind).parent.mkdir(parents=True, exist_ok=True)
        _marker(kind).write_text("compiled (or loaded from the cache) by compile_here\n")
        if os.environ.get(CHILD_FLAG):
            _record_time(kind, time.perf_counter() - t0)


if __name__ == "__main__":
    compile_here(tuple(sys.argv[1:]) or KINDS)
