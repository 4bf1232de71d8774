"""Resource estimates of a checked scenario: bristles, steps, updates, memory and time.

Everything here is arithmetic on the scenario's counts: no point array, grid or state is
built, so ``num = 30000000`` or ``nx = 10**23`` is estimated in microseconds.
:func:`estimate_scenario` gives a :class:`TestEstimate` per test; :func:`check_resources`
refuses (``ScenarioError``, located at the key that makes the test large) a scenario whose
peak memory exceeds :func:`memory_limit`, or whose counts the kernels cannot index
(int64); :func:`format_estimates` is the table ``treadsim check`` prints.

Counts (the bristle solver's drivers, :mod:`treadsim.solvers.bristle`), each given twice:
*expected*, and *at most* (at the iteration limits, an upper bound):

* bristles = n_x n_y. A steady point runs contact passes of n_x steps: with a rigid
  carcass one pass and one check step (one pass flushes every bristle; at most
  ``steady_state.max_passes`` of them when it does not settle), with an elastic carcass a
  fixed point of whole passes: :data:`EXPECTED_ELASTIC_PASSES` expected, at most
  ``max_passes``. A freely rolling wheel repeats the point in a secant iteration
  (:data:`EXPECTED_FREE_SOLVES`, at most ``MAX_FREE_ITER + 1``); ``[thermal] bulk =
  "equilibrium"`` repeats it to a fixed point of the entry temperature
  (:data:`EXPECTED_EQUILIBRIUM_SOLVES`, at most ``MAX_EQUILIBRIUM_ITER + 1``), ``"history"``
  three times.
* a transient runs ceil(distance / dx) steps, dx = 2a / n_x at its first load, in one
  kernel call.
* updates = points x solves x steps x bristles; time = updates / rate of the kernel the
  test runs (:data:`RATES`), plus :data:`CALL_SECONDS` per kernel call, the heat
  model's own time per point (:data:`HEAT_SECONDS`) and a transient's Python time per
  step (:data:`TRANSIENT_STEP_SECONDS`). Measured against the shipped
  scenarios (CPU time, one thread, the kernels compiled, 2026-12-25): lat100_compound_A
  0.13 s estimated / 0.12 s measured, lat100_compound_A_elastic 0.18 / 0.15 s,
  passenger_tire_flat 0.12 / 0.10 s, lat100_compound_A_thermal 0.29 / 0.24 s,
  passenger_tire_thermal 0.98 / 0.65 s: within a factor of 1.6 (the rates below before
  2026-12-25, two weeks of faster kernels and batched sweeps old, gave 10-15x).

Memory (bytes; what the code allocates today, counted array by array):

* kernel state per bristle: ``ex``, ``ey`` float64 and ``sliding`` uint8 (``BristleState``,
  17 B), the grid's pressure shape of every distinct half length and the point's ``q_z``
  (8 B each), with ``[thermal]`` the modal states ``z`` (8 B x modes); scratch of one kernel
  call of n_x steps (``run_kernel``): rigid ``row_out`` (n_x, n_y, N_OUT) = 48 B per
  bristle, elastic its two scratch arrays (24 B), thermal ``row_out`` and the per-row
  thermal totals (48 + 32 B); building a grid takes ~33 B per bristle for a moment and
  storing the fields of a point ~113 B (:data:`BRISTLE_SCRATCH`).
* a transient keeps its per-step arrays: ``row_out`` of the single kernel call (n_steps,
  n_y, N_OUT) = 48 n_y B per step (rigid), and ~200 B per step of drive, inputs, slip
  fields and outputs (:data:`TRANSIENT_STEP_BYTES`, :data:`ELASTIC_STEP_BYTES`).
* fields (``fields = true``, ``FieldStore``): per point and bristle ``ex``, ``ey``, ``qz``,
  ``vsx``, ``vsy``, ``limit`` (6 x 8 B), ``stick`` (1 B), with ``[thermal]`` the tip
  temperature (8 B), for a steady point on a rigid carcass the power density and the
  tips' sliding velocity (3 x 8 B) and with ``[wear]`` the wear rate (8 B); per point the
  cell centres (8 B x (n_x + n_y)).
* results: 8 B per series and point (:data:`RESULT_SERIES` series; more with an elastic
  carcass, ``[thermal]``, ``[wear]``, for a transient's distance and time), kept for every
  test to the end; the steady driver's own per-point arrays while a test runs
  (:data:`STEADY_POINT_BYTES`); 32 B per sweep value in the scenario and ~100 B per value
  in the result's resolved inputs (:data:`RESOLVED_VALUE_BYTES`).
* the peak is that of the worst test: the results and fields of the tests before it, plus
  its own state, scratch, fields and results. Plots and the HDF5 write are not counted.

Agreement with a measurement: the estimated peak against the tracemalloc peak of
``treadsim.solve`` (NumPy allocations are traced; the kernels allocate nothing),
measured 2026-12-16 on this machine. Not fitted: rigid 400 x 50, 4 points with fields
8.43 MiB estimated / 9.82 MiB measured (2026-12-24, with the tips' velocity maps); rigid
2000 x 200, 2 points 31.2 / 31.1 MiB (the per-bristle terms;
``tests/solvers/test_resources.py`` repeats the first). The per-point and per-step
constants were fitted to: 5000 points at 20 x 2, 1.65 / 1.52 MiB; a 2 m transient at 100
x 10 (27028 steps), 20.9 / 20.7 MiB; elastic 200 x 20, 3 points, 411 / 415 KiB; an
elastic 1 m transient, 8.43 / 8.34 MiB. The process itself (Python, NumPy, Numba, ~155
MiB RSS) is not counted: the limit is of the memory still available.

Rates: bristle updates per second of one thread, from ``python -m benchmarks --contended``
of 2026-12-25 10:11 UTC (``benchmarks/results/latest.json``, kernels of 3fd5d05, this
2-core machine): rigid-coulomb 200x50 908 M/s, rigid-exponential 200x50 133 M/s,
elastic-coulomb 200x50 534 M/s (the transient; a steady pass 886 M/s). The elastic kernel
with a mu(v) law is not in that run: its rate is derived (elastic-coulomb x
rigid-exponential / rigid-coulomb). The thermal kernel with a master curve is not either:
3.1 M/s timed 2026-12-25 with ``treadsim.solve`` (CPU time, one thread) on
``scenarios/lat100_compound_A_thermal.toml``'s law and flash model at 200 x 50, ``bulk =
"fixed"``, 3 points of one pass each (6.03e6 updates in 1.92 s; the benchmark's thermal
kernel with the exponential law: 25.8 M/s). One
thread is assumed (the machine is shared); two threads run up to ~1.9x faster.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

from .errors import ScenarioError, TreadsimError
from .memory import (  # noqa: F401  (re-exported: treadsim.resources.parse_size, ...)
    MEMORY_FRACTION,
    MEMORY_LIMIT_ENV,
    available_memory,
    format_bytes,
    memory_limit,
    parse_size,
)
from .scenario_schema import SWEEPABLE, Scenario, SteadyTest, TransientTest

__all__ = ["TestEstimate", "ScenarioEstimate", "estimate_scenario", "estimate_test",
           "memory_limit", "check_resources", "format_estimates", "format_bytes",
           "out_of_memory_message", "RATES", "LONG_RUN_SECONDS", "MEMORY_FRACTION",
           "INT64_MAX"]

logger = logging.getLogger(__name__)

INT64_MAX = 2**63 - 1
"""Largest count the kernels (int64 indices, NumPy shapes) can hold."""

LONG_RUN_SECONDS = 10.0
"""Runs estimated longer than this log their estimate before solving."""

RATES: dict[str, float] = {
    "rigid-coulomb": 908e6,      # benchmarks 2026-12-25 10:11, rigid-coulomb 200x50, 1 thread
    "rigid-mu(v)": 133e6,        # the same run, rigid-exponential 200x50, 1 thread
    "elastic-coulomb": 534e6,    # the same run, elastic-coulomb 200x50 transient, 1 thread
    "elastic-mu(v)": 78e6,       # derived: elastic-coulomb x rigid-exponential / rigid-coulomb
    "thermal": 3.1e6,            # timed 2026-12-25, see the module docstring
}
"""Bristle updates per second of one thread, by kernel kind (see the module docstring)."""
CLOSED_FORM_SECONDS_PER_POINT = 1e-6
"""The closed form per point with its result arrays (benchmarks 2026-12-13: ~0.1 us for
the forces alone; 1 us is a round upper figure)."""

EXPECTED_FREE_SOLVES = 1
"""Solves of a freely rolling point, expected: the secant iteration stops at once when
F_x ~ 0 at kappa = 0, as at every point of the shipped LAT100 scenarios (up to
``MAX_FREE_ITER + 1``)."""
EXPECTED_ELASTIC_PASSES = 5
"""Contact passes of a steady point with an elastic carcass, expected: the shipped
elastic scenarios take 4.0 and 4.4 on average, at most 8 (up to ``max_passes``)."""
EXPECTED_EQUILIBRIUM_SOLVES = 8
"""Solves of a point with ``bulk = "equilibrium"``, expected: 7.4 per point in
``scenarios/passenger_tire_thermal.toml`` (up to ``MAX_EQUILIBRIUM_ITER + 1``)."""
CALL_SECONDS = 1e-4
"""Python time around one kernel call of a steady pass (setup, checks, bookkeeping),
measured 2026-12-25: 86 us a call in ``scenarios/lat100_compound_A.toml`` at 100 x 10
(0.12 s of CPU for 426 points of two calls each, 0.047 s of it in the kernel; the points
of a sweep run in batches since 2026-12-24; 2 ms on 2026-12-16)."""
TRANSIENT_STEP_SECONDS = 20e-6
"""Python time per step of a transient outside the kernel (the programme and the slip field
of each step, built one step at a time): 22 us measured 2026-12-16 (CPU, a 27028-step
transient at 100 x 10, machine loaded)."""
HEAT_SECONDS = {"fixed": 0.0, "equilibrium": 0.005, "history": 0.01}
"""CPU time per point of the tread's heat model outside the kernels [s] (periodic solves,
revolution marches), measured 2026-12-25 (BLAS on one thread, :mod:`treadsim.blas`):
3.4 ms in ``scenarios/passenger_tire_thermal.toml`` (equilibrium), 6.9 ms in
``scenarios/lat100_compound_A_thermal.toml`` (history, 30 s dwell); 0.5 and 1.1 s on
2026-12-16, when BLAS's threads waited for each other."""

