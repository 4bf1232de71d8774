"""Running a study on ``dask.distributed``: one task per run, one HDF5 file per run.

Layout of the study folder ``DIR``:

* ``DIR/study.json``: the plan (:func:`write_manifest`): the study file's text, the
  factors and every run's hash and levels; what :mod:`treadsim.study.collect` reads.
* ``DIR/runs/<hash>.h5``: one results file per run (:mod:`treadsim.hdf5` layout), written
  by the worker that solved it, atomically (:func:`treadsim.output_paths.publish_bytes`:
  a temporary name beside it, ``fsync``, a rename), so a killed worker or a Ctrl-C never
  leaves a partial file. Its ``scenario_sha256`` is the run's hash.
* ``DIR/failures.json``: the runs that raised or whose result failed, each with its
  message (rewritten as the study goes; ``[]`` when none failed). A resumed study keeps
  the failed runs it skips (their files have status ``failed``); a run that raised has
  no file, is run again, and is listed again only if it raises again.

Cluster: by default a :class:`distributed.LocalCluster` of ``workers`` processes (default:
the cores), one thread each, and one numerical thread per worker (``NUMBA_NUM_THREADS``
and the BLAS variables set to 1 in the workers, ``threads=1`` in :func:`treadsim.solve`);
or an existing scheduler at ``scheduler`` (``tcp://host:8786``), whose workers must
import the same treadsim and see ``DIR`` and the base scenario's folder at the same paths.

Resuming: a run whose file exists with the run's hash and a finished status (success,
ill-posed or failed: anything but interrupted) is skipped and counted. A run that raised
(no file) is run again.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import signal
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import interrupts
from ..errors import TreadsimError
from ..output_paths import publish_bytes
from .expand import Plan, Run, si_unit

__all__ = ["StudySummary", "run_study", "solve_run", "finished", "file_status",
           "write_manifest",
           "MANIFEST", "RUNS", "FAILURES", "FINISHED_STATUSES", "open_client", "ONE_THREAD",
           "WORKER_ENV", "SCHEDULER_TIMEOUT"]

logger = logging.getLogger(__name__)

MANIFEST, RUNS, FAILURES = "study.json", "runs", "failures.json"
FINISHED_STATUSES = ("success", "ill-posed", "failed")
ONE_THREAD = {k: "1" for k in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                               "OPENBLAS_NUM_THREADS")}
WORKER_ENV = {**ONE_THREAD, "DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED": "False"}
"""Environment of a local cluster's workers: one numerical thread, and no statistical
profiler (it samples every thread every 10 ms; there is no dashboard to show it)."""
SCHEDULER_TIMEOUT = 5.0
"""Seconds a study waits by default for its ``scheduler`` to answer before it gives up
(``--connect-timeout``; nothing is written before)."""
Progress = Callable[[int, int, int], None]
"""``progress(done, failed, remaining)``: once before the first run starts (``0, 0,
remaining``: the runs skipped are ``total - remaining``), then after each run that ends;
``done`` and ``failed`` count this call's runs only."""


@dataclass
class StudySummary:
    """What a call of :func:`run_study` did (counts of runs; wall time in s)."""

    total: int
    skipped: int = 0
    done: int = 0
    failed: int = 0
    interrupted: bool = False
    seconds: float = 0.0
    failures: list[dict[str, Any]] = field(default_factory=list)
    earlier_failures: list[dict[str, Any]] = field(default_factory=list)
    """Runs skipped with a ``failed`` file (an earlier call's), as in ``failures``."""

    @property
    def remaining(self) -> int:
        return self.total - self.skipped - self.done - self.failed

    def line(self) -> str:
        """One line for the user."""
        head = "interrupted" if self.interrupted else "finished"
        return (f"study {head}: {self.done} run(s) solved, {self.failed} failed, "
                f"{self.skipped} skipped (already finished), {self.remaining} remaining "
                f"of {self.total}, {self.seconds:.3g} s")


