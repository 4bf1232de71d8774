"""The whole run path: scenario file -> solve -> HDF5 -> read back, plus the CLI.

Every expected value here comes from the scenario files themselves, from the brush-model
formulas written out by hand below, or from the HDF5 contract in ``treadsim.hdf5``;
none is copied from the code's own output.
"""

import hashlib
import math
import os
import stat
import tomllib
from datetime import datetime
from pathlib import Path

import h5py
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import treadsim
import treadsim.hdf5
from treadsim.cli import main
from treadsim.solvers import METHODS

SCENARIOS = Path(__file__).parents[2] / "scenarios"
SCENARIO_FILES = sorted(SCENARIOS.glob("*.toml"))
COMPOUND_A = SCENARIOS / "lat100_compound_A.toml"
PASSENGER = SCENARIOS / "passenger_tire_flat.toml"

# The contract of every test group: dataset name -> units attribute.
UNITS = {"slip_angle": "rad", "slip_ratio": "1", "camber": "rad", "speed": "m/s",
         "load": "N", "Fx": "N", "Fy": "N", "Fz": "N", "Mz": "N*m", "pneumatic_trail": "m",
         "stationary_fraction": "1"}
INPUT_NAMES = ("speed", "load", "slip_angle", "slip_ratio", "camber")
ARRAYS = ("slip_angle", "slip_ratio", "camber", "speed", "load", "fx", "fy", "fz", "mz",
          "pneumatic_trail", "stationary_fraction", "frictional_power", "passes",
          "converged", "distance", "time")
FIELDS = ("x", "y", "ex", "ey", "stick", "qz", "vsx", "vsy", "limit")

# Compound A (lat100_compound_A.toml), SI.
KB = 7.6e6         # N/m^2, "7.6 N/mm^2"
A_REF = 3.7e-3     # m, half length at the reference load
FZ_REF = 65.0      # N
MU = 1.2
LOADS = (35.0, 55.0, 75.0, 95.0, 115.0)


def read_text(path: Path) -> str:
    return path.read_bytes().decode("utf-8")


def solved(path: Path, method: str | None = None) -> treadsim.Result:
    return treadsim.solve(treadsim.load_scenario(path), method=method)


def expected_tests(path: Path) -> dict[str, tuple[set[str], int]]:
    """From the TOML alone: test name -> (inputs swept, number of points)."""
    out = {}
    doc = tomllib.loads(read_text(path))
    for t in doc["test"]:
        swept, n = set(), 1
        if t.get("kind") == "transient":
            # one point per step of one cell, dx = 2a / nx (a fixed half length)
            from treadsim.units import LENGTH, to_si
            a = to_si(doc["contact"]["half_length"], LENGTH)
            dist = to_si(t["distance"], LENGTH)
            out[t["name"]] = (set(), math.ceil(dist / (2 * a / doc["grid"]["nx"]) - 1e-9))
            continue
        for key in INPUT_NAMES:
            v = t.get(key)
            if isinstance(v, dict):            # { start, stop, num }
                swept.add(key)
                n *= v["num"]
            elif isinstance(v, list) and len(v) > 1:
                swept.add(key)
                n *= len(v)
        out[t["name"]] = (swept, n)
    return out


def assert_same_result(got: treadsim.Result, want: treadsim.Result) -> None:
    for attr in ("success", "status", "message", "scenario_name", "scenario_text",
                 "scenario_sha256", "treadsim_version", "created"):
        assert getattr(got, attr) == getattr(want, attr), attr
    assert [t.name for t in got.tests] == [t.name for t in want.tests]
    for g, w in zip(got.tests, want.tests, strict=True):
        for attr in ("kind", "method", "swept", "status", "message"):
            assert getattr(g, attr) == getattr(w, attr), (g.name, attr)
        for attr in ARRAYS:
            gv, wv = getattr(g, attr), getattr(w, attr)
            if wv is None:
                assert gv is None, (g.name, attr)
            else:
                assert_array_equal(gv, wv, err_msg=f"{g.name}.{attr}")
                assert np.asarray(gv).dtype == np.asarray(wv).dtype, (g.name, attr)
        assert (g.fields is None) == (w.fields is None), g.name
        if w.fields is not None:
            for attr in FIELDS:
                assert_array_equal(getattr(g.fields, attr), getattr(w.fields, attr),
                                   err_msg=f"{g.name}.fields.{attr}")


