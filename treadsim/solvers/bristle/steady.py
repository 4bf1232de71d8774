"""The steady driver of the bristle solver: whole contact passes to the fixed point.

Each operating point of a sweep runs contact passes of the bristle grid (rigid or
elastic carcass) until one more step leaves the forces unchanged (:func:`steady_state`,
``docs/physics.md``); a freely rolling wheel takes the slip ratio at which F_x vanishes
(secant iteration, :func:`free_rolling`). Points are solved in order, each starting from
the previous one's bristles (``steady_state.warm_start``); with a rigid carcass and given
slip ratios the next points run in batches, in parallel, with the same bits
(:mod:`.steady_batch`). Stick/slip that alternates
along a row signals chatter (:func:`stick_slip_alternations`): the test's status is then
``ill-posed`` (unless a point failed or the run was interrupted, which rank above it) and
its message says which damping would make it well posed (:func:`chatter_note`).

An elastic carcass is solved with its shifts held and no dampers (:func:`steady_carcass`);
the shifts follow from the forces (:func:`steady_shifts`).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from treadsim_kernels.layout import F_COULOMB

from ... import interrupts
from ...carcass import CarcassParameters, carcass_parameters
from ...grid import BristleGrid
from ...interrupts import deferred
from ...points import TestPoints, steady_points
from ...result import CHATTER_ALTERNATIONS, Status, TestKind, TestResult, worst_status
from ...scenario_schema import Scenario, SteadyTest
from ...slip_field import SlipCoefficients, rolling_speed, slip_coefficients
from .. import Progress
from ..outputs import build_test_result, half_lengths
from ..well_posedness import damping_advice
from .binding import (
    BristleState,
    KernelSetup,
    StepTotals,
    carcass_failures,
    drive_steps,
    point_setup,
    run_kernel,
    thermal_steps,
)
from .fields import FieldStore
from .steady_batch import FreeBatch, PointBatch, adopt, adopt_state, batch_size
from .tread_heat import abrasion, test_heat, with_programme

__all__ = ["MAX_ALTERNATIONS", "FX_TOLERANCE", "MAX_FREE_ITER", "PointOut", "solve_steady",
           "steady_state", "free_rolling", "FreeRolling", "steady_carcass", "steady_shifts",
           "stick_slip_alternations", "chatter_note"]

logger = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

MAX_ALTERNATIONS = CHATTER_ALTERNATIONS
"""More stick/slip changes than this along one row of a steady state signal chatter (a
well-posed row sticks at the front and slides behind, possibly sticking again once); the
value is :data:`treadsim.result.CHATTER_ALTERNATIONS`, which readers of a result use."""
FX_TOLERANCE = 1e-7
"""Free rolling: |F_x| <= FX_TOLERANCE * mu(0) F_z ends the slip-ratio iteration."""
MAX_FREE_ITER = 40
"""Secant steps of the free-rolling iteration before it gives up."""


@dataclass
class PointOut:
    """One solved point: the totals after its last step and how they were reached."""

    totals: StepTotals      # one row
    passes: int
    converged: bool
    slip_ratio: float
    coeffs: SlipCoefficients
    message: str = ""


class PointFailure(Exception):
    """A point that cannot be solved; becomes converged = False with this message."""


# --------------------------------------------------------------------------- the test


def solve_steady(scenario: Scenario, test: SteadyTest, progress: Progress | None, *,
                 method: str, quiet: bool = False) -> TestResult:
    """Solve every point of a steady test; ``method`` names the result's method, and a
    ``quiet`` run logs no warnings (the chatter note stays in the result's message)."""
    pts = steady_points(test, scenario)
    n = pts.n_points
    cols = {k: np.full(n, np.nan) for k in ("fx", "fy", "mz", "stick", "power", "u", "v",
                                             "psi", *HEAT_COLUMNS)}
    kappa = pts.slip_ratio.copy()
    half = np.full(n, np.nan)                  # half length a of each point's grid [m]
    passes = np.zeros(n, dtype=np.int64)
    converged = np.zeros(n, dtype=bool)
    state = BristleState(scenario.grid.ny, scenario.grid.nx)
    grids: dict[float, BristleGrid] = {}
    fields = (FieldStore(n, scenario.grid.ny, scenario.grid.nx, wear=scenario.wear)
              if test.fields else None)
    nominal_vr = np.array([rolling_speed(float(v), float(al), 0.0 if pts.free_rolling
                                         else float(k))
                           for v, al, k in zip(pts.speed, pts.slip_angle, pts.slip_ratio,
                                               strict=True)])
    heat = test_heat(scenario, test, pts.speed, nominal_vr, half_lengths(scenario, pts.load))
    messages: list[str] = []
    chatter = np.zeros(n, dtype=np.int64)
    done = 0
    status = Status.SUCCESS

    def finish(p: int, out: PointOut, setup: KernelSetup) -> None:
        """Collect point p's outputs from ``out`` and the bristles it left in ``state``."""
        if scenario.wear is not None and out.converged:
            cols["abrasion"][p], cols["abrasion_mass"][p] = abrasion(
                scenario, state, float(out.totals.power), setup.grid.dx /
                rolling_speed(float(pts.speed[p]), float(pts.slip_angle[p]),
                              out.slip_ratio), setup.grid.cell_area, setup.grid.dx)
        cols["fx"][p], cols["fy"][p], cols["mz"][p] = out.totals.forces
        cols["stick"][p] = out.totals.stick_share
        cols["power"][p] = out.totals.power
        steps = state.carcass_steps
        if steps is not None:
            cols["u"][p], cols["v"][p] = steady_shifts(
                carcass_parameters(scenario, setup.grid.a), out.totals)
            cols["psi"][p] = steps.psi[-1]
        kappa[p], passes[p], converged[p] = out.slip_ratio, out.passes, out.converged
        if not out.converged:
            messages.append(f"point {p}: {out.message}")
        chatter[p] = stick_slip_alternations(state, setup)
        if fields is not None:
            fields.store(p, state, setup, out.coeffs, dt=setup.grid.dx / rolling_speed(
                float(pts.speed[p]), float(pts.slip_angle[p]), out.slip_ratio))
        if progress:
            progress(1)

    def setup_of(fz: float) -> KernelSetup:
        return _steady_setup(scenario, fz, grids)

    try:
        cap = batch_size(scenario, pts, heat is not None, setup_of)   # builds a grid
        batch = (PointBatch(scenario, test, pts, setup_of, cap)
                 if cap and not pts.free_rolling else None)
        free = (FreeBatch(scenario, test, pts, setup_of, cap)
                if cap and pts.free_rolling else None)
        while done < n:
            interrupts.check()              # a signal swallowed elsewhere still stops
            if free is not None:
                with deferred():            # a signal waits for the batch's points
                    solved = free.run(done)
                    for point in solved:
                        adopt_state(state, point.state)
                        half[done] = point.setup.grid.a
                        finish(done, point.out, point.setup)
                        done += 1
                if solved:
                    continue
            if batch is not None:
                with deferred():            # a signal waits for the batch's points
                    whole = True
                    for point in batch.run(done, state):
                        adopt(state, point.run)
                        half[done] = point.setup.grid.a
                        out = steady_state(state, point.setup, point.coeffs, point.dt,
                                           scenario.steady_state.max_passes,
                                           scenario.steady_state.tolerance, point.kappa,
                                           first=point.run.out)
                        finish(done, out, point.setup)
                        done += 1
                        if out.passes > 1:      # the next points' phases were guessed wrong
                            batch.rejected()
                            whole = False
                            break
                    else:
                        whole = batch.last_whole
                if whole or done >= n:
                    continue
            p = done
            setup = _steady_setup(scenario, float(pts.load[p]), grids)
            if not scenario.steady_state.warm_start:
                state.reset()
            half[p] = setup.grid.a
            if heat is None:
                out = _point(scenario, test, pts, p, setup, state)
            else:
                out, setup = _heated_point(scenario, test, pts, p, setup, state, heat,
                                           float(nominal_vr[p]), cols)
            finish(p, out, setup)
            done = p + 1
    except KeyboardInterrupt:
        status = Status.INTERRUPTED
        if not quiet and done:      # none done: the run's own message says so
            logger.warning("test %r interrupted after %d of %d points", test.name, done, n)
    keep = slice(0, done)
    message = "; ".join(messages[:3]) + (f" (+{len(messages) - 3} more)"
                                         if len(messages) > 3 else "")
    note = chatter_note(scenario, test, chatter[keep])
    if note:
        if not quiet:
            logger.warning("test %r: %s", test.name, note)
        message = f"{message}; {note}" if message else note
    status = worst_status(status, Status.FAILED if messages else Status.SUCCESS,
                          Status.ILL_POSED if note else Status.SUCCESS)
    inputs = {"slip_angle": pts.slip_angle, "slip_ratio": kappa, "camber": pts.camber,
              "speed": pts.speed, "load": pts.load}
    return with_programme(test, build_test_result(
        scenario, test, method=method, kind=TestKind.STEADY, swept=pts.swept,
        inputs={k: v[keep] for k, v in inputs.items()}, fx=cols["fx"][keep],
        fy=cols["fy"][keep], mz=cols["mz"][keep], stationary_fraction=cols["stick"][keep],
        frictional_power=cols["power"][keep], passes=passes[keep], converged=converged[keep],
        chatter=chatter[keep], fields=None if fields is None else fields.result(done),
        half_length=half[keep],
        carcass_deflections=(cols["u"][keep], cols["v"][keep], cols["psi"][keep]),
        heat={k: cols[k][keep] for k in HEAT_COLUMNS} if heat is not None or scenario.wear
        else None, status=status, message=message))


HEAT_COLUMNS = ("t_max", "t_mean", "bulk", "q_rubber", "q_surface", "abrasion",
                "abrasion_mass")
"""Per-point thermal and wear outputs the steady driver collects (see build_test_result)."""


def _heated_point(scenario: Scenario, test: SteadyTest, pts: TestPoints, p: int,
                  setup: KernelSetup, state: BristleState, heat, v_r: float,
                  cols: dict[str, FloatArray]) -> tuple[PointOut, KernelSetup]:
    """Solve point p with the flash model, its bristles entering at the tread surface
    temperature of ``heat`` (``[thermal] bulk``); the thermal outputs go into ``cols``."""
    solved: dict[str, object] = {}

    def solve(entry_temperature: float) -> tuple[float, float]:
        s = dataclasses.replace(setup, thermal=heat.setup(float(pts.speed[p]), v_r,
                                                          entry_temperature))
        out = _point(scenario, test, pts, p, s, state)
        solved["out"], solved["setup"] = out, s
        steps = thermal_steps(state, out.totals.rows[None, :])
        if steps is None or not out.converged:
            raise _Unheated(out, s)
        solved["steps"] = steps
        return float(steps.heat_to_rubber[-1]), float(out.totals.loaded_area)

    try:
        t_entry, settled, why = heat.entry_temperature(solve, setup.grid.a, v_r)
    except _Unheated as failed:
        return failed.out, failed.setup
    out, s, steps = solved["out"], solved["setup"], solved["steps"]
    cols["t_max"][p] = steps.tip_temperature_max[-1]
    cols["t_mean"][p] = steps.tip_temperature_mean[-1]
    cols["bulk"][p] = t_entry
    cols["q_rubber"][p] = steps.heat_to_rubber[-1]
    cols["q_surface"][p] = steps.heat_to_surface[-1]
    if not settled:
        out = dataclasses.replace(out, converged=False, message=why)
    return out, s


class _Unheated(Exception):
    """A point whose contact did not converge inside the thermal iteration."""

    def __init__(self, out: PointOut, setup: KernelSetup) -> None:
        super().__init__(out.message)
        self.out, self.setup = out, setup


def _steady_setup(scenario: Scenario, fz: float, grids: dict[float, BristleGrid]
                  ) -> KernelSetup:
    b = scenario.contact.half_width
    a = scenario.contact.half_length.at(fz, scenario.tread.stiffness_per_length(b))
    carcass = carcass_parameters(scenario, a)
    return point_setup(scenario, fz, grids, None if carcass is None else steady_carcass(carcass))


def _point(scenario: Scenario, test: SteadyTest, pts: TestPoints, p: int,
           setup: KernelSetup, state: BristleState) -> PointOut:
    speed, alpha = float(pts.speed[p]), float(pts.slip_angle[p])
    camber = float(pts.camber[p])

    # a rigid carcass's converged pass does not depend on the bristles it starts from,
    # only on the ring-buffer phase: each solve of a freely rolling point starts from
    # undeformed bristles at phase 0, so that its bits (and the message of a pass that
    # does not settle) do not depend on how many solves the points before it took
    # (batches of points in lockstep take the same solves, steady_batch.FreeBatch)
    fresh = pts.free_rolling and setup.carcass is None and setup.thermal is None

    def solve_at(kappa: float) -> PointOut:
        v_r = rolling_speed(speed, alpha, kappa)
        if not v_r > 0.0:
            raise no_rolling_speed(kappa)
        coeffs = slip_coefficients(scenario.machine, scenario.wheel, speed, alpha, camber,
                                   test.path_curvature, v_r)
        if fresh:
            state.ex[:], state.ey[:], state.sliding[:], state.phase = 0.0, 0.0, 0, 0
        return steady_state(state, setup, coeffs, setup.grid.dx / v_r,
                            scenario.steady_state.max_passes,
                            scenario.steady_state.tolerance, kappa)

    try:
        if not pts.free_rolling:
            return solve_at(float(pts.slip_ratio[p]))
        return free_rolling(solve_at, setup)
    except PointFailure as failure:
        return point_failure(failure)


def no_rolling_speed(kappa: float) -> PointFailure:
    """The failure of a point at a slip ratio <= -1 (no forward rolling speed)."""
    return PointFailure(f"slip ratio {kappa:.6g} leaves no forward rolling speed")


def point_failure(failure: PointFailure) -> PointOut:
    """The result of a point that cannot be solved: no forces, converged False, the
    failure's message."""
    return PointOut(StepTotals.missing(), 0, False, math.nan, SlipCoefficients(0.0, 0.0, 0.0),
                    str(failure))


# --------------------------------------------------------------------------- one point


def steady_state(state: BristleState, setup: KernelSetup, coeffs: SlipCoefficients, dt: float,
                 max_passes: int, tolerance: float, kappa: float,
                 first: FloatArray | None = None) -> PointOut:
    """Run contact passes until one more step leaves the forces unchanged.

    The steady state of the Courant-1 scheme is a fixed point of a single step: after each
    pass (n_x steps) one check step is taken, and the point has converged when it changes
    F_x, F_y by at most ``tol mu(0) F_z`` and M_z by at most ``tol mu(0) F_z a``. With a
    rigid carcass one pass flushes every bristle, so one pass (plus the check step) is exact.

    ``first`` (rigid carcass): the totals (n_x + 1, N_OUT) of the first pass and its check
    step, already run (a batch, :mod:`.steady_batch`), with ``state`` the bristles after
    them; further passes, if needed, run here.
    """
    g = setup.grid
    drive = drive_steps(coeffs.c_x, coeffs.c_y, coeffs.spin, dt, 1.0, n_steps=g.n_x)
    scale = np.array([1.0, 1.0, 1.0 / g.a]) / (setup.mu0 * setup.fz)
    out = None
    # rigid carcass: one step after a pass is a complete check; an elastic carcass has slow
    # modes, so compare whole passes (a per-step change would understate what is left)
    elastic = setup.carcass is not None
    prev = None
    for p in range(1, max_passes + 1):
        if p == 1 and first is not None and not elastic:
            out = StepTotals(first[:g.n_x])
            check = StepTotals(first[g.n_x:])[-1]
            if np.all(np.abs(check.forces - out[-1].forces) * scale <= tolerance):
                return PointOut(check, p, True, kappa, coeffs)
            continue
        out = StepTotals(run_kernel(state, setup, drive))
        if elastic:
            check, prev = out[-1], (out[-1] if prev is None else prev)
            if p > 1 and np.all(np.abs(check.forces - prev.forces) * scale <= tolerance):
                stuck = carcass_failures(state)
                if stuck:
                    return PointOut(check, p, False, kappa, coeffs,
                                    f"carcass iteration did not converge at {stuck} of "
                                    f"{g.n_x} steps of the last pass")
                return PointOut(check, p, True, kappa, coeffs)
            prev = StepTotals(out.rows[-1].copy())
            continue
        check = StepTotals(run_kernel(state, setup, drive[:1]))[-1]
        if np.all(np.abs(check.forces - out[-1].forces) * scale <= tolerance):
            return PointOut(check, p, True, kappa, coeffs)
    assert out is not None
    spread = np.ptp(np.stack([out.fx, out.fy], axis=1), axis=0).max() / (setup.mu0 * setup.fz)
    # chatter only where the law can make it (friction that falls with sliding speed or
    # from static to kinetic: not coulomb), and after a pass from a settled state (the
    # first pass from undeformed bristles changes its forces anyway)
    can_chatter = int(setup.friction[0]) != F_COULOMB and max_passes > 1
    why = (f"chatter: forces keep changing step to step by {spread:.2g} mu F_z (friction "
           "falling with sliding speed, too little damping)"
           if can_chatter and spread > 1e3 * tolerance else "forces still changing")
    if not np.all(np.isfinite(check.forces)):     # NaN never compares as converged
        why = "the forces are not finite: the inputs take the model beyond what it computes"
    return PointOut(check, max_passes, False, kappa, coeffs,
                    f"no steady state after {max_passes} passes ({why})")


def free_rolling(solve_at: Callable[[float], PointOut], setup: KernelSetup) -> PointOut:
    """Secant iteration on the slip ratio until |F_x| <= FX_TOLERANCE mu(0) F_z
    (:class:`FreeRolling`, one solve at a time)."""
    iteration = FreeRolling(setup)
    while iteration.result is None:
        iteration.take(solve_at(iteration.kappa))
    return iteration.result


class FreeRolling:
    """The free-rolling secant iteration of one point as a state machine: solve the point
    at :attr:`kappa`, hand the solution to :meth:`take`, until :attr:`result` is set.
    The serial driver (:func:`free_rolling`) and the batches of
    :mod:`.steady_batch` (several points in lockstep) take the same steps."""

    def __init__(self, setup: KernelSetup) -> None:
        self.limit = FX_TOLERANCE * setup.mu0 * setup.fz
        g = setup.grid
        # slip stiffness of the brush, k_x (2a)^2 (2b) / 2, for the first step
        self.c_x = setup.k_x * 2.0 * g.a**2 * 2.0 * g.b
        self.kappa = 0.0            # the slip ratio to solve next
        self.result: PointOut | None = None
        self.passes = 0
        self.steps = -1             # secant steps taken (-1: the first solve, at 0)
        self.k0 = 0.0
        self.f0 = 0.0

    def take(self, out: PointOut) -> None:
        """The solution at :attr:`kappa`: set :attr:`result`, or the next slip ratio."""
        self.passes += out.passes
        f1 = out.totals.fx
        if not out.converged or abs(f1) <= self.limit:
            out.passes = self.passes
            self.result = out
            return
        if self.steps < 0:
            self.k0, self.f0, self.steps = 0.0, f1, 0
            self.kappa = -f1 / self.c_x
            return
        if f1 == self.f0:
            self._fail(out)
            return
        k1 = self.kappa
        self.k0, self.kappa, self.f0 = k1, max(k1 - f1 * (k1 - self.k0) / (f1 - self.f0),
                                               -0.99), f1
        self.steps += 1
        if self.steps >= MAX_FREE_ITER:
            self._fail(out)

    def _fail(self, out: PointOut) -> None:
        out.converged = False
        out.passes = self.passes
        out.message = f"free rolling: F_x did not vanish (last slip ratio {self.kappa:.6g})"
        self.result = out


def chatter_note(scenario: Scenario, test: SteadyTest, alternations: NDArray[np.int64]) -> str:
    """The note for the points whose stick/slip changes along a row exceed
    :data:`MAX_ALTERNATIONS` (``alternations``, per point), with the damping that makes
    the test well posed on this grid; "" when no point chatters."""
    chattering = int(np.count_nonzero(alternations > MAX_ALTERNATIONS))
    if not chattering:
        return ""
    return (f"chatter at {chattering} of {alternations.size} point(s): stick and slip "
            f"alternate up to {int(alternations.max())} times along a row; sliding is "
            "ill-posed (friction falls with speed faster than the bristles are damped) and "
            f"the forces depend on the grid; {damping_advice(scenario, test)}")


def stick_slip_alternations(state: BristleState, setup: KernelSetup) -> int:
    """Largest number of stick/slip changes along a row over the loaded cells."""
    sliding = state.sliding[:, state.cells()].astype(np.int8)
    loaded = setup.qz > 0.0
    changes = (np.diff(sliding, axis=1) != 0) & loaded[:, 1:] & loaded[:, :-1]
    return int(changes.sum(axis=1).max()) if changes.size else 0


# --------------------------------------------------------------------------- carcass


def steady_carcass(carcass: CarcassParameters) -> CarcassParameters:
    """The carcass a steady state is solved with: shifts held, no dampers.

    A uniform shift of the base line changes no deflection gradient, so the steady
    forces do not depend on c_x and c_y, and dampers do nothing in steady state; marching
    them in time only slows the approach (by the relaxation length over 2a per pass).
    The shifts are then ``u = F_x / c_x``, ``v = F_y / c_y`` (:func:`steady_shifts`).
    The yaw twist and the string bending change the gradients and are kept.
    """
    return dataclasses.replace(carcass, c_x=0.0, c_y=0.0, d_x=0.0, d_y=0.0, d_psi=0.0)


def steady_shifts(carcass: CarcassParameters | None,
                  totals: StepTotals) -> tuple[float, float]:
    """Steady ``(u, v)`` [m] = (F_x / c_x, F_y / c_y); 0 for a rigid mode."""
    if carcass is None:
        return 0.0, 0.0
    u = totals.fx / carcass.c_x if carcass.c_x > 0 else 0.0
    v = totals.fy / carcass.c_y if carcass.c_y > 0 else 0.0
    return float(u), float(v)
