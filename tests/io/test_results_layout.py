"""The results file opens in netCDF tools: one axis per test, fields with dimensions.

``xarray.open_dataset(path, group=..., engine="h5netcdf")`` (exactly the call a user
makes) must read a two-input sweep as one ``point`` dimension with both inputs as
coordinates (the bug was dims ``{slip_angle: 305, load: 305}``), a transient on
``distance`` with ``time`` a coordinate, and contact fields on (point, y_cell, x_cell).
Expected values come from the scenario file (5 loads x 61 slip angles, the first swept
input in C order varying slowest) and from arrays built by hand.
"""

import dataclasses
from pathlib import Path

import h5py
import numpy as np
import pytest
import xarray as xr
from numpy.testing import assert_array_equal

import treadsim
from treadsim.hdf5 import FORMAT_VERSION, format_version
from treadsim.result import ContactFields
from treadsim.result import TestKind as Kind  # not "Test*" at module level: pytest would collect it

SCENARIOS = Path(__file__).parents[2] / "scenarios"
OLD_FILE = Path(__file__).with_name("data") / "lat100_small.h5"
LOADS = [35.0, 55.0, 75.0, 95.0, 115.0]                   # load-sweep of compound A [N]
ALPHAS = np.radians(np.linspace(0.0, 60.0, 61))            # its slip angles [rad]


@pytest.fixture(scope="module")
def compound_a_file(tmp_path_factory):
    scenario = treadsim.load_scenario(SCENARIOS / "lat100_compound_A.toml")
    result = treadsim.solve(scenario, method="closed-form")
    return treadsim.write_result(result, tmp_path_factory.mktemp("A") / "A.h5"), result


def test_two_input_sweep_is_one_point_axis_with_both_inputs_as_coordinates(compound_a_file):
    path, _ = compound_a_file
    ds = xr.open_dataset(path, group="tests/load-sweep", engine="h5netcdf")
    assert dict(ds.sizes) == {"point": 5 * 61}
    assert ds["Fy"].dims == ("point",)
    assert {"load", "slip_angle"} <= set(ds.coords)
    assert_array_equal(ds["load"].values, np.repeat(LOADS, 61))
    np.testing.assert_allclose(ds["slip_angle"].values, np.tile(ALPHAS, 5), atol=1e-15)
    assert ds["Fy"].attrs["units"] == "N" and ds["load"].attrs["units"] == "N"
    grid = ds.set_index(point=["load", "slip_angle"]).unstack("point")
    assert grid["Fy"].dims == ("load", "slip_angle")
    assert grid["Fy"].shape == (5, 61)
    assert_array_equal(grid["load"].values, LOADS)


def test_one_input_sweep_keeps_its_input_as_the_dimension(compound_a_file):
    path, result = compound_a_file
    ds = xr.open_dataset(path, group="tests/alpha-sweep", engine="h5netcdf")
    n = result.tests[0].n_points
    assert dict(ds.sizes) == {"slip_angle": n}
    assert ds["Mz"].dims == ("slip_angle",)


def test_two_input_sweep_reads_back_unchanged(compound_a_file):
    path, result = compound_a_file
    back = treadsim.read_result(path)
    for got, want in zip(back.tests, result.tests, strict=True):
        assert got.swept == want.swept
        assert_array_equal(got.fy, want.fy)
        assert_array_equal(got.half_length, want.half_length)
    assert format_version(path) == FORMAT_VERSION == 3


def test_old_files_read_with_their_format_version():
    assert format_version(OLD_FILE) == 2
    result = treadsim.read_result(OLD_FILE)
    assert [t.name for t in result.tests] == ["step", "alpha-sweep"]


def test_bad_format_version_is_refused_and_newer_is_read(tmp_path, compound_a_file):
    path, _ = compound_a_file
    for value, refused in ((np.float64(3.5), True), ("3", True), (0, True), (99, False)):
        copy = tmp_path / "v.h5"
        copy.write_bytes(Path(path).read_bytes())
        with h5py.File(copy, "r+") as f:
            f.attrs["format_version"] = value
        if refused:
            with pytest.raises(treadsim.errors.ResultsFileError, match="format_version"):
                treadsim.read_result(copy)
        else:
            assert len(treadsim.read_result(copy).tests) == 2