# --------------------------------------------------------------------------- 1. every file


def test_scenarios_are_shipped():
    names = {p.name for p in SCENARIO_FILES}
    assert {"lat100_compound_A.toml", "passenger_tire_flat.toml"} <= names


@pytest.mark.slow
@pytest.mark.parametrize("path", SCENARIO_FILES, ids=lambda p: p.stem)
def test_every_scenario_runs_writes_and_reads_back(path, tmp_path):
    text = read_text(path)
    result = solved(path)
    assert result.success and result.status == "success"
    expected = expected_tests(path)
    assert [t.name for t in result.tests] == list(expected)
    for t in result.tests:
        assert set(t.swept) == expected[t.name][0], t.name
        assert t.n_points == expected[t.name][1], t.name

    out = treadsim.write_result(result, tmp_path / "out.h5")
    assert out == tmp_path / "out.h5"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.h5"]   # no temp left

    assert_same_result(treadsim.read_result(out), result)

    with h5py.File(out, "r") as f:
        a = f.attrs
        assert a["treadsim_version"] == treadsim.__version__
        assert a["scenario"] == text
        assert a["scenario_sha256"] == hashlib.sha256(text.encode("utf-8")).hexdigest()
        datetime.fromisoformat(a["created"])
        assert a["status"] == "success"
        assert set(f["tests"]) == set(expected)
        for name, (swept, n_points) in expected.items():
            g = f["tests"][name]
            assert set(filter(None, g.attrs["swept"].split(","))) == swept
            mem = result.test(name)
            for ds_name, unit in UNITS.items():
                assert ds_name in g, (name, ds_name)
                ds = g[ds_name]
                assert ds.attrs["units"] == unit, (name, ds_name)
                assert ds.shape == (n_points,), (name, ds_name)
            for ds_name, attr in (("Fx", "fx"), ("Fy", "fy"), ("Fz", "fz"), ("Mz", "mz"),
                                  ("pneumatic_trail", "pneumatic_trail"),
                                  ("slip_angle", "slip_angle"), ("load", "load")):
                assert_array_equal(g[ds_name][()], getattr(mem, attr), err_msg=ds_name)
            # format 3 (issue 16.4): one axis per test, a dimension scale; the inputs of a
            # grid of two or more are coordinates along "point" (xarray: one dimension)
            scales = set(g["Fy"].dims[0].keys())
            coordinates = set(g["Fy"].attrs.get("coordinates", "").split())
            assert len(scales) == 1 and swept <= scales | coordinates, (name, scales)
            if len(swept) > 1:
                assert scales == {"point"} and coordinates == swept, (name, coordinates)


def test_two_sweeps_are_one_point_axis_with_both_inputs_as_coordinates(tmp_path):
    """Format 3 (issue 16.4; format 2 attached both inputs as scales of the one axis,
    which xarray read as two dimensions of 305)."""
    out = treadsim.write_result(solved(COMPOUND_A), tmp_path / "A.h5")
    with h5py.File(out, "r") as f:
        g = f["tests/load-sweep"]
        assert g.attrs["swept"] == "load,slip_angle"
        for ds_name in ("Fy", "Fx", "Mz", "Fz"):
            assert set(g[ds_name].dims[0].keys()) == {"point"}, ds_name
            assert set(g[ds_name].attrs["coordinates"].split()) == {"load", "slip_angle"}
        assert g["point"].is_scale and not g["load"].is_scale
        assert not g["slip_angle"].is_scale
        assert_array_equal(g["point"][()], np.arange(5 * 61))
        assert set(f["tests/alpha-sweep/Fy"].dims[0].keys()) == {"slip_angle"}


