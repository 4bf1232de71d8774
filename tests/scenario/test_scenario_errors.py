"""Every kind of bad input gets one pinned line: file, line, dotted key, expected, found.

Each case is an edit of compound A's base scenario (the ``compound_a_text`` fixture of
``tests/conftest.py``, whose line numbers the messages pin)."""

import functools
import re
from collections.abc import Callable

import pytest

from treadsim import ScenarioError, loads_scenario
from treadsim.cli import main


def error(text: str) -> str:
    with pytest.raises(ScenarioError) as info:
        loads_scenario(text, source="s.toml")
    message = str(info.value)
    assert "\n" not in message
    return message


Edit = Callable[[str], str]


def sub(old: str, new: str) -> Edit:
    """An edit of the base text: its first ``old`` replaced by ``new``."""
    def edit(text: str) -> str:
        assert old in text, old
        return text.replace(old, new, 1)
    return edit


def add(lines: str) -> Edit:
    """An edit of the base text: ``lines`` appended (to its last table, the test)."""
    return lambda text: text + lines


def both(*edits: Edit) -> Edit:
    """The edits one after the other."""
    return lambda text: functools.reduce(lambda t, e: e(t), edits, text)


def test_base_is_valid(compound_a_text):
    s = loads_scenario(compound_a_text)
    assert s.contact.half_length.value == pytest.approx(3.7e-3)
    assert s.tread.kb == pytest.approx(7.6e6)
    assert s.test[0].speed == pytest.approx((3.7 / 3.6,))


