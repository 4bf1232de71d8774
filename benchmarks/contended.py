"""``--contended``: the default thread count against ``--threads 1`` beside a busy process.

Issue 14 measured the 91-point steady sweep on a 200 x 20 grid (:func:`end_to_end.
sweep_91_text`) at 1.34-1.44 s of solving with the default threads against 0.23 s with
``--threads 1`` while another process kept one core busy. Here each case runs as
``treadsim run`` subprocesses, default and ``--threads 1`` interleaved, first with nothing
started beside them ("idle": whatever else the shared machine runs) and then beside one
spinning process (:func:`busy_process`), which stops by itself after a time limit and is
stopped when the measurement ends. The figure is the solver's own ``run X s`` line.

Cases: the issue's sweep (free rolling: a secant iteration per point) and the same sweep
at slip ratio 0; since the schedule goes by estimated time
(``treadsim.solvers.bristle.rigid_points``) both are too short to run on two threads.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from .end_to_end import sweep_91_text, treadsim_run

__all__ = ["busy_process", "measure"]

BUSY_LIMIT_S = 600.0
"""The busy process stops by itself after this many seconds at most."""


def busy_process(seconds: float) -> subprocess.Popen:
    """A process that keeps one core busy for ``seconds`` (at most :data:`BUSY_LIMIT_S`)
    and then exits by itself."""
    limit = min(float(seconds), BUSY_LIMIT_S)
    code = (f"import time\nend = time.monotonic() + {limit!r}\n"
            "while time.monotonic() < end:\n    pass\n")
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)


def _median(values: list[float]) -> float | None:
    values = sorted(values)
    return values[len(values) // 2] if values else None


def _pair(scenario: Path, tmp: Path, cache: Path, label: str, repeats: int) -> dict:
    """Default threads and ``--threads 1``, interleaved; medians of the solver run time."""
    runs: dict[str, list[dict]] = {"default": [], "one_thread": []}
    for i in range(repeats):
        runs["default"].append(treadsim_run(scenario, tmp, cache, f"{label}-d{i}"))
        runs["one_thread"].append(treadsim_run(scenario, tmp, cache, f"{label}-1t{i}",
                                               threads=1))
    out: dict = {}
    for key, recs in runs.items():
        times = [r["solver_run_s"] for r in recs if "solver_run_s" in r]
        out[f"{key}_run_s"] = _median(times)
        out[f"{key}_runs_s"] = times
        failed = [r.get("stderr", "") for r in recs if r["returncode"] != 0]
        if failed:
            out[f"{key}_errors"] = failed[:2]
    if out["default_run_s"] and out["one_thread_run_s"]:
        out["default_over_one_thread"] = out["default_run_s"] / out["one_thread_run_s"]
    return out


def measure(tmp: Path, quick: bool = False) -> dict:
    """The ``contended`` section: per case, ``idle`` and ``contended`` pairs (module
    docstring), with the load average before each."""
    repeats = 2 if quick else 5
    cache = tmp / "cache-contended"
    free = sweep_91_text()
    fixed = free.replace('name = "alpha-sweep"', 'name = "alpha-sweep"\nslip_ratio = 0.0', 1)
    cases = {"sweep_91_free_rolling_200x20": free, "sweep_91_slip_ratio_0_200x20": fixed}
    paths = {}
    for name, text in cases.items():
        paths[name] = tmp / f"{name}.toml"
        paths[name].write_text(text)
    # one run first: compiles into this section's cache (not timed)
    treadsim_run(paths[next(iter(paths))], tmp, cache, "contended-warm")
    result: dict = {"method": "treadsim run subprocesses, default and --threads 1 "
                              "interleaved; medians of the solver's 'run X s'; contended = "
                              "beside one spinning process (benchmarks/contended.py)",
                    "repeats": repeats, "cases": {}}
    for name, path in paths.items():
        entry: dict = {"fixed_slip": name.endswith("slip_ratio_0_200x20")}
        entry["idle_load_average"] = os.getloadavg()[0]
        entry["idle"] = _pair(path, tmp, cache, f"{name}-idle", repeats)
        busy = busy_process(BUSY_LIMIT_S)
        try:
            time.sleep(0.5)                     # let it reach its core
            entry["contended_load_average"] = os.getloadavg()[0]
            entry["contended"] = _pair(path, tmp, cache, f"{name}-busy", repeats)
        finally:
            busy.kill()
            busy.wait()
        result["cases"][name] = entry
    return result