# --------------------------------------------------------------------------- 2. physics


def brush_by_hand(alpha: float, fz: float, a: float) -> tuple[float, float, float]:
    """(F_y, M_z, t_p) of the parabolic-pressure brush before full sliding (NOTES)."""
    theta = 2.0 * KB * a**2 / (3.0 * MU * fz)
    s = math.tan(alpha)
    u = theta * s
    assert 0.0 < u < 1.0          # not fully sliding: the polynomial branch applies
    fy = 3.0 * MU * fz * theta * s * (1.0 - u + u**2 / 3.0)
    mz = -MU * fz * a * u * (1.0 - u) ** 3
    return fy, mz, -mz / fy


@pytest.fixture(scope="module")
def compound_a_file(tmp_path_factory):
    """Compound A solved with the closed form: its numbers can be checked by hand."""
    return treadsim.write_result(solved(COMPOUND_A, method="closed-form"),
                                 tmp_path_factory.mktemp("A") / "A.h5")


def test_alpha_sweep_matches_hand_formula_at_10_deg(compound_a_file):
    with h5py.File(compound_a_file, "r") as f:
        g = f["tests/alpha-sweep"]
        alpha = g["slip_angle"][()]
        fy, mz, tp = g["Fy"][()], g["Mz"][()], g["pneumatic_trail"][()]
    assert alpha.shape == (121,)
    i = int(np.argmin(np.abs(alpha - math.radians(10.0))))
    assert i == 20                               # 0..60 deg in 0.5 deg steps
    assert alpha[i] == pytest.approx(math.radians(10.0), rel=1e-12)
    want_fy, want_mz, want_tp = brush_by_hand(math.radians(10.0), FZ_REF, A_REF)
    # by hand: theta = 0.88926, u = 0.15680, F_y = 31.24 N, M_z = -0.02713 N m, t_p = 0.868 mm
    assert want_fy == pytest.approx(31.24, abs=0.01)
    assert fy[i] == pytest.approx(want_fy, rel=1e-10)
    assert mz[i] == pytest.approx(want_mz, rel=1e-10)
    assert tp[i] == pytest.approx(want_tp, rel=1e-10)


def test_alpha_sweep_trail_nan_free_rolling_and_load(compound_a_file):
    with h5py.File(compound_a_file, "r") as f:
        g = f["tests/alpha-sweep"]
        alpha, fx, fy = g["slip_angle"][()], g["Fx"][()], g["Fy"][()]
        fz, load, tp = g["Fz"][()], g["load"][()], g["pneumatic_trail"][()]
    assert alpha[0] == 0.0 and fy[0] == 0.0
    assert np.all(fy[1:] > 0.0)                  # positive alpha gives F_y > 0
    assert_array_equal(np.isnan(tp), fy == 0.0)
    assert np.all(fx == 0.0)                     # free rolling on the LAT100
    assert_array_equal(fz, load)
    assert np.all(load == FZ_REF)


# --------------------------------------------------------------------------- 3. flat grid


def test_load_sweep_is_stored_flat(compound_a_file):
    with h5py.File(compound_a_file, "r") as f:
        g = f["tests/load-sweep"]
        data = {k: g[k][()] for k in UNITS}
    n = 5 * 61
    for k, v in data.items():
        assert v.shape == (n,), k
    load, alpha = data["load"], data["slip_angle"]
    for fz in LOADS:
        assert np.count_nonzero(load == fz) == 61, fz
    # first swept input (load) varies slowest: 61 x 35 N, then 61 x 55 N, ...
    assert_array_equal(load, np.repeat(LOADS, 61))
    grid = alpha.reshape(5, 61)
    for row in grid:
        assert_array_equal(row, grid[0])        # the same 61 slip angles for each load
    assert_allclose(grid[0], np.radians(np.linspace(0.0, 60.0, 61)), rtol=1e-12, atol=0.0)
    assert np.all(data["speed"] == data["speed"][0])
    assert data["speed"][0] == pytest.approx(3.7 / 3.6, rel=1e-12)
    assert np.all(data["camber"] == 0.0)
    assert np.all(data["slip_ratio"] == 0.0)
    assert_array_equal(data["Fz"], load)


