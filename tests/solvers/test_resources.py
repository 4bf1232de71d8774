"""Resource estimates (treadsim.resources): counts and bytes by hand, refusals at check time."""

import math
import time
import tracemalloc

import pytest

import treadsim
from treadsim.cli import main
from treadsim.errors import ScenarioError, TreadsimError
from treadsim.resources import (
    CLOSED_FORM_SECONDS_PER_POINT,
    RATES,
    estimate_scenario,
    format_bytes,
    memory_limit,
    parse_size,
)
from treadsim.scenario import loads_scenario as read_only
from treadsim.validation.builders import scenario_text, steady_test, transient_test

THREE_ANGLES = '["1 deg", "2 deg", "3 deg"]'


def _text(nx: int, ny: int, tests: str | None = None, **kw) -> str:
    tests = tests or steady_test(slip_angle=THREE_ANGLES)
    return scenario_text(nx, tests, ny=ny, **kw)


def test_small_grid_counts_and_state_bytes_by_hand():
    # 10 x 4 grid, 3 points, rigid coulomb, slip ratio given (no free rolling)
    est = estimate_scenario(read_only(_text(10, 4), "s.toml")).tests[0]
    n_x, n_y = 10, 4
    cells = n_x * n_y
    assert (est.bristles, est.points, est.kernel) == (40, 3, "rigid-coulomb")
    # one pass and its check step; at most steady_state.max_passes (default 50) of them
    assert (est.steps, est.max_steps, est.solves) == (n_x + 1, 50 * (n_x + 1), 1)
    assert est.updates == 3 * (n_x + 1) * cells                   # 1320
    assert est.max_updates == 50 * est.updates
    # ex, ey float64, sliding uint8, the grid's pressure shape, q_z, and the larger of
    # row_out (n_x steps, n_y rows, 6 totals, float64) and building the grid (33 B)
    per_cell = 8 + 8 + 1 + 8 + 8 + 6 * 8
    per_step = 6 * 8 + 5 * 8 + 9 * 8                          # out, drive, eout rows
    assert est.state_bytes == cells * per_cell + n_x * per_step   # 3240 + 1600
    # 13 float series, passes int64, converged bool, per point
    assert est.results_bytes == 3 * (13 * 8 + 8 + 1)
    assert est.fields_bytes == 0


def test_fields_bytes_by_hand():
    tests = steady_test(slip_angle=THREE_ANGLES, extra="fields = true\n")
    est = estimate_scenario(read_only(_text(10, 4, tests), "s.toml")).tests[0]
    # ex, ey, qz, vsx, vsy, limit float64 and stick bool per point and cell, and on this
    # rigid carcass the power density, tip_vx, tip_vy float64; x and y
    assert est.fields_bytes == 3 * (40 * (6 * 8 + 1 + 3 * 8) + 8 * (10 + 4))


def test_elastic_counts_expected_passes_and_max_passes():
    carcass = 'model = "elastic"\nlateral_stiffness = "100 N/mm"'
    sc = read_only(_text(10, 4, carcass=carcass, steady_state="max_passes = 7"), "s.toml")
    est = estimate_scenario(sc).tests[0]
    assert est.kernel == "elastic-coulomb"
    assert est.updates == 3 * 5 * 10 * 40          # 5 passes expected (EXPECTED_ELASTIC_PASSES)
    assert est.max_updates == 3 * 7 * 10 * 40      # at max_passes


def test_free_rolling_counts_secant_limit():
    from treadsim.validation.builders import LAT100

    sc = read_only(_text(10, 4, steady_test(slip_angle=THREE_ANGLES, slip_ratio=None),
                         machine=LAT100), "s.toml")
    est = estimate_scenario(sc).tests[0]
    assert (est.solves, est.max_solves) == (1, 41)  # MAX_FREE_ITER + 1 secant solves


def test_transient_steps_by_hand():
    # a = 3.7 mm, n_x = 20: dx = 0.37 mm; 30 mm -> ceil(81.08) = 82 steps
    sc = read_only(_text(20, 2, transient_test("30 mm")), "s.toml")
    est = estimate_scenario(sc).tests[0]
    assert est.steps == math.ceil(30.0 / (2 * 3.7 / 20)) == 82
    assert est.updates == 82 * 40


