"""Ill-posed sliding is never "success" (issue 12): chatter sets the status "ill-posed",
the damping advice is the bound of the margin written out by hand, and the status
survives the results file, the command's exit code and the plots."""

import logging
import math
import re
from pathlib import Path

import h5py
import numpy as np
import pytest
from treadsim_kernels import layout as L

import treadsim
from treadsim.cli import EXIT_FAILED, main
from treadsim.plots import steady_figure, transient_figure
from treadsim.result import CHATTER_ALTERNATIONS, Status, worst_status
from treadsim.solvers.bristle.binding import StepTotals
from treadsim.solvers.bristle.transient import (
    MAX_ZIGZAGS,
    PROGRAMME_INPUTS,
    _zigzag_steps,
    force_zigzags,
)
from treadsim.solvers.well_posedness import (
    damping_advice,
    format_number,
    minimal_damping,
    round_up,
    well_posedness_margin,
)
from treadsim.validation.builders import scenario_text

EXPONENTIAL = ('law = "exponential"\nmu_static = 1.2\nmu_kinetic = 0.6\nv_c = "0.5 m/s"\n'
               'exponent = 1')
STEADY = ('[[test]]\nname = "t"\nspeed = "3.7 km/h"\nload = "65 N"\n'
          'slip_angle = ["10 deg", "20 deg"]\nslip_ratio = 0.0\n')
STEP = ('[[test]]\nname = "step"\nkind = "transient"\nspeed = "3.7 km/h"\nload = "65 N"\n'
        'distance = "30 mm"\nslip_ratio = 0.0\n[test.program]\n'
        'distance = ["0 mm", "15 mm", "20 mm", "30 mm"]\n'
        'slip_angle = ["2 deg", "2 deg", "10 deg", "10 deg"]\n')
DAMPED = 'loss_factor = 0.3\nloss_frequency = "10 Hz"'
SCENARIOS = Path(__file__).parents[2] / "scenarios"

# compound A under uniform pressure on 100 cells, written out by hand: q = F_z / (2a 2b),
# the exponential law's steepest fall (mu_s - mu_k) / v_c at v -> 0, k = k_b / 2b, and the
# margin's time step dx / (2 V) (V_r up to twice the speed)
Q_UNIFORM = 65.0 / (2 * 3.7e-3 * 2 * 9e-3)             # 4.88e5 Pa
SLOPE = (1.2 - 0.6) / 0.5                               # 1.2 s/m
K_AREA = 7.6e6 / (2 * 9e-3)                             # 4.22e8 N/m^3
DT = (2 * 3.7e-3 / 100) / (2 * 3.7 / 3.6)               # 3.6e-5 s
C_NEEDED = Q_UNIFORM * SLOPE - K_AREA * DT              # 5.70e5 N s/m^3
PASSAGE = (3.7 / 3.6) / (2 * 3.7e-3)                    # V / (2a) = 139 Hz


def solved(text: str, **options) -> treadsim.Result:
    return treadsim.solve(treadsim.loads_scenario(text), **options)


def test_worst_status_ranks_interrupted_failed_ill_posed_success():
    s = Status
    assert worst_status() is s.SUCCESS
    assert worst_status(s.SUCCESS, s.ILL_POSED) is s.ILL_POSED
    assert worst_status(s.ILL_POSED, s.FAILED) is s.FAILED
    assert worst_status(s.FAILED, s.INTERRUPTED, s.ILL_POSED) is s.INTERRUPTED
    assert Status("ill-posed") is s.ILL_POSED


def test_round_up_and_format_give_a_bound_in_two_digits():
    assert round_up(5.70386e5) == 5.8e5 and round_up(5.8e5) == 5.8e5
    assert round_up(0.1234) == 0.13 and round_up(9.96) == 10.0 and round_up(0.0) == 0.0
    assert format_number(5.8e5) == "5.8e5" and format_number(1.2) == "1.2"
    assert format_number(139.0) == "139"


def test_chatter_makes_the_test_and_the_run_ill_posed(caplog):
    """Undamped exponential law on 100 cells: both points chatter (more than
    CHATTER_ALTERNATIONS stick/slip changes along the row). The test and the run are
    "ill-posed", not a success; every point still reached its fixed point (converged),
    and the per-point chatter series says which points chatter. The note names the
    damping that makes it well posed on this grid."""
    with caplog.at_level(logging.WARNING):
        result = solved(scenario_text(100, STEADY, friction=EXPONENTIAL))
    t = result.tests[0]
    assert t.status == "ill-posed" and result.status == "ill-posed"
    assert result.success is False
    assert result.message.startswith("test 't': chatter at 2 of 2 point(s)")
    assert t.converged.all()
    assert t.chatter.dtype == np.int64 and np.all(t.chatter > CHATTER_ALTERNATIONS)
    assert "give tread.damping >= " in t.message and "give tread.damping >= " in caplog.text


