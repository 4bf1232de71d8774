"""Collecting run files into the data set, without a cluster: the runs are solved here
with the worker's own function, then ``study.nc`` is read back with xarray."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from study_builders import study_text

from treadsim.cli import main
from treadsim.hdf5 import read_result
from treadsim.study.collect import collect
from treadsim.study.expand import expand
from treadsim.study.run import (
    RUNS,
    StudySummary,
    _count_stopping,
    finished,
    solve_run,
    write_manifest,
)
from treadsim.study.study_file import load_study

pytestmark = pytest.mark.slow     # solves two runs in this process (kernel start-up)

COMPOUNDS = ('[[factor]]\nkey = "friction"\nlabels = ["A", "B", "C"]\nvalues = [\n'
             '  { law = "coulomb", mu = 1.2 },\n  { law = "coulomb", mu = 0.9 },\n'
             '  { law = "coulomb", mu = 0.6 },\n]\n\n'
             '[[factor]]\nkey = "test.load"\nvalues = ["65 N", "55 N", "45 N"]\n')


def test_list_design_data_set_has_run_dim_labels_and_missing_runs(study_dir: Path,
                                                                   capsys) -> None:
    path = study_dir / "compounds.toml"
    path.write_text(study_text(COMPOUNDS, design="list"), encoding="utf-8")
    plan = expand(load_study(path))
    out = study_dir / "out"
    write_manifest(plan, out)
    for r in plan.runs[:2]:                       # the third run is left unsolved
        solve_run(r.text, plan.source, str(out / RUNS / r.file_name))
    assert finished(out / RUNS / plan.runs[0].file_name, plan.runs[0].hash)
    # the task run again (its worker died before the client had its result): the file
    # written the first time stays as it is, and its status is returned
    first = (out / RUNS / plan.runs[0].file_name).read_bytes()
    again = solve_run(plan.runs[0].text, plan.source, str(out / RUNS / plan.runs[0].file_name))
    assert again == {"status": "success", "message": "", "seconds": 0.0}
    assert (out / RUNS / plan.runs[0].file_name).read_bytes() == first
    assert not finished(out / RUNS / plan.runs[0].file_name, plan.runs[1].hash)
    nc, csv, _ = collect(out)
    ds = xr.open_dataset(nc, engine="h5netcdf")
    assert dict(ds.sizes) == {"run": 3, "slip_angle": 5}
    assert list(ds.friction.values) == ["A", "B", "C"]
    np.testing.assert_array_equal(ds.test_load.values, [65.0, 55.0, 45.0])
    assert ds.test_load.attrs["units"] == "N"
    assert list(ds.status.values) == ["success", "success", "missing"]
    for i in range(2):
        t = read_result(out / RUNS / plan.runs[i].file_name).test("sweep")
        np.testing.assert_array_equal(ds.Fy.isel(run=i).values, t.fy)
        np.testing.assert_array_equal(ds.Fz.isel(run=i).values, t.fz)
    assert np.all(np.isnan(ds.Fy.isel(run=2).values))
    # the lower mu gives the lower peak: ranks 1 (A) and 2 (B), none for the missing run
    assert ds.rank_peak_Fy.values[0] == 1.0 and ds.rank_peak_Fy.values[1] == 2.0
    assert np.isnan(ds.rank_peak_Fy.values[2])
    rows = csv.read_text(encoding="utf-8").splitlines()
    assert len(rows) == 1 + 3 * 5 and "friction" in rows[0] and "Fy [N]" in rows[0]
    ds.close()
    # the command: its counts, and one line saying a list design has no sensitivity
    assert main(["study", "collect", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].endswith("(1 missing, 2 success)")
    assert lines[1:] == ["sensitivity: none: design list gives no Sobol' indices (design "
                         "= \"grid\" does, or design = \"sobol\" with sensitivity = true)"]
    # runs not recorded when a study was interrupted: the two whose files their workers
    # wrote while it stopped are counted as solved, the third is still to do
    summary = StudySummary(total=3)
    assert _count_stopping(list(plan.runs), out / RUNS, summary, out) == 2
    assert (summary.done, summary.failed, summary.remaining) == (2, 0, 1)
