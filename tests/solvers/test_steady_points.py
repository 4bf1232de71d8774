"""Points of a steady sweep in parallel (issue 14 item 1): every scheduling choice gives
bitwise the results of the serial driver (one thread, point by point).

The reference is ``solve(..., threads=1)``: no batches, every kernel call on the calling
thread. Each choice of :func:`rigid_points.schedule` is forced in turn (the size limit
that keeps small calls serial switched off), so the parallel kernels run on these tiny
grids too.
"""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest
from solvers.test_reproducible import assert_bitwise_equal
from treadsim_kernels import advance_rigid, ensure_compiled
from treadsim_kernels import layout as L
from treadsim_kernels.advance_points import KERNELS, row_loop

import treadsim
from treadsim import interrupts
from treadsim.result import Status
from treadsim.solvers.bristle import rigid_points, steady_batch
from treadsim.validation.builders import COULOMB, EXPONENTIAL, FLAT, LAT100, scenario_text

SWEEP = ('[[test]]\nname = "sweep"\nspeed = "3.7 km/h"\nload = "65 N"\nslip_ratio = 0.0\n'
         'slip_angle = { start = "0 deg", stop = "40 deg", num = 9 }\nfields = true\n')
LOADS = ('[[test]]\nname = "loads"\nspeed = "3.7 km/h"\nslip_ratio = 0.02\n'
         'slip_angle = "5 deg"\nload = { start = "30 N", stop = "90 N", num = 5 }\n')


FREE = ('[[test]]\nname = "free"\nspeed = "3.7 km/h"\nload = "65 N"\nslip_ratio = "free"\n'
        'slip_angle = { start = "0 deg", stop = "40 deg", num = 9 }\nfields = true\n')
"""A freely rolling sweep (:class:`FreeBatch`): each point iterates on its slip ratio."""


def _scenario(friction: str, tread_extra: str = "", steady: str | None = None,
              tests: str = SWEEP + LOADS, machine: str = FLAT):
    return treadsim.loads_scenario(scenario_text(24, tests, ny=5, friction=friction,
                                                 tread_extra=tread_extra,
                                                 steady_state=steady, machine=machine))


def _schedule_always(monkeypatch, how: str) -> None:
    """Force :func:`rigid_points.schedule` to ``how`` and let batches run however small
    (:func:`rigid_points.batch_pays`)."""
    monkeypatch.setattr(rigid_points, "schedule", lambda *args, **kw: how)
    monkeypatch.setattr(rigid_points, "PARALLEL_MIN_UPDATES", 0)


def _force_schedule(monkeypatch, how: str) -> list[int]:
    """:func:`_schedule_always`; the sizes of the batches that
    :func:`steady_batch.run_points` runs go into the list returned."""
    _schedule_always(monkeypatch, how)
    calls: list[int] = []
    run = steady_batch.run_points
    monkeypatch.setattr(steady_batch, "run_points",
                        lambda *a: calls.append(len(a[0])) or run(*a))
    return calls


def _signal_at_second_batch(monkeypatch) -> list[int]:
    """SIGINT to this process as :func:`steady_batch.run_points` starts its second call;
    the sizes of the calls go into the list returned."""
    sizes: list[int] = []
    run = steady_batch.run_points

    def signalled(*args):
        sizes.append(len(args[0]))
        if len(sizes) == 2:
            os.kill(os.getpid(), signal.SIGINT)
        return run(*args)

    monkeypatch.setattr(steady_batch, "run_points", signalled)
    return sizes


