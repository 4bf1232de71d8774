"""``treadsim validate``: the bristle solver against the closed form and exact results.

Every case builds its scenario as TOML text and runs it through the public path
(:func:`treadsim.loads_scenario` -> :func:`treadsim.solve`), so what is validated is what
users run. Errors are normalised: forces by ``mu F_z``, moments by ``mu F_z a``.
The observed order of convergence is the mean of ``log2(e(n) / e(2n))`` over the
doublings of the grid sizes run (which should double: 50, 100, 200, 400).
The test suite runs the same cases on smaller grids.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from . import closed_form as cf
from . import kinematics as km
from .result import TestResult
from .scenario import loads_scenario
from .solve import solve

__all__ = ["CaseResult", "CASES", "run_validation", "format_table", "scenario_text"]

KB, A, B, MU, FZ = 7.6e6, 3.7e-3, 9e-3, 1.2, 65.0      # compound A, seed Table 2
MU_FZ = MU * FZ


@dataclass(frozen=True)
class CaseResult:
    name: str
    max_error: float          # on the finest grid (or the quantity the case checks)
    order: float | None       # observed convergence order, None where not meaningful
    passed: bool
    detail: str


CASES: dict[str, Callable[[Sequence[int]], CaseResult]] = {}


def case(name: str):
    def register(fn: Callable[[Sequence[int]], CaseResult]):
        CASES[name] = fn
        return fn
    return register


def scenario_text(nx: int, tests: str, *, ny: int = 1, pressure: str = '"parabolic"',
                  friction: str = 'law = "coulomb"\nmu = 1.2', machine: str = 'kind = "flat"',
                  tread_extra: str = "", solver: str = "bristle", carcass: str = "") -> str:
    """A compound-A scenario (k_b 7.6 N/mm^2, a 3.7 mm, b 9 mm) with the given tests."""
    return f"""
