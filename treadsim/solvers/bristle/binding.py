"""The bristle solver's binding to :mod:`treadsim_kernels`: with its parts
:mod:`.packing` (the inputs as the kernels' arrays), :mod:`.rigid_points` (the rigid
kernels' calls and their scheduling) and :mod:`.patch_step` (a steady point's replayed
step), the only modules that import it.

It packs plain float64 arrays in the kernels' layouts (``treadsim_kernels.layout``:
material ``params``, the friction law, an elastic carcass, the per-step ``drive``),
holds the bristle state carried from step to step (:class:`BristleState`), calls the
rigid or the elastic-carcass kernel (:func:`run_kernel`) and gives its outputs back by
name (:class:`StepTotals`, :class:`CarcassSteps`). Compilation (or the cache load) is
triggered once per process on a tiny grid and timed apart (:func:`warm_up`).

Nothing here knows about sweeps, free rolling or programmes; those are the drivers
(:mod:`.steady`, :mod:`.transient`).
"""

from __future__ import annotations

import dataclasses
import logging
import signal
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numba
import numpy as np
import treadsim_kernels as tk
from numpy.typing import NDArray
from treadsim_kernels import layout as L
from treadsim_kernels._warm import RIGID_LOOPS, compile_here

from ...carcass import MAX_ITER as MAX_CARCASS_ITER
from ...carcass import CarcassParameters, carcass_parameters
from ...grid import BristleGrid, build_grid
from ...interrupts import Interrupted, deferred
from ...scenario_schema import Friction, Scenario
from .packing import (
    drive_steps,
    fixed_shift,
    friction_slope,
    pack_carcass,
    pack_friction,
    restick_value,
)
from .rigid_points import loop_of, run_rows

__all__ = ["pack_friction", "restick_value", "friction_slope", "pack_carcass", "BristleState",
           "KernelSetup", "point_setup", "StepTotals", "CarcassSteps", "drive_steps",
           "run_kernel", "KernelInterrupted", "chunk_steps", "CHUNK_UPDATES",
           "carcass_failures", "warm_up", "set_threads", "kernel_threads", "thermal_compiled"]

logger = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

_compiled: dict[str, float] = {}
"""Seconds each kernel took to compile (or load from the cache) in this process."""


# --------------------------------------------------------------------------- state, setup


@dataclass
class BristleState:
    """Bristle state carried from step to step and from point to point (warm start).

    ``ex``, ``ey`` [m] and ``sliding`` (n_y, n_x) in ring-buffer storage order (cell i at
    storage index ``(i + phase) % n_x``); ``carcass`` [u, v, psi, w...] of an elastic
    carcass; ``eout`` the elastic kernel's per-step outputs of the last call (None for a
    rigid carcass), read through :attr:`carcass_steps`.
    """

    n_y: int
    n_x: int
    ex: FloatArray = field(init=False)
    ey: FloatArray = field(init=False)
    sliding: NDArray[np.uint8] = field(init=False)
    phase: int = 0

    def __post_init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.ex = np.zeros((self.n_y, self.n_x))
        self.ey = np.zeros((self.n_y, self.n_x))
        self.sliding = np.zeros((self.n_y, self.n_x), dtype=np.uint8)
        self.carcass = np.zeros(L.S_W + self.n_x)     # [u, v, psi, w...] (elastic carcass)
        self.phase = 0
        self.eout: FloatArray | None = None           # last elastic step outputs
        self.z: FloatArray | None = None              # modal heat states (thermal)
        self.tout: FloatArray | None = None           # last thermal step outputs
        self.row_power: FloatArray | None = None      # power of each row, last step [W]

    def cells(self) -> NDArray[np.int64]:
        """Storage index of each cell i (ring buffer)."""
        return (np.arange(self.n_x) + self.phase) % self.n_x

    @property
    def carcass_steps(self) -> CarcassSteps | None:
        """The carcass of every step of the last kernel call (None: rigid carcass)."""
        return None if self.eout is None else CarcassSteps(self.eout)


