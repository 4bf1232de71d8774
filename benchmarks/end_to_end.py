"""End to end: compile time of the kernels and wall time of ``treadsim run`` (subprocesses).

Every subprocess gets its own ``NUMBA_CACHE_DIR`` in a temporary directory: "cold" means
an empty cache (the kernels compile), "warm" a second run on the cache the cold run
wrote. Wall times include starting Python and importing treadsim; the solver's own run
time (``run X s`` printed by ``treadsim run``) is parsed and reported beside them.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

from .stats import relative_spread

REPO = Path(__file__).resolve().parent.parent
SHIPPED = REPO / "scenarios" / "lat100_compound_A.toml"

def sweep_91_text() -> str:
    """The scenario of the 91-point sweep (TOML text): compound A on the LAT100, 200 x 20.

    treadsim is imported here, not at module level: the runner imports this module before
    it chooses the Numba cache and the kernels' revision."""
    from treadsim.validation.builders import LAT100, scenario_text, steady_test

    return ("# benchmark: compound A on the LAT100 (as scenarios/lat100_compound_A.toml), "
            "fixed contact\n# length, a 91-point slip-angle sweep on a 200 x 20 grid, freely "
            "rolling Grosch wheel\n"
            + scenario_text(200, steady_test(name="alpha-sweep", slip_ratio=None,
                                             slip_angle='{ start = "0 deg", stop = "45 deg", '
                                                        'num = 91 }'),
                            ny=20, name="bench-sweep-91",
                            description="91-point slip-angle sweep, 200 x 20 grid (benchmark)",
                            carcass=None, machine=f'{LAT100}\ndisk_radius = "175 mm"'))


_RUN_LINE = re.compile(r"run ([0-9.eE+-]+) s, compile ([0-9.eE+-]+) s")