def test_a_failed_point_ranks_above_chatter(monkeypatch):
    """A chattering test whose last point fails is "failed", not "ill-posed"."""
    import treadsim.solvers.bristle.steady as steady
    original = steady.steady_state

    calls = []

    def second_fails(*args, **kwargs):
        out = original(*args, **kwargs)
        calls.append(1)
        if len(calls) == 2:
            out.converged, out.message = False, "made to fail"
        return out

    monkeypatch.setattr(steady, "steady_state", second_fails)
    result = solved(scenario_text(100, STEADY, friction=EXPONENTIAL), quiet=True)
    assert result.tests[0].status == "failed" and result.status == "failed"
    assert "made to fail" in result.message and "chatter at 2 of 2" in result.message


def test_advice_is_the_margin_bound_by_hand():
    """Uniform pressure: the least damping for margin 1 is q max(-dmu/dv) - k dt =
    5.70e5 N s/m^3, advised rounded up to 5.8e5; on any grid q max(-dmu/dv) = 5.86e5 ->
    5.9e5. The loss factor is quoted at the passage frequency V / (2a) = 139 Hz:
    eta = 2 pi 139 5.8e5 / k = 1.19974 -> 1.2."""
    scenario = treadsim.loads_scenario(scenario_text(100, STEADY, friction=EXPONENTIAL,
                                                     pressure='"uniform"'))
    need = minimal_damping(scenario, scenario.test[0])
    # the slope is sampled from v = 1e-6 m/s up: 1.2 exp(-2e-6), 2e-6 below its limit
    assert need.on_grid == pytest.approx(C_NEEDED, rel=5e-6)
    assert need.any_grid == pytest.approx(Q_UNIFORM * SLOPE, rel=5e-6)
    assert need.frequency == pytest.approx(PASSAGE, rel=1e-12)
    eta = 2 * math.pi * 139 * 5.8e5 / K_AREA
    assert round_up(eta) == 1.2
    assert damping_advice(scenario, scenario.test[0]) == (
        "give tread.damping >= 5.8e5 N*s/m^3 (or tread.loss_factor >= 1.2 at 139 Hz) for a "
        "margin >= 1 on this grid (5.9e5 N*s/m^3 on any grid)")
    # the stated loss frequency is the one the loss factor is quoted at
    stated = treadsim.loads_scenario(scenario_text(
        100, STEADY, friction=EXPONENTIAL, pressure='"uniform"',
        tread_extra='loss_factor = 0.05\nloss_frequency = "10 Hz"'))
    eta_10 = round_up(2 * math.pi * 10 * 5.8e5 / K_AREA)
    assert f"or tread.loss_factor >= {format_number(eta_10)} at 10 Hz" in damping_advice(
        stated, stated.test[0])
    # and that loss factor at that frequency is enough by the margin
    enough = treadsim.loads_scenario(scenario_text(
        100, STEADY, friction=EXPONENTIAL, pressure='"uniform"',
        tread_extra=f'loss_factor = {eta_10!r}\nloss_frequency = "10 Hz"'))
    assert well_posedness_margin(enough, enough.test[0]) >= 1.0


def test_a_loss_factor_no_scenario_accepts_is_not_advised():
    """v_c ten times smaller (0.05 m/s): slope 12 s/m, the least damping q 12 - k dt =
    5.845e6 -> 5.9e6 N s/m^3 (5.86e6 -> 5.9e6 on any grid), which at 139 Hz is the loss
    factor 2 pi 139 5.9e6 / k = 12.2 -> 13, above the 10 that tread.loss_factor accepts:
    the advice gives the damping alone, and a scenario with that damping is well posed."""
    steep = EXPONENTIAL.replace('v_c = "0.5 m/s"', 'v_c = "0.05 m/s"')
    scenario = treadsim.loads_scenario(scenario_text(100, STEADY, friction=steep,
                                                     pressure='"uniform"'))
    c = Q_UNIFORM * (1.2 - 0.6) / 0.05 - K_AREA * DT
    assert round_up(c) == 5.9e6 and round_up(2 * math.pi * 139 * 5.9e6 / K_AREA) == 13
    assert damping_advice(scenario, scenario.test[0]) == (
        "give tread.damping >= 5.9e6 N*s/m^3 for a margin >= 1 on this grid (5.9e6 N*s/m^3 "
        "on any grid); as a loss factor that is 13 at 139 Hz, more than tread.loss_factor "
        "accepts (10: rubber's tan(delta) peaks near 2): mu may fall too steeply with speed")
    damped = treadsim.loads_scenario(scenario_text(
        100, STEADY, friction=steep, pressure='"uniform"',
        tread_extra='damping = "5.9e6 N*s/m^3"'))
    assert well_posedness_margin(damped, damped.test[0]) >= 1.0