STATE_BYTES_PER_BRISTLE = 8 + 8 + 1       # ex, ey float64; sliding uint8
GRID_BYTES_PER_BRISTLE = 8                # pressure shape of each distinct half length
QZ_BYTES_PER_BRISTLE = 8                  # q_z of the point's setup
BRISTLE_SCRATCH = {"rigid": 48, "elastic": 64, "thermal": 48 + 32, "grid": 33,
                   "fields": 17 + 4 * 8 + 16 + 2 * 8 + 4 * 8}
"""Scratch bytes per bristle: one kernel call of n_x steps (rigid ``row_out``; thermal
``row_out`` and the row thermal totals; elastic its (n_y, n_x, 2) and (n_y, n_x) scratch,
24 B, and what the driver holds beside them: 64 B is what tracemalloc measured at
200 x 20), building a grid, storing a point's fields (the replayed step of
``solvers/bristle/patch_step.py``: copies of the state 17 B, new deflections and their
rates 4 x 8 B, the tip velocity 16 B, entry shares and path middles 2 x 8 B, NumPy's
temporaries of the power density ~4 x 8 B)."""
FIELD_BYTES_PER_BRISTLE = 6 * 8 + 1       # ex, ey, qz, vsx, vsy, limit; stick
THERMAL_FIELD_BYTES = 8                   # tip temperature
REPLAY_FIELD_BYTES = 3 * 8                # rigid steady: power density, tip_vx, tip_vy
WEAR_FIELD_BYTES = 8                      # rigid steady with [wear]: wear rate
RESULT_SERIES = 13                        # 5 inputs, fx fy fz mz trail stick power a
RESULT_POINT_BYTES = RESULT_SERIES * 8 + 8 + 1    # + passes int64, converged bool
STEADY_POINT_BYTES = 200
"""The steady driver's per-point arrays while a test runs: the points (5 x 8 B and the
meshgrid that builds them), its 15 output columns, bookkeeping, the half lengths and
rolling speeds built through Python lists, and the copies ``build_test_result`` makes."""
TRANSIENT_STEP_BYTES = 200
"""A transient's per-step arrays besides ``row_out`` and its results: programme inputs,
one slip-field object per step, drive, the kernel's totals (tracemalloc: 194 B)."""
ELASTIC_STEP_BYTES = 270
"""The same with an elastic carcass (its per-step outputs ``eout`` and their copies;
tracemalloc: 470 B besides the results, 200 of them as :data:`TRANSIENT_STEP_BYTES`)."""
SWEEP_VALUE_BYTES = 32
"""Per value of a sweep: the float and its slot in the scenario."""
RESOLVED_VALUE_BYTES = 100
"""Per value of a sweep: its entry in the result's resolved inputs (``resolved_values``,
built after the last test: a key string and a dict slot; 94 B measured)."""
CLOSED_FORM_POINT_BYTES = 400
CLOSED_FORM_FIELD_BYTES = 12 * 8          # per point and cell of the closed-form row


