"""CSV dialects of lab exports: ``;`` and tab separators, decimal commas.

A curve written in a European dialect reads to exactly the values of the same curve
written with commas and points; anything that could be read two ways is refused in one
line naming the file (and the line and column of the cell).
"""

from pathlib import Path

import pytest

from treadsim.analysis import read_curve
from treadsim.cli import main
from treadsim.errors import ScenarioError

META = 'compound = "A"\nload = "65 N"\nspeed = "3.7 km/h"\nmachine = "tire"\n'
SLIPS = [0.0, 0.5, 1.25, 2.0, 3.5, 5.0]
FORCES = [0.0, 12.5, 30.75, 45.0, 60.125, 66.5]


def write(tmp_path: Path, text: str, name: str = "curve") -> Path:
    path = tmp_path / f"{name}.csv"
    path.write_text(text, encoding="utf-8")
    (tmp_path / f"{name}.toml").write_text(META, encoding="utf-8")
    return path


def table(sep: str, decimal: str, header: str = "slip_angle [deg]{s} Fy [N]") -> str:
    rows = [f"{a}{sep}{f}".replace(".", decimal) if decimal == "," else f"{a}{sep}{f}"
            for a, f in zip(SLIPS, FORCES, strict=True)]
    return "# lab export\n" + "\n".join([header.format(s=sep), *rows]) + "\n"


def refused(path: Path, **kw) -> str:
    with pytest.raises(ScenarioError) as err:
        read_curve(path, **kw)
    message = str(err.value)
    assert "\n" not in message and str(path) in message
    return message


@pytest.mark.parametrize("sep, decimal", [(";", ","), (";", "."), ("\t", ","), ("\t", "."),
                                          (",", ".")])
def test_every_dialect_reads_the_same_numbers(tmp_path, sep, decimal):
    curve = read_curve(write(tmp_path, table(sep, decimal)))
    assert curve.force.tolist() == FORCES
    assert curve.slip.tolist() == pytest.approx([a * 3.141592653589793 / 180 for a in SLIPS],
                                                rel=1e-15)


def test_given_decimal_mark_is_used_and_checked(tmp_path):
    path = write(tmp_path, table(";", ","))
    assert read_curve(path, decimal=",").force.tolist() == FORCES
    # told "." the first cell '0,0' is not a number, with the usual hint
    assert "(got '0,0': a decimal comma? use '0.0')" in refused(path, decimal=".")


def test_decimal_comma_with_comma_separators_is_ambiguous(tmp_path):
    path = write(tmp_path, table(",", "."))
    assert "ambiguous ('1,234' is one number or two cells)" in refused(path, decimal=",")
    # without --decimal: "1,234" splits into two cells and the row is refused
    rows = table(",", ".").replace("0.5,12.5", "0.5,12,5")
    message = refused(write(tmp_path, rows, "split"))
    assert "row 3 has 3 cells but the header 2 (a decimal comma?" in message


def test_a_file_mixing_decimal_marks_is_refused_at_the_cell(tmp_path):
    text = table(";", ",").replace("2,0;45,0", "2.0;45,0")
    path = write(tmp_path, text)
    message = refused(path)
    assert message.startswith(f"{path}:6:1:") and "'2.0'" in message
    assert "mixes decimal commas and points" in message


def test_a_decimal_point_in_a_given_decimal_comma_file_is_refused(tmp_path):
    text = table(";", ",").replace("5,0;66,5", "5,0;1.066")
    message = refused(write(tmp_path, text), decimal=",")
    assert ":8:2:" in message and "'1.066' has a decimal point in a file of decimal commas" \
        in message


def test_a_header_that_splits_on_two_separators_is_refused(tmp_path):
    text = "slip_angle [deg];Fy [N],Mz [N*m]\n" + "\n".join(
        f"{a};{f},0" for a, f in zip(SLIPS, FORCES, strict=True)) + "\n"
    assert "the cell separator is ambiguous" in refused(write(tmp_path, text))


def test_characterize_takes_decimal_on_the_command_line(tmp_path, capsys):
    path = write(tmp_path, table(";", ","))
    assert main(["characterize", str(path), "--decimal", ",", "--no-magic-formula"]) == 0
    assert main(["characterize", str(path), "--decimal", ".", "--no-magic-formula"]) == 2
    assert "a decimal comma? use" in capsys.readouterr().err


def test_trailing_separators_of_a_lab_export_are_read(tmp_path):
    text = table(";", ",").replace("\n0", ";\n0").replace("\n1", ";\n1")
    assert ";\n" in text
    assert read_curve(write(tmp_path, text)).force.tolist() == FORCES
