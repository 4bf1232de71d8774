"""Reading measured curves: units to SI, sidecar metadata, and one-line errors."""

import logging
import math
from pathlib import Path

import numpy as np
import pytest

from treadsim.analysis import read_curve, sidecar_path
from treadsim.analysis.measured import machine_kind
from treadsim.errors import ScenarioError

META = 'compound = "A"\nload = "65 N"\nspeed = "3.7 km/h"\nmachine = "LAT100"\n'
ROWS = ["0, 0.1, -0.001", "1, 3.6, -0.01", "2, 7.1, -0.02", "3, 10.4, -0.03",
        "4, 13.5, -0.035", "5, 16.2, -0.04"]


def write(tmp_path: Path, header: str, rows=ROWS, meta: str | None = META,
          name: str = "curve") -> Path:
    path = tmp_path / f"{name}.csv"
    path.write_text("# a comment line\n" + header + "\n" + "\n".join(rows) + "\n")
    if meta is not None:
        (tmp_path / f"{name}.toml").write_text(meta)
    return path


def test_reads_a_slip_angle_sweep_in_si(tmp_path):
    curve = read_curve(write(tmp_path, "slip_angle [deg], Fy [N], Mz [N*m]"))
    assert curve.slip_kind == "slip_angle" and curve.test == "alpha-sweep"
    assert curve.force_name == "Fy" and len(curve) == 6
    assert curve.slip == pytest.approx([k * math.pi / 180 for k in range(6)], rel=1e-15)
    assert curve.force == pytest.approx([0.1, 3.6, 7.1, 10.4, 13.5, 16.2], rel=1e-15)
    assert curve.moment == pytest.approx([-0.001, -0.01, -0.02, -0.03, -0.035, -0.04])
    assert curve.fz is None
    assert (curve.compound, curve.machine) == ("A", "LAT100")
    assert curve.load == 65.0
    assert curve.speed == pytest.approx(3.7 / 3.6, rel=1e-15)     # 1.027778 m/s
    assert curve.sidecar == tmp_path / "curve.toml"
    assert curve.notes == "" and dict(curve.extra) == {}
    with pytest.raises(ValueError):
        curve.slip[0] = 1.0                                         # read-only arrays


def test_units_are_converted(tmp_path):
    rows = ["-2, -0.8, 4000", "-1, -0.4, 4010", "0, 0.0, 3990", "1, 0.41, 4000",
            "2, 0.79, 4005"]
    curve = read_curve(write(tmp_path, "slip_ratio [%], Fx [kN], Fz [N]", rows,
                             META.replace("65 N", "4 kN")))
    assert curve.slip_kind == "slip_ratio" and curve.test == "kappa-sweep"
    assert curve.slip == pytest.approx([-0.02, -0.01, 0.0, 0.01, 0.02], rel=1e-15)
    assert curve.force == pytest.approx([-800.0, -400.0, 0.0, 410.0, 790.0], rel=1e-15)
    assert curve.fz == pytest.approx([4000, 4010, 3990, 4000, 4005])
    assert curve.load == 4000.0 and curve.moment is None
    rows = [f"0.{r.rsplit(',', 1)[0]}" for r in ROWS]          # 0.0, 0.1, .. 0.5 rad
    curve = read_curve(write(tmp_path, "slip_angle [rad], Fy [lbf]", rows))
    assert curve.slip == pytest.approx([0, 0.1, 0.2, 0.3, 0.4, 0.5])
    assert curve.force[1] == pytest.approx(3.6 * 4.4482216152605, rel=1e-12)


def test_decreasing_sweep_is_reversed(tmp_path):
    curve = read_curve(write(tmp_path, "slip_angle [deg], Fy [N], Mz [N*m]", ROWS[::-1]))
    assert np.all(np.diff(curve.slip) > 0)
    assert curve.force[0] == 0.1 and curve.moment[-1] == -0.04


def test_sidecar_lookup_and_explicit_path(tmp_path):
    path = write(tmp_path, "slip_angle [deg], Fy [N]", [r.rsplit(",", 1)[0] for r in ROWS],
                 meta=None)
    assert sidecar_path(path) == tmp_path / "curve.toml"            # for the message
    (tmp_path / "curve.csv.toml").write_text(META)                   # <name>.toml fallback
    assert sidecar_path(path) == tmp_path / "curve.csv.toml"
    assert read_curve(path).compound == "A"
    other = tmp_path / "meta" / "other.toml"
    other.parent.mkdir()
    other.write_text(META.replace('"A"', '"E"') + 'notes = "rig 2"\n[extra]\nkb = "4.5 N/mm^2"\n')
    curve = read_curve(path, sidecar=other)
    assert (curve.compound, curve.notes, curve.extra["kb"]) == ("E", "rig 2", "4.5 N/mm^2")