def solve_run(text: str, source: str, target: str) -> dict[str, Any]:
    """Solve one run's scenario on one numerical thread and write ``target`` (atomically).

    Runs on a worker. Returns ``{"status", "message", "seconds"}``; an exception (a bad
    scenario, a full disk) reaches the client as the task's error. When ``target`` is
    already a finished file of this scenario, it is kept and its status returned
    (``seconds`` 0): Dask runs a task again when the worker holding its result dies
    before the client has it, and the file written the first time must stay as it is.
    """
    import hashlib

    from ..hdf5 import result_image
    from ..solve import loads_scenario, solve

    t0 = time.perf_counter()
    status, message = file_status(Path(target), hashlib.sha256(text.encode()).hexdigest())
    if status in FINISHED_STATUSES:
        return {"status": status, "message": message, "seconds": 0.0}
    result = solve(loads_scenario(text, source=source), threads=1, quiet=True)
    publish_bytes(result_image(result), Path(target), overwrite=True)
    return {"status": str(result.status), "message": result.message,
            "seconds": time.perf_counter() - t0}


def finished(path: Path, scenario_hash: str) -> bool:
    """Whether ``path`` is a results file of the scenario ``scenario_hash`` with a
    finished status (an unreadable or foreign file is not)."""
    return file_status(path, scenario_hash)[0] in FINISHED_STATUSES


def file_status(path: Path, scenario_hash: str) -> tuple[str | None, str]:
    """``(status, message)`` of the results file ``path`` of the scenario
    ``scenario_hash``; ``(None, "")`` when there is none (no file, unreadable, or of
    another scenario)."""
    import h5py

    if not path.is_file():
        return None, ""
    try:
        with h5py.File(path, "r") as f:
            sha = f.attrs.get("scenario_sha256")
            status = f.attrs.get("status")
            message = f.attrs.get("message", "")
    except (OSError, ValueError, KeyError):
        return None, ""
    sha, status, message = (v.decode() if isinstance(v, bytes) else v
                            for v in (sha, status, message))
    if sha != scenario_hash or not isinstance(status, str):
        return None, ""
    return status, str(message)


def write_manifest(plan: Plan, folder: Path) -> Path:
    """``folder/study.json``: the study text and every run's hash and levels."""
    spec = plan.spec
    data = {
        "format": "treadsim-study/1", "name": spec.name, "design": spec.design,
        "study_file": spec.source, "study_text": spec.text, "base_scenario": plan.source,
        "test": plan.test, "shape": list(plan.design.shape) if plan.design.shape else None,
        "dropped": plan.design.dropped, "saltelli_n": plan.design.saltelli_n,
        "factors": [{"name": f.name, "key": f.key, "table": f.is_table,
                     "unit": "" if f.is_table else si_unit(f.key),
                     "labels": list(f.labels)} for f in spec.factors],
        "runs": [{"index": r.index, "hash": r.hash,
                  "levels": [{"label": lv.label, "si": lv.si, "index": lv.index}
                             for lv in r.levels]} for r in plan.runs],
    }
    folder.mkdir(parents=True, exist_ok=True)
    return publish_bytes(json.dumps(data, indent=1).encode(), folder / MANIFEST,
                         overwrite=True)


def open_client(workers: int | None, scheduler: str | None, *,
                connect_timeout: float = SCHEDULER_TIMEOUT) -> tuple[Any, Any]:
    """``(client, cluster)``: a client of the scheduler at ``scheduler``, or of a new
    local cluster of ``workers`` one-thread processes (cluster None for a scheduler).

    A scheduler must answer within ``connect_timeout`` seconds.

    Raises:
        TreadsimError: the scheduler cannot be reached or is not one (an address that
            does not parse, nothing listening, another server on that port), or
            ``workers`` < 1.
    """
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout=connect_timeout), None
        except Exception as err:  # noqa: BLE001 - whatever the address gives: one line
            raise TreadsimError(_unreachable(scheduler, err, connect_timeout)) from None
    n = workers or os.cpu_count() or 1
    if n < 1:
        raise TreadsimError(f"--workers must be >= 1 (got {n})")
    client = cluster = None
    before = interrupts.caught_signal()
    try:
        # a Ctrl-C while the cluster starts stops the study once it has started (then
        # closed here): cut short, Dask's own close at exit fails with a traceback
        with interrupts.deferred():
            with _sigint_blocked():
                cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                       dashboard_address=None, env=dict(WORKER_ENV),
                                       silence_logs=_worker_log_level())
            client = Client(cluster)
            client.run(_ignore_interrupts)
    except BaseException as err:
        _close(client, cluster)
        signum = interrupts.caught_signal()
        if isinstance(err, Exception) and signum is not None and signum != before:
            raise interrupts.Interrupted(signum) from None   # the start failed of it
        raise
    return client, cluster


