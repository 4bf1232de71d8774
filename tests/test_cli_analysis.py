"""The analysis commands: treadsim fit, characterize and compare (via treadsim.cli.main)."""

import csv
import math
import tomllib
from pathlib import Path

import h5py
import numpy as np
import pytest

import treadsim
from treadsim import units as u
from treadsim.analysis import fit_scenario, read_curve
from treadsim.cli import main

ROOT = Path(__file__).resolve().parents[1]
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
    for stem in ("lat100_compound_A", "passenger_tire_flat"):
        text = (SCEN / f"{stem}.toml").read_text().replace('solver = "bristle"',
                                                           'solver = "closed-form"')
        result = treadsim.solve(treadsim.loads_scenario(text))
        paths[stem] = folder / f"{stem}.h5"
        treadsim.write_result(result, paths[stem])
    return paths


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
    assert main(["compare", "--slip-speed", "5.8 km", "--lab-speed", "6.5 km/h"]) == 2
    assert "--slip-speed must be a speed" in _one_line_error(capsys)