def test_load_column_far_from_the_sidecar_load_warns(tmp_path, caplog):
    rows = [r + ", 90" for r in ROWS]
    with caplog.at_level(logging.WARNING):
        read_curve(write(tmp_path, "slip_angle [deg], Fy [N], Mz [N*m], Fz [N]", rows))
    assert "mean Fz 90 N differs from the sidecar load 65 N" in caplog.text


F = "slip_angle [deg], Fy [N], Mz [N*m]"


@pytest.mark.parametrize("header, rows, meta, message", [
    ("slip_angle [deg], Fx [N]", ROWS, META, "has no column 'Fy'"),
    ("alpha [deg], Fy [N]", ROWS, META,
     "needs a slip column, 'slip_angle [deg]' or 'slip_ratio [-]' (has neither"),
    ("slip_angle [deg], slip_ratio [-], Fy [N]", ROWS, META,
     "has both slip columns, 'slip_angle [deg]' and 'slip_ratio [-]', and neither is 0"),
    ("slip_angle [blah], Fy [N], Mz [N*m]", ROWS, META, "column 'slip_angle' unit [blah]"),
    ("slip_angle [deg], Fy [kg], Mz [N*m]", ROWS, META, "column 'Fy' unit [kg]"),
    ("slip_angle, Fy [N], Mz [N*m]", ROWS, META, "column 'slip_angle' needs a unit"),
    ("slip_ratio [deg], Fx [N]", ROWS, META, "unit [deg] is not a slip-ratio unit"),
    (F, ROWS[:2] + ["2, nan, 0"] + ROWS[3:], META, "row 4, column 'Fy' is not finite"),
    (F, ROWS[:2] + ["2, , 0"] + ROWS[3:], META, "row 4, column 'Fy' is not a number"),
    (F, ROWS[:4], META, "has 4 data row(s); a curve needs at least 5"),
    (F, ROWS[:3] + ["1.5, 8, 0"] + ROWS[4:], META,
     "curve.csv:6: column 'slip_angle' must be strictly monotone (increasing or "
     "decreasing); it is not between lines 5 and 6 (2 then 1.5 [deg])"),
    # as written, at the file's lines (a comment, the header, then the rows; was in rad,
    # by data point)
    (F, ROWS[:3] + ["2, 8, 0"] + ROWS[4:], META, "not between lines 5 and 6 (2 then 2 [deg])"),
])
def test_bad_csv(tmp_path, header, rows, meta, message):
    with pytest.raises(ScenarioError) as err:
        read_curve(write(tmp_path, header, rows, meta))
    assert message in str(err.value)
    assert str(tmp_path / "curve.csv") in str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("meta, message", [
    (None, "curve.toml: metadata file not found (it names compound, load, speed, machine)"),
    (META.replace('speed = "3.7 km/h"\n', ""), "curve.toml: speed is required but missing"),
    (META + 'compund = "B"\n',
     "curve.toml:5: compund is not a metadata key; did you mean 'compound'?"),
    (META.replace('"65 N"', '"65 kg"'), "curve.toml:2: load must be a force with a unit"),
    (META.replace('"65 N"', "65"), "got the bare number 65"),
    (META.replace('"65 N"', '"-65 N"'), "curve.toml:2: load must be > 0 N"),
    (META.replace('"LAT100"', '""'), "curve.toml:4: machine must be a non-empty string"),
    (META + 'test = "kappa-sweep"\n', "curve.toml:5: test is 'kappa-sweep' but"),
    (META + "extra = 3\n", "curve.toml:5: extra must be a table"),
    (META + "load = 3\n", "is not valid TOML"),
])
def test_bad_sidecar(tmp_path, meta, message):
    with pytest.raises(ScenarioError) as err:
        read_curve(write(tmp_path, F, ROWS, meta))
    assert message in str(err.value)
    assert "\n" not in str(err.value)


def test_missing_csv(tmp_path):
    (tmp_path / "nothing.toml").write_text(META)
    with pytest.raises(ScenarioError, match="file not found: .*nothing.csv"):
        read_curve(tmp_path / "nothing.csv")


@pytest.mark.parametrize("header, rows, message", [
    # degrees in a [rad] column: 1.6 rad = 91.67 deg is beyond any slip angle
    ("slip_angle [rad], Fy [N]", ["0, 0", "0.5, 10", "1.0, 20", "1.5, 25", "1.6, 26"],
     f"column 'slip_angle [rad]': expected |slip angle| < 90 deg, found "
     f"{math.degrees(1.6):.6g} deg at data point 5 (degrees in a column labelled [rad]?"),
    ("slip_angle [deg], Fy [N]", ["-90, 0", "0, 10", "1, 20", "2, 25", "3, 26"],
     "column 'slip_angle [deg]': expected |slip angle| < 90 deg, found -90 deg at data "
     "point 1\n"),
    # a percentage in a [-] column: kappa = -30 (and -1, the locked wheel, is refused too)
    ("slip_ratio [-], Fx [N]", ["-30, -4000", "-10, -3000", "0, 0", "10, 3000", "30, 4000"],
     "column 'slip_ratio [-]': expected a slip ratio > -1 (-1 is a locked wheel), found "
     "-30 at data point 1 (a percentage in a column labelled [-]? use [%])"),
    ("slip_ratio [%], Fx [N]", ["-100, -4000", "-10, -3000", "0, 0", "10, 3000", "30, 4000"],
     "found -1 at data point 1\n"),
    ("slip_ratio [-], Fx [N]", ["0, 0", "1, 3000", "5, 3500", "10, 3600", "30, 4000"],
     "expected a slip ratio <= 10, found 30 at data point 5"),
])
def test_unphysical_slip_is_refused_naming_file_and_column(tmp_path, header, rows, message):
    with pytest.raises(ScenarioError) as err:
        read_curve(write(tmp_path, header, rows))
    text = str(err.value) + "\n"
    assert text.startswith(f"{tmp_path / 'curve.csv'}: ")
    assert message in text
    assert text.count("\n") == 1