CASES = [
    # unknown keys, with did-you-mean
    (sub("mu = 1.2", "mu = 1.2\nmu_statc = 1.0"),
     "s.toml:20: unknown key friction.mu_statc; did you mean 'mu_static'?"),
    (sub("[machine]", "[machin]"), "s.toml:21: unknown key machin; did you mean 'machine'?"),
    (sub('speed = "3.7 km/h"', 'sped = "3.7 km/h"'),
     "s.toml:26: unknown key test[0].sped; did you mean 'speed'?"),
    # missing required keys
    (sub('radius = "41 mm"\n', ""), "s.toml:5: wheel.radius is required but missing"),
    (sub('load = "65 N"\n', ""), "s.toml:24: test[0].load is required but missing"),
    (lambda text: text[:text.index("[[test]]")], "no tests: at least one [[test]] table is required"),
    (sub('law = "coulomb"\nmu = 1.2', 'law = "static-kinetic"\nmu_statc = 1.2\nmu_kinetic = 0.8'),
     "s.toml:19: unknown key friction.mu_statc; did you mean 'mu_static'?"),
    # units and dimensions
    (sub('radius = "41 mm"', "radius = 41"),
     "s.toml:6: wheel.radius must be a length with a unit, e.g. '41 mm' "
     "(got the bare number 41)"),
    (sub('speed = "3.7 km/h"', 'speed = "3.7 N"'),
     "s.toml:26: test[0].speed must be a speed with a unit, e.g. '3.7 km/h' "
     "(got '3.7 N', which is in N [[mass] * [length] / [time] ** 2])"),
    (sub('kb = "7.6 N/mm^2"', 'kb = "7.6 furlong"'),
     "s.toml:15: tread.kb must be a stiffness per unit length with a unit, e.g. '7.6 N/mm^2' "
     "(got '7.6 furlong', which is in fur [[length]])"),
    (sub('kb = "7.6 N/mm^2"', 'kb = "7.6 N/mmm^2"'),
     "s.toml:15: tread.kb must be a stiffness per unit length with a unit, e.g. '7.6 N/mm^2' "
     "(got '7.6 N/mmm^2': 'mmm' is not defined in the unit registry)"),
    (sub('half_width = "9 mm"', 'half_width = "4,5 mm"'),    # pint would read 45 mm
     "s.toml:11: contact.half_width must be a length with a unit, e.g. '41 mm' (got '4,5 mm': "
     "a comma in the number; the decimal point is '.' and there are no thousands separators: "
     "did you mean '4.5 mm'?)"),
    (sub('speed = "3.7 km/h"', 'speed = "3,7 km/h"'),
     "s.toml:26: test[0].speed must be a speed with a unit, e.g. '3.7 km/h' (got '3,7 km/h': "
     "a comma in the number; the decimal point is '.' and there are no thousands separators: "
     "did you mean '3.7 km/h'?)"),
    (sub('stop = "45 deg"', "stop = 45"),
     "s.toml:28: test[0].slip_angle must be an angle with a unit, e.g. '2 deg' "
     "(got the bare number 45)"),
    # signs and ranges
    (sub('kb = "7.6 N/mm^2"', 'kb = "-1.2e5 N/m^2"'),
     "s.toml:15: tread.kb must be > 0 N/m^2 (got -120000 N/m^2)"),
    (sub('load = "65 N"', 'load = "0 N"'), "s.toml:27: test[0].load must be > 0 N (got '0 N')"),
    (sub('half_width = "9 mm"', 'half_width = "-9 mm"'),
     "s.toml:11: contact.half_width must be > 0 m (got -0.009 m)"),
    (sub("mu = 1.2", "mu = 7"), "s.toml:19: friction.mu must be in (0, 5] (got 7.0)"),
    (sub("mu = 1.2", "mu = 0"), "s.toml:19: friction.mu must be in (0, 5] (got 0.0)"),
    (sub("mu = 1.2", "mu = nan"), "s.toml:19: friction.mu must be finite (got nan)"),
    (sub('load = "65 N"', 'load = "inf N"'), "s.toml:27: test[0].load must be finite (got 'inf N')"),
    # sweeps
    (sub('load = "65 N"', "load = []"),
     "s.toml:27: test[0].load is an empty list; give at least one value"),
    (sub("num = 10", "num = 0"), "s.toml:28: test[0].slip_angle sweep num must be an integer >= 1 "
     "(got 0)"),
    # options
    (sub('pressure = "parabolic"', 'pressure = "triangular"'),
     "s.toml:12: contact.pressure.kind must be 'parabolic', 'uniform', 'hertz', 'power' or 'map' "
     "(got 'triangular')"),
    (sub('kind = "flat"', 'kind = "lat100"'),
     "s.toml:22: machine.kind \"lat100\" needs track_radius (disk centre to contact centre), "
     "e.g. track_radius = \"100 mm\""),
    (sub('law = "coulomb"', 'law = "exponential"'),
     "s.toml:19: friction.mu is not a parameter of law 'exponential' "
     "(it takes: mu_static, mu_kinetic, v_c, exponent)"),
    # contradictory with the closed form
    (sub('law = "coulomb"\nmu = 1.2', 'law = "static-kinetic"\nmu_static = 1.2\nmu_kinetic = 0.8'),
     "s.toml:18: friction.law = 'static-kinetic' cannot be honoured by solver 'closed-form' "
     "(it needs a constant mu, 'coulomb'); use solver = \"bristle\""),
    (sub('pressure = "parabolic"', 'pressure = "hertz"'),
     "s.toml:12: contact.pressure = 'hertz' cannot be honoured by solver 'closed-form' "
     "(it needs 'parabolic' or 'uniform'); use solver = \"bristle\""),
    (add('camber = "1 deg"\n'),
     "s.toml:29: test[0].camber = 1 deg cannot be honoured by solver 'closed-form' "
     "(it has no camber model); use solver = \"bristle\""),
    (sub('kb = "7.6 N/mm^2"', 'kb = "7.6 N/mm^2"\nloss_factor = 0.2\nloss_frequency = "10 Hz"'),
     "s.toml:16: tread.loss_factor = 0.2 cannot be honoured by solver 'closed-form' "
     "(it has no bristle damping); use solver = \"bristle\""),
    (add('path_curvature = "0.02 /m"\n'),
     "s.toml:29: test[0].path_curvature = 0.02 1/m cannot be honoured by solver 'closed-form' "
     "(it has no turn slip); use solver = \"bristle\""),
    (sub('solver = "closed-form"', 'solver = "fem"'),
     "s.toml:3: scenario.solver must be one of 'bristle', 'closed-form' (got 'fem')"),
    # half length forms
    (both(sub('half_length = "3.7 mm"', 'half_length = { load = ["35 N", "115 N"], '
              'length = ["3.0 mm", "4.4 mm"] }'), sub('load = "65 N"', 'load = "130 N"')),
     "s.toml:27: test[0].load 130 N lies outside the measured range of "
     "contact.half_length.load [35, 115] N; extend the table"),
    (sub('half_length = "3.7 mm"', 'half_length = { load = ["35 N"], length = ["3.0 mm", "4 mm"] }'),
     "s.toml:10: contact.half_length.load and length must have the same number of values "
     "(got 1 and 2)"),
    # names, TOML syntax, duplicates
    (add('\n[[test]]\nname = "alpha-sweep"\nspeed = "1 m/s"\nload = "65 N"\n'),
     "s.toml:31: test[1].name: test names must be unique (repeated: alpha-sweep)"),
    (sub('name = "alpha-sweep"', 'name = "a/b"'),
     "s.toml:25: test[0].name must be a name without '/' that does not start with '.' or a "
     "space (got 'a/b')"),
    (sub("mu = 1.2", "mu = "), "s.toml:19: is not valid TOML: Invalid value (at line 19, column 6)"),
    (sub('kind = "flat"', 'kind = "flat"\ntrack_radius = "1 m"'),
     "s.toml:23: machine.track_radius, disk_radius and disk_centre apply only to kind \"lat100\""),
    # relations between keys
    (sub('kind = "flat"', 'kind = "lat100"\ntrack_radius = "200 mm"'),
     "s.toml:23: machine.track_radius (0.2 m) must be smaller than the disk radius (0.175 m)"),
    (sub('kind = "flat"', 'kind = "lat100"\ntrack_radius = "5 mm"'),
     "s.toml:23: machine.track_radius (0.005 m) must exceed contact.half_width (0.009 m): the disk "
     "centre would lie under the contact"),
    (sub('kind = "flat"', 'kind = "lat100"\ntrack_radius = "170 mm"'),
     "s.toml:23: machine.track_radius + contact.half_width (0.179 m) exceeds the disk radius (0.175 m): "
     "the contact would overhang the disk"),
    (both(sub('solver = "closed-form"', 'solver = "bristle"'),
          add('[carcass]\nmodel = "elastic"\nestimate = "grosch-wheel"\nhub_radius = "50 mm"\n')),
     's.toml:32: carcass.hub_radius (0.05 m) must be smaller than wheel.radius (0.041 m) for '
     'estimate = "grosch-wheel"'),
    (sub('law = "coulomb"\nmu = 1.2', 'law = "static-kinetic"\nmu_static = 0.8\nmu_kinetic = 1.2'),
     "s.toml:20: friction.mu_kinetic (1.2) must not exceed mu_static (0.8)"),
    (sub('half_width = "9 mm"', 'half_width = "12 mm"'),
     "s.toml:11: contact.half_width (0.012 m) is more than half the wheel width (0.019 m)"),
    (add("slip_ratio = -1.0\n"),
     "s.toml:29: test[0].slip_ratio must be > -1: the wheel must roll (got -1.0; kappa = -1 is a locked wheel)"),
    (add("fields = 1\n"), "s.toml:29: test[0].fields must be a valid boolean (got 1)"),
    (add('[test.program]\ndistance = ["0 mm"]\n'),
     's.toml:29: test[0].program applies only to transient tests (kind = "transient")'),
    (sub('kb = "7.6 N/mm^2"', 'kb = "7.6 N/mm^2"\nloss_factor = 0.2\nloss_frequency = "6 rad/s"'),
     "s.toml:17: tread.loss_frequency must be a frequency with a unit, e.g. '1 Hz' (got '6 rad/s': an angular velocity; give the frequency f in Hz, omega = 2 pi f)"),
    (sub('half_length = "3.7 mm"', 'half_length = { cornering_stiffness = "500 N" }'),
     "s.toml:10: contact.half_length.cornering_stiffness must be a cornering stiffness with a "
     "unit, e.g. '210 N/rad' (got '500 N', which has no angle unit: write it per rad or per "
     "deg, they differ 57-fold)"),
    # a decimal comma in a plain number: quoted, unquoted (not TOML), in a test
    (sub("mu = 1.2", 'mu = "1,2"'),
     "s.toml:19: friction.mu must be a plain number (got '1,2': a decimal comma? use 1.2)"),
    (sub("mu = 1.2", "mu = 0,5"),
     "s.toml:19: is not valid TOML: Expected newline or end of document after a statement (at "
     "line 19, column 7); a decimal comma? use 0.5"),
    (sub("mu = 1.2", 'mu = "1,250"'),          # three digits: maybe a thousands separator
     "s.toml:19: friction.mu must be a plain number (got '1,250': a decimal comma? use 1.250 "
     "(or 1250))"),
    (sub("mu = 1.2", "mu = 1.2.3  # was = 1,2"),   # a comma in the comment is not the value
     "s.toml:19: is not valid TOML: Expected newline or end of document after a statement (at "
     "line 19, column 9)"),
    (add('slip_ratio = "-0,05"\n'),
     "s.toml:29: test[0].slip_ratio must be a number, a list, a sweep table or \"free\" (got "
     "'-0,05': a decimal comma? use -0.05)"),
    (sub('half_length = "3.7 mm"', "half_length = 3.7"),
     "s.toml:10: contact.half_length must be a length with a unit, e.g. '41 mm' (got the bare number 3.7)"),
]