@dataclass(frozen=True)
class TestEstimate:
    """The estimate of one test. Counts are Python ints (never overflow); bytes too."""

    index: int
    name: str
    kind: str              # "steady" or "transient"
    kernel: str            # a key of RATES, or "closed-form"
    n_x: int
    n_y: int
    points: int            # steady: points of the sweep; transient: 1
    steps: int             # kernel steps of one solve, expected (steady: passes x n_x (+1))
    max_steps: int         # the same at steady_state.max_passes
    solves: int            # solves per point, expected (free rolling, thermal iterations)
    max_solves: int        # the same at the iteration limits
    calls: int             # kernel calls of one solve, expected (Python overhead each)
    point_seconds: float   # time per solve outside the kernels (the tread's heat model) [s]
    state_bytes: int       # bristle state, grids, q_z and the worst scratch
    fields_bytes: int
    results_bytes: int     # kept after the test
    work_bytes: int        # per-point/per-step arrays of the driver while it runs
    key: str               # dotted key that makes the test large (for refusals)

    @property
    def bristles(self) -> int:
        return self.n_x * self.n_y

    @property
    def updates(self) -> int:
        """Bristle updates expected: points x solves x steps x bristles."""
        return self.points * self.solves * self.steps * self.bristles

    @property
    def max_updates(self) -> int:
        """Bristle updates at the iteration limits (an upper bound)."""
        return self.points * self.max_solves * self.max_steps * self.bristles

    @property
    def peak_bytes(self) -> int:
        """Bytes while the test runs (its results and fields included)."""
        return self.state_bytes + self.fields_bytes + self.results_bytes + self.work_bytes

    @property
    def kept_bytes(self) -> int:
        """Bytes the test leaves behind for the rest of the run (results, fields)."""
        return self.fields_bytes + self.results_bytes

    @property
    def seconds(self) -> float:
        """Estimated solve time [s] on one thread, expected."""
        return self._time(self.updates, self.solves, 1.0)

    @property
    def max_seconds(self) -> float:
        """Estimated solve time [s] on one thread at the iteration limits."""
        more_calls = self.max_steps / self.steps if self.steps else 1.0   # closed form: 0
        return self._time(self.max_updates, self.max_solves, more_calls)

    def _time(self, updates: int, solves: int, more_calls: float) -> float:
        if self.kernel == "closed-form":
            return self.points * CLOSED_FORM_SECONDS_PER_POINT
        runs = self.points * solves
        return (float(updates) / RATES[self.kernel]
                + runs * (self.calls * more_calls * CALL_SECONDS + self.point_seconds))


