"""The analysis commands: treadsim fit, characterize and compare (via treadsim.cli.main)."""

import csv
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import h5py
import numpy as np
import pytest

import treadsim
from treadsim import units as u
from treadsim.analysis import fit_scenario, read_curve
from treadsim.cli import main

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "examples" / "data"
SCEN = ROOT / "scenarios"
LAT_A = str(DATA / "lat100_A_alpha.csv")


def _rows(path):
    with open(path, newline="", encoding="utf-8") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].startswith("#")]
    header = [c.split("[", 1)[0].strip() for c in rows[0]]
    return [dict(zip(header, (c.strip() for c in r), strict=True)) for r in rows[1:]]


def _one_line_error(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("treadsim: ")
    return err[0]


# --------------------------------------------------------------------------- fit


@pytest.mark.slow
def test_fit_writes_a_scenario_that_runs_and_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "fitted.toml"
    argv = ["fit", "--scenario", str(SCEN / "lat100_compound_A.toml"), "--data", LAT_A,
            "--test", "alpha-sweep", "--params", "tread.kb,friction.mu", "-o", str(out),
            "--plots", str(tmp_path / "plots")]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "tread.kb" in text and "friction.mu" in text and "residual RMS" in text
    assert (tmp_path / "plots" / "fitted_fit.png").stat().st_size > 0
    # the same values as the Python API, to the 6 digits written
    api = fit_scenario(SCEN / "lat100_compound_A.toml", read_curve(LAT_A), "alpha-sweep",
                       ["tread.kb", "friction.mu"])
    data = tomllib.loads(out.read_text())
    assert u.to_si(data["tread"]["kb"], u.STIFFNESS_PER_LENGTH) == pytest.approx(
        api.param("tread.kb").si_value, rel=1e-5)
    assert data["friction"]["mu"] == pytest.approx(api.param("friction.mu").value, rel=1e-5)
    assert f"tread.kb    = {api.param('tread.kb').text()}" in text
    result = treadsim.solve(treadsim.load_scenario(out))
    assert result.success
    # refuses an existing output: exit 2, one line
    assert main(argv) == 2
    assert "exists; use --overwrite" in _one_line_error(capsys)
    assert main([*argv, "--overwrite"]) == 0


def test_fit_bad_input_is_one_line_with_exit_2(tmp_path, capsys):
    base = ["fit", "--scenario", str(SCEN / "lat100_compound_A.toml"), "--data", LAT_A,
            "-o", str(tmp_path / "f.toml")]
    assert main([*base, "--test", "alpha-sweep", "--params", "friction.mu_statc"]) == 2
    assert "friction.mu_statc is not in the base scenario" in _one_line_error(capsys)
    assert main([*base, "--test", "nope", "--params", "friction.mu"]) == 2
    assert "has no test 'nope'" in _one_line_error(capsys)
    assert main([*base, "--test", "alpha-sweep", "--params", "friction.mu",
                 "--grid", "30"]) == 2
    assert "--grid must be NX,NY" in _one_line_error(capsys)
    assert main([*base, "--test", "alpha-sweep", "--params", "friction.mu", "--method",
                 "bristle", "--grid", "1,1"]) == 2     # grid.nx >= 2: not a rejected trial
    assert "--grid needs NX >= 2 and NY >= 1" in _one_line_error(capsys)
    assert main(["fit", "--scenario", str(tmp_path / "missing.toml"), "--data", LAT_A,
                 "--test", "x", "--params", "friction.mu", "-o", str(tmp_path / "g.toml")]) == 2
    assert "scenario file not found" in _one_line_error(capsys)
    assert not (tmp_path / "f.toml").exists()


# --------------------------------------------------------------------------- characterize


@pytest.fixture(scope="module")
def closed_form_results(tmp_path_factory):
    """Compound A on the LAT100 and the passenger tire, closed form, as results files."""
    folder = tmp_path_factory.mktemp("results")
    paths = {}
    for stem in ("lat100_compound_A", "lat100_compound_E", "passenger_tire_flat"):
        text = (SCEN / f"{stem}.toml").read_text().replace('solver = "bristle"',
                                                           'solver = "closed-form"')
        result = treadsim.solve(treadsim.loads_scenario(text))
        paths[stem] = folder / f"{stem}.h5"
        treadsim.write_result(result, paths[stem])
    return paths


@pytest.mark.slow
def test_characterize_csv_curves_and_results(tmp_path, capsys, closed_form_results):
    out = tmp_path / "lab.csv"
    files = [str(DATA / f"lat100_{c}_alpha.csv") for c in "ABCE"]
    assert main(["characterize", *files, "-o", str(out), "--plots", str(tmp_path / "p"),
                 "--sliding-tolerance", "0.05"]) == 0
    rows = _rows(out)
    assert [r["compound"] for r in rows] == list("ABCE")
    assert all(r["slip"] == "slip_angle" and r["load"] == "65" for r in rows)
    assert float(rows[0]["speed"]) == pytest.approx(3.7)
    assert len(list((tmp_path / "p").glob("*.png"))) == 4
    # noise-free closed form: beyond full sliding F = mu F_z = 78 N exactly
    h5 = tmp_path / "h5.csv"
    assert main(["characterize", str(closed_form_results["lat100_compound_A"]),
                 "--test", "alpha-sweep", "-o", str(h5), "--no-magic-formula"]) == 0
    (row,) = _rows(h5)
    assert row["compound"] == "lat100-compound-A" and row["machine"] == "lat100"
    assert float(row["peak_force"]) == pytest.approx(1.2 * 65, rel=1e-12)
    assert float(row["final_force"]) == pytest.approx(1.2 * 65, rel=1e-12)
    assert row["mf_B"] == ""                                  # --no-magic-formula
    # without --test: every test that sweeps one slip input (the load sweep is a grid)
    capsys.readouterr()
    assert main(["characterize", str(closed_form_results["passenger_tire_flat"])]) == 0
    printed = capsys.readouterr().out
    assert "[alpha-sweep]" in printed and "[kappa-sweep]" in printed
    assert main(["characterize", *files, "-o", str(out)]) == 2
    assert "exists" in _one_line_error(capsys)
    assert main(["characterize", LAT_A, "--test", "x"]) == 2
    assert "--test applies to results files" in _one_line_error(capsys)


# --------------------------------------------------------------------------- compare


@pytest.mark.slow
def test_compare_alpha_kappa_from_results(tmp_path, capsys, closed_form_results):
    h5 = closed_form_results["passenger_tire_flat"]
    out = tmp_path / "mod.csv"
    assert main(["compare", "--alpha", f"{h5}:alpha-sweep", "--kappa", f"{h5}:kappa-sweep",
                 "-o", str(out), "--plots", str(tmp_path / "p"), "--points", "41"]) == 0
    rows = _rows(out)
    sigma = np.array([float(r["sigma"]) for r in rows])
    assert sigma.size == 41 and sigma[0] == 0.0
    # common range: alpha to tan(15 deg) = 0.268, kappa to 0.5 / 1.5 = 0.333
    assert sigma[-1] == pytest.approx(math.tan(math.radians(15)), rel=1e-9)
    theta = 2 * 9e6 * 0.07**2 / (3 * 1.0 * 4000)            # 7.35: sliding at 0.136
    lam = np.array([float(r["stationary_alpha"]) for r in rows])
    lin = sigma < 1 / theta - 0.01      # away from the kink, lambda is linear in sigma
    np.testing.assert_allclose(lam[lin], 1 - theta * sigma[lin], atol=1e-9)
    ratio = np.array([float(r["stationary_ratio"]) for r in rows])
    np.testing.assert_allclose(ratio[lin], 1.0, rtol=1e-9)
    assert sorted(p.name for p in (tmp_path / "p").iterdir()) == [
        "modality_forces.png", "modality_ratio.png", "modality_shares.png"]
    # HDF5 output with units
    out5 = tmp_path / "mod.h5"
    assert main(["compare", "--alpha", str(h5), "--kappa", str(h5), "-o", str(out5)]) == 0
    with h5py.File(out5) as fh:
        assert fh["sigma"].attrs["units"] == "1" and fh["Fy_alpha"].attrs["units"] == "N"
        assert fh["slip_speed_kappa"].attrs["units"] == "m/s"
        # the last common slip is the alpha sweep's end, 15 deg: V sin(15 deg)
        assert fh["slip_speed_alpha"][-1] == pytest.approx(60 / 3.6 * math.sin(math.radians(15)),
                                                           rel=1e-12)


def _heated_results(path):
    """A results file of two hand-built steady tests of compound A's closed-form forces
    at 4 kN and 60 km/h, with temperatures known in the theoretical slip sigma: alpha at
    tan(alpha) = -0.2..0.2 with flash max 293.15 + 300 |sigma| and entry 293.15 +
    250 |sigma| K; kappa at kappa = sigma / (1 - sigma), sigma = -0.2..0.3, with flash max
    293.15 + 400 |sigma| and entry 293.15 + 350 |sigma| K (so 20 degC at sigma = 0)."""
    from treadsim import closed_form as cf
    from treadsim.result import Result, RunStats, Status, TestKind, TestResult

    def heated(name, alpha, kappa, sigma, swept, flash, entry):
        n = sigma.size
        fx, fy = cf.combined_forces(alpha, kappa, 9e6, 0.07, 1.0, 4000.0)
        return TestResult(
            name=name, kind=TestKind.STEADY, method="bristle", swept=swept,
            slip_angle=alpha, slip_ratio=kappa, camber=np.zeros(n),
            speed=np.full(n, 60 / 3.6), load=np.full(n, 4000.0), fx=fx, fy=fy,
            fz=np.full(n, 4000.0), mz=np.zeros(n), pneumatic_trail=np.zeros(n),
            stationary_fraction=np.ones(n), frictional_power=np.zeros(n),
            passes=np.ones(n, dtype=np.int64), converged=np.ones(n, dtype=bool),
            flash_temperature_max=293.15 + flash * np.abs(sigma),
            flash_temperature_mean=293.15 + flash * np.abs(sigma),
            bulk_temperature=293.15 + entry * np.abs(sigma),
            heat_to_rubber=np.zeros(n), heat_to_surface=np.zeros(n))

    sa = np.linspace(-0.2, 0.2, 9)
    sk = np.linspace(-0.2, 0.3, 11)
    tests = (heated("alpha-sweep", np.arctan(sa), np.zeros(sa.size), sa, ("slip_angle",),
                    300.0, 250.0),
             heated("kappa-sweep", np.zeros(sk.size), sk / (1 - sk), sk, ("slip_ratio",),
                    400.0, 350.0))
    result = Result(success=True, status=Status.SUCCESS, message="", tests=tests,
                    stats=RunStats(), scenario_name="heated", scenario_text="",
                    scenario_sha256="", treadsim_version="0", created="")
    treadsim.write_result(result, path)
    return path


def test_compare_prints_and_writes_the_temperatures_of_both_sweeps(tmp_path, capsys):
    h5 = _heated_results(tmp_path / "heated.h5")
    out = tmp_path / "heat.csv"
    assert main(["compare", "--alpha", f"{h5}:alpha-sweep", "--kappa", f"{h5}:kappa-sweep",
                 "--branch", "negative", "-o", str(out), "--points", "21",
                 "--plots", str(tmp_path / "p")]) == 0
    lines = capsys.readouterr().out.splitlines()
    head = lines[2].split()
    assert head[8:12] == ["T_a", "T_k", "Tb_a", "Tb_k"] and "temperatures degC" in lines[2]
    # rows at sigma -0.01, -0.02, -0.05, -0.1, -0.15, -0.2: flash 20 + 300 |sigma| (alpha),
    # 20 + 400 |sigma| (kappa), entry 20 + 250 |sigma| and 20 + 350 |sigma| degC
    rows = {round(float(r.split()[0]), 4): [float(v) for v in r.split()[8:12]]
            for r in lines[3:] if not r.startswith("wrote ")}
    assert rows[-0.1] == [50.0, 60.0, 45.0, 55.0]
    assert rows[-0.05] == [35.0, 40.0, 32.5, 37.5]
    assert rows[-0.2] == [80.0, 100.0, 70.0, 90.0]
    # the CSV: the same in K, with units in the header
    header = out.read_text().splitlines()[1]
    for col in ("flash_temperature_max_alpha [K]", "flash_temperature_max_kappa [K]",
                "flash_temperature_mean_alpha [K]", "bulk_temperature_alpha [K]",
                "bulk_temperature_kappa [K]"):
        assert col in header
    assert "abrasion_mass_rate" not in header                  # no [wear] in these tests
    table = _rows(out)
    sigma = np.array([float(r["sigma"]) for r in table])
    assert sigma[0] == 0.0 and sigma[-1] == pytest.approx(-0.2)
    for name, slope in (("flash_temperature_max_alpha", 300), ("flash_temperature_max_kappa",
                                                                400),
                        ("bulk_temperature_alpha", 250), ("bulk_temperature_kappa", 350)):
        np.testing.assert_allclose([float(r[name]) for r in table],
                                   293.15 + slope * np.abs(sigma), rtol=1e-6)
    assert len(list((tmp_path / "p").glob("modality_*.png"))) == 3
    # measured curves have no temperatures: the table of before, without the columns
    assert main(["compare", "--alpha", str(DATA / "tire_A_alpha.csv"), "--kappa",
                 str(DATA / "tire_A_kappa.csv")]) == 0
    printed = capsys.readouterr().out
    assert "T_a" not in printed and "degC" not in printed
    assert printed.splitlines()[2].endswith("(forces N, shares -, slip speeds km/h)")


def test_compare_measured_sweeps_and_equal_slip_speed(tmp_path, capsys):
    assert main(["compare", "--alpha", str(DATA / "tire_A_alpha.csv"), "--kappa",
                 str(DATA / "tire_A_kappa.csv"), "--lab-speed", "6.5 km/h"]) == 0
    out = capsys.readouterr().out
    assert "brush fit to the data" in out
    # 60 km/h at sigma 0.1 -> 6 km/h -> atan(6 / 6.5)
    assert f"{math.degrees(math.atan(6 / 6.5)):.2f} deg (Eq. 34)" in out
    assert main(["compare", "--slip-speed", "5.8 km/h", "--lab-speed", "6.5 km/h"]) == 0
    out = capsys.readouterr().out
    assert "alpha = 41.74 deg" in out
    assert f"{math.degrees(math.asin(5.8 / 6.5)):.2f} deg" in out


def test_compare_rankings_from_tables(tmp_path, capsys):
    (tmp_path / "lab.csv").write_text("compound, stiffness [N/rad]\nA, 210\nB, 150\nC, 160\n"
                                      "E, 90\n")
    (tmp_path / "road.csv").write_text("# tire\ncompound, stiffness [N/rad]\nA, 9e4\n"
                                       "B, 8.5e4\nC, 8.1e4\nE, 7.6e4\n")
    out = tmp_path / "rank.csv"
    assert main(["compare", "--rank", str(tmp_path / "lab.csv"), str(tmp_path / "road.csv"),
                 "--labels", "LAT100,tire", "-o", str(out), "--plots", str(tmp_path / "p")]) == 0
    rows = _rows(out)
    assert [r["compound"] for r in rows] == ["A", "C", "B", "E"]          # by LAT100 value
    assert [float(r["LAT100_rank"]) for r in rows] == [1, 2, 3, 4]
    assert [float(r["tire_rank"]) for r in rows] == [1, 3, 2, 4]
    # Spearman: d = (0, 1, 1, 0): rho = 1 - 6 * 2 / (4 * 15) = 0.8
    assert "Spearman rho = 0.800" in capsys.readouterr().out
    x, y = np.array([210, 150, 160, 90.0]), np.array([9e4, 8.5e4, 8.1e4, 7.6e4])
    r = np.sum((x - x.mean()) * (y - y.mean())) / math.sqrt(
        np.sum((x - x.mean()) ** 2) * np.sum((y - y.mean()) ** 2))
    assert f"Pearson r = {r:.4f}" in out.read_text()
    assert (tmp_path / "p" / "ranking_stiffness.png").exists()


def test_compare_bad_input_is_one_line_with_exit_2(tmp_path, capsys):
    assert main(["compare"]) == 2
    assert "nothing to compare" in _one_line_error(capsys)
    assert main(["compare", "--alpha", LAT_A]) == 2
    assert "needs both --alpha and --kappa" in _one_line_error(capsys)
    assert main(["compare", "--alpha", str(DATA / "tire_A_kappa.csv"), "--kappa",
                 str(DATA / "tire_A_kappa.csv")]) == 2
    assert "is a kappa sweep" in _one_line_error(capsys)
    assert main(["compare", "--alpha", str(tmp_path / "no.csv"), "--kappa", LAT_A]) == 2
    assert "not found" in _one_line_error(capsys)
    (tmp_path / "t.csv").write_text("compound, peak_force [N]\nA, 1\n")
    assert main(["compare", "--rank", str(tmp_path / "t.csv"), str(tmp_path / "t.csv")]) == 2
    assert "no column 'stiffness'" in _one_line_error(capsys)
    assert main(["compare", "--rank", str(tmp_path / "t.csv"), str(tmp_path / "t.csv"),
                 "--by", "peak_forc"]) == 2
    assert "no column 'peak_forc'; did you mean 'peak_force'?" in _one_line_error(capsys)
    assert main(["compare", "--slip-speed", "5.8 km", "--lab-speed", "6.5 km/h"]) == 2
    assert "--slip-speed must be a speed" in _one_line_error(capsys)


# --------------------------------------------------------------------------- review fixes


def test_characterize_reports_the_near_peak_band_and_the_brush_sliding_estimate(
        tmp_path, capsys, closed_form_results):
    # noise-free closed form, 0.5 deg steps. A: C = 208.088 N/rad, mu F_z = 78 N, full
    # sliding at atan(3 * 78 / 208.088) = 48.3544 deg; within 1 % of the peak from
    # atan((1 - 0.01^(1/3)) / theta) = 41.4204 deg. E: atan(3 * 65 / 86.49) = 66.0809 deg,
    # beyond the 60 deg sweep, and the force still rises at 60 deg.
    out = tmp_path / "cf.csv"
    assert main(["characterize", str(closed_form_results["lat100_compound_A"]),
                 str(closed_form_results["lat100_compound_E"]), "--test", "alpha-sweep",
                 "-o", str(out), "--no-magic-formula"]) == 0
    printed = capsys.readouterr().out
    line_a, line_e = printed.splitlines()[:2]
    assert "within 1 % of peak from 41.42 deg" in line_a
    assert "full sliding 48.5" in line_a and "(brush estimate, atan(3 (F_peak - F_0)/C))" in line_a
    assert "within 1 % of peak from - (still rising at the end)" in line_e
    assert "beyond the sweep's 60 deg)" in line_e
    row_a, row_e = _rows(out)
    assert float(row_a["peak_band_slip"]) == pytest.approx(41.4204, abs=0.02)
    assert float(row_a["sliding_estimate"]) == pytest.approx(48.3544, abs=0.25)
    assert row_e["peak_band_slip"] == ""                        # not reached
    assert float(row_e["sliding_estimate"]) == pytest.approx(66.0809, abs=0.5)
    assert float(row_e["slip_end"]) == pytest.approx(60.0, rel=1e-12)


def test_characterize_offset_is_that_of_the_curved_fit_by_default(tmp_path, capsys):
    # example data: A has no offset, E a +1.5 N offset (examples/data/README.md), 1 % noise
    out, line = tmp_path / "curved.csv", tmp_path / "line.csv"
    files = [str(DATA / f"lat100_{c}_alpha.csv") for c in "AE"]
    assert main(["characterize", *files, "-o", str(out), "--no-magic-formula"]) == 0
    assert main(["characterize", *files, "-o", str(line), "--no-magic-formula",
                 "--stiffness-fit", "line"]) == 0
    a, e = _rows(out)
    for row, true in ((a, 0.0), (e, 1.5)):                     # within 2 standard errors
        assert abs(float(row["offset"]) - true) < 2 * float(row["offset_stderr"])
    # the line through a one-sided window mistakes the curvature for an offset
    a_line = _rows(line)[0]
    assert float(a_line["offset"]) > 3 * float(a_line["offset_stderr"])


def test_compare_prints_no_negative_zero(capsys):
    assert main(["compare", "--alpha", str(DATA / "tire_A_alpha.csv"), "--kappa",
                 str(DATA / "tire_A_kappa.csv"), "--branch", "negative"]) == 0
    out = capsys.readouterr().out
    # braking: from 0 to the alpha sweep's end, -tan(15 deg) = -0.2679
    assert "common theoretical slip 0 .. -0.2679 (101 points)" in out
    assert "-0 " not in out and "-0.0000 " not in out


def _start_closed_stdout(argv, err_path):
    """Start treadsim with its stdout a pipe closed at once (like `| head -0`), unbuffered,
    its stderr into the file ``err_path``."""
    code = f"import sys; from treadsim.cli import main; sys.exit(main({argv!r}))"
    with open(err_path, "wb") as err:
        proc = subprocess.Popen([sys.executable, "-u", "-c", code], stdout=subprocess.PIPE,
                                stderr=err, cwd=ROOT)
    proc.stdout.close()
    return proc


def _closed_stdout_err(proc, err_path):
    """The stderr of the child started by :func:`_start_closed_stdout`, once it has ended."""
    proc.wait(timeout=120)
    return err_path.read_text()


@pytest.mark.slow
def test_a_closed_stdout_loses_no_output_file(tmp_path):
    """Four commands, each with its stdout closed. They are independent (separate outputs)
    and run side by side, for the wall time (each is mostly start-up)."""
    (tmp_path / "x.csv").write_text("compound, stiffness [N/rad]\nA, 3\nB, 2\nC, 1\n")
    commands = {
        "compare": ["compare", "--alpha", str(DATA / "tire_A_alpha.csv"), "--kappa",
                    str(DATA / "tire_A_kappa.csv"), "-o", str(tmp_path / "m.h5"),
                    "--branch", "negative", "--plots", str(tmp_path / "p")],
        "characterize": ["characterize", LAT_A, "-o", str(tmp_path / "c.csv"),
                         "--plots", str(tmp_path / "c")],
        "rank": ["compare", "--rank", str(tmp_path / "x.csv"), str(tmp_path / "x.csv"),
                 "-o", str(tmp_path / "r.csv"), "--plots", str(tmp_path / "r")],
        "fit": ["fit", "--scenario", str(SCEN / "lat100_compound_A.toml"), "--data",
                LAT_A, "--test", "alpha-sweep", "--params", "friction.mu", "-o",
                str(tmp_path / "f.toml"), "--plots", str(tmp_path / "f")],
    }
    procs = {name: _start_closed_stdout(argv, tmp_path / f"{name}.err")
             for name, argv in commands.items()}
    errs = {name: _closed_stdout_err(proc, tmp_path / f"{name}.err")
            for name, proc in procs.items()}
    assert "Traceback" not in errs["compare"]
    with h5py.File(tmp_path / "m.h5") as fh:
        assert fh["sigma"][0] == 0.0 and fh["sigma"][-1] < 0
    assert len(list((tmp_path / "p").glob("modality_*.png"))) == 3
    assert "Traceback" not in errs["characterize"] and len(_rows(tmp_path / "c.csv")) == 1
    assert len(list((tmp_path / "c").glob("*.png"))) == 1
    assert "Traceback" not in errs["rank"] and (tmp_path / "r.csv").exists()
    assert (tmp_path / "r" / "ranking_stiffness.png").exists()
    assert "Traceback" not in errs["fit"] and (tmp_path / "f.toml").exists()
    assert (tmp_path / "f" / "f_fit.png").exists()


def test_fit_refuses_data_of_another_machine_in_one_line(tmp_path, capsys):
    # tire data (sidecar machine = "tire": a flat road) and a LAT100 scenario
    out = tmp_path / "f3.toml"
    assert main(["fit", "--scenario", str(SCEN / "lat100_compound_A.toml"), "--data",
                 str(DATA / "tire_A_kappa.csv"), "--test", "alpha-sweep", "--params",
                 "tread.kb", "-o", str(out)]) == 2
    line = _one_line_error(capsys)
    assert "tire_A_kappa.toml: machine = 'tire' (machine.kind 'flat')" in line
    assert "has machine.kind 'lat100'" in line
    assert not out.exists()


def test_fitted_scenario_runs_without_colliding_with_the_base_run(tmp_path, capsys,
                                                                  monkeypatch):
    monkeypatch.chdir(tmp_path)
    base = tmp_path / "base.toml"
    base.write_text((SCEN / "lat100_compound_A.toml").read_text().replace(
        'solver = "bristle"', 'solver = "closed-form"'))
    assert main(["run", str(base), "--no-plots"]) == 0
    assert main(["fit", "--scenario", str(base), "--data", LAT_A, "--test", "alpha-sweep",
                 "--params", "tread.kb,friction.mu", "-o", "fitted.toml"]) == 0
    assert main(["run", "fitted.toml", "--no-plots"]) == 0
    # the default results file is named after the scenario FILE (issue 12), not its name
    assert (tmp_path / "base.h5").exists()
    assert (tmp_path / "fitted.h5").exists()


def test_ranking_plot_axes_carry_the_units_of_the_tables(tmp_path, capsys):
    # characterize writes stiffness [N/rad|N]: N/rad for slip_angle rows
    lab, road = tmp_path / "lab.csv", tmp_path / "road.csv"
    assert main(["characterize", *(str(DATA / f"lat100_{c}_alpha.csv") for c in "ABCE"),
                 "-o", str(lab), "--no-magic-formula"]) == 0
    assert main(["characterize", *(str(DATA / f"tire_{c}_kappa.csv") for c in "ABCE"),
                 "-o", str(road), "--no-magic-formula"]) == 0
    capsys.readouterr()
    assert main(["compare", "--rank", str(lab), str(road), "--labels", "LAT100,tire"]) == 0
    out = capsys.readouterr().out
    assert "LAT100 stiffness [N/rad]" in out and "tire stiffness [N]" in out
    from treadsim.analysis.figures import ranking_figure
    from treadsim.tables import read_compound_column

    (x, xu), (y, yu) = (read_compound_column(lab, "stiffness"),
                        read_compound_column(road, "stiffness"))
    assert (xu, yu) == ("N/rad", "N")
    from treadsim.analysis import compare_rankings

    rc = compare_rankings(x, y, x_label="LAT100 stiffness [N/rad]", y_label="tire [N]")
    fig = ranking_figure(rc, title="t", names=("LAT100", "tire"))
    assert fig.axes[0].get_xlabel() == "LAT100 stiffness [N/rad]"
    assert "compound (rank on LAT100 / rank on tire; 1 = largest)" in fig.axes[0].get_title()


def test_compare_on_a_full_disk_is_exit_1_in_one_line(tmp_path, capsys, closed_form_results,
                                                      monkeypatch):
    """The work is done when the table is written: a full disk (ENOSPC from os.write) is
    one line, exit 1 (not 2, "bad input"), and leaves no file behind."""
    import errno
    import os

    h5 = closed_form_results["passenger_tire_flat"]
    out = tmp_path / "mod.csv"

    def full(fd, data):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "write", full)
    code = main(["compare", "--alpha", f"{h5}:alpha-sweep", "--kappa", f"{h5}:kappa-sweep",
                 "-o", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and "mod.csv: not written" in err[0], err
    assert list(tmp_path.iterdir()) == []


def test_fit_takes_repeated_test_options_like_a_comma_list(tmp_path, capsys):
    # `--test alpha-sweep --test kappa-sweep` kept only the last (kappa-sweep) and refused
    # the alpha curve; repeated and comma-separated names are the same list now
    curves = [str(DATA / "tire_A_alpha.csv"), str(DATA / "tire_A_kappa.csv")]
    base = ["fit", "--scenario", str(SCEN / "passenger_tire_flat.toml"),
            "--data", curves[0], "--data", curves[1], "--params", "tread.kb,friction.mu"]
    assert main([*base, "--test", "alpha-sweep,kappa-sweep", "-o", str(tmp_path / "a.toml")]) == 0
    comma = capsys.readouterr().out
    assert main([*base, "--test", "alpha-sweep", "--test", "kappa-sweep",
                 "-o", str(tmp_path / "b.toml")]) == 0
    repeated = capsys.readouterr().out
    assert repeated.replace("b.toml", "a.toml") == comma
    assert "tire_A_alpha.csv: 121 points" in comma and "(test 'alpha-sweep')" in comma
    assert "tire_A_kappa.csv: 121 points" in comma and "(test 'kappa-sweep')" in comma
