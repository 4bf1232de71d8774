"""A worker killed mid-study loses no finished run, and a rerun completes the rest.

The test starts a Dask scheduler and two worker processes of its own (``python -m
distributed.cli.dask_scheduler`` / ``dask_worker --no-nanny``, so the worker's pid is the
process that solves), runs ``treadsim study run --scheduler`` in a child process, kills
one worker (SIGKILL) once a run has finished, then interrupts the study (SIGINT) once one
more has; a second ``treadsim study run`` must skip exactly the runs finished by then
and solve the others. Every wait is bounded; the processes are ended in the teardown.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from study_builders import base_text

from treadsim.study.run import RUNS, WORKER_ENV, finished

pytestmark = pytest.mark.slow

N_RUNS = 12
TIMEOUT = 240.0       # s, each wait (the machine is shared)


def _wait(condition, what: str, timeout: float = TIMEOUT) -> None:
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            pytest.fail(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.1)


@pytest.fixture
def cluster(tmp_path: Path) -> Iterator[tuple[str, list[subprocess.Popen]]]:
    """(scheduler address, [worker processes]) of a scheduler and two workers."""
    env = {**os.environ, **WORKER_ENV}
    sched_file = tmp_path / "scheduler.json"
    procs: list[subprocess.Popen] = []
    log = open(tmp_path / "cluster.log", "wb")  # noqa: SIM115 - closed in the teardown
    try:
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
             "--port", "0", "--no-dashboard", "--scheduler-file", str(sched_file)],
            stdout=log, stderr=log, env=env))
        _wait(sched_file.exists, "the scheduler file")
        workers = [subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file",
             str(sched_file), "--nthreads", "1", "--no-nanny", "--no-dashboard"],
            stdout=log, stderr=log, env=env) for _ in range(2)]
        procs.extend(workers)
        import json
        address = json.loads(sched_file.read_text())["address"]
        yield address, workers
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.kill()
            p.wait(timeout=30)
        log.close()


def _study(tmp_path: Path) -> Path:
    (tmp_path / "base.toml").write_text(base_text(nx=60, ny=6, num=11), encoding="utf-8")
    kb = ", ".join(f'"{6 + 0.5 * i} N/mm^2"' for i in range(N_RUNS // 2))
    path = tmp_path / "study.toml"
    path.write_text('[study]\nname = "killed"\nscenario = "base.toml"\n\n'
                    f'[[factor]]\nkey = "tread.kb"\nvalues = [{kb}]\n\n'
                    '[[factor]]\nkey = "friction.mu"\nvalues = [1.0, 1.2]\n',
                    encoding="utf-8")
    return path


def _finished_files(out: Path) -> dict[str, bytes]:
    import json

    manifest = json.loads((out / "study.json").read_text())
    return {r["hash"]: (out / RUNS / f"{r['hash']}.h5").read_bytes()
            for r in manifest["runs"] if finished(out / RUNS / f"{r['hash']}.h5", r["hash"])}


def _n_files(out: Path) -> int:
    return len(list((out / RUNS).glob("*.h5"))) if (out / RUNS).exists() else 0


def test_killed_worker_loses_no_finished_run_and_a_rerun_completes(tmp_path: Path,
                                                                    cluster) -> None:
    address, workers = cluster
    study, out = _study(tmp_path), tmp_path / "out"
    cmd = [sys.executable, "-c", "import sys; from treadsim.cli import main; "
           "sys.exit(main())", "study", "run", str(study), "-o", str(out),
           "--scheduler", address, "--no-progress"]
    first = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        _wait(lambda: _n_files(out) >= 1 or first.poll() is not None, "a finished run")
        workers[0].send_signal(signal.SIGKILL)
        workers[0].wait(timeout=30)
        before_kill = _finished_files(out)
        n = len(before_kill)
        _wait(lambda: _n_files(out) >= n + 1 or first.poll() is not None, "one more run")
        first.send_signal(signal.SIGINT)
        stdout, stderr = first.communicate(timeout=TIMEOUT)
    finally:
        if first.poll() is None:
            first.kill()
            first.wait(timeout=30)
    assert first.returncode in (0, 1), stderr.decode()[-2000:]
    kept = _finished_files(out)
    for h, data in before_kill.items():       # no finished run lost, none rewritten
        assert kept[h] == data
    rerun = subprocess.run(cmd, capture_output=True, timeout=TIMEOUT * 2)
    text = rerun.stdout.decode()
    assert rerun.returncode == 0, rerun.stderr.decode()[-2000:]
    m = re.search(r"(\d+) run\(s\) solved, (\d+) failed, (\d+) skipped", text)
    assert m, text
    solved, failed, skipped = map(int, m.groups())
    assert (skipped, failed, solved) == (len(kept), 0, N_RUNS - len(kept))
    after = _finished_files(out)
    assert len(after) == N_RUNS
    for h, data in kept.items():
        assert after[h] == data