@dataclass(frozen=True)
class KernelSetup:
    """Everything that stays fixed over a point: grid, pressure, material, law, carcass."""

    grid: BristleGrid
    qz: FloatArray                 # (n_y, n_x) pressure [Pa]
    params: FloatArray             # packed material (N_PARAMS,)
    friction: FloatArray           # packed friction law
    mu0: float                     # mu(0)
    fz: float                      # load [N]
    carcass: FloatArray | None     # packed carcass, None: rigid
    thermal: ThermalSetup | None = None   # flash temperature / mu(T, q); None: neither

    @property
    def mu_factors(self) -> bool:
        """True when friction depends on temperature or pressure cell by cell."""
        return self.thermal is not None

    @property
    def k_x(self) -> float:
        """Bristle stiffness per unit area along x [N/m^3]."""
        return float(self.params[L.P_KX])

    @property
    def k_y(self) -> float:
        """Bristle stiffness per unit area along y [N/m^3]."""
        return float(self.params[L.P_KY])


@dataclass(frozen=True)
class ThermalSetup:
    """The thermal kernel's inputs: the exponential sum ``modes`` (N_MODE_ROWS, M) (M = 0:
    no flash heating, only mu(T, q) at the entry temperature), the scalars ``thermal``
    (N_THERMAL,) and the tread surface temperature the bristles enter at [K]."""

    modes: FloatArray
    thermal: FloatArray
    entry_temperature: float

    def at(self, entry_temperature: float) -> ThermalSetup:
        """The same setup with another entry temperature [K]."""
        return dataclasses.replace(self, entry_temperature=float(entry_temperature))


def pack_thermal(friction: Friction, rubber_share: float, modes: FloatArray,
                 entry_temperature: float, temperature_shift: bool = True) -> ThermalSetup:
    """The packed thermal inputs: share of the frictional heat into the rubber [-], the
    modes table (weights over the rubber's effusivity), the WLF and pressure parameters
    of ``friction`` (none: C1 = 0, n = 0) and the entry temperature [K].

    ``temperature_shift=False`` packs C1 = 0: for a law already packed at its fixed
    temperature (:func:`point_setup` without a thermal setup, ``friction.temperature``),
    which the kernel must not shift a second time; only the pressure factor applies."""
    th = np.zeros(L.N_THERMAL)
    th[L.TH_RUBBER_SHARE] = rubber_share
    if temperature_shift and friction.reference_temperature is not None:
        th[L.TH_T_REF] = friction.reference_temperature
        th[L.TH_WLF_C1], th[L.TH_WLF_C2] = friction.wlf_c1, friction.wlf_c2
    else:
        th[L.TH_WLF_C2] = 1.0            # C1 = 0: no shift (C2 only keeps 0/0 away)
    if friction.pressure_exponent:
        th[L.TH_P_REF] = friction.reference_pressure
        th[L.TH_P_EXPONENT] = friction.pressure_exponent
    else:
        th[L.TH_P_REF] = 1.0
    return ThermalSetup(modes=np.ascontiguousarray(modes), thermal=th,
                        entry_temperature=float(entry_temperature))


def modes_table(tau: FloatArray, weight_over_effusivity: FloatArray) -> FloatArray:
    """The kernels' ``modes`` table from time constants [s] and weights w_m/e [K m^2/J]."""
    table = np.zeros((L.N_MODE_ROWS, len(tau)))
    table[L.MODE_TAU], table[L.MODE_WEIGHT] = tau, weight_over_effusivity
    return table


def point_setup(scenario: Scenario, fz: float, grids: dict[float, BristleGrid],
                carcass: CarcassParameters | None,
                thermal: ThermalSetup | None = None) -> KernelSetup:
    """The packed inputs of a point at load ``fz`` [N]; ``grids`` caches the grid of each
    half length a [m]; ``carcass`` is what the kernel is given (None: rigid)."""
    b = scenario.contact.half_width
    kb = scenario.tread.stiffness_per_length(b)
    a = scenario.contact.half_length.at(fz, kb)
    grid = grids.get(a)
    if grid is None:
        grid = grids[a] = build_grid(scenario.contact, a, scenario.grid.nx,
                                     scenario.grid.ny, scenario.source_path)
    k = scenario.tread.stiffness_per_area(b)
    c = scenario.tread.damping_per_area(b)
    ratio = scenario.tread.kx_over_ky
    params = np.zeros(L.N_PARAMS)
    params[L.P_KX], params[L.P_KY] = k * ratio, k
    params[L.P_CX], params[L.P_CY] = c * ratio, c
    params[L.P_DX], params[L.P_DA] = grid.dx, grid.cell_area
    params[L.P_MU_STICK] = scenario.friction.static_value
    params[L.P_MU_RESTICK] = restick_value(scenario.friction)
    friction = scenario.friction
    shift = 1.0 if thermal is not None else fixed_shift(friction)
    return KernelSetup(grid=grid, qz=grid.pressure(fz), params=params,
                       friction=pack_friction(friction, shift), thermal=thermal,
                       mu0=scenario.friction.static_value, fz=fz,
                       carcass=None if carcass is None else pack_carcass(carcass))