def test_the_advised_damping_removes_chatter_and_half_of_it_does_not(caplog):
    """The same scenario with 1.05 times the advised damping: no warning, no chatter,
    success; with half of it: the check warns, the bristles chatter and the test is
    ill-posed. The check and the result agree."""
    def run(factor: float):
        text = scenario_text(100, STEADY, friction=EXPONENTIAL, pressure='"uniform"',
                             tread_extra=f'damping = "{factor * C_NEEDED!r} N*s/m^3"')
        caplog.clear()
        with caplog.at_level(logging.WARNING):
            result = solved(text)
        return result, caplog.text

    enough, said = run(1.05)
    assert enough.success and enough.tests[0].message == "" and "ill-posed" not in said
    assert np.all(enough.tests[0].chatter <= CHATTER_ALTERNATIONS)
    half, said = run(0.5)
    assert half.status == "ill-posed" and half.tests[0].status == "ill-posed"
    assert "sliding is ill-posed on this grid" in said and "give tread.damping >= 5.8e5" in said
    assert np.any(half.tests[0].chatter > CHATTER_ALTERNATIONS)


def test_zigzag_counts_one_step_reversals_above_the_floor():
    """A ramp of 0.26 N per step with +1, -1, +1, -1, +1 N added on steps 10..14: the
    changes d9..d15 are r+1, r-2, r+2, r-2, r+2, r-1, r, reversing six times in a row,
    so each of steps 10..14 has a change into it, out of it and out of the next that
    alternate, all far above 1e-6 mu F_z; a jitter of 1e-9 N is below that floor; a
    programme that jitters itself excuses the forces."""
    n = 40
    rows = np.zeros((n, L.N_OUT))
    rows[:, L.O_FY] = np.linspace(0.0, 10.0, n)
    rows[10:15, L.O_FY] += np.array([1.0, -1.0, 1.0, -1.0, 1.0])
    rows[20:30, L.O_FX] = 1e-9 * (-1.0) ** np.arange(10)
    totals = StepTotals(rows)

    class Setup:
        mu0, fz = 1.2, 65.0

        class grid:  # noqa: N801 - stands in for the setup's grid
            a = 3.7e-3

    inputs = {k: np.zeros(n) for k in PROGRAMME_INPUTS}
    assert np.flatnonzero(_zigzag_steps(rows[:, L.O_FY], 1e-6 * 1.2 * 65)).tolist() == [
        10, 11, 12, 13, 14]
    assert force_zigzags(totals, inputs, Setup) == 5 > MAX_ZIGZAGS
    inputs["slip_angle"] = np.where(np.arange(n) % 2, 0.01, 0.0)
    assert force_zigzags(totals, inputs, Setup) == 0


def test_transient_chatter_is_ill_posed_and_damped_is_not():
    """The slip-angle step of lat100_compound_A_step on one row, flat road: undamped
    exponential friction chatters (ill-posed, with the advice); with a loss factor of
    0.3 at 10 Hz (margin 2.3) it is a success with no message."""
    bare = solved(scenario_text(100, STEP, friction=EXPONENTIAL), quiet=True)
    t = bare.tests[0]
    assert t.status == "ill-posed" and bare.status == "ill-posed" and not bare.success
    assert t.message.startswith("chatter: the forces zigzag") and "tread.damping >=" in t.message
    damped = solved(scenario_text(100, STEP, friction=EXPONENTIAL, tread_extra=DAMPED))
    assert damped.success and damped.tests[0].message == ""


@pytest.mark.parametrize("name", ["lat100_compound_A_step.toml"])
def test_shipped_transients_do_not_chatter(name):
    """The shipped rigid transient (a Coulomb law: well posed) raises no chatter."""
    scenario = treadsim.load_scenario(SCENARIOS / name)
    scenario = scenario.model_copy(update={"test": [t for t in scenario.test
                                                    if t.kind == "transient"]})
    result = treadsim.solve(scenario)
    assert result.success and all(t.message == "" for t in result.tests)