# --------------------------------------------------------------------------- 4. load scaling


def test_load_sweep_force_over_load_is_load_independent(compound_a_file):
    """a = a0 sqrt(Fz / F0) gives theta = 2 kb a0^2 / (3 mu F0): the same for every load,
    so F_y / F_z = mu (1 - (1 - theta tan alpha)^3) depends on alpha only."""
    with h5py.File(compound_a_file, "r") as f:
        g = f["tests/load-sweep"]
        ratio = (g["Fy"][()] / g["Fz"][()]).reshape(5, 61)
        alpha = g["slip_angle"][()].reshape(5, 61)
    for row in ratio[1:]:
        assert_allclose(row, ratio[0], rtol=1e-12, atol=0.0)
    # and the shared curve is the hand formula at the reference load
    theta = 2.0 * KB * A_REF**2 / (3.0 * MU * FZ_REF)
    u = np.minimum(theta * np.tan(alpha[0]), 1.0)
    assert_allclose(ratio[0], MU * (1.0 - (1.0 - u) ** 3), rtol=1e-12, atol=1e-15)
    assert ratio[0][-1] == pytest.approx(MU, rel=1e-12)   # 60 deg: fully sliding


# --------------------------------------------------------------------------- 5. facts carried


def test_result_carries_half_length_machine_and_resolved_values():
    """From the file: compound A on the LAT100, a = 3.7 mm sqrt(F_z / 65 N), b = 9 mm,
    nx = 100, slip angles 0..60 deg in 0.5 deg steps; a rigid carcass has no stiffness."""
    result = solved(COMPOUND_A, method="closed-form")
    assert result.machine_kind == "lat100"
    sweep = result.test("load-sweep")
    assert_allclose(sweep.half_length, A_REF * np.sqrt(sweep.load / FZ_REF), rtol=1e-12)
    assert sweep.carcass_cx is None and sweep.carcass_cy is None and sweep.carcass_cpsi is None
    r = result.resolved
    assert r["contact.half_width"] == pytest.approx(9e-3, rel=1e-12)
    assert r["tread.kb"] == pytest.approx(KB, rel=1e-12)
    assert r["grid.nx"] == 100 and r["machine.kind"] == "lat100"
    assert r["test[0].slip_angle[2]"] == pytest.approx(math.radians(1.0), rel=1e-12)
    assert r["test[1].load[4]"] == pytest.approx(115.0, rel=1e-12)
    assert not any(k.startswith("source_") for k in r)
    assert all(isinstance(v, float | int | str | bool) for v in r.values())
    assert all(v is not None for v in r.values())


def test_elastic_result_carries_the_carcass_stiffnesses_used():
    """Grosch-wheel estimate of compound A by hand (as for `treadsim check`): G = 7.6 MPa,
    W = 19 mm, h = 23.5 mm, L = 2a + h: c_x = c_y = G W L / h,
    c_psi = G (W L^3 + L W^3) / (12 h), at every point of both tests."""
    text = read_text(SCENARIOS / "lat100_compound_A_elastic.toml")
    text = text.replace("nx = 100", "nx = 20").replace("ny = 10", "ny = 2")
    text = text.replace("num = 121", "num = 3")
    result = treadsim.solve(treadsim.loads_scenario(text))
    g, w, h = 7.6e6, 0.019, 0.0235
    length = 2 * 3.7e-3 + h
    c_y, c_psi = g * w * length / h, g * (w * length**3 + length * w**3) / (12 * h)
    for t in result.tests:
        assert_allclose(t.half_length, 3.7e-3, rtol=1e-12)
        assert_allclose(t.carcass_cx, c_y, rtol=1e-12)
        assert_allclose(t.carcass_cy, c_y, rtol=1e-12)
        assert_allclose(t.carcass_cpsi, c_psi, rtol=1e-12)
        assert t.carcass_cy.shape == (t.n_points,)


