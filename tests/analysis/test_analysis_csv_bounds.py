"""CSV readers within bounds: rows, line length, values, encoding, quoted input.

Measured curves (:func:`treadsim.analysis.read_curve`), scenario tables
(:func:`treadsim.tables.read_table`) and tables of compounds
(:func:`treadsim.tables.read_compound_column`) all read through
:func:`treadsim.csv_rows.read_rows`. Line numbers below count the file's lines from 1.
"""

import contextlib
import io
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from treadsim import csv_rows
from treadsim import units as u
from treadsim.analysis import read_curve
from treadsim.analysis.measured import MAX_FORCE
from treadsim.cli import main
from treadsim.errors import ScenarioError, TreadsimError
from treadsim.tables import read_compound_column, read_table

META = 'compound = "A"\nload = "65 N"\nspeed = "3.7 km/h"\nmachine = "tire"\n'
HEADER = "slip_angle [deg], Fy [N]"
ROWS = [f"{k}, {3.5 * k}" for k in range(6)]


def write(tmp_path: Path, rows=ROWS, header: str = HEADER, meta: str = META,
          prefix: bytes = b"") -> Path:
    path = tmp_path / "curve.csv"
    path.write_bytes(prefix + ("\n".join([header, *rows]) + "\n").encode("utf-8"))
    (tmp_path / "curve.toml").write_text(meta, encoding="utf-8")
    return path


def refused(path: Path, **kw) -> str:
    with pytest.raises(ScenarioError) as err:
        read_curve(path, **kw)
    message = str(err.value)
    assert "\n" not in message and len(message) < len(str(path)) + 200
    return message


def test_a_byte_order_mark_is_accepted_in_the_csv_and_the_sidecar(tmp_path):
    plain = read_curve(write(tmp_path))
    path = write(tmp_path, prefix=b"\xef\xbb\xbf")
    (tmp_path / "curve.toml").write_bytes(b"\xef\xbb\xbf" + META.encode())
    curve = read_curve(path)
    assert curve.force.tolist() == plain.force.tolist() == [3.5 * k for k in range(6)]
    assert curve.compound == "A"


@pytest.mark.parametrize("cell, found", [
    ("1e308", "expected |Fy| <= 1e+09 N, found 1e+308 N"),
    ("-2e9", "expected |Fy| <= 1e+09 N, found -2e+09 N"),
    ("inf", "is not finite (got 'inf')"),
    ("1e999", "is not finite (got '1e999')"),
    ("NaN", "is not finite (got 'NaN')"),
    ("1_000", "is not a number (got '1_000')"),
    ('"4,5"', "is not a number (got '4,5': a decimal comma? use '4.5')"),
])
def test_a_bad_force_is_refused_at_file_line_column(tmp_path, cell, found):
    rows = ROWS[:3] + [f"3, {cell}"] + ROWS[4:]
    path = write(tmp_path, rows)
    message = refused(path)
    assert message.startswith(f"{path}:5:2: row 5, column 'Fy'") and found in message


def test_a_row_with_more_cells_than_the_header_is_refused(tmp_path):
    rows = ROWS[:3] + ["3, 4,5"] + ROWS[4:]          # a decimal comma splits the cell
    assert ("curve.csv:5: row 5 has 3 cells but the header 2 (a decimal comma?"
            in refused(write(tmp_path, rows)))
    assert len(read_curve(write(tmp_path, [r + "," for r in ROWS]))) == 6  # trailing comma