# --------------------------------------------------------------------------- outputs


@dataclass(frozen=True)
class StepTotals:
    """The kernels' totals by name: ``rows`` is ``out``, (n_steps, N_OUT), or one row."""

    rows: FloatArray

    @classmethod
    def missing(cls) -> StepTotals:
        """One row of NaN: a point that could not be solved."""
        return cls(np.full(L.N_OUT, np.nan))

    def __getitem__(self, index: int | slice) -> StepTotals:
        """Step ``index`` (or a range of steps) of a multi-step view."""
        return StepTotals(self.rows[index])

    def _column(self, index: int | list[int]) -> FloatArray:
        # a scalar (np.float64) for one row, an array over steps otherwise
        return self.rows[index] if self.rows.ndim == 1 else self.rows[:, index]

    @property
    def fx(self) -> FloatArray:
        """F_x [N]."""
        return self._column(L.O_FX)

    @property
    def fy(self) -> FloatArray:
        """F_y [N]."""
        return self._column(L.O_FY)

    @property
    def mz(self) -> FloatArray:
        """M_z about the contact centre [N m]."""
        return self._column(L.O_MZ)

    @property
    def forces(self) -> FloatArray:
        """(F_x, F_y, M_z) [N, N, N m] along the last axis."""
        return self._column([L.O_FX, L.O_FY, L.O_MZ])

    @property
    def loaded_area(self) -> FloatArray:
        """Loaded area (q_z > 0) [m^2]."""
        return self._column(L.O_LOADED_AREA)

    @property
    def stick_share(self) -> FloatArray:
        """Sticking share of the loaded area [-]."""
        return self._column(L.O_STICK_AREA) / self._column(L.O_LOADED_AREA)

    @property
    def power(self) -> FloatArray:
        """Frictional power [W]."""
        return self._column(L.O_POWER)


@dataclass(frozen=True)
class CarcassSteps:
    """The elastic kernel's per-step carcass outputs by name (``eout``, (n_steps, N_EOUT))."""

    rows: FloatArray

    @property
    def u(self) -> FloatArray:
        """Longitudinal shift of the base line [m]."""
        return self.rows[:, L.E_U]

    @property
    def v(self) -> FloatArray:
        """Lateral shift of the base line [m]."""
        return self.rows[:, L.E_V]

    @property
    def psi(self) -> FloatArray:
        """Yaw twist of the base line [rad]."""
        return self.rows[:, L.E_PSI]

    @property
    def iterations(self) -> FloatArray:
        """Carcass iterations of each step (MAX_ITER + 1: not converged)."""
        return self.rows[:, L.E_ITER]


def carcass_failures(state: BristleState) -> int:
    """Steps of the last kernel call whose carcass iteration hit its limit."""
    steps = state.carcass_steps
    if steps is None:
        return 0
    return int(np.count_nonzero(steps.iterations > MAX_CARCASS_ITER))


# --------------------------------------------------------------------------- kernel calls


CHUNK_UPDATES = 2_000_000
"""Bristle updates (cells x steps) per kernel call at most: a long call is split into
calls of this size so that a signal is honoured between them (:mod:`treadsim.interrupts`;
a few tenths of a second per call on one core). Splitting leaves the results bitwise
unchanged: the rigid and the thermal kernels' state is the arrays and the phase, and the
elastic kernel's carcass predictor is passed on from chunk to chunk."""