@dataclass(frozen=True)
class ScenarioEstimate:
    """The estimate of every test, and of the run as a whole."""

    tests: tuple[TestEstimate, ...]
    values_bytes: int       # the sweep values in the scenario
    resolved_bytes: int     # the result's resolved inputs, built after the last test

    @property
    def peak_bytes(self) -> int:
        """Peak bytes of the run: at the worst test (with the kept results of those before
        it), or at the end (every result and the resolved inputs)."""
        kept, peak = 0, 0
        for t in self.tests:
            peak = max(peak, kept + t.peak_bytes)
            kept += t.kept_bytes
        return self.values_bytes + max(peak, kept + self.resolved_bytes)

    @property
    def seconds(self) -> float:
        """Expected solve time of every test [s], one thread."""
        return sum(t.seconds for t in self.tests)

    @property
    def max_seconds(self) -> float:
        """Solve time at the iteration limits [s], one thread."""
        return sum(t.max_seconds for t in self.tests)

    def worst(self) -> TestEstimate:
        """The test that needs the most memory of its own."""
        return max(self.tests, key=lambda t: t.peak_bytes)


# --------------------------------------------------------------------------- counts


def _sweep_len(test: SteadyTest | TransientTest, key: str, free: bool) -> int:
    value = getattr(test, key)
    if key == "slip_ratio" and (free or value is None or value == "free"):
        return 1
    return len(value)


