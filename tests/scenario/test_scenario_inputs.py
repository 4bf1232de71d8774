"""Hardened inputs (issue 12): the strict quantity grammar, the TOML reader's refusals and
the physical ranges, each one line naming file, line and key.

Scenario cases are edits of compound A's base text (``compound_a_text`` in
``tests/conftest.py``: line 6 ``radius``, 10 ``half_length``, 11 ``half_width``, 15 ``kb``,
18 ``law``, 19 ``mu``, 25 the test's ``name``, 27 ``load``, 28 ``slip_angle``)."""

import logging
import math
from pathlib import Path

import pytest

from treadsim import ScenarioError, loads_scenario
from treadsim import units as u
from treadsim.errors import quoted, shorten


def error(text: str) -> str:
    with pytest.raises(ScenarioError) as info:
        loads_scenario(text, source="s.toml")
    message = str(info.value)
    assert "\n" not in message and len(message) < 400
    return message


def sub(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def bristle(text: str) -> str:
    return sub(text, 'solver = "closed-form"', 'solver = "bristle"')


# --------------------------------------------------------------------------- the grammar


@pytest.mark.parametrize("text,dim,si", [
    ("0.05 mm^3/(N*m)", u.ABRADABILITY, 0.05e-9),        # mm^3 = 1e-9 m^3
    ("0.05 mm**3/(N*m)", u.ABRADABILITY, 0.05e-9),
    ("40 degC", u.TEMPERATURE, 313.15),
    ("1.2 N*m*s/rad", u.ROTATIONAL_DAMPING, 1.2),
    ("0.02 /m", u.CURVATURE, 0.02),
    ("0.02 1/m", u.CURVATURE, 0.02),
    ("5 m^-1", u.CURVATURE, 5.0),
    ("5 m^(-1)", u.CURVATURE, 5.0),
    ("65N", u.FORCE, 65.0),
    ("1e3 N", u.FORCE, 1000.0),
    (".5 kN", u.FORCE, 500.0),
    ("3 N m/rad", u.ROTATIONAL_STIFFNESS, 3.0),           # a space multiplies, as in pint
    ("25 W/m^2/K", u.HEAT_TRANSFER_COEFFICIENT, 25.0),   # left to right: W/(m^2 K)
    ("2 N/m*s", u.DAMPING, 2.0),                         # (N/m)*s
    ("  7.6  N / mm ^ 2 ", u.STIFFNESS_PER_LENGTH, 7.6e6),
    ("1 ((((m))))", u.LENGTH, 1.0),                      # 4 deep: the limit
])
def test_the_grammar_accepts(text, dim, si):
    assert u.to_si(text, dim) == pytest.approx(si, rel=1e-12)


def test_parse_quantity_keeps_the_names_as_written():
    q = u.parse_quantity("7.6 N/mm^2")
    assert q.magnitude == 7.6 and q.names == ("N", "mm")
    assert q.unit == u.ureg.Unit("newton") / u.ureg.Unit("millimeter") ** 2


@pytest.mark.parametrize("text,reason", [
    ("9**9**9 mm", "unexpected '**' at character 2"),            # hung pint (issue 12)
    ("2**2**2**2**2 mm", "unexpected '**' at character 2"),      # overflowed
    ("4.5 N/mm**99999999", "an exponent must be an integer from -4 to 4 (got '99999999')"),
    ("4.5 N/mm^5", "an exponent must be an integer from -4 to 4 (got '5')"),
    ("4.5 N/mm^2/0", "a number ('0') inside the unit at character 12; only '1' may stand "
                     "there, as in '1/m'"),                      # ZeroDivisionError
    ("4.5 N/mm^2 (", "the unit ends where a unit name was expected"),   # TokenError
    ("4.5 N/(mm^2", "expected ')' (the unit ends there); unbalanced parentheses?"),
    ("4.5 m^2^3", "a second exponent at character 8"),
    ("4.5 m^0.5", "unexpected '.' at character 8"),
    ("4.5 N,m", "unexpected ',' at character 6"),
    ("4.5 mm\x00", "unexpected '\\x00' at character 7"),
    ("1 (((((m)))))", "parentheses nested deeper than 4"),
    ("4.5 N/mmm^2", "'mmm' is not defined in the unit registry"),
    ("4.5 " + "mm*" * 1000 + "mm", "longer than 200 characters (3006)"),   # RecursionError
])
def test_the_grammar_refuses_in_one_line(text, reason):
    with pytest.raises(ValueError) as info:
        u.to_si(text, u.LENGTH)
    message = str(info.value)
    assert message.startswith("must be a length with a unit, e.g. '41 mm' (got ")
    assert reason in message and "\n" not in message


def test_a_huge_unit_string_is_refused_at_once_and_quoted_short():
    """100 000 characters took pint over 60 s; the length bound refuses it before parsing."""
    text = "1 " + "m*" * 50_000 + "m"
    with pytest.raises(ValueError) as info:
        u.to_si(text, u.LENGTH)
    message = str(info.value)
    assert f"'{text[:77]}...'" in message and len(message) < 200


def test_parse_unit_is_the_unit_alone():
    assert u.ureg.Quantity(1.0, u.parse_unit("N*m/rad")).to("N*m/rad").magnitude == 1.0
    with pytest.raises(ValueError, match="a number"):
        u.parse_unit("N/0")


def test_quoted_cuts_at_80_characters():
    assert shorten("x" * 100) == "x" * 77 + "..."
    assert quoted("abc") == "'abc'"
    assert quoted("y" * 1000) == "'" + "y" * 77 + "...'"
    assert quoted(10**5000) == "an integer of about 5000 digits"
    assert len(quoted(list(range(1000)))) == 80


# --------------------------------------------------------------------------- the reader


def test_a_byte_order_mark_is_dropped_and_lines_stay(compound_a_text):
    assert loads_scenario("\ufeff" + compound_a_text).tread.kb == pytest.approx(7.6e6)
    bad = sub(compound_a_text, "mu = 1.2", "mu = 7")
    assert error("\ufeff" + bad) == "s.toml:19: friction.mu must be in (0, 5] (got 7.0)"


def test_deep_nesting_is_refused_before_tomllib(compound_a_text):
    text = compound_a_text + "deep = " + "[" * 2000 + "]" * 2000 + "\n"
    assert error(text) == ("s.toml:29: nests arrays or inline tables more than 16 deep (a "
                           "scenario needs at most 3)")


def test_brackets_in_strings_and_comments_are_not_nesting(compound_a_text):
    text = sub(compound_a_text, 'name = "base"', 'name = "[[[[[[[[[[[[[[[[[[" # [[[[[[[[[[[[[[[[[[')
    assert loads_scenario(text).name == "[" * 18


def test_integers_beyond_a_float_are_refused(compound_a_text):
    digits = error(sub(compound_a_text, "mu = 1.2", "mu = " + "9" * 5000))
    assert digits.startswith("s.toml:19: holds a number that cannot be read (")
    assert digits.endswith("numbers must be within the range of a float, about 1.8e308")
    assert error(sub(compound_a_text, "mu = 1.2", "mu = 1" + "0" * 400)) == (
        "s.toml:19: friction.mu must be a number within the range of a float, about 1.8e308 "
        f"(got 1{'0' * 76}...)")                           # quoted: 80 characters


def test_a_list_for_a_string_is_refused(compound_a_text):
    assert error(sub(compound_a_text, 'law = "coulomb"', 'law = ["coulomb"]')) == (
        "s.toml:18: friction.law must be 'coulomb', 'static-kinetic', 'exponential', "
        "'treadsim', 'table' or 'grosch' (got ['coulomb'])")


def test_huge_counts_are_refused(compound_a_text):
    assert error(sub(compound_a_text, "num = 10", "num = 9223372036854775807")) == (
        "s.toml:28: test[0].slip_angle sweep num must be at most 10000 (got "
        "9223372036854775807); split the sweep into several tests")
    grid = bristle(compound_a_text) + "\n[grid]\nnx = 100000\nny = 100000\n"
    assert error(grid) == "s.toml:31: grid.nx * ny must be at most 1e+09 (got 1e+10)"


def test_exponents_are_bounded_where_the_kernels_overflow(compound_a_text):
    text = bristle(compound_a_text)
    law = ('law = "exponential"\nmu_static = 1.2\nmu_kinetic = 0.6\nv_c = "0.5 m/s"\n'
           'exponent = 1e6')
    assert error(sub(text, 'law = "coulomb"\nmu = 1.2', law)) == (
        "s.toml:22: friction.exponent must be <= 20 (got 1000000.0): (v/v_c)^n must stay "
        "finite at the sliding speeds the solver tries")
    power = ('half_length = { reference_load = "65 N", reference = "3.7 mm", '
             'exponent = 1e6 }')
    assert error(sub(text, 'half_length = "3.7 mm"', power)).startswith(
        "s.toml:10: contact.half_length.exponent must be in (0, 2] (got 1000000.0)")
    wear = ('\n[wear]\nabradability = "0.05 mm^3/(N*m)"\nenergy_exponent = 1e6\n'
            'reference_work_per_area = "100 J/m^2"\n')
    assert error(text + wear).startswith("s.toml:32: wear.energy_exponent must be <= 4 (got "
                                         "1000000.0)")


@pytest.mark.parametrize("name,why", [
    ("a\\u0000b", "without a control character (got 'a\\x00b')"),
    ("a\\\\b", "without a backslash (got 'a\\\\b')"),
    ("a\\nb", "without a control character (got 'a\\nb')"),
    ("x" * 101, "without more than 100 characters"),
])
def test_test_names_that_cannot_be_paths_are_refused(compound_a_text, name, why):
    message = error(sub(compound_a_text, 'name = "alpha-sweep"', f'name = "{name}"'))
    assert message.startswith(f"s.toml:25: test[0].name must be a name {why}")


@pytest.mark.parametrize("name,why", [
    ("/tmp/x/victim", "without a '/' (got '/tmp/x/victim')"),
    ("..", "without '.' or '..' (got '..')"),
    ("a\\u0000b", "without a control character (got 'a\\x00b')"),
])
def test_scenario_names_that_cannot_be_paths_are_refused(compound_a_text, name, why):
    message = error(sub(compound_a_text, 'name = "base"', f'name = "{name}"'))
    assert message == (f"s.toml:2: scenario.name must be a name {why}; names become parts "
                       "of file paths and HDF5 groups")


def test_a_nul_in_a_key_is_quoted_on_one_line(compound_a_text):
    assert error(compound_a_text + '"a\\u0000b" = 1\n') == (
        "s.toml:24: unknown key test[0].'a\\x00b'")     # the line of its table


def test_a_long_value_is_quoted_short(compound_a_text):
    message = error(sub(compound_a_text, 'law = "coulomb"', 'law = "' + "x" * 10**6 + '"'))
    assert message.endswith("(got '" + "x" * 77 + "...')")


# --------------------------------------------------------------------------- physical ranges


@pytest.mark.parametrize("old,new,expected", [
    ('slip_angle = { start = "0 deg", stop = "45 deg", num = 10 }', 'slip_angle = "90 deg"',
     "s.toml:28: test[0].slip_angle must lie within -90 deg and 90 deg, exclusive (got "
     "'90 deg' = 90 deg): at 90 deg the wheel rolls sideways"),
    ('stop = "45 deg"', 'stop = "95 deg"',
     "s.toml:28: test[0].slip_angle must lie within -90 deg and 90 deg, exclusive (got "
     "'95 deg' = 95 deg): at 90 deg the wheel rolls sideways"),
    ('start = "0 deg"', 'start = "-1000 deg"',
     "s.toml:28: test[0].slip_angle must lie within -90 deg and 90 deg, exclusive (got "
     "'-1000 deg' = -1000 deg): at 90 deg the wheel rolls sideways"),
    ('load = "65 N"', 'load = "65 N"\nslip_ratio = 1e18',
     "s.toml:28: test[0].slip_ratio must be <= 10 (got 1e+18): kappa = 10 is a wheel "
     "spinning 11 times faster than free rolling"),
    ('half_length = "3.7 mm"', 'half_length = "1e-300 m"',
     "s.toml:10: contact.half_length must be from 1 um to 10 m to make a brush "
     "(got 1e-300 m)"),
    ('half_width = "9 mm"', 'half_width = "1e-308 um"',
     "s.toml:11: contact.half_width must be from 1 um to 10 m to make a brush "
     "(got 1e-314 m)"),
    ('radius = "41 mm"', 'radius = "20 m"',
     "s.toml:6: wheel.radius must be from 1 um to 10 m to make a brush (got 20 m)"),
])
def test_physical_ranges(compound_a_text, old, new, expected):
    assert error(sub(compound_a_text, old, new)) == expected


def test_ninety_degrees_less_a_little_is_a_slip_angle(compound_a_text):
    text = sub(compound_a_text, 'stop = "45 deg"', 'stop = "89.9 deg"')
    assert loads_scenario(text).test[0].slip_angle[-1] == pytest.approx(math.radians(89.9))


def test_a_half_width_that_gives_no_finite_stiffness(compound_a_text):
    text = sub(compound_a_text, 'half_width = "9 mm"', 'half_width = "1 um"')
    text = sub(text, 'kb = "7.6 N/mm^2"', 'kb = "1e308 N/m^2"')
    # k = kb / (2 b) = 1e308 / 2e-6 overflows
    assert error(text) == ("s.toml:15: tread.kb with contact.half_width = 1e-06 m gives a "
                           "stiffness per unit area k of inf N/m^3; it must be finite and > 0")


def test_a_power_law_half_length_out_of_range_at_a_test_load(compound_a_text):
    power = 'half_length = { reference_load = "65 N", reference = "3.7 mm", exponent = 2 }'
    text = sub(sub(compound_a_text, 'half_length = "3.7 mm"', power), '\nload = "65 N"',
               '\nload = "1e6 N"')
    # a = 3.7 mm (1e6 / 65)^2 = 875.7 km
    assert error(bristle(text)) == (
        "s.toml:27: test[0].load 1e+06 N gives a contact half length a = 875740 m "
        "(power-law contact.half_length); it must be from 1 um to 10 m")


def test_one_cell_is_refused_and_a_coarse_grid_warned(compound_a_text, caplog):
    text = bristle(compound_a_text)
    assert error(text + "\n[grid]\nnx = 1\n") == (
        "s.toml:31: grid.nx must be >= 2 (got 1): a bristle is carried from the cell where it "
        "enters to the next one; give >= 20 for forces within about 5 %")
    with caplog.at_level(logging.WARNING, logger="treadsim"):
        loads_scenario(text + "\n[grid]\nnx = 10\n")
    assert "grid.nx = 10 is coarse" in caplog.text and "(10 %)" in caplog.text


# --------------------------------------------------------------------------- other readers


def test_a_csv_header_unit_goes_through_the_grammar(tmp_path):
    from treadsim.tables import read_table

    path = tmp_path / "c.csv"
    path.write_text("slip_angle [deg],Fy [N/0]\n1,2\n2,3\n")
    with pytest.raises(ScenarioError) as info:
        read_table(path, {"Fy": u.FORCE})
    assert "column 'Fy' unit [N/0] must be a force" in str(info.value)
    assert "a number ('0') inside the unit" in str(info.value)


def test_a_fit_parameter_unit_goes_through_the_grammar():
    from treadsim.analysis.fit.parameters import parameter_spec

    spec = parameter_spec({"tread": {"kb": "7.6 N/mm^2"}}, "tread.kb", None, None, False)
    assert (spec.initial, spec.si_per_unit) == (7.6, pytest.approx(1e6))
    with pytest.raises(ScenarioError, match=r"unit '\*\*9\*\*9 mm' not understood"):
        parameter_spec({"tread": {"kb": "9**9**9 mm"}}, "tread.kb", None, None, False)


def test_mutations_of_a_shipped_scenario_name_their_line():
    """A slice of ``benchmarks/scenario_mutations.py``: no crash, every refusal located."""
    from benchmarks.scenario_mutations import SCENARIOS, cases

    text = (SCENARIOS / "lat100_compound_A.toml").read_text(encoding="utf-8")
    for label, edited in list(cases(text))[:60]:
        try:
            loads_scenario(edited, source="A.toml")
        except ScenarioError as err:
            assert str(err).startswith("A.toml:") and str(err).split(":")[1].isdigit(), label


def test_the_shipped_scenarios_still_load():
    for path in sorted((Path(__file__).parents[2] / "scenarios").glob("*.toml")):
        loads_scenario(path.read_text(encoding="utf-8"), source=path.name)


@pytest.mark.parametrize("value, got", [('"hundred"', "'hundred'"), ("100.5", "100.5"),
                                        ("inf", "inf"), ("0", "0")])
def test_the_least_nx_is_the_same_in_every_message(compound_a_text, value, got):
    # grid.nx needs 2 cells (MIN_NX) whatever is wrong with the value given
    grid = bristle(compound_a_text) + f"\n[grid]\nnx = {value}\n"
    message = error(grid)
    assert message.startswith("s.toml:31: grid.nx must be ") and f"= 2 (got {got}" in message


def test_files_that_are_not_scenario_text_are_refused_before_reading_them_whole(tmp_path):
    """A fuzz trial: `treadsim check /dev/zero` took all 24 GiB of memory (the OOM killer
    ended it, no message), a UTF-16 file was 'utf-8 codec can't decode'. A pipe is read
    (`treadsim check <(sed ... base.toml)`), within the size bound; study files alike."""
    import os
    import threading

    from treadsim import load_scenario
    from treadsim.scenario import MAX_SCENARIO_BYTES
    from treadsim.study.study_file import load_study

    if Path("/dev/zero").exists():
        with pytest.raises(ScenarioError, match="is not a regular file .a device or socket"):
            load_scenario("/dev/zero")
        with pytest.raises(ScenarioError, match="a study file is a TOML text file"):
            load_study("/dev/zero")
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    shipped = Path(__file__).resolve().parents[2] / "scenarios" / "lat100_compound_A.toml"
    writer = threading.Thread(target=lambda: fifo.write_bytes(shipped.read_bytes()))
    writer.start()
    assert load_scenario(fifo).name == "lat100-compound-A"
    writer.join()
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * MAX_SCENARIO_BYTES + b"\n")
    with pytest.raises(ScenarioError, match="big.toml: is larger than 8 MiB"):
        load_scenario(big)
    utf16 = tmp_path / "u16.toml"
    utf16.write_text("[scenario]\n", encoding="utf-16")
    with pytest.raises(ScenarioError, match="u16.toml: is not UTF-8 text .it is UTF-16"):
        load_scenario(utf16)
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b"# ok\nname = \"caf\xe9\"\n")
    with pytest.raises(ScenarioError, match=r"latin.toml: is not UTF-8 text \(byte 0xe9 at "
                                            r"line 2\)"):
        load_scenario(latin)