[scenario]
name = "validate"
solver = "{solver}"
[wheel]
radius = "41 mm"
width = "19 mm"
[contact]
half_length = "3.7 mm"
half_width = "9 mm"
pressure = {pressure}
[tread]
kb = "7.6 N/mm^2"
{tread_extra}
[friction]
{friction}
[carcass]
{carcass or 'model = "rigid"'}
[machine]
{machine}
[grid]
nx = {nx}
ny = {ny}
{tests}
"""


def _sweep(alpha_deg: str = "", kappa: str = "", extra: str = "") -> str:
    lines = ['[[test]]', 'name = "sweep"', 'speed = "3.7 km/h"', 'load = "65 N"']
    if alpha_deg:
        lines.append(f"slip_angle = {alpha_deg}")
    lines.append(f"slip_ratio = {kappa or 0.0}")
    return "\n".join(lines) + "\n" + extra


def _run(text: str) -> TestResult:
    result = solve(loads_scenario(text, source="<validate>"))
    if not result.success:
        raise RuntimeError(f"validation run failed: {result.message}")
    return result.tests[0]


def _order(errors: Sequence[float]) -> float | None:
    """Mean observed order ``log2(e_first / e_last) / (number of doublings)``."""
    if len(errors) < 2 or errors[0] <= 0 or errors[-1] <= 0:
        return None
    return math.log2(errors[0] / errors[-1]) / (len(errors) - 1)


def _halves(errors: Sequence[float], floor: float = 1e-9) -> bool:
    """True when the error falls at every doubling of n_x and, over the whole range,
    at least halves per doubling on average (mean observed order >= 1); an error already
    below ``floor`` counts as converged. The maximum over a sweep fluctuates with where
    the break-away point falls inside a cell, so single doublings may gain less."""
    if errors[-1] <= floor:
        return True
    falling = all(e1 < e0 for e0, e1 in zip(errors, errors[1:], strict=False))
    mean_order = math.log2(errors[0] / errors[-1]) / (len(errors) - 1)
    return falling and mean_order >= 1.0


def _against_closed_form(name: str, sizes: Sequence[int], tests: str, sigma_of,
                         kind: str = "y", ny: int = 1, pressure: str = '"parabolic"',
                         uniform: bool = False) -> CaseResult:
    """Max errors of F, M_z and stationary share on each grid; criteria at n_x = 200."""
    ef, em, el = [], [], []
    for nx in sizes:
        t = _run(scenario_text(nx, tests, ny=ny, pressure=pressure))
        sigma = sigma_of(t)
        f, m, lam = cf.brush_outputs(sigma, KB, A, MU, FZ, uniform)
        got_f = t.fy if kind == "y" else t.fx
        other = t.fx if kind == "y" else t.fy
        want_m = m if kind == "y" else np.zeros_like(m)
        ef.append(float(max(np.max(np.abs(got_f - f)), np.max(np.abs(other))) / MU_FZ))
        em.append(float(np.max(np.abs(t.mz - want_m)) / (MU_FZ * A)))
        el.append(float(np.max(np.abs(t.stationary_fraction - lam))))
    i = list(sizes).index(200) if 200 in sizes else len(sizes) - 1
    ok = ef[i] <= 0.005 and em[i] <= 0.01 and el[i] <= 0.01 and _halves(ef) and _halves(em)
    detail = (f"nx={sizes[i]}: F {ef[i]:.2e}, Mz {em[i]:.2e}, stationary {el[i]:.2e}; "
              f"F errors {', '.join(f'{e:.1e}' for e in ef)}; "
              f"Mz errors {', '.join(f'{e:.1e}' for e in em)}")
    return CaseResult(name, max(ef[-1], em[-1]), _order(ef), ok, detail)


ALPHAS = '{ start = "-60 deg", stop = "60 deg", num = 49 }'


@case("side slip, 1 row, alpha -60..60 deg")
def side_slip(sizes: Sequence[int]) -> CaseResult:
    return _against_closed_form("side slip, 1 row, alpha -60..60 deg", sizes,
                                _sweep(alpha_deg=ALPHAS), lambda t: np.tan(t.slip_angle))


@case("longitudinal slip, kappa -0.5..1.0")
def longitudinal(sizes: Sequence[int]) -> CaseResult:
    return _against_closed_form("longitudinal slip, kappa -0.5..1.0", sizes,
                                _sweep(kappa="{ start = -0.5, stop = 1.0, num = 31 }"),
                                lambda t: t.slip_ratio / (1 + t.slip_ratio), kind="x")


@case("five identical rows, side slip")
def identical_rows(sizes: Sequence[int]) -> CaseResult:
    return _against_closed_form("five identical rows, side slip", sizes,
                                _sweep(alpha_deg=ALPHAS), lambda t: np.tan(t.slip_angle), ny=5)


@case("uniform pressure, side slip")
def uniform(sizes: Sequence[int]) -> CaseResult:
    return _against_closed_form("uniform pressure, side slip", sizes, _sweep(alpha_deg=ALPHAS),
                                lambda t: np.tan(t.slip_angle), pressure='"uniform"',
                                uniform=True)


@case("zero slip, odd symmetry, full sliding")
def symmetry(sizes: Sequence[int]) -> CaseResult:
    nx = sizes[-1]
    t = _run(scenario_text(nx, _sweep(alpha_deg='["-20 deg", "0 deg", "20 deg", "80 deg"]')))
    zero = max(abs(t.fx[1]), abs(t.fy[1]), abs(t.mz[1]) / A) / MU_FZ
    odd = max(abs(t.fy[0] + t.fy[2]), abs(t.mz[0] + t.mz[2]) / A) / MU_FZ
    full = abs(abs(t.fy[3]) - MU_FZ) / MU_FZ
    err = max(zero, odd, full)
    return CaseResult("zero slip, odd symmetry, full sliding", err, None, err <= 1e-12,
                      f"zero {zero:.1e}, odd {odd:.1e}, full sliding {full:.1e} (of mu F_z)")


@case("transient step, uniform pressure (exact)")
def transient_step(sizes: Sequence[int]) -> CaseResult:
    """All-stick step from the undeformed state: F_y(s) = k_b tan(a) (2 a s - s^2/2), s <= 2a.

    Bristles present at the start carry s tan(alpha); those that entered later
    (a - x) tan(alpha). The kink sits on a cell boundary and the midpoint sums of the
    linear pieces are exact, so the discrete force equals the formula at every step.
    """
    nx = sizes[-1]
    alpha = math.radians(0.5)
    tests = ('[[test]]\nname = "step"\nkind = "transient"\nspeed = "3.7 km/h"\n'
             'load = "65 N"\ndistance = "10 mm"\nslip_angle = "0.5 deg"\nslip_ratio = 0.0\n')
    t = _run(scenario_text(nx, tests, pressure='"uniform"'))
    s = np.minimum(t.distance, 2 * A)
    want = KB * math.tan(alpha) * (2 * A * s - s**2 / 2)
    err = float(np.max(np.abs(t.fy - want)) / MU_FZ)
    stick = float(np.min(t.stationary_fraction))
    return CaseResult("transient step, uniform pressure (exact)", err, None,
                      err <= 1e-12 and stick == 1.0,
                      f"{t.n_points} steps, max error {err:.1e} of mu F_z, all stick: {stick == 1}")


@case("LAT100 disk field and slip-speed spread")
def lat100_field(sizes: Sequence[int]) -> CaseResult:
    """Base slip velocities of the solver's fields against treadsim.kinematics."""
    nx, ny, R, alpha = sizes[-1], 5, 0.1, math.radians(25)   # odd ny: a row at y = 0
    tests = ('[[test]]\nname = "point"\nspeed = "6.5 km/h"\nload = "65 N"\n'
             'slip_angle = "25 deg"\nslip_ratio = 0.0\nfields = true\n')
    t = _run(scenario_text(nx, tests, ny=ny,
                           machine='kind = "lat100"\ntrack_radius = "100 mm"'))
    f = t.fields
    assert f is not None
    vt = 6.5 / 3.6
    xx, yy = np.meshgrid(f.x[0], f.y[0])
    exact = km.base_slip_velocity(xx, yy, alpha, R, vt, km.free_rolling_speed(vt, alpha))
    field_err = float(np.max(np.hypot(f.vsx[0] - exact[..., 0], f.vsy[0] - exact[..., 1])) / vt)
    speeds = np.hypot(f.vsx[0], f.vsy[0])
    dx, dy = 2 * A / nx, 2 * B / ny
    spread = km.slip_speed_spread(A - dx / 2, B - dy / 2, alpha, R, vt)
    spread_err = abs((speeds.max() - speeds.min()) - spread.spread) / spread.spread
    err = max(field_err, spread_err)
    return CaseResult("LAT100 disk field and slip-speed spread", err, None, err <= 1e-12,
                      f"field {field_err:.1e} of V_t; Delta V_s {spread.spread * 3.6:.4f} km/h "
                      f"over cell centres, relative error {spread_err:.1e}")