@pytest.mark.parametrize("edit,expected", CASES, ids=range(len(CASES)))
def test_error_message(edit, expected, compound_a_text):
    message = error(edit(compound_a_text))
    assert message == expected or message == f"s.toml: {expected}"


def test_pressure_map_missing_and_malformed(tmp_path, compound_a_text):
    text = sub('pressure = "parabolic"', 'pressure = { map = "p.csv" }')(compound_a_text)
    text = sub('solver = "closed-form"', 'solver = "closed-form"')(text)
    path = tmp_path / "s.toml"
    path.write_text(text)
    from treadsim import load_scenario
    with pytest.raises(ScenarioError, match=re.escape(
            f"contact.pressure.map file not found: {tmp_path / 'p.csv'}")):
        load_scenario(path)
    (tmp_path / "p.csv").write_text("x [mm],y [mm],pressure [kPa]\n0,0,100\n1,0,abc\n2,1,3\n")
    with pytest.raises(ScenarioError, match="row 3, column 'pressure' is not a number "
                                            r"\(got 'abc'\)"):
        load_scenario(path)
    (tmp_path / "p.csv").write_text("x [mm],y [mm],p [kPa]\n0,0,100\n")
    with pytest.raises(ScenarioError, match="has no column 'pressure'"):
        load_scenario(path)
    (tmp_path / "p.csv").write_text("x [mm],y [furlongz],pressure [kPa]\n0,0,1\n1,0,1\n0,1,1\n")
    with pytest.raises(ScenarioError, match=r"column 'y' unit \[furlongz\]"):
        load_scenario(path)