def run_child(cmd: list[str], cache_dir: Path | None, cwd: Path | None = None,
              timeout: float = 240.0) -> dict:
    """Run ``cmd``; wall time, exit code, output and the child's peak RSS (from wait4)."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = str(cache_dir)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=cwd or REPO, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    timer = threading.Timer(timeout, proc.kill)
    timer.start()
    err_chunks: list[str] = []
    reader = threading.Thread(target=lambda: err_chunks.append(proc.stderr.read()))
    reader.start()
    out = proc.stdout.read()
    reader.join()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    timer.cancel()
    proc.returncode = os.waitstatus_to_exitcode(status)
    return {"wall_s": wall, "returncode": proc.returncode, "stdout": out,
            "stderr": "".join(err_chunks)[-2000:], "maxrss_kib": usage.ru_maxrss}


def _treadsim() -> list[str]:
    script = Path(sys.executable).with_name("treadsim")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-c", "import sys; from treadsim.cli import main; sys.exit(main())"]


def compile_times(tmp: Path) -> dict:
    """First call of the kernel in a fresh process: cold (compiles) and from the cache."""
    cache = tmp / "cache-compile"
    cmd = [sys.executable, "-m", "benchmarks.compile_child"]
    res = {}
    for label in ("cold", "cached"):
        r = run_child(cmd, cache)
        if r["returncode"] != 0:
            res[label] = {"error": r["stderr"][-500:]}
            continue
        res[label] = json.loads(r["stdout"].strip().splitlines()[-1])
        res[label]["process_wall_s"] = r["wall_s"]
    res["cache_dir"] = "fresh temporary NUMBA_CACHE_DIR (cold), the same again (cached)"
    # what a coulomb scenario compiles (one row loop), in its own empty cache
    kind_cache = tmp / "cache-compile-coulomb"
    for label in ("cold", "cached"):
        r = run_child([sys.executable, "-m", "benchmarks.compile_child", "rigid-coulomb"],
                      kind_cache)
        key = f"scenario_coulomb_{label}"
        if r["returncode"] != 0:
            res[key] = {"error": r["stderr"][-500:]}
            continue
        res[key] = json.loads(r["stdout"].strip().splitlines()[-1])
        res[key]["process_wall_s"] = r["wall_s"]
    return res


def treadsim_run(scenario: Path, tmp: Path, cache: Path, label: str, plots: bool = False,
                 threads: int | None = None) -> dict:
    out = tmp / f"{label}.h5"
    cmd = [*_treadsim(), "run", str(scenario), "-o", str(out), "--overwrite", "--no-progress"]
    cmd += ["--plots", str(tmp / f"{label}_plots")] if plots else ["--no-plots"]
    if threads:
        cmd += ["--threads", str(threads)]
    r = run_child(cmd, cache)
    rec = {"wall_s": r["wall_s"], "returncode": r["returncode"]}
    m = _RUN_LINE.search(r["stdout"])
    if m:
        rec["solver_run_s"], rec["solver_compile_s"] = float(m.group(1)), float(m.group(2))
    if r["returncode"] != 0:
        rec["stderr"] = r["stderr"][-500:]
    return rec


def _summary(runs: list[dict]) -> dict:
    walls = [r["wall_s"] for r in runs]
    solver = [r["solver_run_s"] for r in runs if "solver_run_s" in r]
    s = {"runs": runs, "repeats": len(runs), "median_wall_s": sorted(walls)[len(walls) // 2],
         "spread": relative_spread(walls)}
    if solver:
        s["median_solver_run_s"] = sorted(solver)[len(solver) // 2]
        s["solver_run_spread"] = relative_spread(solver)
    return s


def measure(tmp: Path, warm_repeats: int = 3) -> dict:
    """Shipped LAT100 alpha sweep cold and warm; the 91-point 200 x 20 sweep warm."""
    cache = tmp / "cache-e2e"
    result: dict = {"scenario": str(SHIPPED.relative_to(REPO)),
                    "command": "treadsim run SCENARIO -o OUT.h5 --overwrite --no-progress "
                               "--no-plots"}
    result["cold"] = treadsim_run(SHIPPED, tmp, cache, "cold")
    result["warm"] = _summary([treadsim_run(SHIPPED, tmp, cache, f"warm{i}")
                               for i in range(warm_repeats)])
    result["warm_one_thread"] = _summary([treadsim_run(SHIPPED, tmp, cache, f"warm1t{i}",
                                                       threads=1)
                                          for i in range(warm_repeats)])
    result["warm_with_plots"] = treadsim_run(SHIPPED, tmp, cache, "plots", plots=True)
    sweep = tmp / "bench_sweep_91.toml"
    sweep_text = sweep_91_text()
    sweep.write_text(sweep_text)
    result["sweep_91_points_200x20"] = _summary([treadsim_run(sweep, tmp, cache, f"sweep{i}")
                                                 for i in range(warm_repeats)])
    result["sweep_91_points_200x20"]["scenario_text"] = sweep_text
    return result


def memory(tmp: Path, nx: int = 1000, ny: int = 200, threads: int = 2) -> dict:
    """Peak RSS of a process running the nx x ny coulomb case, and of a baseline process.

    The child reports its VmHWM; when ``/usr/bin/time`` exists the child runs under it and
    its ``%M`` (max RSS, from the small ``time`` process's wait4) is the cross-check. The
    benchmark process's own wait4/RUSAGE_CHILDREN figure is not used: Linux starts a
    forked child's ru_maxrss at the parent's RSS (here ~300 MB), which hides the case.
    """
    cache = tmp / "cache-compile"         # compiled by compile_times (or compiles here)
    timer = Path("/usr/bin/time")
    out: dict = {}
    base_args = ["coulomb", "0", "0", str(threads)]
    # prime: compiling into an empty cache would inflate the baseline (LLVM's memory)
    run_child([sys.executable, "-m", "benchmarks.memory_child", *base_args], cache)
    for label, args in (("baseline", base_args),
                        ("case", ["coulomb", str(nx), str(ny), str(threads)])):
        cmd = [sys.executable, "-m", "benchmarks.memory_child", *args]
        if timer.exists():
            cmd = [str(timer), "-f", "TIME_MAXRSS_KIB=%M", *cmd]
        r = run_child(cmd, cache)
        if r["returncode"] != 0:
            out[label] = {"error": r["stderr"][-500:]}
            continue
        rec = json.loads(r["stdout"].strip().splitlines()[-1])
        rec["process_wall_s"] = r["wall_s"]
        m = re.search(r"TIME_MAXRSS_KIB=(\d+)", r["stderr"])
        rec["usr_bin_time_maxrss_kib"] = int(m.group(1)) if m else None
        out[label] = rec
    case, base = out.get("case", {}), out.get("baseline", {})
    if case.get("vmhwm_kib") and base.get("vmhwm_kib"):
        out["peak_rss_MiB"] = case["vmhwm_kib"] / 1024
        out["baseline_rss_MiB"] = base["vmhwm_kib"] / 1024
        out["increase_MiB"] = (case["vmhwm_kib"] - base["vmhwm_kib"]) / 1024
        out["array_MiB"] = case["array_bytes"] / 2**20
        out["full_grid_updates_per_s"] = case["updates"] / case["call_s"]
    out["method"] = ("peak RSS = VmHWM of the child process (cross-check: /usr/bin/time %M); "
                     "baseline = the same imports and a tiny call; case = one 2-pass call on "
                     "the full grid (rigid coulomb)")
    return out
