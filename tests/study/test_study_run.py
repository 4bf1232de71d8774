"""A study of 8 runs on a two-worker local cluster: one file per run, resumed without
rerunning, collected into a data set equal to the single runs (and to a run solved here)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from treadsim.hdf5 import read_result
from treadsim.solve import loads_scenario, solve
from treadsim.study.collect import collect
from treadsim.study.expand import expand
from treadsim.study.run import RUNS, run_study
from treadsim.study.study_file import load_study

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    from treadsim.study.run import WORKER_ENV

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, env=dict(WORKER_ENV)) as cluster, \
            Client(cluster) as c:
        yield c


def test_eight_runs_resume_and_collect(study_dir: Path, client, monkeypatch,
                                       capsys) -> None:
    plan = expand(load_study(study_dir / "kb_mu.toml"))
    out = study_dir / "out"
    seen: list[tuple[int, int, int]] = []
    summary = run_study(plan, out, client=client, progress=lambda *a: seen.append(a))
    assert (summary.done, summary.failed, summary.skipped) == (8, 0, 0)
    # once before any run (nothing finished yet), then once per run that ends
    assert seen[0] == (0, 0, 8) and seen[-1] == (8, 0, 0) and len(seen) == 1 + 8
    files = sorted((out / RUNS).glob("*.h5"))
    assert [f.stem for f in files] == sorted(r.hash for r in plan.runs)
    assert not list((out / RUNS).glob(".*"))          # no temporary file left

    seen.clear()
    again = run_study(plan, out, client=client, progress=lambda *a: seen.append(a))
    assert (again.done, again.skipped) == (0, 8)
    assert seen == [(0, 0, 0)]                          # 8 - 0 remaining: 8 skipped
    # two runs lost: the first call already counts the 6 others as skipped
    kept = {f.name: f.read_bytes() for f in files[2:]}
    for f in files[:2]:
        f.unlink()
    seen.clear()
    resumed = run_study(plan, out, client=client, progress=lambda *a: seen.append(a))
    assert (resumed.done, resumed.failed, resumed.skipped) == (2, 0, 6)
    assert seen == [(0, 0, 2), (1, 0, 1), (2, 0, 0)]
    assert {f.name: f.read_bytes() for f in files[2:]} == kept

    nc, csv, _ = collect(out)
    ds = xr.open_dataset(nc, engine="h5netcdf")
    assert dict(ds.sizes) == {"tread_kb": 2, "friction_mu": 4, "slip_angle": 5}
    np.testing.assert_array_equal(ds.tread_kb.values, [6e6, 7.6e6])      # N/mm^2 in Pa
    np.testing.assert_array_equal(ds.friction_mu.values, [0.8, 1.0, 1.2, 1.4])
    np.testing.assert_allclose(ds.slip_angle.values, np.deg2rad([0, 5, 10, 15, 20]))
    assert ds.tread_kb.attrs["units"] == "N/m^2" and ds.Fy.attrs["units"] == "N"
    assert tomllib.loads(ds.attrs["study"])["study"]["name"] == "tiny"
    assert set(ds.status.values.ravel()) == {"success"}
    for r in plan.runs:
        test = read_result(out / RUNS / r.file_name).test("sweep")
        cell = ds.sel(tread_kb=r.levels[0].si, friction_mu=r.levels[1].si)
        np.testing.assert_array_equal(cell.Fy.values, test.fy)
        np.testing.assert_array_equal(cell.Mz.values, test.mz)
        assert str(cell.run_hash.values) == r.hash
        assert float(cell.peak_Fy) == np.max(np.abs(test.fy))
    # one run solved here, from its own text, on one thread
    here = solve(loads_scenario(plan.runs[3].text, source=plan.source), threads=1)
    cell = ds.sel(tread_kb=6e6, friction_mu=1.4)
    np.testing.assert_allclose(cell.Fy.values, here.test("sweep").fy, rtol=1e-12, atol=0)
    # the flat CSV: a header and one row per run and slip angle
    rows = csv.read_text(encoding="utf-8").splitlines()
    assert len(rows) == 1 + 8 * 5 and rows[0].startswith("tread_kb [N/m^2],friction_mu,")
    ds.close()
    # the command on the finished study (no cluster: nothing to run), Ctrl-C while it
    # collects: the runs are complete, so not "nothing written" (130) but exit 1
    from treadsim.cli import main
    from treadsim.study import collect as collect_module

    def interrupted(folder):
        raise KeyboardInterrupt
    monkeypatch.setattr(collect_module, "collect", interrupted)
    code = main(["study", "run", str(study_dir / "kb_mu.toml"), "-o", str(out),
                 "--no-progress"])
    captured = capsys.readouterr()
    assert code == 1
    assert captured.out.startswith("study finished: 0 run(s) solved, 0 failed, 8 skipped")
    assert captured.err == (f"treadsim: interrupted while collecting; every run is in "
                            f"{out / RUNS}; `treadsim study collect {out}` writes study.nc "
                            "and study.csv\n")


def test_a_failing_run_is_recorded_and_the_study_goes_on(study_dir: Path, client) -> None:
    import json

    # a run whose scenario cannot be solved: the grid of 1 x 1 is refused by the method
    # (only where it is solved: validation is switched off for this plan)
    body = ('[[factor]]\nkey = "grid.nx"\nvalues = [8, 1]\n')
    (study_dir / "nx.toml").write_text(
        '[study]\nname = "nx"\nscenario = "base.toml"\ndesign = "list"\n' + body,
        encoding="utf-8")
    plan = expand(load_study(study_dir / "nx.toml"), validate=False)
    summary = run_study(plan, study_dir / "nx", client=client)
    assert (summary.done, summary.failed) == (1, 1)
    failures = json.loads((study_dir / "nx" / "failures.json").read_text())
    assert [f["index"] for f in failures] == [1] and failures[0]["message"]
    # resumed: run 0, now a file of status "failed", is skipped but stays in the list;
    # run 1 (raised, no file) is run again and fails again
    import h5py

    with h5py.File(study_dir / "nx" / RUNS / plan.runs[0].file_name, "r+") as f:
        f.attrs["status"], f.attrs["message"] = "failed", "diverged at point 3"
    again = run_study(plan, study_dir / "nx", client=client)
    assert (again.done, again.failed, again.skipped) == (0, 1, 1)
    failures = json.loads((study_dir / "nx" / "failures.json").read_text())
    assert [(f["index"], f["hash"]) for f in failures] == [(0, plan.runs[0].hash),
                                                          (1, plan.runs[1].hash)]
    assert failures[0]["message"] == "diverged at point 3"
    assert failures[0]["levels"] == ["8"]


def test_a_signal_while_a_finished_run_is_recorded_loses_no_run(study_dir: Path, client,
                                                                 monkeypatch) -> None:
    # both runs' files are written before the signal, which lands while the first is
    # recorded (as while its result is fetched): the closing count is both, as the files
    import os
    import signal
    import time

    from study_builders import study_text

    import treadsim.study.run as run_module

    body = '[[factor]]\nkey = "friction.mu"\nvalues = [0.9, 1.1]\n'
    (study_dir / "two.toml").write_text(study_text(body, design="list"), encoding="utf-8")
    plan = expand(load_study(study_dir / "two.toml"))
    out = study_dir / "two"
    original = run_module._record
    calls = []

    def record(fut, run, summary, folder):
        calls.append(run.index)
        if len(calls) == 1:
            deadline = time.monotonic() + 120.0
            while len(list((out / RUNS).glob("*.h5"))) < 2:
                assert time.monotonic() < deadline
                time.sleep(0.01)
            os.kill(os.getpid(), signal.SIGINT)
        return original(fut, run, summary, folder)

    monkeypatch.setattr(run_module, "_record", record)
    summary = run_study(plan, out, client=client)
    assert summary.interrupted and calls and len(calls) == 1
    assert summary.done == len(list((out / RUNS).glob("*.h5"))) == 2