def test_cli_bad_input_exit_2_and_no_file(tmp_path, capsys, compound_a_text):
    bad = tmp_path / "bad.toml"
    bad.write_text(sub("mu = 1.2", "mu = -1")(compound_a_text))
    out = tmp_path / "out.h5"
    assert main(["run", str(bad), "-o", str(out), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == f"treadsim: {bad}:19: friction.mu must be in (0, 5] (got -1.0)"
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == [bad]


def test_cli_missing_file_and_refuses_overwrite(tmp_path, capsys, compound_a_text):
    assert main(["check", str(tmp_path / "nope.toml")]) == 2
    assert capsys.readouterr().err.strip() == (
        f"treadsim: {tmp_path / 'nope.toml'}: scenario file not found")
    good = tmp_path / "good.toml"
    good.write_text(compound_a_text)
    out = tmp_path / "out.h5"
    out.write_bytes(b"precious")
    assert main(["run", str(good), "-o", str(out), "--no-plots"]) == 2
    assert "exists; use --overwrite" in capsys.readouterr().err
    assert out.read_bytes() == b"precious"


def test_closed_stdout_is_not_a_traceback():
    """`treadsim check ... | head -0`: the reader closes the pipe; exit 141, no traceback."""
    import subprocess
    import sys
    from pathlib import Path

    scenario = Path(__file__).parents[2] / "scenarios" / "lat100_compound_A.toml"
    proc = subprocess.Popen([sys.executable, "-m", "treadsim.cli", "check", str(scenario)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()                                   # the reader goes away at once
    err = proc.stderr.read().decode()
    assert proc.wait() == 141
    assert "Traceback" not in err and "Exception ignored" not in err


def test_internal_error_is_one_line(monkeypatch, capsys):
    import treadsim.cli as cli

    def broken(args):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(cli, "_check", broken)
    assert cli.main(["check", "x.toml"]) == 3
    err = capsys.readouterr().err.strip()
    assert err == ("treadsim: internal error (ZeroDivisionError: float division by zero); "
                   "this is a bug in treadsim - rerun with -v for the traceback and report it")



def test_what_is_the_key_and_the_detail_without_the_place():
    from treadsim.errors import ScenarioError

    err = ScenarioError("must be in (0, 5] (got 7.0)", file="w.toml", key="friction.mu", line=3)
    assert err.what == "friction.mu must be in (0, 5] (got 7.0)"
    assert str(err) == "w.toml:3: friction.mu must be in (0, 5] (got 7.0)"
    comma = ScenarioError(", disk_radius and disk_centre apply only to kind \"lat100\"",
                          key="machine.track_radius")
    assert comma.what == 'machine.track_radius, disk_radius and disk_centre apply only to kind "lat100"'
    assert ScenarioError("no tests").what == "no tests"
