"""``treadsim study check|run|collect``: parameter studies (``docs/study.md``).

The work is done by :mod:`treadsim.study`; this module parses the arguments and prints.
Exit codes as :mod:`treadsim.cli`: 0 every run finished, 1 a run failed or the study was
interrupted (finished runs are kept; running it again resumes), 2 bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

EXIT_OK, EXIT_FAILED = 0, 1
RUN_OVERHEAD_SECONDS = 0.05
"""Per-run cost outside the solver in a study (task, scenario check, HDF5 image and
write), measured by ``benchmarks/study_bench.py`` (about 20-40 ms on this machine)."""
CLUSTER_SECONDS = 13.0
"""Fixed cost of a local cluster in a study, outside its runs: measured 2026-12-24 on this
2-core machine under load (load average 3.4), the shipped 9-run study on 2 workers:
4.0 s to start the cluster, 5.4-5.6 s for each worker's first run (importing treadsim,
loading the compiled kernels; its later runs took 0.09-0.19 s), 3.5 s to close it. The
first study after an install also compiles the kernels (40.8 s against 10.5 s here)."""
SHOWN_RUNS = 5


def add_commands(sub: Any) -> None:
    """Add ``study`` and its subcommands to the ``treadsim`` subparsers ``sub``."""
    study = sub.add_parser("study", help="parameter studies: check, run (Dask), collect")
    ssub = study.add_subparsers(dest="study_command", required=True)

    check = ssub.add_parser("check", help="validate a study file; run count, time "
                                          "estimate, the first expanded scenarios")
    check.add_argument("study", type=Path, help="study file (TOML)")
    check.add_argument("--workers", type=int, default=None,
                       help="workers the time estimate assumes (default: the cores)")
    check.set_defaults(func=_check)

    run = ssub.add_parser("run", help="run every combination on dask.distributed; "
                                      "resumes a study folder")
    run.add_argument("study", type=Path, help="study file (TOML)")
    run.add_argument("-o", "--output", type=Path, required=True, metavar="DIR",
                     help="study folder (runs/<hash>.h5, study.nc, study.csv)")
    run.add_argument("--workers", type=int, default=None,
                     help="local cluster workers, one thread each (default: the cores)")
    run.add_argument("--scheduler", metavar="ADDRESS",
                     help="an existing Dask scheduler, e.g. tcp://10.0.0.5:8786")
    run.add_argument("--connect-timeout", type=float, default=None, metavar="SECONDS",
                     help="how long to wait for --scheduler to answer (default: 5)")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.set_defaults(func=_run)

    collect = ssub.add_parser("collect", help="rebuild study.nc and study.csv from the "
                                              "run files of a study folder")
    collect.add_argument("folder", type=Path, metavar="DIR")
    collect.set_defaults(func=_collect)


class _CheckBar:
    """A progress bar on stderr while the runs of a study of more than :data:`BAR_RUNS`
    are checked as scenarios (none for fewer: they take under a second)."""

    BAR_RUNS = 400

    def __init__(self) -> None:
        self._bar = None

    def __call__(self, done: int, total: int) -> None:
        if total <= self.BAR_RUNS:
            return
        if self._bar is None:
            from tqdm import tqdm
            self._bar = tqdm(total=total, desc="checking the runs", unit="run",
                             file=sys.stderr, leave=False)
        self._bar.update(done - self._bar.n)
        if done >= total:
            self._bar.close()


def _check(args: argparse.Namespace) -> int:
    import os

    from .resources import estimate_scenario, format_seconds
    from .study.expand import expand
    from .study.sensitivity import sensitivity_plan
    from .study.study_file import load_study

    plan = expand(load_study(args.study), checked=_CheckBar())
    n = len(plan.runs)
    workers = args.workers or os.cpu_count() or 1
    per_run = (estimate_scenario(plan.first).seconds if plan.first is not None else 0.0
               ) + RUN_OVERHEAD_SECONDS
    spec = plan.spec
    print(f"# {spec.source}: valid; study {spec.name!r}, design {spec.design}, "
          f"base {plan.source}, test {plan.test!r}")
    print(f"runs: {n} ({plan.design.dropped} dropped by the constraints)")
    print("factors: " + ", ".join(f"{f.name} ({f.key}, "
                                    f"{len(f.values) or 'sampled'} levels)"
                                    for f in spec.factors))
    print(f"estimated time: {format_seconds(per_run)} per run on one thread, "
          f"{format_seconds(per_run * n / workers)} on {workers} worker(s) "
          "(kernel rates of treadsim.resources, from the benchmarks), plus about "
          f"{CLUSTER_SECONDS:.0f} s to start and close a local cluster")
    print(sensitivity_plan(spec.design, spec.sensitivity))
    for r in plan.runs[:SHOWN_RUNS]:
        levels = ", ".join(f"{f.name} = {lv.label}" for f, lv in zip(spec.factors, r.levels,
                                                                      strict=True))
        print(f"run {r.index}: {r.hash[:12]}  {levels}")
    if n > SHOWN_RUNS:
        print(f"... {n - SHOWN_RUNS} more")
    if plan.runs:
        print(f"# scenario of run 0 ({plan.runs[0].hash}):")
        print(plan.runs[0].text.rstrip())
    return EXIT_OK


def _run(args: argparse.Namespace) -> int:
    from .errors import TreadsimError
    from .study.expand import expand
    from .study.run import SCHEDULER_TIMEOUT, run_study
    from .study.study_file import load_study

    if args.workers is not None and args.workers < 1:
        raise TreadsimError(f"--workers must be >= 1 (got {args.workers})")
    timeout = SCHEDULER_TIMEOUT if args.connect_timeout is None else args.connect_timeout
    if not timeout > 0:
        raise TreadsimError(f"--connect-timeout must be > 0 s (got {timeout:g})")
    plan = expand(load_study(args.study), checked=_CheckBar())
    _quiet_dask(args.verbose)
    bar = None if args.no_progress else _Bar(len(plan.runs), plan.spec.name)
    try:
        summary = run_study(plan, args.output, workers=args.workers,
                            scheduler=args.scheduler, progress=bar,
                            connect_timeout=timeout)
    except BaseException:
        if bar is not None:   # the command's one line, not a bar, is what stays
            bar.close(erase=True)
        raise
    if bar is not None:
        bar.close()
    print(summary.line())
    for f in summary.failures:
        print(f"failed: run {f['index']} ({', '.join(f['levels'])}): {f['message']}",
              file=sys.stderr)
    if summary.interrupted:
        print(f"treadsim: interrupted; finished runs are kept in {args.output / 'runs'}; "
              "run the same command again to resume", file=sys.stderr)
        return EXIT_FAILED
    try:
        _write_collection(args.output)
    except KeyboardInterrupt:   # the runs are all there; study.nc is written atomically
        print(f"treadsim: interrupted while collecting; every run is in {args.output / 'runs'}"
              f"; `treadsim study collect {args.output}` writes study.nc and study.csv",
              file=sys.stderr)
        return EXIT_FAILED
    return EXIT_FAILED if summary.failed else EXIT_OK


def _quiet_dask(verbose: bool) -> None:
    """Dask's own log lines (INFO and the tracebacks of closing connections) only
    with -v; the study's own messages stay."""
    import logging

    import distributed  # noqa: F401 - its import sets its loggers' levels; ours come after

    if not verbose:
        for name in ("distributed", "tornado"):
            logging.getLogger(name).setLevel(logging.CRITICAL)


