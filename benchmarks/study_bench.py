"""Parameter studies on Dask (issue 15, item 6): 2 local workers against 1, and the
per-run overhead of the Dask path against a plain loop.

The study: compound A on the flat road (bristle solver, rigid carcass, 200 x 20
bristles), one steady test of 91 slip angles 0..45 deg, over a grid of ``tread.kb`` x
``friction.mu`` (40 runs; ``quick``: 16 runs).

Three ways of running the same runs, each into a fresh folder, interleaved over
``repeats`` rounds (medians reported, with the spread (max - min) / median):

* ``loop``: :func:`treadsim.study.run.solve_run` called in this process run after run
  (the same work per run as a worker's task: check the scenario, solve on one thread,
  build the HDF5 image, write it atomically);
* ``dask_1``: :func:`treadsim.study.run.run_study` on a LocalCluster of 1 worker;
* ``dask_2``: the same on 2 workers.

Both clusters are started, and every worker has solved one run (kernels loaded from the
cache), before timing; cluster start-up is reported apart (``startup_s``). Derived:
``speedup_2_over_1 = dask_1 / dask_2`` (aim >= 1.8) and ``overhead_per_run_ms =
(dask_1 - loop) / runs`` (aim < 50 ms), in wall time and in CPU time (this process,
which holds the local scheduler and nannies, plus the workers' ``time.process_time``):
on a loaded machine the CPU figure is the one to read, the wall one moves with the load.
The machine's load average is recorded before and after: with other work on the 2
cores the 2-worker figure cannot reach 2x.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["study_section"]

GRID = (200, 20)
POINTS = 91


def _study_files(folder: Path, runs: int) -> Path:
    from treadsim.validation.builders import scenario_text, steady_test

    sweep = f'{{ start = "0 deg", stop = "45 deg", num = {POINTS} }}'
    base = scenario_text(GRID[0], steady_test(name="sweep", slip_angle=sweep), ny=GRID[1],
                         name="bench-base")
    (folder / "base.toml").write_text(base, encoding="utf-8")
    n_kb = runs // 4
    kb = ", ".join(f'"{5 + 0.25 * i} N/mm^2"' for i in range(n_kb))
    study = folder / "study.toml"
    study.write_text('[study]\nname = "bench"\nscenario = "base.toml"\n\n'
                     f'[[factor]]\nkey = "tread.kb"\nvalues = [{kb}]\n\n'
                     '[[factor]]\nkey = "friction.mu"\nvalues = [0.9, 1.0, 1.1, 1.2]\n',
                     encoding="utf-8")
    return study


def _load() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def _worker_cpu(client: Any) -> float:
    """CPU time [s] used so far by the worker processes of ``client``, summed."""
    return float(sum(client.run(time.process_time).values()))


def study_section(quick: bool) -> dict[str, Any]:
    """Measure the study path (module docstring); a dict for the benchmark JSON."""
    import logging

    from distributed import Client, LocalCluster

    from treadsim.study.expand import expand
    from treadsim.study.run import WORKER_ENV, run_study, solve_run
    from treadsim.study.study_file import load_study

    logging.getLogger("treadsim").setLevel(logging.ERROR)
    runs = 16 if quick else 40
    repeats = 1 if quick else 3
    out: dict[str, Any] = {"runs": runs, "points_per_run": POINTS, "grid": list(GRID),
                           "repeats": repeats, "cpu_count": os.cpu_count(),
                           "load_average_before": _load()}
    times: dict[str, list[float]] = {"loop": [], "dask_1": [], "dask_2": []}
    cpu: dict[str, list[float]] = {k: [] for k in times}
    with tempfile.TemporaryDirectory(prefix="treadsim-study-bench-") as tmp:
        root = Path(tmp)
        plan = expand(load_study(_study_files(root, runs)), validate=1)
        clients = {}
        t0 = time.perf_counter()
        for n in (1, 2):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                   dashboard_address=None, env=dict(WORKER_ENV),
                                   silence_logs=logging.ERROR)
            clients[n] = (Client(cluster), cluster)
        out["startup_s"] = time.perf_counter() - t0
        try:
            warm = plan.runs[0]
            for n, (client, _) in clients.items():     # every worker loads the kernels
                workers = list(client.scheduler_info()["workers"])
                futs = [client.submit(solve_run, warm.text, plan.source,
                                      str(root / f"warm-{n}-{i}.h5"), workers=[w],
                                      pure=False) for i, w in enumerate(workers)]
                client.gather(futs)
            solve_run(warm.text, plan.source, str(root / "warm-here.h5"))
            for rep in range(repeats):
                t, c = time.perf_counter(), time.process_time()
                for r in plan.runs:
                    solve_run(r.text, plan.source, str(root / f"loop-{rep}" / r.file_name))
                times["loop"].append(time.perf_counter() - t)
                cpu["loop"].append(time.process_time() - c)
                for n, (client, _) in clients.items():
                    c = time.process_time() + _worker_cpu(client)
                    t = time.perf_counter()
                    s = run_study(plan, root / f"dask{n}-{rep}", client=client)
                    times[f"dask_{n}"].append(time.perf_counter() - t)
                    cpu[f"dask_{n}"].append(time.process_time() + _worker_cpu(client) - c)
                    if s.done != runs:
                        out.setdefault("notes", []).append(
                            f"dask_{n} round {rep}: {s.done} of {runs} runs solved")
        finally:
            for client, cluster in clients.values():
                client.close()
                cluster.close()
    for k, v in times.items():
        med = statistics.median(v)
        out[k] = {"median_s": med, "per_run_ms": 1e3 * med / runs,
                  "spread": (max(v) - min(v)) / med if med else 0.0, "times_s": v,
                  "cpu_s": statistics.median(cpu[k]),
                  "cpu_per_run_ms": 1e3 * statistics.median(cpu[k]) / runs}
    out["speedup_2_over_1"] = out["dask_1"]["median_s"] / out["dask_2"]["median_s"]
    out["overhead_per_run_ms"] = 1e3 * (out["dask_1"]["median_s"]
                                        - out["loop"]["median_s"]) / runs
    out["cpu_overhead_per_run_ms"] = (out["dask_1"]["cpu_per_run_ms"]
                                      - out["loop"]["cpu_per_run_ms"])
    out["aims"] = {"speedup_2_over_1": ">= 1.8", "overhead_per_run_ms": "< 50"}
    out["load_average_after"] = _load()
    return out


if __name__ == "__main__":  # pragma: no cover
    import json
    import sys

    print(json.dumps(study_section("--quick" in sys.argv), indent=1))