class KernelInterrupted(Interrupted):
    """A kernel call stopped by a signal between two chunks: ``out`` (n_done, N_OUT) holds
    the totals of the ``n_done`` steps that were completed (the state is theirs)."""

    def __init__(self, signum: int, out: FloatArray) -> None:
        super().__init__(signum)
        self.out = out

    @property
    def n_done(self) -> int:
        """Steps completed before the signal."""
        return int(self.out.shape[0])


def chunk_steps(setup: KernelSetup, n_steps: int) -> int:
    """Steps per kernel call for ``n_steps`` steps of ``setup``: at most
    :data:`CHUNK_UPDATES` bristle updates per call (at least one step)."""
    cells = setup.grid.n_y * setup.grid.n_x
    return max(1, min(n_steps, CHUNK_UPDATES // max(cells, 1)))


def run_kernel(state: BristleState, setup: KernelSetup, drive: FloatArray) -> FloatArray:
    """Advance ``state`` by ``len(drive)`` steps; per-step totals ``out`` (n_steps, N_OUT)
    (wrap in :class:`StepTotals` to read them by name). The elastic kernel runs when the
    setup has a carcass; its per-step outputs are left in ``state.eout``.

    Long calls are split (:func:`chunk_steps`); a signal between chunks raises
    :class:`KernelInterrupted` with the totals of the completed steps (the state, its
    phase, ``state.tout`` and ``state.eout`` are theirs)."""
    n_steps = drive.shape[0]
    drive = np.ascontiguousarray(drive)
    out = np.empty((n_steps, L.N_OUT))
    chunk = chunk_steps(setup, n_steps)
    tout = None if setup.thermal is None else np.empty((n_steps, L.N_TOUT))
    # the elastic kernel's per-step outputs and its carcass predictor, carried over chunks
    eout = None if setup.carcass is None else np.empty((n_steps, L.N_EOUT))
    predictor = None if setup.carcass is None else tk.new_predictor(state.n_x)
    done = 0
    try:
        while done < n_steps:
            stop = min(n_steps, done + chunk)
            with deferred():
                _run_chunk(state, setup, drive[done:stop], out[done:stop],
                           None if tout is None else tout[done:stop],
                           None if eout is None else (eout[done:stop], predictor))
                state.phase = (state.phase + stop - done) % state.n_x
                done = stop
    except KeyboardInterrupt as err:
        if tout is not None:
            state.tout = tout[:done]
        if eout is not None:
            state.eout = eout[:done]
        raise KernelInterrupted(getattr(err, "signum", signal.SIGINT), out[:done]) from None
    if tout is not None:
        state.tout = tout
    if eout is not None:
        state.eout = eout
    return out


def _run_chunk(state: BristleState, setup: KernelSetup, drive: FloatArray, out: FloatArray,
               tout: FloatArray | None,
               elastic: tuple[FloatArray, FloatArray] | None = None) -> None:
    """One kernel call over the rows of ``drive`` (from ``state.phase``) into ``out``
    (and ``tout``, thermal; ``elastic`` = (its rows of ``eout``, the carcass predictor
    of ``treadsim_kernels.elastic.new_predictor``, zeros at the start of a call); the phase
    is the caller's to advance."""
    n_steps = drive.shape[0]
    g = setup.grid
    if setup.thermal is not None:
        assert tout is not None
        row_out = np.empty((n_steps, g.n_y, L.N_OUT))
        _run_thermal(state, setup, drive, row_out, out, tout)
        state.row_power = row_out[-1, :, L.O_POWER].copy()
    elif setup.carcass is None:
        row_out = np.empty((n_steps, g.n_y, L.N_OUT))
        run_rows(state.ex, state.ey, state.sliding, state.phase, g.x, g.y, setup.qz, g.entry,
                 g.entry_frac, setup.params, setup.friction, drive, row_out, out)
        state.row_power = row_out[-1, :, L.O_POWER].copy()
    else:
        assert elastic is not None
        eout, predictor = elastic
        tk.advance_elastic(state.ex, state.ey, state.sliding, state.phase, g.x, g.y, setup.qz,
                           g.entry, g.entry_frac, g.row_half_length, setup.params,
                           setup.friction, setup.carcass, state.carcass, predictor, drive,
                           np.zeros((g.n_y, g.n_x, 2)), np.zeros((g.n_y, g.n_x)), out, eout)
        state.eout = eout


def thermal_compiled() -> None:
    """Have a child compile the thermal kernels into the cache once per process (as
    :func:`warm_up` does the others), so every run executes the same cached code."""
    if "thermal" not in _compiled:
        _compiled["thermal"] = tk.ensure_compiled(("thermal",))


def _run_thermal(state: BristleState, setup: KernelSetup, drive: FloatArray,
                 row_out: FloatArray, out: FloatArray, tout: FloatArray) -> None:
    """The thermal rigid kernel; its per-step outputs go into ``tout``."""
    from treadsim_kernels.advance_thermal import advance_rigid_thermal

    thermal_compiled()
    g, th = setup.grid, setup.thermal
    assert th is not None
    n_modes = th.modes.shape[1]
    if state.z is None or state.z.shape[2] != n_modes:
        state.z = np.zeros((g.n_y, g.n_x, n_modes))
    n_steps = drive.shape[0]
    advance_rigid_thermal(state.ex, state.ey, state.sliding, state.z, state.phase, g.x, g.y,
                          setup.qz, g.entry, g.entry_frac, setup.params, setup.friction,
                          th.modes, th.thermal, np.full(g.n_y, th.entry_temperature), drive,
                          row_out, np.empty((n_steps, g.n_y, L.N_TOUT)), out, tout)


@dataclass(frozen=True)
class ThermalSteps:
    """The thermal kernel's per-step totals by name (``tout``, (n_steps, N_TOUT)) with the
    loaded area of each step [m^2] (``out``)."""

    rows: FloatArray
    loaded_area: FloatArray

    @property
    def tip_temperature_max(self) -> FloatArray:
        """Highest bristle-tip temperature over the loaded area [K]."""
        return self.rows[:, L.TO_T_MAX]

    @property
    def tip_temperature_mean(self) -> FloatArray:
        """Area mean of the bristle-tip temperature over the loaded area [K]."""
        return self.rows[:, L.TO_T_AREA] / self.loaded_area

    @property
    def heat_to_rubber(self) -> FloatArray:
        """Heat flow into the rubber [W]."""
        return self.rows[:, L.TO_HEAT_RUBBER]

    @property
    def heat_to_surface(self) -> FloatArray:
        """Heat flow into the counter-surface [W]."""
        return self.rows[:, L.TO_HEAT_SURFACE]


def thermal_steps(state: BristleState, out: FloatArray) -> ThermalSteps | None:
    """The thermal outputs of the last kernel call (None: no thermal kernel)."""
    if state.tout is None:
        return None
    return ThermalSteps(state.tout, out[-state.tout.shape[0]:, L.O_LOADED_AREA])


def tip_temperatures(state: BristleState, setup: KernelSetup) -> FloatArray | None:
    """Bristle-tip temperature of each cell (n_y, n_x) [K] in cell order, from the modal
    states (None: no thermal state)."""
    if state.z is None or setup.thermal is None:
        return None
    rise = state.z[:, state.cells()] @ setup.thermal.modes[L.MODE_WEIGHT]
    return setup.thermal.entry_temperature + rise


def set_threads(threads: int | None) -> None:
    """Threads for the kernels (capped at Numba's pool); None or 0 leaves the default."""
    if threads:
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


@contextmanager
def kernel_threads(threads: int | None) -> Iterator[None]:
    """:func:`set_threads` for the ``with`` block; the thread count before it is restored
    after (a ``solve(..., threads=1)`` does not leave later calls on one thread)."""
    before = numba.get_num_threads()
    set_threads(threads)
    try:
        yield
    finally:
        numba.set_num_threads(before)


def rigid_loop(scenario: Scenario) -> str:
    """The rigid kernel's row loop for ``scenario`` (``coulomb``, ``isotropic`` or
    ``general``, :mod:`treadsim_kernels.advance_points`): from its law, stiffness ratio
    and damping, as :func:`point_setup` packs them."""
    b = scenario.contact.half_width
    params = np.zeros(L.N_PARAMS)
    k, c, ratio = (scenario.tread.stiffness_per_area(b), scenario.tread.damping_per_area(b),
                   scenario.tread.kx_over_ky)
    params[L.P_KX], params[L.P_KY], params[L.P_CX], params[L.P_CY] = k * ratio, k, c * ratio, c
    return loop_of(params, pack_friction(scenario.friction))   # the law kind only


def warm_up(elastic: bool = False, scenario: Scenario | None = None) -> float:
    """Compile (or load from cache) the kernels once per process: the rigid kernel of
    ``scenario``'s row loop (every row loop without a scenario) and, for an ``elastic``
    carcass, the variants of the elastic kernel its grid and carcass call
    (:func:`elastic_kinds`; all of them without a scenario), and the thermal kernels of a
    ``[thermal]`` scenario or a pressure-dependent friction. The seconds it took now (0
    when they were ready), kept apart from the run time."""
    loops = (rigid_loop(scenario),) if scenario is not None else RIGID_LOOPS
    kinds = tuple(f"rigid-{loop}" for loop in loops)
    if elastic:
        kinds += elastic_kinds(scenario) if scenario is not None else \
            tk.elastic.VARIANT_KINDS
    # a [thermal] scenario's kernels in the same child (one status line), and their
    # compile counted here, not in the first test's run time (:func:`thermal_compiled`)
    # the thermal kernel runs with [thermal] and for a pressure-dependent friction too
    # (tread_heat.test_heat)
    heat = scenario is not None and (scenario.thermal is not None
                                     or bool(scenario.friction.pressure_exponent))
    thermal = ("thermal",) if heat else ()
    wanted = kinds + thermal
    spent = tk.ensure_compiled(wanted) if not all(k in _compiled for k in wanted) else 0.0
    if thermal and "thermal" not in _compiled:
        _compiled["thermal"] = spent
    for kind in kinds:
        if kind not in _compiled:
            t0 = time.perf_counter()
            _call_kernel_tiny(kind)
            _compiled[kind] = time.perf_counter() - t0
            spent += _compiled[kind]
            logger.info("%s kernel ready in %.3g s (compile or cache load)", kind,
                        _compiled[kind])
    return spent


def elastic_kinds(scenario: Scenario) -> tuple[str, ...]:
    """The compiled variants of the elastic kernel a solve of ``scenario`` may call in
    this process (``treadsim_kernels.elastic.variant_kinds``): by its grid's bristles,
    the most threads Numba may use here (``NUMBA_NUM_THREADS``: one thread never runs
    the parallel loop) and whether its carcass has the string (a tension and a
    foundation > 0; they do not depend on the contact length the estimate takes, so any
    length will do here)."""
    carcass = carcass_parameters(scenario, 1.0)
    string = carcass is not None and tk.elastic.has_string(pack_carcass(carcass))
    return tk.elastic.variant_kinds(int(scenario.grid.nx) * int(scenario.grid.ny), string,
                                    numba.config.NUMBA_NUM_THREADS)


def _call_kernel_tiny(kind: str) -> None:
    """One step on a 1 x 2 grid with the kernel of ``kind`` (``rigid-<loop>`` or a variant
    of the elastic kernel, ``elastic``, ``elastic-string`` ...): triggers compilation (or
    the cache load)."""
    if kind in tk.elastic.VARIANT_KINDS:       # forced to the variant (a tiny grid runs
        compile_here((kind,))                  # the plain loop), as the child compiled it
        return
    grid = BristleGrid(a=1.0, b=1.0, x=np.array([-0.5, 0.5]), y=np.zeros(1),
                       row_half_length=np.ones(1), shape=np.ones((1, 2)),
                       entry=np.array([1], dtype=np.int64), entry_frac=np.array([0.5]))
    params = np.zeros(L.N_PARAMS)
    params[[L.P_KX, L.P_KY, L.P_DX, L.P_DA, L.P_MU_STICK, L.P_MU_RESTICK]] = 1.0
    if kind == "rigid-isotropic":
        params[[L.P_CX, L.P_CY]] = 1.0        # damped: not the radial return
    elif kind == "rigid-general":
        params[L.P_KX] = 2.0                  # anisotropic
    setup = KernelSetup(grid=grid, qz=np.ones((1, 2)), params=params,
                        friction=np.array([0.0, 1.0]), mu0=1.0, fz=1.0, carcass=None)
    run_kernel(BristleState(1, 2), setup, drive_steps(0.0, -0.1, 0.0, 1.0, 1.0, n_steps=1))