def _transient_with_fields(result):
    """A 3-point transient of the first test's values with hand-made fields of
    1 snapshot on 2 x 4 cells."""
    t = result.tests[0]
    pick = {k: v[:3] for k, v in t.series().items()}
    n_y, n_x = 2, 4
    x = np.linspace(-1e-3, 1e-3, n_x)[None, :]
    y = np.array([[-2e-3, 2e-3]])
    cells = np.arange(n_y * n_x, dtype=float).reshape(1, n_y, n_x)
    fields = ContactFields(x=x, y=y, ex=cells, ey=-cells, stick=cells > 3, qz=cells * 1e5,
                           vsx=cells, vsy=cells, limit=cells + 1)
    return dataclasses.replace(t, name="step", kind=Kind.TRANSIENT, swept=(),
                               distance=np.array([0.0, 1e-3, 2e-3]),
                               time=np.array([0.0, 1e-3, 2e-3]) / 1.03, fields=fields,
                               **{k: v for k, v in pick.items()
                                  if k not in ("distance", "time")})


def test_transient_is_on_distance_and_fields_have_labelled_dimensions(tmp_path,
                                                                      compound_a_file):
    _, result = compound_a_file
    step = _transient_with_fields(result)
    path = treadsim.write_result(dataclasses.replace(result, tests=(step,), references={}),
                                 tmp_path / "T.h5")
    ds = xr.open_dataset(path, group="tests/step", engine="h5netcdf")
    assert dict(ds.sizes) == {"distance": 3}
    assert "time" in ds.coords and ds["Fy"].dims == ("distance",)
    fields = xr.open_dataset(path, group="tests/step/fields", engine="h5netcdf")
    assert dict(fields.sizes) == {"snapshot": 1, "y_cell": 2, "x_cell": 4}
    assert fields["qz"].dims == ("snapshot", "y_cell", "x_cell")
    assert fields["x"].dims == ("snapshot", "x_cell")
    assert fields["qz"].attrs["units"] == "Pa" and "pressure" in fields["qz"].attrs["long_name"]
    assert fields["qz"].values[0, 1, 2] == 6e5
    back = treadsim.read_result(path).tests[0]
    assert_array_equal(back.fields.qz, step.fields.qz)
    assert_array_equal(back.fields.stick, step.fields.stick)