def _free_rolling(test: SteadyTest | TransientTest, scenario: Scenario) -> bool:
    # as treadsim.points.free_rolling (not imported: it would pull NumPy point building in)
    if test.slip_ratio == "free":
        return True
    return test.slip_ratio is None and scenario.machine.kind == "lat100"


def _largest_sweep(index: int, test: SteadyTest | TransientTest, free: bool) -> str:
    key = max(SWEEPABLE, key=lambda k: _sweep_len(test, k, free))
    return f"test[{index}].{key}"


def _kernel_kind(scenario: Scenario) -> str:
    if scenario.scenario.solver == "closed-form":
        return "closed-form"
    speed_free = scenario.friction.law in ("coulomb", "static-kinetic")
    if scenario.thermal is not None or scenario.friction.pressure_exponent:
        return "thermal"
    if scenario.carcass.model == "elastic":
        return "elastic-coulomb" if speed_free else "elastic-mu(v)"
    tread = scenario.tread
    damped = tread.damping_per_area(scenario.contact.half_width) > 0.0
    # the kernels' radial-return path: speed-free law, isotropic, undamped
    fast = speed_free and tread.kx_over_ky == 1.0 and not damped
    return "rigid-coulomb" if fast else "rigid-mu(v)"


def _thermal_modes(scenario: Scenario, test: SteadyTest) -> int:
    """Modes of the flash model's exponential sum (``treadsim.thermal.duhamel``: ~1.4 per
    decade of the time range, from a tenth of the shortest step to twice the longest pass,
    ~20 n_x times the spread of speeds and half lengths, plus ~3), at most MAX_MODES."""
    if scenario.thermal is None:
        return 0
    from .thermal.duhamel import MAX_MODES
    kb = scenario.tread.stiffness_per_length(scenario.contact.half_width)
    hl = scenario.contact.half_length
    a_lo, a_hi = hl.at(min(test.load), kb), hl.at(max(test.load), kb)
    spread = (max(test.speed) / min(test.speed)) * max(a_hi / a_lo, a_lo / a_hi)
    return min(MAX_MODES, math.ceil(1.4 * math.log10(20.0 * scenario.grid.nx * spread)) + 3)


def _grid_key(scenario: Scenario) -> str:
    return "grid.ny" if scenario.grid.ny > scenario.grid.nx else "grid.nx"