def test_reference_true_gives_the_closed_form_of_each_steady_test():
    """The overlay curves are the closed-form method's own results, test by test."""
    scenario = treadsim.load_scenario(COMPOUND_A)
    closed = treadsim.solve(scenario, method="closed-form")
    with_ref = treadsim.solve(scenario, method="closed-form", reference=True)
    assert closed.references == {}
    assert set(with_ref.references) == {t.name for t in closed.tests}
    for t in closed.tests:
        assert_array_equal(with_ref.references[t.name].fy, t.fy)
        assert_array_equal(with_ref.references[t.name].mz, t.mz)


def test_method_check_is_apart_from_reading_and_located():
    """Reading does not ask the method; checking it (or solving) gives the same located
    line as the package's load_scenario, which does both."""
    from treadsim.scenario import loads_scenario as read_only
    text = read_text(COMPOUND_A).replace('solver = "bristle"', 'solver = "closed-form"', 1)
    text = text.replace('law = "coulomb"', 'law = "treadsim"', 1).replace(
        "mu = 1.2", 'mu0 = 1.2\na_mu = "0.1 s/m"', 1)
    line = text.splitlines().index('law = "treadsim"') + 1
    want = (f"A.toml:{line}: friction.law = 'treadsim' cannot be honoured by solver "
            "'closed-form' (it needs a constant mu, 'coulomb'); use solver = \"bristle\"")
    scenario = read_only(text, source="A.toml")
    for refuse in (lambda: treadsim.check_scenario(scenario), lambda: treadsim.solve(scenario),
                   lambda: treadsim.loads_scenario(text, source="A.toml")):
        with pytest.raises(treadsim.ScenarioError) as info:
            refuse()
        assert str(info.value) == want
    with pytest.raises(treadsim.ScenarioError, match="must be one of 'bristle', 'closed-form'"):
        treadsim.check_scenario(read_only(text.replace('"closed-form"', '"fem"', 1)))


# --------------------------------------------------------------------------- 6. atomic write


def test_failed_write_leaves_no_file(tmp_path, monkeypatch):
    result = solved(COMPOUND_A)

    def broken(*args, **kwargs):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(treadsim.hdf5, "_write_test", broken)
    with pytest.raises(RuntimeError, match="disk on fire"):
        treadsim.write_result(result, tmp_path / "A.h5")
    assert list(tmp_path.iterdir()) == []


def test_failed_overwrite_keeps_old_file(tmp_path, monkeypatch):
    target = treadsim.write_result(solved(COMPOUND_A), tmp_path / "A.h5")
    old = target.read_bytes()

    def broken(*args, **kwargs):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(treadsim.hdf5, "_write_test", broken)
    with pytest.raises(RuntimeError):
        treadsim.write_result(solved(PASSENGER), target, overwrite=True)
    assert target.read_bytes() == old
    assert [p.name for p in tmp_path.iterdir()] == ["A.h5"]


def test_existing_file_needs_overwrite(tmp_path):
    target = treadsim.write_result(solved(COMPOUND_A), tmp_path / "A.h5")
    old = target.read_bytes()
    passenger = solved(PASSENGER)
    with pytest.raises(FileExistsError):
        treadsim.write_result(passenger, target)
    assert target.read_bytes() == old
    treadsim.write_result(passenger, target, overwrite=True)
    assert target.read_bytes() != old
    back = treadsim.read_result(target)
    assert back.scenario_name == "passenger-tire-flat"
    assert back.scenario_text == read_text(PASSENGER)
    assert [p.name for p in tmp_path.iterdir()] == ["A.h5"]


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_files_get_the_permissions_of_the_umask(tmp_path, umask, mode):
    # as a file opened for writing would: 0o666 without the umask's bits (a results file
    # readable by the owner alone was what a temporary file's 0o600 gave it)
    from treadsim.output_paths import publish_bytes

    before = os.umask(umask)
    try:
        new = publish_bytes(b"x", tmp_path / "new.bin", overwrite=False)
        replaced = publish_bytes(b"y", new, overwrite=True)
        result = treadsim.write_result(solved(COMPOUND_A), tmp_path / "A.h5")
    finally:
        os.umask(before)
    for path in (new, replaced, result):
        assert stat.S_IMODE(path.stat().st_mode) == mode, path