def test_points_multiply_over_sweeps():
    tests = ('[[test]]\nname = "grid"\nspeed = ["1 m/s", "2 m/s"]\nload = "65 N"\n'
             'slip_angle = { start = "0 deg", stop = "10 deg", num = 11 }\n'
             'slip_ratio = [0.0, 0.01, 0.02]\n')
    est = estimate_scenario(read_only(_text(10, 1, tests), "s.toml")).tests[0]
    assert est.points == 2 * 11 * 3


def test_closed_form_has_no_bristle_updates():
    tests = steady_test(slip_angle=THREE_ANGLES)
    sc = read_only(scenario_text(None, tests, solver="closed-form", carcass=None), "s.toml")
    est = estimate_scenario(sc).tests[0]
    assert est.kernel == "closed-form" and est.updates == 0 and est.points == 3
    # time at the iteration limits: the same 3 closed-form points (no steps to scale by)
    assert est.max_seconds == est.seconds == 3 * CLOSED_FORM_SECONDS_PER_POINT


def test_check_of_a_closed_form_scenario_prints_its_table(tmp_path, capsys):
    path = tmp_path / "cf.toml"
    path.write_text(scenario_text(None, steady_test(slip_angle=THREE_ANGLES),
                                  solver="closed-form", carcass=None), encoding="utf-8")
    assert main(["check", str(path)]) == 0
    assert "closed-form" in capsys.readouterr().out


def test_parse_size():
    assert parse_size("1000") == 1000
    assert parse_size("2 GiB") == 2 * 2**30
    assert parse_size("1.5MB") == 1_500_000
    with pytest.raises(ValueError):
        parse_size("lots")


def test_memory_limit_from_env(monkeypatch):
    monkeypatch.setenv("TREADSIM_MEMORY_LIMIT", "3 MiB")
    assert memory_limit()[0] == 3 * 2**20
    monkeypatch.setenv("TREADSIM_MEMORY_LIMIT", "huge")
    with pytest.raises(TreadsimError, match="TREADSIM_MEMORY_LIMIT"):
        memory_limit()


def test_memory_limit_default_is_a_fraction_of_available(monkeypatch):
    monkeypatch.delenv("TREADSIM_MEMORY_LIMIT", raising=False)
    limit, source = memory_limit()
    assert limit is None or (limit > 0 and "available" in source)


def test_large_grid_refused_at_grid_line_with_estimate_and_limit(monkeypatch):
    monkeypatch.setenv("TREADSIM_MEMORY_LIMIT", "1 MB")
    text = _text(1000, 100)      # 1e5 bristles x ~81 B = ~8 MB of state
    line = text.splitlines().index("nx = 1000") + 1
    t0 = time.perf_counter()
    with pytest.raises(ScenarioError) as info:
        treadsim.loads_scenario(text, source="big.toml")
    assert time.perf_counter() - t0 < 1.0
    msg = str(info.value)
    assert msg.startswith(f"big.toml:{line}: grid.nx ")
    assert "(test 'sweep': " in msg and "limit of 977 KiB (TREADSIM_MEMORY_LIMIT=1 MB)" in msg
    assert "about 7.88 MiB" in msg   # 100000 x 81 B + 1000 x 160 B = 8.26e6 B = 7.88 MiB


def test_many_points_refused_at_the_sweep_line(monkeypatch):
    monkeypatch.setenv("TREADSIM_MEMORY_LIMIT", "1 MB")
    tests = steady_test(slip_angle='{ start = "0 deg", stop = "10 deg", num = 20000 }')
    text = _text(10, 1, tests)
    line = next(i for i, s in enumerate(text.splitlines(), 1) if s.startswith("slip_angle"))
    with pytest.raises(ScenarioError, match=rf"^s\.toml:{line}: test\[0\]\.slip_angle "):
        treadsim.loads_scenario(text, source="s.toml")


def test_fields_that_make_the_run_large_are_named_with_fields_false(monkeypatch):
    # 1000 points with fields on a 100 x 10 grid: about 1000 x 1000 x 73 B = 73 MB of
    # fields against ~0.1 MB of state; refused at the fields line, with the way out
    monkeypatch.setenv("TREADSIM_MEMORY_LIMIT", "10 MB")
    tests = steady_test(slip_angle='{ start = "0 deg", stop = "10 deg", num = 1000 }',
                        extra="fields = true\n")
    text = _text(100, 10, tests)
    est = estimate_scenario(read_only(text, "s.toml")).tests[0]
    assert est.fields_bytes > 0.9 * est.peak_bytes
    line = next(i for i, s in enumerate(text.splitlines(), 1) if s == "fields = true")
    with pytest.raises(ScenarioError) as info:
        treadsim.loads_scenario(text, source="s.toml")
    msg = str(info.value)
    assert msg.startswith(f"s.toml:{line}: test[0].fields makes the run need about ")
    assert msg.endswith("; give fields = false in test 'sweep', or use a coarser grid, fewer "
                        "points or a shorter distance, or split the scenario")