def estimate_test(scenario: Scenario, index: int) -> TestEstimate:
    """The estimate of ``scenario.test[index]`` (arithmetic only; see the module docstring).

    Raises:
        ScenarioError: a count beyond int64 (bristles, points or steps), at its key.
    """
    test = scenario.test[index]
    kernel = _kernel_kind(scenario)
    n_x, n_y = int(scenario.grid.nx), int(scenario.grid.ny)
    if kernel == "closed-form":
        n_y = 1
    bristles = n_x * n_y
    if bristles > INT64_MAX:
        raise ScenarioError(f"gives n_x x n_y = {float(bristles):.3g} bristles, more than the "
                            f"kernels can index (int64: {float(INT64_MAX):.3g})",
                            key=_grid_key(scenario))
    free = _free_rolling(test, scenario)
    if isinstance(test, TransientTest):
        return _transient(scenario, index, test, kernel, n_x, n_y)
    points = math.prod(_sweep_len(test, k, free) for k in SWEEPABLE)
    sweep_key = _largest_sweep(index, test, free)
    if points > INT64_MAX:
        raise ScenarioError(f"gives {float(points):.3g} points, more than int64 can count",
                            key=sweep_key)
    if kernel == "closed-form":
        fields = points * n_x * CLOSED_FORM_FIELD_BYTES if test.fields else 0
        return TestEstimate(index, test.name, "steady", kernel, n_x, 1, points, 0, 0, 1, 1, 0,
                            0.0, 0, fields, points * RESULT_POINT_BYTES,
                            points * CLOSED_FORM_POINT_BYTES,
                            sweep_key if points >= n_x else _grid_key(scenario))
    elastic = kernel.startswith("elastic")
    max_passes = int(scenario.steady_state.max_passes)
    if elastic:     # whole passes, compared pass to pass
        passes = min(EXPECTED_ELASTIC_PASSES, max_passes)
        steps, max_steps, calls = passes * n_x, max_passes * n_x, passes
    else:           # one pass and a check step (more only if it does not settle)
        steps, max_steps, calls = n_x + 1, max_passes * (n_x + 1), 2
    solves = max_solves = 1
    if free:
        from .solvers.bristle.steady import MAX_FREE_ITER
        solves, max_solves = EXPECTED_FREE_SOLVES, MAX_FREE_ITER + 1
    th = scenario.thermal
    heat_seconds = 0.0
    if th is not None:
        heat_seconds = HEAT_SECONDS.get(th.bulk or "fixed", 0.0)
        if th.bulk == "equilibrium":
            from .solvers.bristle.tread_heat import MAX_EQUILIBRIUM_ITER
            solves *= EXPECTED_EQUILIBRIUM_SOLVES
            max_solves *= MAX_EQUILIBRIUM_ITER + 1
        elif th.bulk == "history":
            solves, max_solves = 3 * solves, 3 * max_solves
    loads = len(set(test.load)) if scenario.contact.half_length.mode != "fixed" else 1
    modes = _thermal_modes(scenario, test)
    scratch = max(BRISTLE_SCRATCH["thermal" if kernel == "thermal" else
                                  "elastic" if elastic else "rigid"],
                  BRISTLE_SCRATCH["grid"], BRISTLE_SCRATCH["fields"] if test.fields else 0)
    per_bristle = (STATE_BYTES_PER_BRISTLE + GRID_BYTES_PER_BRISTLE * loads
                   + QZ_BYTES_PER_BRISTLE + 8 * modes + scratch)
    state = bristles * per_bristle + n_x * (8 * 6 + 5 * 8 + 9 * 8)   # out, drive, eout
    fields = 0
    if test.fields:
        per = FIELD_BYTES_PER_BRISTLE + (THERMAL_FIELD_BYTES if th is not None else 0)
        if not elastic:         # the maps of the replayed step (solvers/bristle/patch_step)
            per += REPLAY_FIELD_BYTES + (WEAR_FIELD_BYTES if scenario.wear is not None else 0)
        fields = points * (bristles * per + 8 * (n_x + n_y))
    results = points * _result_point_bytes(scenario, transient=False)
    work = points * STEADY_POINT_BYTES
    if fields > max(state, results + work):
        key = sweep_key if points > bristles else _grid_key(scenario)
    else:
        key = _grid_key(scenario) if state > results + work else sweep_key
    return TestEstimate(index, test.name, "steady", kernel, n_x, n_y, points, steps, max_steps,
                        solves, max_solves, calls, heat_seconds / max(solves, 1), state,
                        fields, results, work, key)


