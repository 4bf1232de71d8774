"""Points of a steady sweep in parallel: the rigid carcass's one-pass points, batched.

With a rigid carcass one contact pass flushes every bristle: the last step of a point's
first pass and its check step do not depend on the bristles it started from, only on the
ring-buffer phase it started at (the row loops' sums follow the buffer's runs). The serial
driver (:func:`.steady.steady_state`) starts point p at the phase its predecessors left,
``(p_0 + p (n_x + 1)) % n_x`` when each converged at its first pass (n_x steps and one
check step) with a warm start, 0 without. :class:`PointBatch` runs the next points at
those phases in one kernel call (:func:`.rigid_points.run_points`); the driver hands each
first pass to :func:`.steady.steady_state` (``first``) in order and keeps the points while
they converge at their first pass. The first that does not goes on with further passes
from the bristles its first pass left, as in the serial driver; the batch's later points
are dropped (their phases were guessed from one pass each), and the serial driver takes
the next 1, 2, 4, ... (at most 64) points after each further such point before batches
resume (a chattering stretch of a sweep wastes at most one batch per doubling). A point
that cannot be solved (no rolling speed) ends a batch before it. Every point is bitwise
the serial driver's: the same totals, bristles, phase and row powers.

Freely rolling points (:class:`FreeBatch`) iterate on their slip ratio
(:class:`.steady.FreeRolling`); each solve of such a point starts from undeformed bristles
at phase 0 in the serial driver too, so a batch runs the next points' secant iterations in
lockstep, one kernel call per iteration for the points still iterating, and each point's
solves, passes, messages and bits are the serial driver's (a slip ratio without rolling
speed fails the point as there).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numba
import numpy as np
from numpy.typing import NDArray

from ... import interrupts
from ...points import TestPoints
from ...scenario_schema import Scenario, SteadyTest
from ...slip_field import SlipCoefficients, rolling_speed, slip_coefficients
from . import rigid_points
from .binding import BristleState, KernelSetup, drive_steps
from .rigid_points import PointRun, batch_cap, cost_of, loop_of, run_points

FloatArray = NDArray[np.float64]

if TYPE_CHECKING:
    from .steady import FreeRolling, PointOut

__all__ = ["PointBatch", "BatchPoint", "FreeBatch", "FreePoint", "batch_size", "adopt",
           "adopt_state"]


def batch_size(scenario: Scenario, pts: TestPoints, heated: bool, setup_of) -> int:
    """Points per batch of a steady test, 0 when its points do not run in batches. They
    do with a rigid carcass, no flash heating, more than one thread, two points fitting
    into one batch (:func:`.rigid_points.batch_cap`; ``setup_of(fz)`` the packed inputs
    at load fz [N]) and a full batch long enough to pay for its threads
    (:func:`.rigid_points.batch_pays`); :class:`PointBatch` for given slip ratios,
    :class:`FreeBatch` for free rolling."""
    if (scenario.carcass.model == "elastic" or heated or pts.n_points < 2
            or numba.get_num_threads() < 2):
        return 0
    n_y, n_x = scenario.grid.ny, scenario.grid.nx
    setup = setup_of(float(pts.load[0]))      # the row loop and law of every point
    cost = cost_of(loop_of(setup.params, setup.friction), setup.friction)
    cap = batch_cap(n_y, n_x, cost)
    pays = rigid_points.batch_pays(min(cap, pts.n_points), n_y, n_x, cost)
    return cap if cap >= 2 and pays else 0


def adopt(state: BristleState, run: PointRun) -> None:
    """Make ``state`` the bristles a batched point left (as the serial driver's)."""
    state.ex, state.ey, state.sliding = run.ex.copy(), run.ey.copy(), run.sliding.copy()
    state.phase = run.phase
    state.row_power = run.row_power


def adopt_state(state: BristleState, solved: BristleState) -> None:
    """Make ``state`` the bristles a point of a :class:`FreeBatch` left."""
    state.ex, state.ey, state.sliding = solved.ex, solved.ey, solved.sliding
    state.phase, state.row_power = solved.phase, solved.row_power


def first_pass(scenario: Scenario, test: SteadyTest, pts: TestPoints, p: int,
               setup: KernelSetup, v_r: float) -> tuple[SlipCoefficients, float, FloatArray]:
    """Point p's slip field, time step dt = dx / v_r [s] and the drive of its first pass
    and check step (n_x + 1 steps) at rolling speed ``v_r`` [m/s] > 0."""
    speed, alpha = float(pts.speed[p]), float(pts.slip_angle[p])
    coeffs = slip_coefficients(scenario.machine, scenario.wheel, speed, alpha,
                               float(pts.camber[p]), test.path_curvature, v_r)
    dt = setup.grid.dx / v_r
    return coeffs, dt, drive_steps(coeffs.c_x, coeffs.c_y, coeffs.spin, dt, 1.0,
                                   n_steps=scenario.grid.nx + 1)


class PointBatch:
    """Batches of the points of one steady test (module docstring); ``setup_of(fz)`` gives
    the packed inputs of a point at load fz [N] (the driver's, with its grid cache)."""

    def __init__(self, scenario: Scenario, test: SteadyTest, pts: TestPoints,
                 setup_of, cap: int) -> None:
        self.scenario, self.test, self.pts, self.setup_of = scenario, test, pts, setup_of
        self.cap = cap      # points per batch (batch_size)
        self.pause = 0      # points the serial driver takes before the next batch
        self.backoff = 1    # the pause after the next rejected point
        self.last_whole = False
        self.after_rejection = False

    def run(self, first: int, state: BristleState) -> list[BatchPoint]:
        """Run the first pass and check step of points ``first, first + 1, ...`` as one
        batch from ``state`` (before the driver's reset), in order; [] when no batch runs
        now (the serial driver takes point ``first``). :attr:`last_whole` says whether the
        batch reached the next point the serial driver has to take."""
        self.last_whole = False
        if self.pause > 0:
            self.pause -= 1
            return []
        if not self.after_rejection:        # the last batch was kept whole
            self.backoff = 1
        self.after_rejection = False
        sc, pts = self.scenario, self.pts
        n_x = sc.grid.nx
        warm = sc.steady_state.warm_start
        phase = state.phase if warm else 0
        todo: list[tuple] = []
        stop = min(pts.n_points, first + self.cap)
        for p in range(first, stop):
            setup = self.setup_of(float(pts.load[p]))
            speed, alpha, kappa = float(pts.speed[p]), float(pts.slip_angle[p]), \
                float(pts.slip_ratio[p])
            v_r = rolling_speed(speed, alpha, kappa)
            if setup.carcass is not None or setup.thermal is not None or not v_r > 0.0:
                break
            coeffs, dt, drive = first_pass(sc, self.test, pts, p, setup, v_r)
            todo.append((setup, kappa, coeffs, dt, drive, phase))
            phase = (phase + n_x + 1) % n_x if warm else 0
        if len(todo) < 2:
            return []
        self.last_whole = len(todo) == stop - first
        runs = run_points([t[0].grid for t in todo], [t[0].qz for t in todo],
                          [t[0].params for t in todo], todo[0][0].friction,
                          [t[5] for t in todo], [t[4] for t in todo])
        return [BatchPoint(setup, kappa, coeffs, dt, run)
                for (setup, kappa, coeffs, dt, _, _), run in zip(todo, runs, strict=True)]

    def rejected(self) -> None:
        """A point of the last batch needed more than one pass: the serial driver takes
        the next 1, 2, 4, ... (at most 64) points before the next batch."""
        self.pause, self.backoff = self.backoff, min(2 * self.backoff, 64)
        self.after_rejection = True


@dataclass
class BatchPoint:
    """A point of a batch: its packed inputs, slip ratio, slip field, time step [s] and
    its first pass with the check step (:class:`.rigid_points.PointRun`)."""

    setup: KernelSetup
    kappa: float
    coeffs: SlipCoefficients
    dt: float
    run: PointRun


@dataclass
class FreePoint:
    """A freely rolling point of a :class:`FreeBatch`: its packed inputs, its solution
    (as :func:`.steady.free_rolling` returns it) and the bristles its last solve left."""

    setup: KernelSetup
    out: PointOut
    state: BristleState


class FreeBatch:
    """Batches of the freely rolling points of one steady test (module docstring);
    ``setup_of(fz)`` as for :class:`PointBatch`."""

    def __init__(self, scenario: Scenario, test: SteadyTest, pts: TestPoints,
                 setup_of, cap: int) -> None:
        self.scenario, self.test, self.pts, self.setup_of = scenario, test, pts, setup_of
        self.cap = cap      # points per batch (batch_size)

    def run(self, first: int) -> list[FreePoint]:
        """Solve points ``first, first + 1, ...`` (at most :attr:`cap`) together; the
        solved points from ``first`` on, in order, up to the first one not solved; []
        when fewer than two can be batched (the serial driver takes point ``first``).

        A signal held back by the caller's :func:`treadsim.interrupts.deferred` block
        ends the batch before its next solve: the points solved by then (a prefix) are
        kept, the run stops when the block ends."""
        from .steady import FreeRolling, no_rolling_speed, point_failure, steady_state

        sc, pts = self.scenario, self.pts
        todo: list[tuple[int, KernelSetup, FreeRolling]] = []
        for p in range(first, min(pts.n_points, first + self.cap)):
            setup = self.setup_of(float(pts.load[p]))
            if setup.carcass is not None or setup.thermal is not None or not \
                    rolling_speed(float(pts.speed[p]), float(pts.slip_angle[p]), 0.0) > 0.0:
                break
            todo.append((p, setup, FreeRolling(setup)))
        if len(todo) < 2:
            return []
        states: dict[int, BristleState] = {}
        n_x, n_y = sc.grid.nx, sc.grid.ny
        while not interrupts.held_back():
            solves = []
            for p, setup, iteration in todo:
                if iteration.result is not None:
                    continue
                speed, alpha = float(pts.speed[p]), float(pts.slip_angle[p])
                v_r = rolling_speed(speed, alpha, iteration.kappa)
                if not v_r > 0.0:           # as the serial driver's solve_at (_point)
                    iteration.result = point_failure(no_rolling_speed(iteration.kappa))
                    continue
                solves.append((p, setup, iteration,
                               *first_pass(sc, self.test, pts, p, setup, v_r)))
            if not solves:
                break
            runs = run_points([t[1].grid for t in solves], [t[1].qz for t in solves],
                              [t[1].params for t in solves], solves[0][1].friction,
                              [0] * len(solves), [t[5] for t in solves])
            for (p, setup, iteration, coeffs, dt, _), run in zip(solves, runs, strict=True):
                if interrupts.held_back():
                    break
                state = BristleState(n_y, n_x)
                adopt(state, run)
                out = steady_state(state, setup, coeffs, dt, sc.steady_state.max_passes,
                                   sc.steady_state.tolerance, iteration.kappa,
                                   first=run.out)
                states[p] = state
                iteration.take(out)
        solved = []
        for p, setup, iteration in todo:
            if iteration.result is None:
                break
            solved.append(FreePoint(setup, iteration.result, states[p]))
        return solved