def _collect(args: argparse.Namespace) -> int:
    _write_collection(args.folder)
    return EXIT_OK


def _write_collection(folder: Path) -> None:
    import numpy as np

    from .study.collect import collect
    from .study.sensitivity import sensitivity_figure, sensitivity_plan, study_sensitivity

    nc, csv, ds = collect(folder)
    status = ds["status"].values.ravel()
    counts = {s: int(np.sum(status == s)) for s in sorted(set(status))}
    print(f"wrote {nc} and {csv} (" + ", ".join(f"{v} {k}" for k, v in counts.items())
          + ")")
    if ds["status"].dims == ("run",) and not ds.attrs.get("saltelli_n"):
        print(sensitivity_plan(str(ds.attrs.get("design", "")), False))
        return
    indices = study_sensitivity(ds)
    for name, ix in indices.items():
        print(ix.table(name))
    if indices:
        print(f"wrote {sensitivity_figure(indices, folder / 'sensitivity.png')}")


class _Bar:
    """A tqdm bar of runs on stderr: done / failed / skipped / remaining, and the ETA.

    Drawn at the first call, which :func:`treadsim.study.run.run_study` makes before
    any run starts: the runs skipped (finished by an earlier call) are on it from the
    start, counted as ended but not in the rate behind the ETA (tqdm's ``initial``).
    """

    def __init__(self, total: int, name: str, file: Any = None,
                 disable: bool | None = None) -> None:
        self.total, self.name = total, name
        self._file = sys.stderr if file is None else file
        self._disable = disable             # None: tqdm's own, off when not a terminal
        self._bar: Any = None

    def __call__(self, done: int, failed: int, remaining: int) -> None:
        ended = self.total - remaining
        counts = (f"done {done}, failed {failed}, skipped {ended - done - failed}, "
                  f"remaining {remaining}")
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, initial=ended, desc=self.name, unit="run",
                             file=self._file, disable=self._disable, postfix=counts)
            return
        bar = self._bar
        bar.set_postfix_str(counts, refresh=False)
        bar.update(ended - bar.n)
        bar.refresh()

    def close(self, *, erase: bool = False) -> None:
        """Close the bar; ``erase``: take it off the terminal (the command failed)."""
        if self._bar is not None:
            if erase:
                self._bar.leave = False
            self._bar.close()
