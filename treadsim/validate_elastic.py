"""``treadsim validate`` cases of the elastic carcass (``docs/physics.md`` Sect. 4).

Small-slip results derived by hand for an all-stick brush (uniform pressure, mu = 5):
the yaw twist in closed form on the grid, the relaxation length of a lateral shift, the
stretched string's steady state from its ODE, and the transient approach of the yaw twist,
the string and all lateral modes together from their closed-form Laplace transforms
(:mod:`treadsim.carcass_transient`); plus the stiff-carcass limit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

from .validate import CaseResult, _order, _run, case, scenario_text

__all__ = ["string_steady_force", "relaxation_length"]

KB, A, MU_FZ = 7.6e6, 3.7e-3, 1.2 * 65.0
STICK = 'law = "coulomb"\nmu = 5.0'


def relaxation_length(c: float, kb: float = KB, a: float = A) -> float:
    """L [m] of a shift mode of stiffness c [N/m]: ``L (exp(2a/L) - 1) - 2a = c / k_b``."""
    return brentq(lambda L: L * math.expm1(2 * a / L) - 2 * a - c / kb, 0.01 * a, 1e3)


def string_steady_force(S: float, kw: float, alpha: float, kb: float = KB,
                        a: float = A) -> float:
    """Steady all-stick F_y [N] of a brush on a stretched string (tension S [N],
    foundation kw [N/m^2]): ``-S w'' + (kw + kb) w = kb (t (a - x) + w(a))`` with
    ``w' = -+ w / sigma`` at ``x = +-a``, ``sigma = sqrt(S / kw)``, ``t = tan(alpha)``;
    ``F_y = kb int (t (a - x) - w + w(a)) dx``."""
    t = math.tan(alpha)
    K = kw + kb
    beta, sigma = math.sqrt(K / S), math.sqrt(S / kw)
    ch, sh = math.cosh(beta * a), math.sinh(beta * a)
    M = np.array([[ch, sh, kb / K - 1],
                  [beta * sh, beta * ch, 1 / sigma],
                  [-beta * sh - ch / sigma, beta * ch + sh / sigma, -kb / K / sigma]])
    rhs = np.array([0.0, kb * t / K, kb * t / K + kb * t * 2 * a / K / sigma])
    c_, s_, wa = np.linalg.solve(M, rhs)

    def w(x: float) -> float:
        return c_ * math.cosh(beta * x) + s_ * math.sinh(beta * x) + (kb * t * (a - x)
                                                                      + kb * wa) / K

    return quad(lambda x: kb * (t * (a - x) - w(x) + wa), -a, a, epsrel=1e-12)[0]


def _steady(nx: int, carcass: str, alpha: str = '"1 deg"', ny: int = 1,
            friction: str = STICK, pressure: str = '"uniform"', machine: str = 'kind = "flat"',
            tolerance: float = 1e-12):
    tests = ('[[test]]\nname = "t"\nspeed = "3.7 km/h"\nload = "65 N"\n'
             f'slip_angle = {alpha}\nslip_ratio = 0.0\n')
    text = scenario_text(nx, tests, ny=ny, friction=friction, pressure=pressure,
                         machine=machine, carcass=carcass)
    text = text.replace("[[test]]", f"[steady_state]\ntolerance = {tolerance}\n"
                                    "max_passes = 400\n\n[[test]]", 1)
    return _run(text)


@case("elastic: very stiff carcass equals the rigid solver")
def stiff_limit(sizes: Sequence[int]) -> CaseResult:
    nx = sizes[-1]
    alpha = '{ start = "0 deg", stop = "40 deg", num = 9 }'
    lat = 'kind = "lat100"\ntrack_radius = "100 mm"'
    friction = 'law = "coulomb"\nmu = 1.2'
    rigid = _steady(nx, "", alpha, ny=4, friction=friction, pressure='"parabolic"',
                    machine=lat)
    stiff = _steady(nx, 'model = "elastic"\nlateral_stiffness = "1e12 N/m"\n'
                        'longitudinal_stiffness = "1e12 N/m"\nyaw_stiffness = "1e9 N*m/rad"',
                    alpha, ny=4, friction=friction, pressure='"parabolic"', machine=lat)
    err = float(max(np.max(np.abs(stiff.fy - rigid.fy)),
                    np.max(np.abs(stiff.mz - rigid.mz)) / A) / MU_FZ)
    return CaseResult("elastic: very stiff carcass equals the rigid solver", err, None,
                      err <= 1e-6, f"max difference {err:.1e} of mu F_z (c_y 1e12 N/m)")


@case("elastic: yaw twist, steady all-stick (exact)")
def yaw_twist(sizes: Sequence[int]) -> CaseResult:
    """psi = t M / (c_psi - M), F_y = t C c_psi / (c_psi - M) with the grid sums
    C = k_b sum (a - x_i) dx and M = k_b sum (a - x_i) x_i dx."""
    nx, c_psi = sizes[-1], 0.5
    t = _steady(nx, f'model = "elastic"\nyaw_stiffness = "{c_psi} N*m/rad"')
    dx = 2 * A / nx
    x = -A + (np.arange(nx) + 0.5) * dx
    c, m = KB * np.sum(A - x) * dx, KB * np.sum((A - x) * x) * dx
    tan_a = math.tan(math.radians(1.0))
    err = abs(t.fy[0] / (tan_a * c * c_psi / (c_psi - m)) - 1)
    ok = err <= 3e-8                # the carcass iteration stops at 1e-12 m over 2a
    return CaseResult("elastic: yaw twist, steady all-stick (exact)", err, None, ok,
                      f"F_y {t.fy[0]:.6g} N vs {tan_a * c * c_psi / (c_psi - m):.6g} N "
                      f"(rigid {2 * KB * A**2 * tan_a:.6g} N)")


def _decay_length(t, force: np.ndarray, steady: float) -> float:
    """1 / (log-slope of steady - F between 20 and 30 mm of rolled distance)."""
    i1, i2 = np.searchsorted(t.distance, [0.02, 0.03])
    rate = math.log((steady - force[i1]) / (steady - force[i2])) / (t.distance[i2]
                                                                    - t.distance[i1])
    return 1.0 / rate


@case("elastic: relaxation length of the shift modes")
def relaxation(sizes: Sequence[int]) -> CaseResult:
    """A step of slip from the undeformed state, all stick: the steady state is the rigid
    brush's, reached as exp(-s/L) with L from ``L (exp(2a/L) - 1) - 2a = c / k_b``, for the
    lateral (side slip) and the longitudinal (slip ratio) shift."""
    tan_a = math.tan(math.radians(1.0))
    want = relaxation_length(2e4)
    modes = {"lateral": ('lateral_stiffness = "2e4 N/m"', 'slip_angle = "1 deg"\n'
                         'slip_ratio = 0.0', "fy", KB * 2 * A**2 * tan_a),
             "longitudinal": ('longitudinal_stiffness = "2e4 N/m"', "slip_ratio = 0.01", "fx",
                              KB * 2 * A**2 * 0.01 / 1.01)}
    errors: dict[str, list[float]] = {name: [] for name in modes}
    for nx in sizes:
        for name, (carcass, slip, attr, steady) in modes.items():
            t = _transient(nx, carcass, slip)
            errors[name].append(abs(_decay_length(t, getattr(t, attr), steady) / want - 1))
    worst = max(e[-1] for e in errors.values())
    ok = worst <= 0.02 and all(all(e1 < e0 for e0, e1 in zip(e, e[1:], strict=False))
                               for e in errors.values())
    return CaseResult("elastic: relaxation length of the shift modes", worst,
                      _order(errors["lateral"]), ok,
                      f"L = {want * 1e3:.3f} mm by hand (C/c = {2 * KB * A**2 / 2e4 * 1e3:.3f} "
                      "mm); relative errors " + "; ".join(
                          f"{k} " + ", ".join(f"{x:.1e}" for x in v) for k, v in errors.items()))


def _transient(nx: int, carcass: str, slip: str):
    tests = ('[[test]]\nname = "t"\nkind = "transient"\nspeed = "3.7 km/h"\n'
             f'load = "65 N"\ndistance = "40 mm"\n{slip}\n')
    return _run(scenario_text(nx, tests, friction=STICK, pressure='"uniform"',
                              carcass=f'model = "elastic"\n{carcass}'))


@case("elastic: stretched string, steady all-stick")
def string(sizes: Sequence[int]) -> CaseResult:
    S, kw = 50.0, 1e6
    want = string_steady_force(S, kw, math.radians(1.0))
    errors = []
    for nx in sizes:
        t = _steady(nx, f'model = "elastic"\nstring_tension = "{S} N"\n'
                        f'string_foundation = "{kw} N/m^2"')
        errors.append(abs(t.fy[0] / want - 1))
    ok = errors[-1] <= 1e-4 and all(e1 < e0 for e0, e1 in zip(errors, errors[1:], strict=False))
    return CaseResult("elastic: stretched string, steady all-stick", errors[-1], _order(errors),
                      ok, f"F_y {want:.6g} N from the ODE (rigid "
                      f"{2 * KB * A**2 * math.tan(math.radians(1.0)):.6g} N); relative errors "
                      + ", ".join(f"{e:.1e}" for e in errors))


SPEED = 3.7 / 3.6                   # [m/s], the 3.7 km/h of the transient tests
TRANSIENT_DISTANCES = np.linspace(1.5e-3, 28.5e-3, 10)
"""Rolled distances [m] where the transient is compared (between the kinks at 2a k)."""


def _row_inertia(ny: int, kb: float = KB, b: float = 9e-3) -> float:
    """I = k_x sum_j y_j^2 dy [N] of n_y equal rows over the width 2b (k_x = k_b / 2b)."""
    dy = 2 * b / ny
    y = -b + (np.arange(ny) + 0.5) * dy
    return float(kb / (2 * b) * np.sum(y**2) * dy)


def _against_laplace(name: str, sizes: Sequence[int], carcass: str, model_of, ny: int,
                     quantities: dict[str, str]) -> CaseResult:
    """Step of 1 deg from rest, all stick: the grid transient against the inverse Laplace
    transform of the closed-form response (:mod:`treadsim.carcass_transient`). Error: max
    over the distances of |grid - exact| / max |exact| per quantity; passes when it falls
    at every doubling of n_x and is first order with a constant below 1 (error n_x <= 1)."""
    from .carcass_transient import step_response

    slip = math.tan(math.radians(1.0))
    model = model_of(_row_inertia(ny))
    exact = {q: step_response(model, slip, TRANSIENT_DISTANCES, q) for q in quantities}
    tests = ('[[test]]\nname = "t"\nkind = "transient"\nspeed = "3.7 km/h"\nload = "65 N"\n'
             'distance = "30 mm"\nslip_angle = "1 deg"\nslip_ratio = 0.0\n')
    errors: list[float] = []
    for nx in sizes:
        t = _run(scenario_text(nx, tests, ny=ny, friction=STICK, pressure='"uniform"',
                               carcass=f'model = "elastic"\n{carcass}'))
        errors.append(max(
            float(np.max(np.abs(np.interp(TRANSIENT_DISTANCES, t.distance,
                                          getattr(t, attr)) - exact[q]))
                  / np.max(np.abs(exact[q])))
            for q, attr in quantities.items()))
    falling = all(e1 < e0 for e0, e1 in zip(errors, errors[1:], strict=False))
    ok = falling and errors[-1] * sizes[-1] <= 1.0
    peak = exact["fy"] / exact["fy"][-1]
    return CaseResult(name, errors[-1], _order(errors), ok,
                      f"exact F_y/F_y(28.5 mm) spans {peak.min():.3f}..{peak.max():.3f}; "
                      "errors " + ", ".join(f"{e:.1e}" for e in errors)
                      + " (" + ", ".join(quantities) + ")")


@case("elastic: yaw twist, transient approach (Laplace)")
def yaw_transient(sizes: Sequence[int]) -> CaseResult:
    """c_psi = 0.5 N m/rad with a damper, four rows (the lengthwise shear of the twist):
    the approach overshoots (the delay equation has complex roots)."""
    from .carcass_transient import AllStickCarcass

    return _against_laplace(
        "elastic: yaw twist, transient approach (Laplace)", sizes,
        'yaw_stiffness = "0.5 N*m/rad"\nyaw_damping = "1e-3 N*m*s/rad"',
        lambda inertia: AllStickCarcass(k=KB, a=A, speed=SPEED, c_psi=0.5, d_psi=1e-3,
                                        inertia_x=inertia),
        ny=4, quantities={"fy": "fy", "mz": "mz", "psi": "carcass_psi"})


@case("elastic: stretched string, transient approach (Laplace)")
def string_transient(sizes: Sequence[int]) -> CaseResult:
    from .carcass_transient import AllStickCarcass

    return _against_laplace(
        "elastic: stretched string, transient approach (Laplace)", sizes,
        'string_tension = "50 N"\nstring_foundation = "1e6 N/m^2"',
        lambda inertia: AllStickCarcass(k=KB, a=A, tension=50.0, foundation=1e6),
        ny=1, quantities={"fy": "fy", "mz": "mz"})


@case("elastic: all lateral modes with dampers, transient (Laplace)")
def lateral_modes_transient(sizes: Sequence[int]) -> CaseResult:
    """Lateral shift, yaw twist and string together (they act in series), all damped."""
    from .carcass_transient import AllStickCarcass

    return _against_laplace(
        "elastic: all lateral modes with dampers, transient (Laplace)", sizes,
        'lateral_stiffness = "4e4 N/m"\nlateral_damping = "10 N*s/m"\n'
        'yaw_stiffness = "0.5 N*m/rad"\nyaw_damping = "1e-3 N*m*s/rad"\n'
        'string_tension = "50 N"\nstring_foundation = "1e6 N/m^2"',
        lambda inertia: AllStickCarcass(k=KB, a=A, speed=SPEED, c_v=4e4, d_v=10.0,
                                        c_psi=0.5, d_psi=1e-3, inertia_x=inertia,
                                        tension=50.0, foundation=1e6),
        ny=4, quantities={"fy": "fy", "mz": "mz", "v": "carcass_v", "psi": "carcass_psi"})