def test_a_value_that_overflows_in_si_units_is_refused(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("x [mm], y [mm], pressure [kPa]\n0, 0, 1\n1, 0, 1e306\n")
    with pytest.raises(ScenarioError, match=r"p.csv:3:3: row 3, column 'pressure' overflows "
                                            r"in SI units \('1e306' kPa"):
        read_table(path, {"x": u.LENGTH, "y": u.LENGTH, "pressure": u.MODULUS})


def test_the_force_limit_is_far_above_any_wheel_and_far_below_overflow():
    assert MAX_FORCE >= 1e6 * 1e3                     # a 1000 kN load, a thousandfold
    assert (MAX_FORCE ** 2) * csv_rows.MAX_ROWS < 1e300


def test_more_rows_than_the_limit_are_refused_with_the_count(tmp_path, monkeypatch):
    monkeypatch.setattr(csv_rows, "MAX_ROWS", 10)
    rows = ["# a comment"] + [f"{k * 0.1}, {k}" for k in range(25)]
    message = refused(write(tmp_path, rows))
    assert "has 27 lines, more than the 10 data rows a table may hold" in message
    monkeypatch.setattr(csv_rows, "MAX_ROWS", 30)
    assert len(read_curve(write(tmp_path, rows))) == 25


def test_a_million_rows_are_refused_without_parsing_them_all(tmp_path):
    n = 1_000_000
    path = tmp_path / "curve.csv"
    with open(path, "w") as fh:
        fh.write(HEADER + "\n")
        fh.writelines(f"{k * 1e-5:.5f}, 1.0\n" for k in range(n))
    (tmp_path / "curve.toml").write_text(META)
    message = refused(path)
    assert f"has {n + 1} lines, more than the {csv_rows.MAX_ROWS} data rows" in message


def test_a_long_line_is_refused_with_its_number(tmp_path):
    rows = ROWS[:2] + ["1" * 20_000_000] + ROWS[2:]
    message = refused(write(tmp_path, rows))
    assert f"curve.csv:4: line longer than {csv_rows.MAX_LINE_CHARS} characters" in message


def test_bytes_that_are_not_utf8_are_refused_with_the_line(tmp_path):
    path = write(tmp_path)
    path.write_bytes(path.read_bytes().replace(b"2, 7.0", b"2, 7\xff0"))
    assert "curve.csv:4: is not UTF-8 text (byte 0xff" in refused(path)


def test_a_long_cell_is_quoted_in_at_most_about_80_characters(tmp_path):
    rows = ROWS[:3] + ["3, " + "x" * 5000] + ROWS[4:]
    message = refused(write(tmp_path, rows))
    assert "is not a number (got '" + "x" * 77 + "...'" in message    # 80 characters


def test_a_column_given_twice_is_refused(tmp_path):
    message = refused(write(tmp_path, [r + ", 1" for r in ROWS], header=HEADER + ", Fy [kN]"))
    assert "curve.csv:1: column 'Fy' appears twice in the header (columns 2 and 3)" in message


def test_sidecar_bounds(tmp_path):
    path = write(tmp_path)
    (tmp_path / "curve.toml").write_text("a = " + "[" * 5000 + "]" * 5000)
    assert "curve.toml: is not valid TOML" in refused(path)
    (tmp_path / "curve.toml").write_text(META + "# " + "x" * (1 << 20) + "\n")
    assert "is larger than 1048576 bytes" in refused(path)
    (tmp_path / "curve.toml").write_text(META + "k" * 10_000 + " = 1\n")
    assert "is not a metadata key" in refused(path)


def test_compound_tables_are_bounded_too(tmp_path):
    path = tmp_path / "lab.csv"
    path.write_bytes(b"\xef\xbb\xbfcompound, stiffness [N/rad]\nA, 1500\nB, 1e308\n")
    with pytest.raises(TreadsimError, match=r"lab.csv:3:2: row 3, column 'stiffness': "
                                            r"expected \|stiffness\| <= 1e\+100"):
        read_compound_column(path, "stiffness")
    path.write_bytes(b"\xef\xbb\xbfcompound, stiffness [N/rad]\nA, 1500\nB, 1400\n")
    assert read_compound_column(path, "stiffness") == ({"A": 1500.0, "B": 1400.0}, "N/rad")


def test_characterize_of_huge_forces_is_one_line_and_no_runtime_warning(tmp_path):
    """The issue's case: 1e308 N forces gave exit 0, '+- inf' and RuntimeWarnings (the sum
    of squares of the residuals overflowed in the zero-slip line fit)."""
    rows = ["0, 0"] + [f"{k}, 1e308" for k in range(1, 8)]
    path = write(tmp_path, rows)
    err = io.StringIO()
    with warnings.catch_warnings(record=True) as caught, contextlib.redirect_stderr(err), \
            contextlib.redirect_stdout(io.StringIO()):
        warnings.simplefilter("always")
        code = main(["characterize", str(path)])
    lines = err.getvalue().strip().splitlines()
    assert code == 2 and len(lines) == 1 and "curve.csv:3:2: row 3, column 'Fy'" in lines[0]
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)]


def test_the_limit_row_count_reads(tmp_path):
    """Exactly MAX_ROWS rows are accepted (the slip strictly increasing)."""
    n = csv_rows.MAX_ROWS
    slip = np.linspace(0.0, 20.0, n)
    rows = [f"{s:.9f}, {math.tanh(s / 3):.6f}" for s in slip]
    assert len(read_curve(write(tmp_path, rows))) == n


@pytest.mark.parametrize("end", [b"\r\n", b"\r"])
def test_lines_ended_by_crlf_or_a_carriage_return_alone_read_as_newlines(tmp_path, end):
    # classic Mac OS ends lines with CR alone: the csv module saw one line with a newline
    # character in an unquoted field (an internal error, exit 3); the same rows and line
    # numbers as the file with newlines now
    path = write(tmp_path)
    plain = csv_rows.read_rows(path, TreadsimError)
    path.write_bytes(path.read_bytes().replace(b"\n", end))
    other = csv_rows.read_rows(path, TreadsimError)
    assert (other.header, other.rows, other.lines) == (plain.header, plain.rows, plain.lines)
    assert np.array_equal(read_curve(path).force, np.array([3.5 * k for k in range(6)]))


def test_a_file_the_csv_module_cannot_read_is_one_line(tmp_path):
    # a carriage return inside a line of a file of newlines: "new-line character seen in
    # unquoted field" from the csv module, while the separator is detected
    path = write(tmp_path, rows=[*ROWS[:2], "2, 7\r8", *ROWS[3:]])
    with pytest.raises(TreadsimError) as err:
        csv_rows.read_rows(path, TreadsimError)
    assert str(err.value).startswith(f"{path}: not valid CSV (") and "\n" not in str(err.value)