@case("turn slip on a flat road equals the LAT100 track")
def turn_slip(sizes: Sequence[int]) -> CaseResult:
    nx = sizes[-1]
    sweep = '{ start = "0 deg", stop = "30 deg", num = 7 }'
    base = _sweep(alpha_deg=sweep)
    flat = _run(scenario_text(nx, base.replace('slip_ratio = 0.0',
                                               'slip_ratio = 0.0\npath_curvature = "10 /m"'),
                              ny=4))
    disk = _run(scenario_text(nx, base, ny=4, machine='kind = "lat100"\ntrack_radius = "100 mm"'))
    err = float(max(np.max(np.abs(flat.fy - disk.fy)), np.max(np.abs(flat.mz - disk.mz)) / A)
                / MU_FZ)
    return CaseResult("turn slip on a flat road equals the LAT100 track", err, None,
                      err <= 1e-12, f"max difference {err:.1e} of mu F_z")


EXPONENTIAL = ('law = "exponential"\nmu_static = 1.2\nmu_kinetic = 0.6\nv_c = "0.5 m/s"\n'
               'exponent = 1')


@case("exponential friction, LAT100, damped: grid convergence")
def exponential(sizes: Sequence[int]) -> CaseResult:
    """Self-convergence of F_y and M_z under refinement at the issue's LAT100 conditions.

    3.7 km/h, 65 N, mu_s 1.2, mu_k 0.6, v_c 0.5 m/s, tread loss factor 0.3 at 10 Hz
    (Kelvin-Voigt damping 2.0e6 N s/m^3, twice the bound q_z max(-dmu/dv) = 8.8e5).
    """
    tests = _sweep(alpha_deg='{ start = "0 deg", stop = "40 deg", num = 21 }')
    runs = [_run(scenario_text(nx, tests, ny=4, friction=EXPONENTIAL,
                               machine='kind = "lat100"\ntrack_radius = "100 mm"',
                               tread_extra='loss_factor = 0.3\nloss_frequency = "10 Hz"'))
            for nx in sizes]
    diffs = [float(max(np.max(np.abs(r1.fy - r0.fy)), np.max(np.abs(r1.mz - r0.mz)) / A)
                   / MU_FZ) for r0, r1 in zip(runs, runs[1:], strict=False)]
    ok = diffs[-1] <= 0.005 and all(d1 < d0 for d0, d1 in zip(diffs, diffs[1:], strict=False))
    return CaseResult("exponential friction, LAT100, damped: grid convergence", diffs[-1],
                      _order(diffs), ok,
                      "changes between grids " + ", ".join(f"{d:.1e}" for d in diffs)
                      + " of mu F_z")


def run_validation(sizes: Sequence[int] = (50, 100, 200, 400),
                   names: Sequence[str] | None = None) -> list[CaseResult]:
    """Run the named cases (default all) on the grids ``sizes`` (n_x)."""
    return [CASES[n](sizes) for n in (names or list(CASES))]


def format_table(results: Sequence[CaseResult]) -> str:
    width = max(len(r.name) for r in results)
    lines = [f"{'case':<{width}}  {'max error':>9}  {'order':>5}  result  detail"]
    for r in results:
        order = "-" if r.order is None else f"{r.order:.2f}"
        lines.append(f"{r.name:<{width}}  {r.max_error:9.2e}  {order:>5}  "
                     f"{'pass' if r.passed else 'FAIL':<6}  {r.detail}")
    return "\n".join(lines)


# the elastic-carcass cases register themselves in CASES
from . import validate_elastic  # noqa: E402, F401