def _free_rolling_scenario(folder):
    """:data:`FREE` on the LAT100 with a pressure map higher on one side (as
    ``test_bristle.test_free_rolling_drives_fx_to_zero``): the disk's spin slips the rows
    longitudinally in opposite senses, so F_x(kappa = 0) != 0 and the points iterate."""
    rows = ["x [mm],y [mm],pressure [kPa]"]
    for x in np.linspace(-3.7, 3.7, 9):
        for y in np.linspace(-9, 9, 7):
            rows.append(f"{x},{y},{(1 - (x / 3.7) ** 2) * (1.5 + y / 9) * 100}")
    (folder / "p.csv").write_text("\n".join(rows) + "\n")
    path = folder / "free.toml"
    path.write_text(scenario_text(24, FREE, ny=5, pressure='{ map = "p.csv" }',
                                  machine=LAT100))
    return treadsim.load_scenario(path)


@pytest.mark.parametrize("how", ["points", "rows", "serial"])
def test_free_rolling_batches_are_bitwise_the_serial_driver(how, monkeypatch, tmp_path):
    """The points' secant iterations in lockstep, one kernel call per iteration: every
    point's slip ratio, forces, passes and fields are the serial driver's bits; F_x
    vanishes at each (|F_x| <= 1e-7 mu F_z, the iteration's own stopping test)."""
    scenario = _free_rolling_scenario(tmp_path)
    serial = treadsim.solve(scenario, threads=1, quiet=True)
    test = serial.tests[0]
    assert np.all(np.abs(test.fx) <= 1e-7 * 1.2 * 65.0) and np.all(test.converged)
    assert np.all(test.passes >= 3) and np.all(test.slip_ratio != 0.0)   # secant steps
    calls = _force_schedule(monkeypatch, how)
    batched = treadsim.solve(scenario, threads=2, quiet=True)
    assert len(calls) >= 3 and max(calls) >= 2, "no lockstep batch ran"
    assert_bitwise_equal(serial, batched, f"free rolling, {how}")


def test_free_rolling_point_without_rolling_speed_fails_as_in_the_serial_driver(
        monkeypatch, tmp_path):
    """A first secant step below kappa = -1 (here: a brush slip stiffness 1e4 times too
    small for the first step) leaves no rolling speed: the serial driver fails the point
    with its message; the batch must do the same, bitwise."""
    from treadsim.solvers.bristle.steady import FreeRolling

    init = FreeRolling.__init__

    def soft(self, setup):
        init(self, setup)
        self.c_x *= 1e-4

    monkeypatch.setattr(FreeRolling, "__init__", soft)
    scenario = _free_rolling_scenario(tmp_path)
    serial = treadsim.solve(scenario, threads=1, quiet=True)
    test = serial.tests[0]
    assert not test.converged.any() and np.isnan(test.fy).all()
    assert "leaves no forward rolling speed" in serial.message
    calls = _force_schedule(monkeypatch, "points")
    batched = treadsim.solve(scenario, threads=2, quiet=True)
    assert calls, "no batch ran"
    assert batched.message == serial.message
    assert_bitwise_equal(serial, batched, "no rolling speed")


def test_a_signal_during_a_free_rolling_batch_keeps_the_solved_prefix(monkeypatch, tmp_path):
    """SIGINT while the lockstep batch runs its second kernel call: the batch stops before
    its next solve; the points kept (those solved, in order) are the serial sweep's, and
    fewer kernel calls ran than without the signal."""
    scenario = _free_rolling_scenario(tmp_path)
    serial = treadsim.solve(scenario, threads=1, quiet=True).tests[0]
    whole = _force_schedule(monkeypatch, "points")
    treadsim.solve(scenario, threads=2, quiet=True)
    n_calls = len(whole)
    sizes = _signal_at_second_batch(monkeypatch)
    with interrupts.handling():
        stopped = treadsim.solve(scenario, threads=2, quiet=True).tests[0]
    assert stopped.status == Status.INTERRUPTED
    assert len(sizes) == 2 < n_calls
    k = len(stopped.fy)
    assert k < serial.n_points
    assert stopped.fy.tobytes() == serial.fy[:k].tobytes()
    assert stopped.slip_ratio.tobytes() == serial.slip_ratio[:k].tobytes()