def _result_point_bytes(scenario: Scenario, transient: bool) -> int:
    n = RESULT_POINT_BYTES
    if scenario.carcass.model == "elastic":
        n += 6 * 8
    if scenario.thermal is not None:
        n += 5 * 8
    if scenario.wear is not None:
        n += 2 * 8
    if transient:
        n += 2 * 8
    return n


def _transient(scenario: Scenario, index: int, test: TransientTest, kernel: str,
               n_x: int, n_y: int) -> TestEstimate:
    b = scenario.contact.half_width
    a = scenario.contact.half_length.at(float(test.load[0]),
                                        scenario.tread.stiffness_per_length(b))
    dx = 2.0 * a / n_x
    ratio = test.distance / dx if dx > 0.0 else math.inf
    key = f"test[{index}].distance"
    if not ratio < INT64_MAX:
        raise ScenarioError(f"needs {ratio:.3g} steps of dx = 2a/n_x = {dx:.3g} m, more than "
                            "int64 can count", key=key)
    steps = max(1, math.ceil(ratio - 1e-9))
    bristles = n_x * n_y
    elastic = kernel.startswith("elastic")
    scratch = BRISTLE_SCRATCH["elastic"] if elastic else 0
    if test.fields:
        scratch = max(scratch, BRISTLE_SCRATCH["fields"])
    state = bristles * (STATE_BYTES_PER_BRISTLE + GRID_BYTES_PER_BRISTLE + QZ_BYTES_PER_BRISTLE
                        + max(scratch, BRISTLE_SCRATCH["grid"]))
    per_step = TRANSIENT_STEP_BYTES + (ELASTIC_STEP_BYTES if elastic else 8 * 6 * n_y)  # row_out
    work = steps * per_step
    results = steps * _result_point_bytes(scenario, transient=True)
    fields = bristles * FIELD_BYTES_PER_BRISTLE + 8 * (n_x + n_y) if test.fields else 0
    if state > work + results:
        key = _grid_key(scenario)
    return TestEstimate(index, test.name, "transient", kernel, n_x, n_y, 1, steps, steps, 1, 1,
                        1, steps * TRANSIENT_STEP_SECONDS, state, fields, results, work, key)


def estimate_scenario(scenario: Scenario) -> ScenarioEstimate:
    """The estimate of every test of ``scenario`` (see :func:`estimate_test`)."""
    tests = tuple(estimate_test(scenario, i) for i in range(len(scenario.test)))
    values = sum(len(getattr(t, k)) for t in scenario.test for k in SWEEPABLE
                 if isinstance(getattr(t, k), tuple))
    return ScenarioEstimate(tests, values * SWEEP_VALUE_BYTES, values * RESOLVED_VALUE_BYTES)


# --------------------------------------------------------------------------- check


def check_resources(scenario: Scenario, estimate: ScenarioEstimate | None = None
                    ) -> ScenarioEstimate:
    """Refuse a scenario that cannot run here; its estimate otherwise.

    Raises:
        ScenarioError: a count beyond int64, or a peak memory above :func:`memory_limit`,
            keyed to the grid or the count of the test that makes it large (not located:
            :func:`treadsim.solve.check_scenario` adds file and line).
    """
    est = estimate_scenario(scenario) if estimate is None else estimate
    limit, source = memory_limit()
    peak = est.peak_bytes
    if limit is not None and peak > limit:
        t = est.worst()
        advice = "use a coarser grid, fewer points or a shorter distance, or split the scenario"
        key = t.key
        if 2 * t.fields_bytes > peak:   # the contact fields of every point make it large
            advice = f"give fields = false in test {t.name!r}, or {advice}"
            key = f"test[{t.index}].fields"
        raise ScenarioError(
            f"makes the run need about {format_bytes(peak)} of memory (test {t.name!r}: "
            f"{_breakdown(t)}), more than the limit of {format_bytes(limit)} ({source}); "
            f"{advice}", key=key)
    return est