@contextlib.contextmanager
def _sigint_blocked() -> Iterator[None]:
    """SIGINT blocked in this thread for the block: the threads that the cluster starts
    in it, and the worker processes they spawn, inherit the mask and never see a Ctrl-C
    (sent to the whole process group, it would cut a worker's start with a traceback of
    its own); a SIGINT that came meanwhile is delivered to this process at the end."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _worker_log_level() -> int:
    """The level of Dask's loggers in local workers: this process's own, at least ERROR
    (the ``treadsim`` command sets CRITICAL without -v: a worker's heartbeat that fails
    as the cluster closes after a Ctrl-C is not the user's business)."""
    return max(logging.ERROR, logging.getLogger("distributed").getEffectiveLevel())


def _unreachable(scheduler: str, err: BaseException, timeout: float) -> str:
    """The line for a scheduler that cannot be used, from the error of the connection."""
    if isinstance(err, MemoryError):
        # something else answered: Dask read its first bytes as a message length
        why = ("something answered that is not a Dask scheduler: the dashboard's port? "
               "the scheduler's is 8786 unless it was started with --port")
    elif isinstance(err, ValueError | TypeError):   # the address itself cannot be parsed
        text = str(err).splitlines()[0] if str(err) else repr(err)
        return (f"--scheduler {scheduler}: not a scheduler address ({text}); give one like "
                "tcp://HOST:8786; nothing written")
    else:
        text = str(err).splitlines()[0] if str(err) else repr(err)
        why = f"{type(err).__name__}: {text}"
    return (f"--scheduler {scheduler}: no Dask scheduler answered within {timeout:g} s "
            f"({why}); nothing written")


def _ignore_interrupts() -> None:
    """In a local worker: ignore SIGINT. A Ctrl-C reaches the whole process group; the
    client alone handles it (cancels, closes the cluster), so workers do not die with a
    traceback each while their runs are being cancelled."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_study(plan: Plan, folder: Path, *, workers: int | None = None,
              scheduler: str | None = None, client: Any = None,
              progress: Progress | None = None,
              connect_timeout: float = SCHEDULER_TIMEOUT) -> StudySummary:
    """Run every run of ``plan`` not finished in ``folder`` (see the module docstring).

    Args:
        workers: local cluster size (default: the cores); ignored with a scheduler.
        scheduler: address of an existing scheduler; one that does not answer within
            ``connect_timeout`` s is a :class:`~treadsim.errors.TreadsimError` raised
            before anything is written (the folder is left as it was).
        client: an existing :class:`distributed.Client` to use (neither is then opened
            nor closed here).
        progress: called as runs end (see :data:`Progress`).

    Returns:
        The counts; ``interrupted`` when Ctrl-C (or SIGTERM) stopped it: the futures
        are cancelled, the cluster closed, finished runs kept.
    """
    start = time.perf_counter()
    runs_dir = folder / RUNS
    todo, earlier = [], []
    for r in plan.runs:
        status, message = file_status(runs_dir / r.file_name, r.hash)
        if status not in FINISHED_STATUSES:
            todo.append(r)
        elif status == "failed":
            earlier.append(_failure(r, message or "failed"))
    summary = StudySummary(total=len(plan.runs), skipped=len(plan.runs) - len(todo),
                           earlier_failures=earlier)
    logger.info("%d run(s) to solve, %d skipped", len(todo), summary.skipped)
    if progress is not None:
        progress(0, 0, summary.remaining)
    own = client is None and bool(todo)
    cluster = None
    if own:   # before anything is written: a scheduler out of reach leaves the folder
        _check_folder(folder)     # and a folder that cannot be made fails before it
        client, cluster = open_client(workers, scheduler, connect_timeout=connect_timeout)
    futures: dict[Any, Run] = {}
    try:
        runs_dir.mkdir(parents=True, exist_ok=True)
        write_manifest(plan, folder)
        _write_failures(folder, summary)
        if not todo:
            return summary
        from distributed import as_completed

        for r in todo:
            fut = client.submit(solve_run, r.text, plan.source, str(runs_dir / r.file_name),
                                key=f"treadsim-run-{r.hash}-{time.time_ns()}", pure=False,
                                retries=0)
            futures[fut] = r
        for fut in as_completed(list(futures)):
            # recorded and taken off together: a signal between the two (while its result
            # was fetched) lost a finished run from the closing line's count
            with interrupts.deferred():
                _record(fut, futures[fut], summary, folder)
                del futures[fut]
            if progress is not None:
                progress(summary.done, summary.failed, summary.remaining)
    except KeyboardInterrupt:
        summary.interrupted = True
        if futures:
            client.cancel(list(futures), force=True)
    finally:
        if own:
            _close(client, cluster)
        if summary.interrupted and _count_stopping(list(futures.values()), runs_dir,
                                                   summary, folder) and progress:
            progress(summary.done, summary.failed, summary.remaining)
        summary.seconds = time.perf_counter() - start
    return summary


def _check_folder(folder: Path) -> None:
    """Raise the :class:`OSError` that making ``folder/runs`` and writing in it would
    raise (a file in the way, no write permission), without writing anything."""
    import errno

    for path in (folder, folder / RUNS):
        if path.exists() and not path.is_dir():
            raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(path))
    existing = folder / RUNS
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(existing))
    if not os.access(existing, os.W_OK | os.X_OK):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(existing))


def _count_stopping(runs: list[Run], runs_dir: Path, summary: StudySummary,
                    folder: Path) -> int:
    """Count the ``runs`` not recorded when the study was interrupted whose file was
    written meanwhile: a run already running is not stopped by the cancel (a worker's
    thread cannot be), and its worker writes its file while the cluster closes. (A
    run on a scheduler's workers may still end after this: the next call skips it.)
    Returns how many it counted."""
    counted = 0
    for r in runs:
        status, message = file_status(runs_dir / r.file_name, r.hash)
        if status == "failed":
            _fail(summary, r, message or "failed", folder)
        elif status in FINISHED_STATUSES:
            summary.done += 1
        counted += status in FINISHED_STATUSES
    return counted


def _record(fut: Any, run: Run, summary: StudySummary, folder: Path) -> None:
    if fut.status == "finished":
        out = fut.result()
        if out["status"] == "failed":
            _fail(summary, run, out["message"] or "failed", folder)
        else:
            summary.done += 1
        return
    if fut.status == "cancelled":
        return
    err = fut.exception()
    _fail(summary, run, f"{type(err).__name__}: {err}", folder)


def _fail(summary: StudySummary, run: Run, message: str, folder: Path) -> None:
    summary.failed += 1
    summary.failures.append(_failure(run, message))
    logger.warning("run %d (%s) failed: %s", run.index, run.hash[:12], message)
    _write_failures(folder, summary)


def _failure(run: Run, message: str) -> dict[str, Any]:
    return {"index": run.index, "hash": run.hash, "message": message,
            "levels": [lv.label for lv in run.levels]}


def _write_failures(folder: Path, summary: StudySummary) -> None:
    """``failures.json``: the earlier calls' failed runs (skipped now), then this one's,
    in run order."""
    rows = sorted(summary.earlier_failures + summary.failures, key=lambda f: f["index"])
    publish_bytes(json.dumps(rows, indent=1).encode(), folder / FAILURES,
                  overwrite=True)


def _close(client: Any, cluster: Any) -> None:
    """Close the client and the local cluster; a second Ctrl-C while closing is ignored
    (the workers are daemon processes of this one and end with it)."""
    for thing in (client, cluster):
        if thing is None:
            continue
        try:
            thing.close()
        except (KeyboardInterrupt, OSError, RuntimeError, TimeoutError) as err:
            logger.info("closing %s: %s", type(thing).__name__, err)