CASES = {
    "coulomb": (COULOMB, "", None),
    "isotropic": (EXPONENTIAL, "loss_factor = 0.3\nloss_frequency = \"10 Hz\"", None),
    "general": (COULOMB, "kx_over_ky = 0.7", None),
}


@pytest.mark.parametrize("how", ["points", "rows", "serial"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_each_schedule_is_bitwise_the_serial_driver(case, how, monkeypatch):
    friction, extra, steady = CASES[case]
    scenario = _scenario(friction, extra, steady)
    serial = treadsim.solve(scenario, threads=1, quiet=True)
    calls = _force_schedule(monkeypatch, how)
    batched = treadsim.solve(scenario, threads=2, quiet=True)
    assert calls and max(calls) >= 2, "no batch ran"
    assert_bitwise_equal(serial, batched, f"{case}, {how}")


@pytest.mark.parametrize("warm", ["true", "false"])
def test_points_that_need_more_passes_keep_the_serial_bits(warm, monkeypatch):
    """A rigid point converges at its first pass (its check step repeats the last step
    bitwise); with a tolerance below zero none does, so every batch is cut at its first
    point, which goes on with more passes, and the serial driver takes over for 1, 2, 4
    points in turn; the sweep stays bitwise the serial one."""
    scenario = _scenario(COULOMB, "", steady=f"warm_start = {warm}\nmax_passes = 2")
    steady = scenario.steady_state.model_copy(update={"tolerance": -1.0})
    scenario = scenario.model_copy(update={"steady_state": steady})
    serial = treadsim.solve(scenario, threads=1, quiet=True)
    assert set(serial.tests[0].passes) == {2}
    _schedule_always(monkeypatch, "points")
    calls = []
    run = steady_batch.run_points
    monkeypatch.setattr(steady_batch, "run_points",
                        lambda *a: calls.append(len(a[0])) or run(*a))
    batched = treadsim.solve(scenario, threads=2, quiet=True)
    assert len(calls) >= 2, "no batch ran after a rejection"
    assert_bitwise_equal(serial, batched, f"warm_start = {warm}, more passes")


def test_cold_start_points_are_bitwise_the_serial_driver(monkeypatch):
    scenario = _scenario(COULOMB, "", steady="warm_start = false")
    serial = treadsim.solve(scenario, threads=1, quiet=True)
    _schedule_always(monkeypatch, "points")
    assert_bitwise_equal(serial, treadsim.solve(scenario, threads=2, quiet=True), "cold")


def test_default_schedule_follows_size_and_threads():
    big = rigid_points.PARALLEL_MIN_UPDATES
    assert rigid_points.schedule(10, 20, 10 * big, threads=1) == "serial"
    assert rigid_points.schedule(10, 20, big - 1, threads=2) == "serial"
    assert rigid_points.schedule(4, 20, big, threads=2) == "points"
    assert rigid_points.schedule(3, 20, big, threads=2) == "rows"
    assert rigid_points.schedule(1, 3, big, threads=2) == "serial"
    # an update that costs 10 coulomb updates (the exponential law's lockstep loop)
    assert rigid_points.schedule(4, 20, big // 10, threads=2, cost=10.0) == "points"
    assert rigid_points.schedule(4, 20, big // 10 - 1, threads=2, cost=10.0) == "serial"


def test_cost_of_each_loop_and_law():
    cost_of, table = rigid_points.cost_of, rigid_points.LOOP_COST
    coulomb, exponential = np.array([L.F_COULOMB, 1.2]), np.array([L.F_EXPONENTIAL, 1.2])
    assert cost_of("coulomb", coulomb) == table["coulomb"] == 1.0
    assert cost_of("isotropic", coulomb) == table["isotropic"]      # coulomb with damping
    assert cost_of("isotropic", exponential) == table["isotropic"]  # the lockstep solve
    assert cost_of("general", coulomb) == table["general"]
    assert cost_of("general", exponential) == rigid_points.SCALAR_SOLVE_COST
    assert cost_of("isotropic", np.array([L.F_TABLE, 0.0])) == rigid_points.SCALAR_SOLVE_COST


def test_batch_cap_is_the_smaller_of_work_and_scratch():
    # 200 x 20 bristles, 201 steps: 480e6 / (20 * 200 * 201) = 597 coulomb points of work,
    # 64 MiB / (201 * 20 * 48 B) = 347.8 points of row_out: 347; at 10x the cost of an
    # update: 59.7 -> 59; one point at least
    assert rigid_points.batch_cap(20, 200, 1.0) == 347
    assert rigid_points.batch_cap(20, 200, 10.0) == 59
    assert rigid_points.batch_cap(2000, 2000, 20.0) == 1


@pytest.mark.parametrize("n_rows", [1, 3, 4, 5, 20, 21])
@pytest.mark.parametrize("per_row", [False, True])
def test_items_cover_every_row_of_every_point_once(n_rows, per_row):
    items = rigid_points._items(3, n_rows, per_row)
    covered = [(p, j) for p, lo, hi in items for j in range(lo, hi)]
    assert covered == [(p, j) for p in range(3) for j in range(n_rows)]
    assert np.all(items[:, 2] > items[:, 1])
    per_point = len(items) // 3
    assert per_point == (n_rows if per_row else min(rigid_points.POINT_PIECES, n_rows))


def _problem(loop: str, seed: int = 3):
    """A 5 x 12 grid (parabolic rows, entry at the front cell) for ``loop``."""
    rng = np.random.default_rng(seed)
    n_y, n_x = 5, 12
    x = np.linspace(-1.0, 1.0, n_x) * 3.7e-3
    y = np.linspace(-1.0, 1.0, n_y) * 9e-3
    qz = np.outer(1.0 - (y / 0.01) ** 2, 1.0 - (x / 3.8e-3) ** 2) * 4e5
    params = np.zeros(L.N_PARAMS)
    params[[L.P_KX, L.P_KY]] = 4e8 * (0.7 if loop == "general" else 1.0), 4e8
    params[[L.P_CX, L.P_CY]] = (2e6, 2e6) if loop == "isotropic" else (0.0, 0.0)
    params[L.P_DX], params[L.P_DA] = x[1] - x[0], (x[1] - x[0]) * (y[1] - y[0])
    params[[L.P_MU_STICK, L.P_MU_RESTICK]] = 1.2
    friction = (np.array([L.F_COULOMB, 1.2]) if loop != "isotropic"
                else np.array([L.F_EXPONENTIAL, 1.2, 0.6, 0.5, 1.0]))
    n_steps = 30
    drive = np.zeros((n_steps, L.N_DRIVE))
    drive[:, L.D_CX] = 0.02 * rng.standard_normal(n_steps)
    drive[:, L.D_CY] = -0.1 + 0.02 * rng.standard_normal(n_steps)
    drive[:, L.D_SPIN], drive[:, L.D_DT], drive[:, L.D_QSCALE] = 0.5, 3.6e-4, 1.0
    entry = np.full(n_y, n_x - 1, dtype=np.int64)
    return (x, y, qz, entry, np.full(n_y, 0.5), params, friction, drive)


@pytest.mark.parametrize("loop", ["coulomb", "isotropic", "general"])
def test_kernels_equal_advance_rigid_on_a_small_grid(loop):
    """A grid below advance_rigid's parallel size runs its rows on one thread. The
    serial, points and rows schedules of one row-loop kernel give bitwise the same
    results, each point at its own phase; that kernel agrees with advance_rigid (a
    different kernel) to rounding: both are compiled with ``reassoc``, so LLVM may order
    a row's sums differently in each for the CPU it compiles for (bitwise equal on one
    CI machine, last bits apart on another). The bound: a sum of ``n_x`` terms reordered
    differs by at most ~``n_x`` eps of its largest term, over ``n_steps`` steps of
    carried state; 1e-12 of mu F_z is far above that and far below any physics."""
    ensure_compiled(("rigid", f"rigid-{loop}"))
    x, y, qz, entry, frac, params, friction, drive = _problem(loop)
    assert row_loop(params, friction) == loop
    n_y, n_x, n_steps = qz.shape[0], qz.shape[1], drive.shape[0]
    phases = [0, 5, 11]
    reference = []
    for phase in phases:
        ex, ey, sl = np.zeros((n_y, n_x)), np.zeros((n_y, n_x)), np.zeros((n_y, n_x), np.uint8)
        out = np.empty((n_steps, L.N_OUT))
        advance_rigid(ex, ey, sl, phase, x, y, qz, entry, frac, params, friction, drive,
                      np.empty((n_steps, n_y, L.N_OUT)), out)
        reference.append((out, ex, ey, sl))
    mu_fz = 1.2 * float(np.sum(qz)) * params[L.P_DA]
    kernel = KERNELS[loop]
    n_p = len(phases)
    schedules = {}
    for how, workers in (("serial", 1), ("points", 2), ("rows", 2)):
        ex, ey = np.zeros((n_p, n_y, n_x)), np.zeros((n_p, n_y, n_x))
        sl = np.zeros((n_p, n_y, n_x), np.uint8)
        args = (ex, ey, sl, np.array(phases), np.tile(x, (n_p, 1)), np.tile(y, (n_p, 1)),
                np.tile(qz, (n_p, 1, 1)), np.tile(entry, (n_p, 1)), np.tile(frac, (n_p, 1)),
                np.tile(params, (n_p, 1)), friction, np.tile(drive, (n_p, 1, 1)))
        row_out, out = np.empty((n_p, n_steps, n_y, L.N_OUT)), np.empty((n_p, n_steps, L.N_OUT))
        kernel(*args, rigid_points._items(n_p, n_y, per_row=how == "rows"), workers, row_out,
               out)
        schedules[how] = (out, ex, ey, sl)
        for p, (r_out, r_ex, r_ey, _) in enumerate(reference):
            for column, scale in ((L.O_FX, mu_fz), (L.O_FY, mu_fz), (L.O_MZ, mu_fz * x[-1])):
                np.testing.assert_allclose(out[p][:, column], r_out[:, column], rtol=0,
                                           atol=1e-12 * scale, err_msg=f"{how}, point {p}")
            np.testing.assert_allclose(ex[p], r_ex, rtol=0, atol=1e-12 * np.abs(r_ex).max())
            np.testing.assert_allclose(ey[p], r_ey, rtol=0, atol=1e-12 * np.abs(r_ey).max())
        assert np.any(out[:, :, L.O_FY] != 0.0)
    serial = schedules.pop("serial")
    for how, arrays in schedules.items():
        for a, b in zip(serial, arrays, strict=True):
            assert a.tobytes() == b.tobytes(), how


def test_a_signal_during_a_batch_stops_after_it(monkeypatch):
    """SIGINT while the second batch runs: that batch finishes (the signal waits for the
    kernel call), the sweep stops with the points of both batches, which are the serial
    sweep's."""
    scenario = _scenario(COULOMB, "")
    serial = treadsim.solve(scenario, threads=1, quiet=True).tests[0]
    _schedule_always(monkeypatch, "points")
    monkeypatch.setattr(rigid_points, "BATCH_UPDATES", 3 * 5 * 24 * 25)   # 3 per batch
    sizes = _signal_at_second_batch(monkeypatch)
    with interrupts.handling():
        stopped = treadsim.solve(scenario, threads=2, quiet=True).tests[0]
    assert sizes == [3, 3]
    assert stopped.status == Status.INTERRUPTED
    assert len(stopped.fy) == 6
    assert stopped.fy.tobytes() == serial.fy[:6].tobytes()