def test_long_transient_refused_at_its_distance(monkeypatch):
    monkeypatch.setenv("TREADSIM_MEMORY_LIMIT", "100 MB")
    text = _text(100, 10, transient_test("1 km"))
    est = estimate_scenario(read_only(text, "s.toml")).tests[0]
    assert est.steps == math.ceil(1000.0 / (2 * 3.7e-3 / 100))   # 13.5 million steps
    with pytest.raises(ScenarioError, match=r"test\[0\]\.distance .*13,513,514 steps"):
        treadsim.loads_scenario(text, source="s.toml")


def test_counts_beyond_int64_refused(monkeypatch):
    """nx = 1e23 is refused by the reader's range (at most 1e9 bristles); a transient of
    1e30 m needs 1e30 / (2a/nx) = 1.35e34 steps, beyond int64: refused at its distance."""
    monkeypatch.delenv("TREADSIM_MEMORY_LIMIT", raising=False)
    with pytest.raises(ScenarioError, match=r"grid\.nx must be at most 1e\+09"):
        treadsim.loads_scenario(_text(10**23, 1), source="s.toml")
    text = _text(100, 10, transient_test("1e30 m"))
    with pytest.raises(ScenarioError, match=r"test\[0\]\.distance needs 1\.35e\+34 steps"
                                            r".*int64"):
        treadsim.loads_scenario(text, source="s.toml")


def test_check_prints_the_table_and_refuses_with_exit_2(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("TREADSIM_MEMORY_LIMIT", raising=False)
    path = tmp_path / "s.toml"
    path.write_text(_text(10, 4))
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "# resources" in out and "1.32e+03" in out and "sweep" in out
    monkeypatch.setenv("TREADSIM_MEMORY_LIMIT", "1000")
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "more than the limit of 1000 B" in err


def test_run_refuses_before_solving(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("TREADSIM_MEMORY_LIMIT", "1000")
    path = tmp_path / "s.toml"
    path.write_text(_text(10, 4))
    assert main(["run", str(path), "-o", str(tmp_path / "o.h5"), "--no-plots"]) == 2
    assert not (tmp_path / "o.h5").exists()
    assert "memory" in capsys.readouterr().err


def test_memory_error_while_solving_is_a_failed_result(monkeypatch):
    from treadsim.solvers.bristle import method

    def exhausted(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(method, "solve_steady", exhausted)
    result = treadsim.solve(treadsim.loads_scenario(_text(10, 4)), quiet=True)
    assert result.status == "failed" and not result.success
    assert result.message.startswith("out of memory while solving test 'sweep'")


def test_rates_are_positive():
    assert all(r > 0 for r in RATES.values())
    assert format_bytes(1536) == "1.5 KiB"


def test_estimate_against_tracemalloc_peak(monkeypatch):
    """The estimated peak against the traced peak of a real solve (NumPy allocations are
    traced; the kernels allocate nothing): within 0.8 .. 1.5 of it."""
    monkeypatch.delenv("TREADSIM_MEMORY_LIMIT", raising=False)
    tests = steady_test(slip_angle='{ start = "0 deg", stop = "10 deg", num = 4 }',
                        extra="fields = true\n")
    scenario = treadsim.loads_scenario(_text(400, 50, tests))
    estimate = estimate_scenario(scenario).peak_bytes
    treadsim.solve(scenario, quiet=True)       # compile / load the kernels first
    tracemalloc.start()
    try:
        treadsim.solve(scenario, quiet=True)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert 0.8 <= estimate / peak <= 1.5


def test_memory_error_in_check_or_start_up_is_one_line_exit_2(tmp_path, monkeypatch, capsys):
    import importlib

    import treadsim.scenario

    solve_module = importlib.import_module("treadsim.solve")   # treadsim.solve: the function

    def exhausted(*args, **kwargs):
        raise MemoryError

    path = tmp_path / "s.toml"
    path.write_text(_text(10, 4))
    monkeypatch.setattr(treadsim.scenario, "load_scenario", exhausted)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "out of memory while checking the scenario" in err
    monkeypatch.setattr(solve_module, "load_scenario", exhausted)
    assert main(["run", str(path), "-o", str(tmp_path / "o.h5"), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "out of memory" in err