def test_export_writes_one_tidy_csv_per_test_with_units(tmp_path, compound_a_file, capsys):
    import csv

    from treadsim.cli import main

    path, result = compound_a_file
    out = tmp_path / "csv"
    assert main(["export", str(path), "--csv", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["alpha-sweep.csv", "load-sweep.csv"]
    with open(out / "load-sweep.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[:5] == ["slip_angle [rad]", "slip_ratio [1]", "camber [rad]",
                          "speed [m/s]", "load [N]"]
    assert "Fy [N]" in header and "Mz [N*m]" in header and "half_length [m]" in header
    assert len(rows) == 1 + 5 * 61
    want = {t.name: t for t in result.tests}["load-sweep"]
    fy = np.array([float(r[header.index("Fy [N]")]) for r in rows[1:]])
    assert_array_equal(fy, want.fy)                       # 17 digits: the same float64
    assert [float(r[header.index("load [N]")]) for r in rows[1:6]] == [35.0] * 5
    # an existing file is refused before anything is written; --overwrite replaces it
    capsys.readouterr()
    assert main(["export", str(path), "--csv", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    assert main(["export", str(path), "--csv", str(out), "--overwrite"]) == 0


def test_fields_of_a_sweep_lie_on_the_sweep_axis(tmp_path, compound_a_file):
    _, result = compound_a_file
    t = result.test("alpha-sweep")
    m, n_y, n_x = t.n_points, 1, 3
    x = np.tile(np.array([-1e-3, 0.0, 1e-3]), (m, 1))
    y = np.zeros((m, n_y))
    cells = np.ones((m, n_y, n_x))
    fields = ContactFields(x=x, y=y, ex=cells, ey=cells, stick=cells > 0, qz=cells,
                           vsx=cells, vsy=cells, limit=cells)
    sweep = dataclasses.replace(t, fields=fields)
    path = treadsim.write_result(dataclasses.replace(result, tests=(sweep,), references={}),
                                 tmp_path / "F.h5")
    ds = xr.open_dataset(path, group="tests/alpha-sweep/fields", engine="h5netcdf")
    assert dict(ds.sizes) == {"slip_angle": m, "y_cell": 1, "x_cell": 3}
    assert ds["ex"].dims == ("slip_angle", "y_cell", "x_cell")
    assert ds["x"].attrs["units"] == "m"


def test_export_sidecars_read_back_as_the_measured_curve_of_the_sweep(tmp_path, compound_a_file,
                                                                      capsys, caplog):
    """``--sidecars``: the alpha sweep's CSV reads back (read_curve) as the very float64
    curve of the result, with the scenario's load (65 N), speed (3.7 km/h) and machine;
    the load sweep (load x slip angle) gets no metadata file, and says so."""
    from treadsim.analysis import read_curve
    from treadsim.cli import main

    path, result = compound_a_file
    out = tmp_path / "csv"
    assert main(["export", str(path), "--csv", str(out), "--sidecars"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["alpha-sweep.csv", "alpha-sweep.toml",
                                                     "load-sweep.csv"]
    assert "no metadata file for test 'load-sweep': a sweep of load x slip_angle" in caplog.text
    with pytest.raises(treadsim.ScenarioError,
                       match=r"load-sweep.toml: metadata file not found .*--sidecars"):
        read_curve(out / "load-sweep.csv")
    curve = read_curve(out / "alpha-sweep.csv")
    want = result.test("alpha-sweep")
    assert curve.slip_kind == "slip_angle" and curve.test == "alpha-sweep"
    assert_array_equal(curve.slip, want.slip_angle)
    assert_array_equal(curve.force, want.fy)
    assert_array_equal(curve.moment, want.mz)
    assert curve.load == 65.0 and curve.speed == 3.7 / 3.6
    assert curve.compound == "lat100-compound-A" and curve.machine_kind == "lat100"
    # the metadata file is one of the files an existing copy of refuses
    (out / "alpha-sweep.csv").unlink()
    (out / "load-sweep.csv").unlink()
    assert main(["export", str(path), "--csv", str(out), "--sidecars"]) == 2
    assert "alpha-sweep.toml exists" in capsys.readouterr().err
    assert not (out / "alpha-sweep.csv").exists()


def test_export_sidecars_only_for_pure_successful_sweeps(compound_a_file):
    """A kappa sweep at 5 deg slip angle, a camber, or a test that did not succeed is not
    a measured pure sweep: no metadata file (review: a combined-slip sweep had one)."""
    from treadsim.export import sidecar_of_test
    from treadsim.result import Status

    _, result = compound_a_file
    sweep = result.test("alpha-sweep")
    assert sidecar_of_test(result, sweep)[0] is not None
    n = sweep.n_points
    camber = dataclasses.replace(sweep, camber=np.full(n, 0.01))
    assert "its camber is not 0" in sidecar_of_test(result, camber)[1]
    fixed_ratio = dataclasses.replace(sweep, slip_ratio=np.full(n, 0.05))
    assert "its slip_ratio is not 0" in sidecar_of_test(result, fixed_ratio)[1]
    free = dataclasses.replace(sweep, slip_ratio=np.linspace(0.0, 1e-3, n))  # solved
    assert sidecar_of_test(result, free)[0] is not None
    kappa = dataclasses.replace(sweep, swept=("slip_ratio",), slip_ratio=np.linspace(-0.2, 0.2, n),
                                slip_angle=np.full(n, np.radians(5.0)))
    assert "its slip_angle is not 0" in sidecar_of_test(result, kappa)[1]
    failed = dataclasses.replace(sweep, status=Status.FAILED)
    assert sidecar_of_test(result, failed)[1] == "its status is failed, not success"