def test_a_replaced_file_keeps_its_permissions(tmp_path):
    # as writing over it with open would: a results file the user restricted stays so
    from treadsim.output_paths import publish_bytes

    target = publish_bytes(b"x", tmp_path / "own.bin", overwrite=False)
    for mode in (0o600, 0o640, 0o444):
        target.chmod(mode)
        publish_bytes(b"y", target, overwrite=True)
        assert stat.S_IMODE(target.stat().st_mode) == mode and target.read_bytes() == b"y"


# --------------------------------------------------------------------------- 7. Ctrl-C


def interrupt_second_test(monkeypatch) -> list[str]:
    """Make the passenger tire's method run its first test, then raise KeyboardInterrupt."""
    method = METHODS[treadsim.load_scenario(PASSENGER).scenario.solver]
    original = method.solve_test
    calls: list[str] = []

    def solve_test(self, scenario, test, progress=None):
        calls.append(test.name)
        if len(calls) >= 2:
            raise KeyboardInterrupt
        return original(self, scenario, test, progress)

    monkeypatch.setattr(method, "solve_test", solve_test)
    return calls


def test_ctrl_c_keeps_completed_tests(tmp_path, monkeypatch):
    calls = interrupt_second_test(monkeypatch)
    result = solved(PASSENGER)
    assert calls == ["alpha-sweep", "kappa-sweep"]
    assert result.status == "interrupted"
    assert result.success is False
    assert [t.name for t in result.tests] == ["alpha-sweep"]
    assert result.tests[0].n_points == 121
    assert "kappa-sweep" in result.message

    out = treadsim.write_result(result, tmp_path / "P.h5")
    with h5py.File(out, "r") as f:
        assert f.attrs["status"] == "interrupted"
        assert list(f["tests"]) == ["alpha-sweep"]
    back = treadsim.read_result(out)
    assert back.status == "interrupted" and back.success is False


def test_ctrl_c_via_cli_exits_1_and_saves(tmp_path, monkeypatch, capsys):
    calls = interrupt_second_test(monkeypatch)
    out = tmp_path / "P.h5"
    assert main(["run", str(PASSENGER), "-o", str(out), "--no-plots"]) == 1
    assert calls == ["alpha-sweep", "kappa-sweep"]
    assert out.exists()
    with h5py.File(out, "r") as f:
        assert f.attrs["status"] == "interrupted"
        assert list(f["tests"]) == ["alpha-sweep"]
    assert not (tmp_path / "P_plots").exists()
    assert "interrupted" in capsys.readouterr().err


# --------------------------------------------------------------------------- 8. CLI


PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def pngs(folder: Path) -> set[str]:
    found = sorted(folder.glob("*.png"))
    for p in found:
        assert p.read_bytes()[:8] == PNG_MAGIC, p
    return {p.name for p in found}


@pytest.mark.slow
def test_cli_run_then_plot(tmp_path):
    out = tmp_path / "A.h5"
    assert main(["run", str(COMPOUND_A), "-o", str(out)]) == 0
    assert out.exists()
    with h5py.File(out, "r") as f:
        assert f.attrs["status"] == "success"
        assert f.attrs["scenario"] == read_text(COMPOUND_A)
    written = pngs(tmp_path / "A_plots")
    assert "alpha-sweep_forces.png" in written
    assert "load-sweep_forces.png" in written

    replot = tmp_path / "replot"
    assert main(["plot", str(out), "-o", str(replot)]) == 0
    again = pngs(replot)
    assert "alpha-sweep_forces.png" in again
    assert again == written