def test_ill_posed_survives_the_file_the_exit_code_and_the_plots(tmp_path, capsys):
    """`treadsim run` of a chattering scenario exits 1 with the note on stderr; the file
    says "ill-posed" at the root and the test, keeps the chatter series, and reads back
    so; its figures (as `treadsim plot` draws them) say ILL-POSED; a file without the
    chatter series (as older ones) still reads."""
    path = tmp_path / "bare.toml"
    path.write_text(scenario_text(100, STEADY, friction=EXPONENTIAL, name="bare"))
    out = tmp_path / "bare.h5"
    code = main(["run", str(path), "-o", str(out), "--no-plots", "--no-progress"])
    err = capsys.readouterr().err
    assert code == EXIT_FAILED
    assert "chatter at 2 of 2 point(s)" in err and "give tread.damping >= " in err
    with h5py.File(out, "r") as f:
        assert f.attrs["status"] == "ill-posed" and f["tests/t"].attrs["status"] == "ill-posed"
        assert f["tests/t/chatter"].attrs["units"] == "1"
    back = treadsim.read_result(out)
    assert back.status == "ill-posed" and back.success is False
    t = back.tests[0]
    assert t.status == "ill-posed" and np.all(t.chatter > CHATTER_ALTERNATIONS)
    fig = steady_figure(t, back.scenario_name)
    texts = [x.get_text() for ax in fig.axes for x in ax.texts]
    assert texts.count("ILL-POSED") == len(fig.axes)
    assert "ill-posed" in fig._suptitle.get_text()
    assert main(["plot", str(out), "-o", str(tmp_path / "plots")]) == 0
    with h5py.File(out, "r+") as f:             # an older file: no chatter, success
        del f["tests/t/chatter"]
        f.attrs["status"] = "success"
        f["tests/t"].attrs["status"] = "success"
    old = treadsim.read_result(out)
    assert old.success and old.tests[0].chatter is None
    fig = steady_figure(old.tests[0])
    assert all(x.get_text() != "ILL-POSED" for ax in fig.axes for x in ax.texts)


def test_transient_figure_of_an_ill_posed_test_is_marked():
    bare = solved(scenario_text(100, STEP, friction=EXPONENTIAL), quiet=True)
    fig = transient_figure(bare.tests[0])
    assert [x.get_text() for ax in fig.axes for x in ax.texts].count("ILL-POSED") == 3


def test_the_issue_lat100_case_is_ill_posed_and_exits_1(tmp_path, capsys):
    """Issue 12's case: compound A on the LAT100 (scenarios/lat100_compound_A.toml: 100 x
    10 cells, 3.7 km/h, 65 N) with the velocity-weakening treadsim law
    mu = mu0 / (1 + a_mu v), undamped, at -20 deg. It chatters: exit 1, status
    ill-posed, and the advice is the bound k dt + c >= q_max mu0 a_mu by hand (the law
    falls fastest at v = 0, by mu0 a_mu)."""
    text = (SCENARIOS / "lat100_compound_A.toml").read_text()
    text = text.replace('law = "coulomb"\nmu = 1.2', 'law = "treadsim"\nmu0 = 1.2\n'
                        'a_mu = "1.5 s/m"')
    text = text[:text.index("[[test]]")] + (
        '[[test]]\nname = "alpha"\nspeed = "3.7 km/h"\nload = "65 N"\n'
        'slip_angle = ["-20 deg"]\n')
    path = tmp_path / "undamped.toml"
    path.write_text(text)
    code = main(["run", str(path), "-o", str(tmp_path / "u.h5"), "--no-plots",
                 "--no-progress"])
    err = capsys.readouterr().err
    assert code == EXIT_FAILED and "chatter at 1 of 1 point(s)" in err
    scenario = treadsim.load_scenario(path)
    dx = 2 * 3.7e-3 / 100
    # the parabola sampled at the cell centres, normalised to F_z over the 2b width
    shape = 1 - ((np.arange(100) + 0.5) / 50 - 1) ** 2
    q_max = shape.max() * 65.0 / (shape.sum() * dx * 2 * 9e-3)
    want = q_max * 1.2 * 1.5 - K_AREA * dx / (2 * 3.7 / 3.6)
    need = minimal_damping(scenario, scenario.test[0])
    assert need.on_grid == pytest.approx(want, rel=1e-3)
    c = float(re.search(r"tread\.damping >= (\S+) N", err).group(1))
    assert c == round_up(need.on_grid)