def test_largest_physical_slips_are_accepted(tmp_path):
    curve = read_curve(write(tmp_path, "slip_angle [deg], Fy [N]",
                             ["-89.9, -1", "0, 0", "30, 1", "60, 2", "89.9, 3"]))
    assert curve.slip[-1] == pytest.approx(math.radians(89.9), rel=1e-15)
    curve = read_curve(write(tmp_path, "slip_ratio [-], Fx [N]",
                             ["-0.999, -1", "0, 0", "1, 1", "5, 2", "10, 3"]))
    assert (curve.slip[0], curve.slip[-1]) == (-0.999, 10.0)


@pytest.mark.parametrize("text, kind", [
    ("LAT100", "lat100"), ("lat100", "lat100"), ("LAT-100", "lat100"), ("lat_100", "lat100"),
    ("Grosch wheel", "lat100"), ("tire", "flat"), ("Tyre", "flat"), ("flat", "flat"),
    ("flat road", "flat"), ("Flat-Road", "flat"), ("MTS Flat-Trac", None), ("drum", None),
])
def test_machine_spellings_map_to_the_scenario_kind(tmp_path, text, kind):
    assert machine_kind(text) == kind
    curve = read_curve(write(tmp_path, F, ROWS, META.replace('"LAT100"', f'"{text}"')))
    assert curve.machine == text and curve.machine_kind == kind


def _both_columns(tmp_path, angles, ratios, test=None):
    """A CSV with both slip columns (as ``treadsim export`` writes) and its sidecar."""
    lines = ["slip_angle [deg],slip_ratio [-],Fy [N],Fx [N]"]
    lines += [f"{a},{k},{10.0 * (i + 1)},{-1.0 * (i + 1)}"
              for i, (a, k) in enumerate(zip(angles, ratios, strict=True))]
    path = tmp_path / "both.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    meta = 'compound = "A"\nload = "65 N"\nspeed = "3.7 km/h"\nmachine = "LAT100"\n'
    if test is not None:
        meta += f'test = "{test}"\n'
    path.with_suffix(".toml").write_text(meta, encoding="utf-8")
    return path


def test_both_slip_columns_the_swept_one_is_the_one_that_is_not_zero(tmp_path):
    angles, zeros = [0.0, 1.0, 2.0, 3.0, 4.0], [0.0] * 5
    curve = read_curve(_both_columns(tmp_path, angles, zeros))
    assert curve.slip_kind == "slip_angle"
    np.testing.assert_allclose(curve.slip, np.radians(angles), rtol=1e-15)
    assert list(curve.force) == [10.0, 20.0, 30.0, 40.0, 50.0]
    curve = read_curve(_both_columns(tmp_path, zeros, [0.0, 0.01, 0.02, 0.03, 0.04]))
    assert curve.slip_kind == "slip_ratio" and list(curve.force) == [-1.0, -2.0, -3.0, -4.0, -5.0]


def test_both_slip_columns_the_sidecar_test_decides_else_one_line(tmp_path):
    angles, ratios = [0.0, 1.0, 2.0, 3.0, 4.0], [0.0, 0.001, 0.002, 0.003, 0.004]
    # a free-rolling alpha sweep: the solved slip ratio is not zero; test = says which
    curve = read_curve(_both_columns(tmp_path, angles, ratios, test="alpha-sweep"))
    assert curve.slip_kind == "slip_angle" and list(curve.force) == [10.0, 20.0, 30.0, 40.0, 50.0]
    path = _both_columns(tmp_path, angles, ratios)
    with pytest.raises(ScenarioError, match="neither is 0 at every point.*test = \"alpha-sweep\""):
        read_curve(path)
    with pytest.raises(ScenarioError, match="both are 0 at every point"):
        read_curve(_both_columns(tmp_path, [0.0] * 5, [0.0] * 5))
    with pytest.raises(ScenarioError, match=r"both.toml:5: test must be 'alpha-sweep' or"):
        read_curve(_both_columns(tmp_path, angles, ratios, test="braking"))