def test_cli_check_prints_si(capsys):
    assert main(["check", str(COMPOUND_A)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "tread.kb = 7.6e+06 N/m^2" in lines


def test_cli_check_prints_the_estimated_carcass(capsys):
    """Grosch-wheel estimate of compound A by hand: G = 7.6 MPa, W = 19 mm,
    h = 41 - 17.5 = 23.5 mm, L = 2a + h = 30.9 mm: c_y = G W L / h,
    c_psi = G (W L^3 + L W^3) / (12 h)."""
    assert main(["check", str(SCENARIOS / "lat100_compound_A_elastic.toml")]) == 0
    out = capsys.readouterr().out
    g, w, h = 7.6e6, 0.019, 0.0235
    length = 2 * 3.7e-3 + h
    c_y, c_psi = g * w * length / h, g * (w * length**3 + length * w**3) / (12 * h)
    assert f"c_y = {c_y:.6g} N/m" in out and f"c_psi = {c_psi:.6g} N*m/rad" in out


def test_cli_plot_missing_file(tmp_path, capsys):
    missing = tmp_path / "missing.h5"
    assert main(["plot", str(missing)]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "missing.h5" in lines[0]
    assert "Traceback" not in err
    assert not missing.exists()


def test_file_created_during_the_write_is_not_replaced(tmp_path, monkeypatch):
    """Another process creates the target after the existence check: it is kept."""
    target = tmp_path / "A.h5"
    real = treadsim.hdf5._write_root

    def meanwhile(f, r):
        target.write_bytes(b"someone else's results")
        real(f, r)

    monkeypatch.setattr(treadsim.hdf5, "_write_root", meanwhile)
    with pytest.raises(FileExistsError):
        treadsim.write_result(solved(COMPOUND_A), target)
    assert target.read_bytes() == b"someone else's results"
    assert [p.name for p in tmp_path.iterdir()] == ["A.h5"]


def test_the_scenario_file_is_never_the_output(tmp_path, capsys, monkeypatch):
    # -o naming the scenario itself (even with --overwrite) would replace it with HDF5
    scenario = tmp_path / "s.toml"
    scenario.write_text(read_text(COMPOUND_A))
    monkeypatch.chdir(tmp_path)
    for output in ("s.toml", str(scenario), "./s.toml"):
        assert main(["run", "s.toml", "-o", output, "--overwrite", "--no-plots"]) == 2
        assert capsys.readouterr().err.strip() == (
            f"treadsim: output {Path(output)} is the scenario file itself; give another -o")
    assert scenario.read_text() == read_text(COMPOUND_A)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_plots_and_no_plots_together_are_refused(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["run", str(COMPOUND_A), "--plots", "p", "--no-plots"])
    assert stop.value.code == 2
    assert "not allowed with argument --plots" in capsys.readouterr().err


def test_unwritable_output_is_bad_input(tmp_path, capsys):
    """An output path under a regular file cannot be created: exit 2, one line."""
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    assert main(["run", str(COMPOUND_A), "-o", str(blocker / "out.h5"), "--no-plots",
                 "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("treadsim: ") and "\n" not in err and "internal error" not in err
    assert "a_file" in err


def test_a_results_name_that_is_not_h5_is_written_as_hdf5_with_a_warning(tmp_path, caplog):
    """`-o results.csv` wrote an HDF5 file silently (new-user trial)."""
    import logging

    out = tmp_path / "results.csv"
    with caplog.at_level(logging.WARNING):
        assert main(["run", str(COMPOUND_A), "-o", str(out), "--no-plots",
                     "--no-progress"]) == 0
    assert h5py.is_hdf5(out)
    assert f"-o {out}: the results file is HDF5 whatever its name" in caplog.text
    assert "treadsim export" in caplog.text