def _breakdown(t: TestEstimate) -> str:
    parts = [f"{t.points:,} point(s)" if t.kind == "steady" else f"{t.steps:,} steps",
             f"{t.n_x:,} x {t.n_y:,} bristles", f"state {format_bytes(t.state_bytes)}"]
    if t.fields_bytes:
        parts.append(f"fields {format_bytes(t.fields_bytes)}")
    parts.append(f"results {format_bytes(t.results_bytes + t.work_bytes)}")
    return ", ".join(parts)


def long_run_notice(scenario: Scenario, estimate: ScenarioEstimate) -> str | None:
    """A line for a run expected to take longer than LONG_RUN_SECONDS (None below)."""
    if estimate.seconds <= LONG_RUN_SECONDS:
        return None
    return (f"{scenario.source_path or scenario.name}: estimated run time about "
            f"{format_seconds(estimate.seconds)} on one thread (up to "
            f"{format_seconds(estimate.max_seconds)} at the iteration limits), "
            f"{float(sum(t.updates for t in estimate.tests)):.3g} bristle updates, peak "
            f"memory about {format_bytes(estimate.peak_bytes)}")


def out_of_memory_message(scenario: Scenario | None, where: str) -> str:
    """One line for a MemoryError ``where`` (e.g. "while solving test 'x'"), with the
    estimate when the scenario is known."""
    line = f"out of memory {where}"
    if scenario is None:
        return line
    try:
        est = estimate_scenario(scenario)
        limit, source = memory_limit()
    except TreadsimError:
        return line
    tail = "" if limit is None else f", limit {format_bytes(limit)} ({source})"
    return (f"{line} (estimated peak {format_bytes(est.peak_bytes)}{tail}); use a coarser "
            "grid or fewer points")


# --------------------------------------------------------------------------- printing


def format_seconds(s: float) -> str:
    """``0.012`` -> ``'0.012 s'``, ``5400`` -> ``'1.5 h'``."""
    if s < 120.0:
        return f"{s:.2g} s"
    if s < 7200.0:
        return f"{s / 60.0:.3g} min"
    if s < 3 * 86400.0:
        return f"{s / 3600.0:.3g} h"
    return f"{s / 86400.0:.3g} d"


def format_estimates(estimate: ScenarioEstimate) -> str:
    """The table ``treadsim check`` prints: one line per test and the run's peak."""
    head = ("test", "kernel", "bristles", "points", "updates", "(at most)", "memory",
            "time", "(at most)")
    rows = []
    for t in estimate.tests:
        points = f"{t.points:,}" if t.kind == "steady" else f"{t.steps:,} steps"
        rows.append((t.name, t.kernel, f"{t.n_x:,} x {t.n_y:,}", points,
                     f"{float(t.updates):.3g}", f"{float(t.max_updates):.3g}",
                     format_bytes(t.peak_bytes), format_seconds(t.seconds),
                     format_seconds(t.max_seconds)))
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
    lines = ["# resources (estimated, one thread; 'at most': at the iteration limits)"]
    for r in [head, *rows]:
        lines.append("#   " + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True))
                     .rstrip())
    limit, source = memory_limit()
    tail = "no limit known" if limit is None else f"limit {format_bytes(limit)} ({source})"
    lines.append(f"#   peak memory about {format_bytes(estimate.peak_bytes)} ({tail}); "
                 f"run time about {format_seconds(estimate.seconds)} (at most "
                 f"{format_seconds(estimate.max_seconds)})")
    return "\n".join(lines)
